//! `fisx report` on a fixture runs folder: the fixture's numbers land in the right cells, and
//! every figure decodes and is not blank.

mod common;
use common::*;
use fisx::eval::EvalConfig;
use fisx::kinds::train_defaults;
use fisx::models::{PredictorConfig, StateKind, TrunkConfig};
use fisx::rundir::config::{CriticRun, PredictorRun, TrunkRun};
use fisx::rundir::{Kind, KindConfig, RunConfig, RunState, Status};
use fisx::sim::Preset;
use serde_json::json;
use std::fs;
use std::path::Path;

fn config(kind: Kind, name: &str, predictor: Option<PredictorConfig>) -> RunConfig {
    let (train, eval) = (train_defaults(kind, Preset::Lab), EvalConfig::paper(Preset::Lab));
    let model = predictor.as_ref().map(|p| p.name()).unwrap_or_else(|| kind.name().to_string());
    let spec = match kind {
        Kind::Predictor => KindConfig::Predictor(PredictorRun {
            dataset: "../data".into(),
            predictor: predictor.unwrap(),
            train,
            eval,
        }),
        Kind::Critic => KindConfig::Critic(CriticRun {
            dataset: "../data".into(),
            predictor_run: Some("../p1".into()),
            trunk: TrunkConfig::default(),
            train,
            eval,
        }),
        _ => KindConfig::Bc(TrunkRun { dataset: "../data".into(), trunk: TrunkConfig::default(), train, eval }),
    };
    RunConfig::new(name.into(), 1, "lab", &model, spec)
}

fn done(dir: &Path) {
    let mut st = Status::new("done", 10);
    st.state = RunState::Done;
    st.step = 10;
    fs::write(dir.join("status.json"), serde_json::to_string(&st).unwrap()).unwrap();
}

fn rate(k: u64, n: u64) -> serde_json::Value {
    json!({"successes": k, "trials": n, "rate": k as f64 / n as f64, "ci95": [0.0, 1.0]})
}

fn closed_loop(k: u64, n: u64, dtw: f64) -> serde_json::Value {
    json!({
        "success": rate(k, n),
        "per_class": [["trash-can", rate(k.min(3), 3)], ["cone", rate(0, 3)], ["volleyball", rate(1, 4)]],
        "outcomes": [["success", k], ["collision", 1], ["out-of-bounds", 0], ["timeout", n - k - 1]],
        "dtw": {"mean": dtw, "std": 1.25, "n": 10},
        "distractor_success": rate(2, 4),
        "distractor_dtw": {"mean": 9.5, "std": 0.5, "n": 4},
        "decision_ms_median": 21.5, "decision_ms_p90": 30.25
    })
}

/// A closed-loop result whose decisions were compared with the privileged policy's: 30
/// decisions, 20 of them with the target in view.
fn closed_loop_steering(k: u64, n: u64, dtw: f64) -> serde_json::Value {
    let part = |d: u64, mean: f64, on: u64| json!({"decisions": d, "mean_abs_deg": mean, "on_course": rate(on, d)});
    let mut c = closed_loop(k, n, dtw);
    c["steering"] =
        json!({"all": part(30, 6.5, 18), "target_in_view": part(20, 4.0, 15), "target_out_of_view": part(10, 11.5, 3)});
    c
}

fn ranking() -> serde_json::Value {
    json!({
        "split": "test", "states": 256, "candidates": 16, "candidate_mode": "uniform", "max_deg": 30.0,
        "exclude_deg": 1.0, "top": 3, "chance": 0.1875,
        "model": rate(64, 256), "oracle": rate(200, 256), "command": rate(110, 256),
        "heading_error_deg": {"model": {"mean": 12.5, "std": 3.0, "n": 256}, "oracle": null, "command": null,
            "random": {"mean": 15.9, "std": 1.0, "n": 256}},
        "within_state_correlation": {"mean": 0.25, "std": 0.5, "n": 256},
        "cues": {"distance_between_states": 0.794, "score_between_states": 0.981, "score_vs_distance_across_states": 0.912,
            "distance_vs_sharpness_across_states": 0.834,
            "score_vs_sharpness": {"mean": -0.302, "std": 0.57, "n": 256},
            "distance_vs_sharpness": {"mean": 0.425, "std": 0.54, "n": 256},
            "sharpness_vs_offset": {"mean": 0.49, "std": 0.35, "n": 256},
            "blurriest_first": rate(120, 256)}
    })
}

