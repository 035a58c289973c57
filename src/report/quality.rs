//! The predictors' sections: test SSIM beside the paper's Table 1 (two SSIM conventions, PSNR,
//! the copy-the-current-frame baseline) and counterfactual quality, the futures of turns
//! against what the simulator renders for them.

use super::collect::{predictor_rows, Record, Row};
use super::{cell_mean, datasets_of, pair, predictor_of, runs_of, Table, NO_DATA};
use crate::eval::counterfactual::{Counterfactual, OFFSETS_DEG};
use crate::eval::{paper, MeanStd, SsimResult};
use crate::rundir::{self, Kind, RunState};
use crate::train::MetricSplit;
use std::fmt::Write as _;

/// The finished predictor runs of `row` on `dataset`.
fn predictor_runs<'a>(recs: &'a [Record], row: &Row, dataset: &str) -> Vec<&'a Record> {
    runs_of(recs, row.model, dataset, &[Kind::Predictor]).into_iter().filter(|r| row.holds(r)).collect()
}

/// The copy baseline is measured in every predictor run on the same pairs or states (one set
/// per seed): one finished predictor run per seed that has it, so that a seed counts once.
fn one_per_seed<'a>(recs: &'a [Record], dataset: &str, has: impl Fn(&Record) -> bool) -> Vec<&'a Record> {
    let mut seen = Vec::new();
    recs.iter()
        .filter(|r| r.dataset == dataset && r.kind == Kind::Predictor && r.state == RunState::Done && has(r))
        .filter(|r| {
            let fresh = !seen.contains(&r.seed);
            seen.push(r.seed);
            fresh
        })
        .collect()
}

/// Table 1: SSIM under both conventions and PSNR, with the copy baseline's row.
pub fn ssim_section(recs: &[Record], md: &mut String) -> Table {
    let _ = writeln!(md, "## Predicted image quality (paper Table 1)\n");
    let _ = writeln!(
        md,
        "SSIM between the image predicted from (I_t, expert a_t) and the true I_t+1 on test pairs; stochastic models sample \
         z from the prior; mean ± std over pairs (over seeds when several). Two conventions: Wang et al. 2004 (fisx's \
         default: 11x11 Gaussian window, sigma 1.5, data range 1) and SVG's `eval_seq`, the code the paper's evaluation \
         most likely used (old scikit-image `compare_ssim` per channel with its defaults: 7x7 uniform window, sample \
         covariance, and for float images a data range of 2, which raises every value). Copy the current frame: I_t \
         itself as the prediction, on the same pairs; a predictor must beat \"nothing moves\". Action sensitivity is the \
         mean per-pixel difference between the predictions for a 15 degree turn left and right from the same frame: near \
         zero, the predictor ignores the action and a critic on it cannot tell candidates apart.\n"
    );
    let mut t = Table { name: "ssim".into(), header: vec!["Model".into()], rows: vec![] };
    let ds: Vec<String> = datasets_of(recs, "lab").into_iter().chain(datasets_of(recs, "sim")).collect();
    for d in &ds {
        t.header.push(format!("fisx {d}"));
    }
    t.header.extend(["paper Lab".into(), "paper Sim".into()]);
    for d in &ds {
        t.header.push(format!("SVG convention {d}"));
    }
    for d in &ds {
        t.header.push(format!("PSNR (dB) {d}"));
    }
    for d in &ds {
        t.header.push(format!("action sensitivity {d}"));
    }
    let field = |runs: &[&Record], f: fn(&SsimResult) -> &MeanStd, digits: usize| {
        cell_mean(runs, |r| predictor_of(r).map(|p| pair(f(&p.ssim))), digits)
    };
    for row in predictor_rows(&recs.iter().collect::<Vec<_>>()) {
        let mut cells = vec![row.label.clone()];
        let runs: Vec<Vec<&Record>> = ds.iter().map(|d| predictor_runs(recs, &row, d)).collect();
        cells.extend(runs.iter().map(|r| field(r, |s| &s.ssim, 4)));
        let (pl, ps) = paper::ssim(row.model);
        cells.extend([pl.to_string(), ps.to_string()]);
        cells.extend(runs.iter().map(|r| field(r, |s| &s.ssim_svg, 4)));
        cells.extend(runs.iter().map(|r| field(r, |s| &s.psnr, 2)));
        cells.extend(runs.iter().map(|r| field(r, |s| &s.action_sensitivity, 4)));
        t.rows.push(cells);
    }
    let copies: Vec<Vec<&Record>> = ds
        .iter()
        .map(|d| one_per_seed(recs, d, |r| predictor_of(r).is_some_and(|p| p.ssim.copy_ssim.mean.is_finite())))
        .collect();
    let mut cells = vec!["Copy the current frame (baseline)".to_string()];
    cells.extend(copies.iter().map(|r| field(r, |s| &s.copy_ssim, 4)));
    cells.extend(["n/a".to_string(), "n/a".to_string()]);
    cells.extend(copies.iter().map(|r| field(r, |s| &s.copy_ssim_svg, 4)));
    cells.extend(copies.iter().map(|r| field(r, |s| &s.copy_psnr, 2)));
    cells.extend(copies.iter().map(|r| if r.is_empty() { NO_DATA.into() } else { "0 (ignores the action)".into() }));
    t.rows.push(cells);
    let _ = writeln!(md, "{}", t.markdown());
    t
}

/// The offsets shown as columns (the table keeps +-5 and +-15 in its CSV only).
const SHOWN_DEG: [f32; 7] = [-30.0, -20.0, -10.0, 0.0, 10.0, 20.0, 30.0];

fn counterfactual_of(r: &Record) -> Option<&Counterfactual> {
    predictor_of(r)?.counterfactual.as_ref()
}

/// Mean over runs (seeds) of a per-run value, or `None` without data.
fn mean_over(runs: &[&Record], get: impl Fn(&Counterfactual) -> f64) -> Option<f64> {
    let v: Vec<f64> = runs.iter().filter_map(|r| counterfactual_of(r)).map(get).filter(|x| x.is_finite()).collect();
    (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64)
}

fn offset(c: &Counterfactual, deg: f32) -> &crate::eval::counterfactual::OffsetQuality {
    c.offsets.iter().find(|o| o.offset_deg == deg).expect("every offset is measured")
}

/// Counterfactual quality, one table per dataset.
pub fn counterfactual_section(recs: &[Record], md: &mut String) -> Vec<Table> {
    let ds: Vec<String> = datasets_of(recs, "lab").into_iter().chain(datasets_of(recs, "sim")).collect();
    let rows = predictor_rows(&recs.iter().collect::<Vec<_>>());
    let any = recs.iter().any(|r| counterfactual_of(r).is_some());
    if !any && !recs.iter().any(|r| r.kind == Kind::Predictor) {
        return vec![];
    }
    let _ = writeln!(md, "## Counterfactual quality: predicted futures of turns against the rendered truth\n");
    let states = recs.iter().find_map(counterfactual_of).map(|c| c.states).unwrap_or(0);
    let pan_row = if recs.iter().filter_map(counterfactual_of).any(|c| c.pan_sensitivity.is_some()) {
        ", and the pan control the current frame moved by the true shift, its revealed edge repeating the edge column \
         (it knows how far each turn pans and nothing the turn brings into view: its sensitivity is what panning alone \
         reaches)"
    } else {
        ""
    };
    let _ = writeln!(
        md,
        "Test SSIM scores only the expert's action; the critic ranks candidates, so it depends on how well the futures of \
         other actions are predicted. On {states} held-out states (the same for every predictor of a dataset), each \
         heading change below is applied at the expert's step length and the prediction is scored against the view the \
         simulator renders for it (a recorded dataset cannot measure this). SSIM (Wang et al. 2004) per heading change, \
         mean over states; the copy row scores the current frame against the same truths{pan_row}. Pan: the horizontal image \
         shift (pixels) from the current frame at +20 degrees, predicted / true, and the slope of predicted on true \
         shift over all heading changes (1: the prediction pans as far as the view does; 0: not at all). Sensitivity: \
         mean |I(+15 deg) - I(-15 deg)| per pixel, predicted / true, and their ratio.\n"
    );
    let mut tables = Vec::new();
    for d in &ds {
        let mut t = Table { name: format!("counterfactual_{d}"), header: vec!["Model".into()], rows: vec![] };
        t.header.extend(SHOWN_DEG.iter().map(|o| format!("{o:+.0}°")));
        t.header.extend(["mean SSIM".into(), "pan at +20° (px)".into(), "pan slope".into(), "sensitivity".into()]);
        let mut skipped = Vec::new();
        for row in &rows {
            let runs = predictor_runs(recs, row, d);
            let mut cells = vec![row.label.clone()];
            let num = |v: Option<f64>, digits: usize| v.map_or(NO_DATA.to_string(), |x| format!("{x:.digits$}"));
            for &o in &SHOWN_DEG {
                cells.push(num(mean_over(&runs, |c| offset(c, o).ssim.mean), 3));
            }
            cells.push(num(mean_over(&runs, |c| c.mean_ssim().0), 3));
            let pan = mean_over(&runs, |c| offset(c, 20.0).shift_px.mean);
            let true_pan = mean_over(&runs, |c| offset(c, 20.0).true_shift_px.mean);
            cells.push(match (pan, true_pan) {
                (Some(p), Some(t)) => format!("{p:.1} / {t:.1}"),
                _ => NO_DATA.into(),
            });
            cells.push(num(mean_over(&runs, |c| c.shift_slope()), 2));
            let sens = mean_over(&runs, |c| c.sensitivity.mean);
            let true_sens = mean_over(&runs, |c| c.true_sensitivity.mean);
            cells.push(match (sens, true_sens) {
                (Some(s), Some(t)) => format!("{s:.4} / {t:.4} ({:.0}%)", 100.0 * s / t),
                _ => NO_DATA.into(),
            });
            if runs.iter().all(|r| counterfactual_of(r).is_none()) {
                if let Some(why) = runs.iter().find_map(|r| predictor_of(r)?.counterfactual_skipped.clone()) {
                    skipped.push(format!("{}: {why}", row.label));
                }
            }
            t.rows.push(cells);
        }
        // The copy baseline: the same states and truths in every run, so one run per seed.
        let copies = one_per_seed(recs, d, |r| counterfactual_of(r).is_some());
        let mut cells = vec!["Copy the current frame (baseline)".to_string()];
        let num = |v: Option<f64>| v.map_or(NO_DATA.to_string(), |x| format!("{x:.3}"));
        for &o in &SHOWN_DEG {
            cells.push(num(mean_over(&copies, |c| offset(c, o).copy_ssim.mean)));
        }
        cells.push(num(mean_over(&copies, |c| c.mean_ssim().1)));
        let true_pan = mean_over(&copies, |c| offset(c, 20.0).true_shift_px.mean);
        cells.push(true_pan.map_or(NO_DATA.into(), |t| format!("0 / {t:.1}")));
        cells.push(if copies.is_empty() { NO_DATA.into() } else { "0".into() });
        cells.push(if copies.is_empty() { NO_DATA.into() } else { "0 (ignores the action)".into() });
        t.rows.push(cells);
        // The pan-only control, from runs that measured it (older runs did not).
        let panned = one_per_seed(recs, d, |r| counterfactual_of(r).is_some_and(|c| c.pan_sensitivity.is_some()));
        if !panned.is_empty() {
            let mut cells = vec!["Pan the current frame by the true shift (control)".to_string()];
            for &o in &SHOWN_DEG {
                cells.push(num(mean_over(&panned, |c| offset(c, o).pan_ssim.as_ref().map_or(f64::NAN, |m| m.mean))));
            }
            cells.push(num(mean_over(&panned, Counterfactual::mean_pan_ssim)));
            let true_pan = mean_over(&panned, |c| offset(c, 20.0).true_shift_px.mean);
            cells.push(true_pan.map_or(NO_DATA.into(), |t| format!("{t:.1} / {t:.1}")));
            cells.push("1".into());
            let sens = mean_over(&panned, |c| c.pan_sensitivity.as_ref().map_or(f64::NAN, |m| m.mean));
            let true_sens = mean_over(&panned, |c| c.true_sensitivity.mean);
            cells.push(match (sens, true_sens) {
                (Some(s), Some(t)) => format!("{s:.4} / {t:.4} ({:.0}%)", 100.0 * s / t),
                _ => NO_DATA.into(),
            });
            t.rows.push(cells);
        }
        let _ = writeln!(md, "**`{d}`**\n\n{}", t.markdown());
        for s in skipped {
            let _ = writeln!(md, "- not measured, {s}");
        }
        tables.push(t);
    }
    // The CSV keeps every offset.
    let mut all = Table { name: "counterfactual_offsets".into(), header: vec![], rows: vec![] };
    all.header =
        ["dataset", "model", "seed", "offset_deg", "ssim", "l1", "copy_ssim", "shift_px", "true_shift_px", "pan_ssim"]
            .map(String::from)
            .to_vec();
    for r in recs {
        let Some(c) = counterfactual_of(r) else { continue };
        let label = rows.iter().find(|row| row.holds(r)).map_or(r.model.clone(), |row| row.label.clone());
        for o in &c.offsets {
            all.rows.push(vec![
                r.dataset.clone(),
                label.clone(),
                r.seed.to_string(),
                format!("{}", o.offset_deg),
                format!("{:.4}", o.ssim.mean),
                format!("{:.4}", o.l1.mean),
                format!("{:.4}", o.copy_ssim.mean),
                format!("{:.2}", o.shift_px.mean),
                format!("{:.2}", o.true_shift_px.mean),
                o.pan_ssim.as_ref().map_or(NO_DATA.into(), |m| format!("{:.4}", m.mean)),
            ]);
        }
    }
    debug_assert!(OFFSETS_DEG.iter().all(|o| SHOWN_DEG.contains(o) || o.abs() == 5.0 || o.abs() == 15.0));
    tables.push(all);
    tables
}