/// Every heading change predicted at SSIM 0.6 (copy 0.4), panning 0.2 px per degree where
/// the truth pans 0.9.
fn counterfactual() -> serde_json::Value {
    let ms = |m: f64| json!({"mean": m, "std": 0.1, "n": 128});
    let offsets: Vec<serde_json::Value> = fisx::eval::counterfactual::OFFSETS_DEG
        .iter()
        .map(|&o| {
            let o = o as f64;
            json!({"offset_deg": o, "ssim": ms(0.6), "l1": ms(0.05), "copy_ssim": ms(0.4), "shift_px": ms(0.2 * o), "true_shift_px": ms(0.9 * o)})
        })
        .collect();
    json!({"split": "test", "states": 128, "offsets": offsets, "sensitivity": ms(0.01), "true_sensitivity": ms(0.05)})
}

fn fixture(root: &Path) {
    let pc = PredictorConfig::variant(StateKind::Conv, true);
    let runs = [
        (
            "p1",
            config(Kind::Predictor, "lab/predictor-stoch-conv/seed1", Some(pc.clone())),
            json!({"format_version": 2, "name": "lab/predictor-stoch-conv/seed1", "kind": "predictor", "model": "stoch-conv", "preset": "lab", "params": 1000, "ssim": {"convention": "wang", "ssim": {"mean": 0.6123, "std": 0.0456, "n": 500}, "ssim_svg": {"mean": 0.8123, "std": 0.0222, "n": 500}, "psnr": {"mean": 21.0, "std": 1.0, "n": 500}, "copy_ssim": {"mean": 0.5555, "std": 0.1, "n": 500}, "copy_ssim_svg": {"mean": 0.7777, "std": 0.05, "n": 500}, "copy_psnr": {"mean": 18.5, "std": 2.0, "n": 500}, "action_sensitivity": {"mean": 0.02, "std": 0.01, "n": 500}}, "counterfactual": counterfactual(), "train_s": 100.0, "eval_s": 5.0, "peak_memory_mib": 812.4, "stolen_share": 0.0312, "machine": {"cpu": "Test CPU A", "kernels": "kernels avx2 on a CPU with avx2"}}),
        ),
        (
            "c1",
            config(Kind::Critic, "lab/stoch-conv/seed1", Some(pc.clone())),
            json!({"format_version": 2, "name": "lab/stoch-conv/seed1", "kind": "critic", "model": "stoch-conv", "preset": "lab", "params": 100, "closed_loop": closed_loop_steering(7, 10, 12.5), "hard": closed_loop(2, 6, 0.0), "ranking": ranking(), "train_s": 50.0, "eval_s": 20.0}),
        ),
        (
            "b1",
            config(Kind::Bc, "lab/bc/seed1", None),
            json!({"format_version": 2, "name": "lab/bc/seed1", "kind": "bc", "model": "bc", "preset": "lab", "params": 100, "closed_loop": closed_loop(4, 10, 30.75), "hard": closed_loop(5, 6, 0.0), "train_s": 10.0, "eval_s": 2.0}),
        ),
    ];
    for (id, cfg, res) in runs {
        let dir = root.join(id);
        fs::create_dir_all(&dir).unwrap();
        fs::write(dir.join("config.toml"), cfg.to_toml()).unwrap();
        fs::write(dir.join("results.json"), res.to_string()).unwrap();
        done(&dir);
        let mut metrics: String = (1..=20)
            .map(|s| format!("{{\"step\":{},\"split\":\"train\",\"loss\":{}}}\n", s * 10, 1.0 / s as f64))
            .collect();
        if id == "p1" {
            // The predictor's counterfactual curve at two test evaluations; the second has no
            // slope (left out where undefined).
            metrics += "{\"step\":100,\"split\":\"test\",\"loss\":0.2,\"time_s\":60.0,\"cf_ssim\":0.35,\"cf_pan_slope\":0.05,\"cf_sensitivity\":0.1}\n";
            metrics += "{\"step\":200,\"split\":\"test\",\"loss\":0.1,\"time_s\":150.0,\"cf_ssim\":0.41,\"cf_sensitivity\":0.25}\n";
        }
        fs::write(dir.join("metrics.jsonl"), metrics).unwrap();
        if id == "c1" {
            // A run from before results recorded the machine: its log's start line names the kernels.
            let line = "[1] run c1 (lab/stoch-conv/seed1) starting: critic; kernels avx512 on a CPU with avx512\n";
            fs::write(dir.join("log.txt"), line).unwrap();
        }
        if id != "p1" {
            // The same ten scenarios for both models: the critic succeeds in the first 7, BC in
            // the first 4 (its results.json says so too).
            let wins = if id == "c1" { 7 } else { 4 };
            let lines: String = (1..=10u64)
                .map(|seed| {
                    let outcome = if seed <= wins { "success" } else { "timeout" };
                    let mut trial = json!({"preset": "lab", "class": "cone", "scenario_seed": seed, "distractor": false, "outcome": outcome, "steps": 3,
                        "path": [[0.0, 0.0, 0.0], [0.2, 0.05, 0.1], [0.4, 0.1, 0.1]], "expert_path": [[0.0, 0.0], [0.2, 0.0], [0.45, 0.05]],
                        "target": [0.8, 0.1], "dtw": 0.3, "decision_ms_median": 20.0});
                    if id == "c1" {
                        // The critic's decisions: the first trial loses the target at its second decision.
                        let seen = |v: bool| json!({"aim_deg": 1.0, "chosen_deg": 2.0, "target_in_view": v});
                        trial["decisions"] = json!([seen(true), seen(seed != 1), seen(true)]);
                        if seed == 2 {
                            // ... and the second turns to the candidates' edge, 30 degrees off.
                            trial["decisions"][0] = json!({"aim_deg": 0.0, "chosen_deg": 30.0, "target_in_view": true});
                        }
                    }
                    format!("{trial}\n")
                })
                .collect();
            // Six hard-protocol scenarios of their own: the critic succeeds in the first 2, BC in
            // the first 5. They must not enter the standard comparison.
            let hard_wins = if id == "c1" { 2 } else { 5 };
            let hard: String = (101..=106u64)
                .map(|seed| {
                    let outcome = if seed - 100 <= hard_wins { "success" } else { "collision" };
                    let trial = json!({"preset": "lab", "class": "cone", "scenario_seed": seed, "distractor": false, "protocol": "hard",
                        "outcome": outcome, "steps": 3, "path": [[0.0, 0.0, 0.0], [0.2, 0.05, 0.1]], "expert_path": null,
                        "target": [0.8, 0.1], "dtw": null, "decision_ms_median": 20.0});
                    format!("{trial}\n")
                })
                .collect();
            fs::write(dir.join("trials.jsonl"), lines + &hard).unwrap();
        }
    }
}