/// One test evaluation of a predictor's counterfactual curve (see
/// `EvalConfig::counterfactual_curve_states`).
pub struct CurvePoint {
    pub step: u64,
    pub minutes: f64,
    pub ssim: f64,
    /// None where the slope was undefined (no turn moved the truth).
    pub slope: Option<f64>,
    /// Predicted sensitivity as a share of the rendered truth's.
    pub sensitivity: f64,
}

/// A predictor run's counterfactual curve from its metrics; empty where it measured none.
pub fn curve_of(r: &Record) -> Vec<CurvePoint> {
    rundir::read_metrics(&r.dir)
        .into_iter()
        .filter(|m| m.split == MetricSplit::Test)
        .filter_map(|m| {
            Some(CurvePoint {
                step: m.step,
                minutes: m.time_s / 60.0,
                ssim: *m.terms.get("cf_ssim")?,
                slope: m.terms.get("cf_pan_slope").copied(),
                sensitivity: *m.terms.get("cf_sensitivity")?,
            })
        })
        .collect()
}

/// The counterfactual measures at each test evaluation of every predictor with a curve, a
/// row per predictor and dataset (one run per row: the first seed's); None when no run has one.
pub fn curve_section(recs: &[Record], md: &mut String) -> Option<Table> {
    let curves: Vec<(&Record, Vec<CurvePoint>)> = recs
        .iter()
        .filter(|r| r.kind == Kind::Predictor)
        .map(|r| (r, curve_of(r)))
        .filter(|(_, c)| !c.is_empty())
        .collect();
    if curves.is_empty() {
        return None;
    }
    let states = curves.iter().find_map(|(r, _)| r.config.eval().map(|e| e.counterfactual_curve_states)).unwrap_or(0);
    let _ = writeln!(
        md,
        "### Counterfactual quality over training\n\nAt each of a predictor's test evaluations, the measures above on \
         {states} held-out states of the same draw (fewer than the table's, so its last point differs from the table by \
         sampling): action sensitivity as a share of the truth's, the pan slope and the mean SSIM over turns, with the \
         minutes of training at each (the run's own clock: a sweep gives a run one core while others are ready and \
         every free core when it runs alone, so compare minutes between runs that ran side by side). A curve still \
         rising at the last evaluation is stopped by the budget, not by what the model can learn.\n"
    );
    let mut t = Table {
        name: "counterfactual_curve".into(),
        header: ["Model", "dataset", "steps", "minutes", "sensitivity / true", "pan slope", "mean SSIM"]
            .map(String::from)
            .to_vec(),
        rows: vec![],
    };
    let rows = predictor_rows(&recs.iter().collect::<Vec<_>>());
    let ds: Vec<String> = datasets_of(recs, "lab").into_iter().chain(datasets_of(recs, "sim")).collect();
    let seq = |c: &[CurvePoint], f: &dyn Fn(&CurvePoint) -> String| c.iter().map(f).collect::<Vec<_>>().join(" → ");
    for d in &ds {
        for row in &rows {
            let mut here: Vec<&(&Record, Vec<CurvePoint>)> =
                curves.iter().filter(|(r, _)| &r.dataset == d && row.holds(r)).collect();
            here.sort_by_key(|(r, _)| r.seed);
            let Some((_, c)) = here.first() else { continue };
            t.rows.push(vec![
                row.label.clone(),
                d.clone(),
                seq(c, &|p| p.step.to_string()),
                seq(c, &|p| format!("{:.1}", p.minutes)),
                seq(c, &|p| format!("{:.0}%", 100.0 * p.sensitivity)),
                seq(c, &|p| p.slope.map_or("n/a".into(), |x| format!("{x:.2}"))),
                seq(c, &|p| format!("{:.3}", p.ssim)),
            ]);
        }
    }
    let _ = writeln!(md, "{}", t.markdown());
    Some(t)
}

/// `key = value` for each predictor setting of `r` that differs from architecture.md's
/// reference widths for its model, a KL weight other than the paper's, and rendered
/// counterfactual pairs in training.
fn deviations(r: &Record) -> Vec<String> {
    let crate::rundir::KindConfig::Predictor(c) = &r.config.spec else { return vec![] };
    let reference = crate::models::PredictorConfig {
        arch: c.predictor.arch,
        ..crate::models::PredictorConfig::variant(c.predictor.state, c.predictor.stochastic)
    };
    let table = |p: &crate::models::PredictorConfig| toml::Value::try_from(p).ok().and_then(|v| v.as_table().cloned());
    let mut out = Vec::new();
    if let (Some(have), Some(want)) = (table(&c.predictor), table(&reference)) {
        for (k, v) in &have {
            // The latent and its recurrent cell exist only in the stochastic models.
            if !c.predictor.stochastic && (k == "zc" || k == "hid")
                || ["skips", "action_scale", "fuse_kernel", "mix_kernel"].contains(&k.as_str())
            {
                continue;
            }
            if want.get(k) != Some(v) {
                out.push(format!("{k} = {v}"));
            }
        }
    }
    let paper_beta = crate::train::TrainConfig::paper(crate::sim::Preset::Lab).beta;
    if c.predictor.stochastic && c.train.beta != paper_beta {
        out.push(format!("beta = {:e} (paper {paper_beta:e})", c.train.beta));
    }
    if !c.predictor.skips {
        out.push("no U-Net skips: the decoder sees only the fused state (skips = false, a control)".into());
    }
    let k = c.predictor.fuse_kernel;
    if k != 1 {
        out.push(format!("Fuse's two convolutions {k}x{k} instead of 1x1, moving the 8x8 state (fuse_kernel)"));
    }
    let k = c.predictor.mix_kernel;
    if k != 0 {
        out.push(format!(
            "Mix: two {k}x{k} convolutions over the decoded state and the e3 skip before d3, moving the skip \
             (mix_kernel)"
        ));
    }
    if c.predictor.action_scale != [1.0; 3] {
        let [x, y, t] = c.predictor.action_scale;
        out.push(format!("the action scaled by ({x}, {y}, {t}) before Act (action_scale)"));
    }
    if c.train.counterfactual_pairs > 0 {
        out.push(format!(
            "{} rendered turns of +-30 degrees per batch from {} states (counterfactual_pairs)",
            c.train.counterfactual_pairs, c.train.cache_states
        ));
    }
    if c.predictor.stochastic && c.train.beta_warmup > 0 {
        out.push(format!(
            "the KL weight rises from 0 to beta over the first {} steps (beta_warmup)",
            c.train.beta_warmup
        ));
    }
    if c.train.lr_schedule == crate::train::LrSchedule::Cosine {
        out.push(format!(
            "the learning rate decays from {:e} to 0 over the steps (lr_schedule = \"cosine\")",
            c.train.lr
        ));
    }
    out
}