#[test]
fn report_cells_hold_the_fixture_numbers_and_figures_are_real() {
    let d = tempfile::tempdir().unwrap();
    let root = d.path().join("runs/fixture");
    fixture(&root);
    let out = ok(d.path(), &["report", "runs/fixture", "--out", "rep"]);
    assert!(out.contains("rep/report.md"), "{out}");
    let md = fs::read_to_string(d.path().join("rep/report.md")).unwrap();
    // The runs' own machines, not the writer's: recorded, from the log, or not at all.
    assert!(md.contains("  - Test CPU A; kernels avx2 on a CPU with avx2: 1 of 3 runs\n"), "{md}");
    assert!(md.contains("  - CPU not recorded; kernels avx512 on a CPU with avx512: 1 of 3 runs\n"), "{md}");
    let row = |label: &str| {
        md.lines()
            .find(|l| l.starts_with(&format!("| {label} |")))
            .unwrap_or_else(|| panic!("no row {label}:\n{md}"))
            .to_string()
    };
    // Table 1: the predictor's SSIM beside the paper's.
    let ssim = row("Stoch Conv State");
    assert!(ssim.contains("| 0.6123 ± 0.0456 |") && ssim.contains("0.7436 ± 0.0153"), "{ssim}");
    assert!(row("Det Conv State").contains("no data"));
    // Both SSIM conventions and PSNR, and the copy-the-current-frame baseline on the same pairs.
    assert!(ssim.contains("| 0.8123 ± 0.0222 |") && ssim.contains("| 21.00 ± 1.00 |"), "{ssim}");
    let copy = row("Copy the current frame (baseline)");
    assert!(
        copy.starts_with(
            "| Copy the current frame (baseline) | 0.5555 ± 0.1000 | n/a | n/a | 0.7777 ± 0.0500 | 18.50 ± 2.00 |"
        ),
        "{copy}"
    );
    // Counterfactual quality: per heading change, the pan predicted / true and its slope, the sensitivities.
    let cf = md.lines().find(|l| l.starts_with("| Stoch Conv State | 0.600 |")).unwrap_or_else(|| panic!("{md}"));
    assert!(cf.ends_with("| 0.600 | 4.0 / 18.0 | 0.22 | 0.0100 / 0.0500 (20%) |"), "{cf}");
    let cf_copy = md.lines().find(|l| l.starts_with("| Copy the current frame (baseline) | 0.400 |")).unwrap();
    assert!(cf_copy.contains("| 0.400 | 0 / 18.0 | 0 |"), "{cf_copy}");
    // ... and over training, at each test evaluation, with its figure against minutes.
    let curve = md.lines().find(|l| l.starts_with("| Stoch Conv State | lab |")).unwrap_or_else(|| panic!("{md}"));
    assert_eq!(curve, "| Stoch Conv State | lab | 100 → 200 | 1.0 → 2.5 | 10% → 25% | 0.05 → n/a | 0.350 → 0.410 |");
    assert!(d.path().join("rep/counterfactual_curve_lab.png").exists());
    let offsets = fs::read_to_string(d.path().join("rep/counterfactual_offsets.csv")).unwrap();
    assert_eq!(offsets.lines().count(), 1 + fisx::eval::counterfactual::OFFSETS_DEG.len(), "{offsets}");
    // Table 2: per-target cells, the mean with its Wilson interval and count, the paper beside.
    let sc = md.lines().find(|l| l.starts_with("| Stoch. Conv State |") && l.contains("(3/3)")).unwrap();
    assert!(sc.contains("| 100% [44–100] (3/3) | 0% [0–56] (0/3) | 25% [5–70] (1/4) | 70% [40–89] (7/10) |"), "{sc}");
    assert!(sc.ends_with("| 100% | 89% | 94% | 94% |"), "{sc}");
    let bc = md.lines().find(|l| l.starts_with("| Behavioral Cloning |") && l.contains("(4/10)")).unwrap();
    assert!(bc.contains("40% [17–69] (4/10)"), "{bc}");
    assert!(row("Det. Linear State").contains("no data"));
    // The ranking diagnostic: rate, oracle, noise-free command, the gap closed ((25 - 18.75) / (43 - 18.75)),
    // heading error [random], correlation.
    let rk = md.lines().find(|l| l.starts_with("| Stoch. Conv State |") && l.contains("(64/256)")).unwrap();
    assert!(
        rk.contains("| 25% [20–31] (64/256) | 78% [73–83] (200/256) | 43% [37–49] (110/256) | 26% | 12.5 ± 3.0 [15.9] | 0.25 ± 0.50 |"),
        "{rk}"
    );
    // What the scores follow: shares between states, the sharpness correlations, the blur ranking.
    let cues = md.lines().find(|l| l.starts_with("| Stoch. Conv State | 79% |")).unwrap_or_else(|| panic!("{md}"));
    assert_eq!(
        cues,
        "| Stoch. Conv State | 79% | 98% | 0.91 | 0.83 | 0.49 ± 0.35 | -0.30 ± 0.57 | 47% [41–53] (120/256) |"
    );
    // DTW, distractor and latency.
    let dtw_row = md.lines().find(|l| l.starts_with("| Stoch. Conv State |") && l.contains("12.50 ± 1.25")).unwrap();
    assert!(dtw_row.contains("9.50 ± 0.50") && dtw_row.contains("5.98 (FutureSim-Stoch)"), "{dtw_row}");
    assert!(
        md.contains("| Stoch. Conv State | 21.5 | 30.2 |") || md.contains("| Stoch. Conv State | 21.5 | 30.3 |"),
        "latency row"
    );
    // An honest line where the paper lies outside fisx's interval (BC 37% is inside [17-69]; stoch-conv 94% is outside [40-89]).
    assert!(md.contains("Stoch. Conv State on `lab`: fisx measures 70% where the paper reports 94%"), "{md}");
    // Peak memory and stolen time per run kind: recorded by the predictor run, not by results
    // written before they existed.
    assert!(md.contains("| predictor | 1 | 100 | 5 | 812 | 3.1 |"), "{md}");
    assert!(md.contains("| bc | 1 | 10 | 2 | not recorded | not recorded |"), "{md}");
    let ends = md.lines().find(|l| l.starts_with("| Behavioral Cloning | 10 |")).unwrap();
    assert_eq!(ends, "| Behavioral Cloning | 10 | 4 (40%) | 1 (10%) | 0 (0%) | 5 (50%) |");
    // Paired over the same ten scenarios: 4 both, 3 only the critic, 3 neither.
    let (diff, lo, hi) = fisx::eval::metrics::paired_difference(4, 3, 0, 3);
    let cell = format!("| {:+.0} [{:+.0}, {:+.0}] |", 100.0 * diff, 100.0 * lo, 100.0 * hi);
    let paired = md.lines().find(|l| l.starts_with("| Stoch. Conv State vs Behavioral Cloning |")).unwrap();
    assert!(paired.contains("| 10 (1) | 3 / 0 |") && paired.contains(&cell), "{paired} {cell}");
    let verdict = if lo > 0.0 { "as the paper" } else { "not separated" };
    assert!(paired.ends_with(&format!("| {verdict} |")), "{paired}");
    // The hard protocol's own table, outcomes and paired rows (its six scenarios only).
    let hard = &md[md.find("## Hard protocol").expect("a hard protocol section")..];
    let sc = hard.lines().find(|l| l.starts_with("| Stoch. Conv State |")).unwrap();
    assert!(sc.ends_with("| 33% [10–70] (2/6) | 70% [40–89] (7/10) |"), "{sc}");
    assert!(hard.contains("| Behavioral Cloning | 6 | 5 (83%) | 1 (17%) |"), "{hard}");
    let (diff, lo, hi) = fisx::eval::metrics::paired_difference(2, 0, 3, 1);
    let cell = format!("| {:+.0} [{:+.0}, {:+.0}] |", 100.0 * diff, 100.0 * lo, 100.0 * hi);
    let hp = hard.lines().find(|l| l.starts_with("| Stoch. Conv State vs Behavioral Cloning |")).unwrap();
    assert!(hp.contains("| 6 (1) | 0 / 3 |") && hp.contains(&cell), "{hp} {cell}");
    // Steering on the models' own states: the critic's decisions pooled, beside its error on the
    // expert's states; BC recorded none.
    let steer = &md[md.find("## Steering on the model's own states").expect("a steering section")..];
    let sc = steer.lines().find(|l| l.starts_with("| Stoch. Conv State |")).unwrap();
    let on = fisx::eval::Rate::of(18, 30).cell();
    // Lost the target: one trial of ten, at decision 1, 0.60 m from the target's centre; one wrong
    // turn to the edge (both from trials.jsonl).
    let (lost, edge) = (fisx::eval::Rate::of(1, 10).cell(), fisx::eval::Rate::of(1, 10).cell());
    assert_eq!(
        sc,
        format!(
            "| Stoch. Conv State | 70% [40–89] (7/10) | 12.5 ± 3.0 | 6.5 (30) | {on} | 4.0 (20) | 11.5 (10) | {lost} | 0.60 ± 0.00 | 1.0 ± 0.0 | {edge} |"
        )
    );
    let bc = steer.lines().find(|l| l.starts_with("| Behavioral Cloning |")).unwrap();
    assert!(bc.ends_with(&format!("{}|", "| no data ".repeat(8))), "{bc}");
    // CSV and JSON.
    let csv = fs::read_to_string(d.path().join("rep/ssim.csv")).unwrap();
    assert!(csv.lines().next().unwrap().starts_with("Model,fisx lab"));
    let js: serde_json::Value =
        serde_json::from_str(&fs::read_to_string(d.path().join("rep/report.json")).unwrap()).unwrap();
    assert_eq!(js["runs"].as_array().unwrap().len(), 3);
    // Figures decode and are not blank.
    let mut n = 0;
    for e in fs::read_dir(d.path().join("rep")).unwrap().flatten() {
        if e.path().extension().is_some_and(|x| x == "png") {
            let img = image::open(e.path()).unwrap().to_rgb8();
            let first = img.get_pixel(0, 0).0;
            assert!(img.pixels().any(|p| p.0 != first), "{} is blank", e.path().display());
            n += 1;
        }
    }
    assert!(n >= 3, "curves, success bars and trajectories: {n} figures");
}