/// Which settings each predictor row trained with, deviations from the reference named.
pub fn settings_section(recs: &[Record], md: &mut String) -> Option<Table> {
    let mut t = Table { name: "predictor_settings".into(), header: vec![], rows: vec![] };
    let mut pytorch_init_or_scale = false;
    t.header =
        ["Model", "latent z", "beta", "deviations from architecture.md and the paper"].map(String::from).to_vec();
    for row in predictor_rows(&recs.iter().collect::<Vec<_>>()) {
        let Some(r) = recs.iter().find(|r| r.kind == Kind::Predictor && row.holds(r)) else { continue };
        let crate::rundir::KindConfig::Predictor(c) = &r.config.spec else { continue };
        let p = &c.predictor;
        let latent = match (p.stochastic, p.arch, p.state) {
            (false, _, _) => "none".to_string(),
            (true, crate::models::predictor::Architecture::PaperArch, _) => "official: 64 values (16 x 2 x 2)".into(),
            (true, _, crate::models::StateKind::Conv) => format!("{} values ({} x 8 x 8)", p.zc * 64, p.zc),
            (true, _, crate::models::StateKind::Linear) => format!("{} values", p.zc),
        };
        let dev = deviations(r);
        pytorch_init_or_scale |= p.init != crate::nn::params::WeightInit::Paper || p.action_scale != [1.0; 3];
        t.rows.push(vec![
            row.label.clone(),
            latent,
            if p.stochastic { format!("{:e}", c.train.beta) } else { "-".into() },
            if dev.is_empty() { "none".into() } else { format!("extension: {}", dev.join(", ")) },
        ]);
    }
    if t.rows.is_empty() {
        return None;
    }
    // The reason for the init and scale extensions, where a row uses them.
    let why_init = if pytorch_init_or_scale {
        " PyTorch's init and the action scale: under the paper code's N(0, 0.02) on metres and radians a predictor \
         starts to use the action late on `lab` and not at all on `sim` within 3,000 steps \
         (`experiments/predictor-budget.toml`, `experiments/predictor-action.toml`)."
    } else {
        ""
    };
    let _ = writeln!(
        md,
        "### Predictor settings\n\nAs resolved in each predictor run's config. Reference: architecture.md's widths (nf 16, cs 32, \
         g 128, ac 8, zc 8, hid 32 conv / 128 linear) and the paper's KL weight beta = 1e-4; anything else is a fisx \
         extension, named here. `experiments/predictor-latent.toml` measures the stochastic conv-state predictor's \
         latent size and KL weight against its action sensitivity.{}\n\n{}",
        why_init,
        t.markdown()
    );
    Some(t)
}
