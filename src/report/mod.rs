//! Reports: the paper's tables (SSIM, success rates, DTW, decision latency) filled with what
//! the runs measured, beside the paper's values, as Markdown, CSV and JSON, with figures.
//! Every number comes from a run's results; a cell without data says so.

pub mod collect;
mod efficiency;
pub mod figures;
pub mod paired;
mod quality;

use crate::eval::{paper, MeanStd, Rate};
use crate::rundir::results::{PolicyResults, PredictorResults};
use crate::rundir::{Kind, RunState};
use crate::sim::{ExpertStyle, TaskArea, TrialProtocol};
use anyhow::{bail, Result};
use collect::{collect, Record, Row};
use serde_json::{json, Value};
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// A table as written: header, rows of cells; also its CSV.
#[derive(Clone, Debug, Default, serde::Serialize)]
pub struct Table {
    pub name: String,
    pub header: Vec<String>,
    pub rows: Vec<Vec<String>>,
}

impl Table {
    fn markdown(&self) -> String {
        let mut s = format!(
            "| {} |\n|{}|\n",
            self.header.join(" | "),
            self.header.iter().map(|_| "---").collect::<Vec<_>>().join("|")
        );
        for r in &self.rows {
            s.push_str(&format!("| {} |\n", r.join(" | ")));
        }
        s
    }
    fn csv(&self) -> String {
        let esc = |c: &str| {
            if c.contains(',') || c.contains('"') {
                format!("\"{}\"", c.replace('"', "\"\""))
            } else {
                c.to_string()
            }
        };
        let mut s = self.header.iter().map(|h| esc(h)).collect::<Vec<_>>().join(",") + "\n";
        for r in &self.rows {
            s.push_str(&(r.iter().map(|c| esc(c)).collect::<Vec<_>>().join(",") + "\n"));
        }
        s
    }
}

pub const NO_DATA: &str = "no data";

fn mean_std(v: &[f64]) -> (f64, f64) {
    let n = v.len() as f64;
    let m = v.iter().sum::<f64>() / n;
    (m, (v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / n).sqrt())
}

/// Done runs of one model on one dataset (all seeds).
fn runs_of<'a>(recs: &'a [Record], model: &str, dataset: &str, kinds: &[Kind]) -> Vec<&'a Record> {
    recs.iter()
        .filter(|r| {
            r.model == model
                && r.dataset == dataset
                && kinds.contains(&r.kind)
                && r.state == RunState::Done
                && r.results.is_some()
        })
        .collect()
}

fn datasets_of(recs: &[Record], preset: &str) -> Vec<String> {
    let mut v: Vec<String> =
        recs.iter().filter(|r| r.preset == preset && r.kind != Kind::Dataset).map(|r| r.dataset.clone()).collect();
    v.sort();
    v.dedup();
    v
}

fn pair(m: &MeanStd) -> (f64, f64) {
    (m.mean, m.std)
}

/// The predictor results of finished runs.
fn predictor_of(r: &Record) -> Option<&PredictorResults> {
    r.results.as_ref()?.predictor()
}

/// The closed-loop results of finished runs.
fn policy_of(r: &Record) -> Option<&PolicyResults> {
    r.results.as_ref()?.policy()
}

/// "0.712 ± 0.010" of a per-run value; with several seeds the spread is across seeds.
fn cell_mean(runs: &[&Record], get: impl Fn(&Record) -> Option<(f64, f64)>, digits: usize) -> String {
    let vals: Vec<(f64, f64)> = runs.iter().filter_map(|r| get(r)).filter(|v| v.0.is_finite()).collect();
    match vals.len() {
        0 => NO_DATA.into(),
        1 => format!("{:.d$} ± {:.d$}", vals[0].0, vals[0].1, d = digits),
        n => {
            let (m, s) = mean_std(&vals.iter().map(|v| v.0).collect::<Vec<_>>());
            format!("{m:.d$} ± {s:.d$} ({n} seeds)", d = digits)
        }
    }
}

/// One value per run, as `show` writes it; with several seeds the mean, its spread across
/// seeds (in `show`'s units) and their count.
fn value_cell(runs: &[&Record], get: impl Fn(&Record) -> Option<f64>, show: impl Fn(f64) -> String) -> String {
    let vals: Vec<f64> = runs.iter().filter_map(|r| get(r)).filter(|v| v.is_finite()).collect();
    match vals.len() {
        0 => NO_DATA.into(),
        1 => show(vals[0]),
        n => {
            let (m, s) = mean_std(&vals);
            format!("{} ± {} ({n} seeds)", show(m), show(s).trim_end_matches('%'))
        }
    }
}

/// Successes and trials pooled over seeds, or `None` without data.
fn pooled(runs: &[&Record], get: &impl Fn(&Record) -> Option<Rate>) -> Option<(usize, usize, Vec<Rate>)> {
    let rates: Vec<Rate> = runs.iter().filter_map(|r| get(r)).collect();
    let k: usize = rates.iter().map(|r| r.successes).sum();
    let n: usize = rates.iter().map(|r| r.trials).sum();
    (n > 0).then_some((k, n, rates))
}

fn rate_cell(runs: &[&Record], get: impl Fn(&Record) -> Option<Rate>) -> String {
    let Some((k, n, rates)) = pooled(runs, &get) else { return NO_DATA.into() };
    let seeds = if rates.len() > 1 {
        let per: Vec<f64> = rates.iter().map(|r| r.rate).collect();
        let (_, s) = mean_std(&per);
        format!(", ± {:.0}% across {} seeds", 100.0 * s, rates.len())
    } else {
        String::new()
    };
    Rate::of(k, n).cell_note(&seeds)
}

/// See [`collect::rows`].
fn models_of(recs: &[Record]) -> Vec<Row> {
    collect::rows(&recs.iter().collect::<Vec<_>>())
}

/// The finished runs of `row` on `dataset`.
/// `cell` for a quantity of predicted futures (the oracle, the correlation), or "n/a" where
/// the row's runs have none: BC and the handcrafted critic score actions, not images.
fn needs_futures(runs: &[&Record], cell: String) -> String {
    if runs.is_empty() || runs.iter().all(|r| r.kind == Kind::Critic) {
        cell
    } else {
        "n/a (no futures)".to_string()
    }
}

fn row_runs<'a>(recs: &'a [Record], row: &Row, dataset: &str) -> Vec<&'a Record> {
    runs_of(recs, row.model, dataset, &closed_loop_kinds()).into_iter().filter(|r| row.holds(r)).collect()
}

/// How much of the way from chance to the noise-free command's rate the model's rate goes,
/// on pooled counts: 0% is chance, 100% the command's rate (above 100% is possible, see
/// `eval::ranking`).
fn gap_closed(runs: &[&Record], ranking: &impl Fn(&Record) -> Option<crate::eval::ranking::Ranking>) -> String {
    let model = pooled(runs, &|r: &Record| ranking(r).map(|k| k.model));
    let command = pooled(runs, &|r: &Record| ranking(r).and_then(|k| k.command));
    let chance = runs.iter().find_map(|r| ranking(r)).map(|k| k.chance);
    match (model, command, chance) {
        (Some((k, n, _)), Some((kc, nc, _)), Some(c)) => {
            let (m, cmd) = (k as f64 / n as f64, kc as f64 / nc as f64);
            if cmd - c > 0.02 {
                format!("{:.0}%", 100.0 * (m - c) / (cmd - c))
            } else {
                "n/a (command at chance)".into()
            }
        }
        (None, _, _) => NO_DATA.into(),
        _ => "n/a (no command)".into(),
    }
}

/// Each distinct training schedule of the runs against the paper's default for the kind.
fn budget_table(recs: &[Record]) -> Table {
    let mut t = Table {
        name: "budgets".into(),
        header: ["run kind", "preset", "steps x batch", "paper", "share of the paper's examples"]
            .map(String::from)
            .to_vec(),
        rows: vec![],
    };
    let mut seen = std::collections::BTreeSet::new();
    for r in recs {
        let (Some(tc), Some(preset)) = (r.config.train(), crate::sim::Preset::parse(&r.preset)) else { continue };
        let paper = crate::kinds::train_defaults(r.kind, preset);
        let key = (r.kind.name(), r.preset.clone(), tc.steps, tc.batch, tc.seq_len);
        if !seen.insert(key) {
            continue;
        }
        // A predictor's examples are sequences; a critic's, states of `candidates` candidates.
        let per = |c: &crate::train::TrainConfig| match r.kind {
            Kind::Critic | Kind::Handcrafted => c.candidates as u64,
            _ => 1,
        };
        let frames = |c: &crate::train::TrainConfig| match r.kind {
            Kind::Predictor => format!(" ({} frames)", c.seq_len),
            Kind::Critic | Kind::Handcrafted => format!(" ({} candidates)", c.candidates),
            _ => String::new(),
        };
        let examples = |c: &crate::train::TrainConfig| c.steps * c.batch as u64 * per(c);
        let share = examples(tc) as f64 / examples(&paper).max(1) as f64;
        t.rows.push(vec![
            r.kind.name().into(),
            r.preset.clone(),
            format!("{} x {}{}", tc.steps, tc.batch, frames(tc)),
            format!("{} x {}{}", paper.steps, paper.batch, frames(&paper)),
            format!("{:.2}%", 100.0 * share),
        ]);
    }
    t.rows.sort();
    t
}

/// An enum value as the TOML spells it.
fn kebab<T: serde::Serialize>(v: &T) -> String {
    serde_json::to_value(v).ok().and_then(|v| v.as_str().map(String::from)).unwrap_or_default()
}

fn closed_loop_kinds() -> [Kind; 5] {
    [Kind::Critic, Kind::Bc, Kind::Handcrafted, Kind::ForwardConsistency, Kind::Reference]
}

/// The machine the report is written on: its figures' predictions are computed here.
fn writer_machine() -> String {
    let cores = std::thread::available_parallelism().map(|n| n.get()).unwrap_or(0);
    let here = crate::rundir::Machine::here();
    format!("{cores} cores, {}; {}", here.cpu, here.kernels)
}

/// The machines the finished runs ran on, each with its number of runs, most runs first.
fn run_machines(recs: &[Record]) -> Vec<(crate::rundir::Machine, usize)> {
    let mut counts: Vec<(crate::rundir::Machine, usize)> = Vec::new();
    let finished = recs.iter().filter(|r| r.state == RunState::Done);
    for m in finished.filter_map(|r| crate::rundir::Machine::of_run(&r.dir, r.results.as_ref()?.machine.as_ref())) {
        match counts.iter_mut().find(|(c, _)| *c == m) {
            Some((_, n)) => *n += 1,
            None => counts.push((m, 1)),
        }
    }
    counts.sort_by(|a, b| b.1.cmp(&a.1).then_with(|| a.0.cmp(&b.0)));
    counts
}

/// Where a runs folder's report goes by default: beside the folder its sweeps write into, so
/// `runs/ablation` -> `reports/ablation`, `/scratch/runs/x` -> `/scratch/reports/x`.
pub fn default_out(root: &Path) -> PathBuf {
    let sweep = root.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_else(|| "report".into());
    let base = root.parent().and_then(|p| p.parent()).unwrap_or(Path::new(""));
    base.join("reports").join(sweep)
}

/// What an existing report at `out` was built from: its runs folder and finished runs.
fn existing_report(out: &Path) -> Option<(Option<String>, usize)> {
    let text = std::fs::read_to_string(out.join("report.json")).ok()?;
    let v: Value = serde_json::from_str(&text).ok()?;
    let done = v["runs"].as_array().map(|a| a.iter().filter(|r| r["state"] == "done").count()).unwrap_or(0);
    Some((v["runs_folder"].as_str().map(String::from), done))
}

/// Writes report.md, report.json, one CSV per table and the figures to `out`. A report there
/// built from another runs folder, or from more finished runs, is kept unless `force`.
pub fn write(root: &Path, out: &Path, force: bool) -> Result<PathBuf> {
    let recs = collect(root);
    if recs.is_empty() {
        bail!("{} holds no runs", root.display());
    }
    let folder = std::fs::canonicalize(root).unwrap_or_else(|_| root.to_path_buf()).display().to_string();
    let done_now = recs.iter().filter(|r| r.state == RunState::Done).count();
    if let (Some((from, done_before)), false) = (existing_report(out), force) {
        let other_folder = from.as_ref().is_some_and(|f| *f != folder);
        if other_folder || done_before > done_now {
            bail!(
                "{} holds a report of {done_before} finished run(s) from {}; this one would have {done_now} from {folder}. \
                 Not replaced: write it elsewhere with --out DIR, or replace it with `fisx report {} --force`",
                out.display(),
                from.as_deref().unwrap_or("an unrecorded runs folder"),
                root.display()
            );
        }
    }
    std::fs::create_dir_all(out)?;
    let mut tables: Vec<Table> = Vec::new();
    let mut md = String::new();
    let sweep = root.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    let _ = writeln!(md, "# fisx report: `{sweep}`\n");
    let _ = writeln!(
        md,
        "Reproduction of *Model-based Behavioral Cloning with Future Image Similarity Learning* (CoRL 2019) on fisx's \
         embedded simulator. Every fisx number below was measured by the runs in `{}`; the paper's numbers are \
         from its real robot and Gazebo, so they are context, not targets.\n",
        root.display()
    );
    // Setup.
    let mut ids: Vec<&str> = recs.iter().map(|r| r.id.as_str()).collect();
    ids.sort();
    let hash = {
        use sha2::Digest;
        format!("{:x}", sha2::Sha256::digest(ids.join(",").as_bytes()))[..12].to_string()
    };
    let done = recs.iter().filter(|r| r.state == RunState::Done).count();
    let _ = writeln!(md, "## Setup\n");
    let machines = run_machines(&recs);
    let _ = writeln!(
        md,
        "- runs made on (each run's own record; numbers agree bit for bit only on one CPU and kernel set):{}",
        if machines.is_empty() { " not recorded" } else { "" }
    );
    for (m, n) in &machines {
        let _ = writeln!(md, "  - {}; {}: {n} of {done} runs", m.cpu, m.kernels);
    }
    let _ = writeln!(md, "- report written on: {} (the figures' predictions are computed here)", writer_machine());
    let _ = writeln!(
        md,
        "- fisx {} · sweep config hash `{hash}` (over the run ids) · {done} of {} runs done",
        env!("CARGO_PKG_VERSION"),
        recs.len()
    );
    for r in recs.iter().filter(|r| r.kind == Kind::Dataset) {
        if let Some(res) = r.results.as_ref().and_then(|x| x.dataset()) {
            let c = &res.manifest.counts;
            let expert = match res.manifest.expert_style() {
                ExpertStyle::Human => "the human-style expert, smooth like the paper's teleoperation",
                ExpertStyle::Recovering => {
                    "extension: the recovering expert, which swerves and recovers (recovery data, which favours BC)"
                }
            };
            let views = match res.manifest.generation.as_ref().and_then(|g| g.views) {
                Some(v) => format!("; {}", v.describe(r.preset == "sim")),
                None => String::new(),
            };
            let _ = writeln!(
                md,
                "- dataset `{}` ({}; {expert}): {} train / {} test trajectories, {} + {} frames, generated in {:.0} s{views}",
                r.dataset,
                r.preset,
                c.train_trajectories,
                c.test_trajectories,
                c.train_frames,
                c.test_frames,
                res.seconds
            );
        } else {
            let _ = writeln!(md, "- dataset `{}`: {NO_DATA} (run {} is {:?})", r.dataset, r.id, r.state);
        }
    }
    let mut stage = Table {
        name: "wall_time".into(),
        header: vec![
            "run kind".into(),
            "runs".into(),
            "train (s)".into(),
            "evaluate (s)".into(),
            "peak memory (MiB)".into(),
            "most stolen (%)".into(),
        ],
        rows: vec![],
    };
    // The largest value the runs recorded, and how many of them recorded one.
    let largest = |vals: Vec<f64>, runs: usize, digits: usize| match vals.iter().copied().reduce(f64::max) {
        None => "not recorded".to_string(),
        Some(m) if vals.len() < runs => format!("{m:.digits$} ({} of {runs} runs recorded)", vals.len()),
        Some(m) => format!("{m:.digits$}"),
    };
    for kind in Kind::ALL.into_iter().filter(|k| *k != Kind::Dataset) {
        let rs: Vec<&Record> = recs.iter().filter(|r| r.kind == kind && r.results.is_some()).collect();
        if rs.is_empty() {
            continue;
        }
        let (train, eval) = rs
            .iter()
            .filter_map(|r| r.results.as_ref())
            .map(|r| r.wall_time())
            .fold((0.0, 0.0), |(t, e), (t2, e2)| (t + t2, e + e2));
        let peaks: Vec<f64> = rs.iter().filter_map(|r| r.results.as_ref()?.peak_memory_mib).collect();
        let stolen: Vec<f64> = rs.iter().filter_map(|r| Some(100.0 * r.results.as_ref()?.stolen_share?)).collect();
        stage.rows.push(vec![
            kind.name().into(),
            rs.len().to_string(),
            format!("{train:.0}"),
            format!("{eval:.0}"),
            largest(peaks, rs.len(), 0),
            largest(stolen, rs.len(), 1),
        ]);
    }
    let _ = writeln!(
        md,
        "\nWall time per stage, summed over runs (the sweep runs several side by side, so the sums exceed its \
         wall clock), the largest peak resident memory of a run of that kind (each run is its own process), and the \
         most processor time a hypervisor took from the machine while a run of that kind ran (steal, as a share of \
         the time wanted; above a few percent the times measured the machine's neighbours too):\n\n{}",
        stage.markdown()
    );
    // The span of the done runs' own clocks: the sweep's wall time when it ran in one go.
    let spans = recs.iter().filter(|r| r.state == RunState::Done).filter_map(|r| r.status.as_ref());
    let (first, last) =
        spans.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), s| (a.min(s.started_s), b.max(s.updated_s)));
    if first < last {
        let _ = writeln!(
            md,
            "From the first run's start to the last run's end: {:.1} min (this includes any pause between sweep \
             invocations).\n",
            (last - first) / 60.0
        );
    }
    tables.push(stage);
    let budgets = budget_table(&recs);
    if !budgets.rows.is_empty() {
        let _ = writeln!(
            md,
            "What the budget leaves out: each training schedule of this sweep against the paper's default for its kind \
             (examples seen: steps x batch, times the candidates per state for the critics; frames per predictor \
             sequence).\n\n{}",
            budgets.markdown()
        );
        tables.push(budgets);
    }
    // Table 1: SSIM; then the futures of turns against the truth.
    tables.push(quality::ssim_section(&recs, &mut md));
    tables.extend(quality::settings_section(&recs, &mut md));
    tables.extend(quality::counterfactual_section(&recs, &mut md));
    tables.extend(quality::curve_section(&recs, &mut md));
    let lab_ds = datasets_of(&recs, "lab");
    let sim_ds = datasets_of(&recs, "sim");
    // Does each model prefer the expert's action? Read against chance, the oracle and the noise-free command.
    let _ = writeln!(md, "## Does the critic prefer the expert's action?\n");
    let _ = writeln!(
        md,
        "On {} held-out expert states (the same for every model of a dataset), the expert's action and {} others drawn as \
         in the model's training (none within {} degree of the expert's heading change) are scored. Rate: how often the \
         expert's action is among the {} best (ties count against it; chance {:.0}%) [Wilson 95%]. Oracle: the same \
         ranking by each future's true distance to the next frame, what V_hat regresses (near chance: the futures do not \
         tell the actions apart). Command: ranking by closeness to the expert's noise-free command, the heading that faces \
         where it steers (the expert is noisy on purpose; a model that knows only where to go reaches this rate, \
         one that reads the expert's correlated noise from the view can exceed it). Heading error: \
         |heading change of the model's choice - the expert's| in degrees, mean ± std over states (BC: its own predicted \
         heading; a random candidate in brackets). Gap closed: (rate - chance) / (command - chance). Correlation: \
         corr(score, true distance) within a state, mean ± std. \
         BC ranks candidates by closeness to its predicted heading; the handcrafted critic by -Q_hat.\n",
        crate::eval::ranking::STATES,
        crate::eval::ranking::CANDIDATES - 1,
        crate::eval::ranking::EXCLUDE_DEG,
        crate::eval::ranking::TOP,
        100.0 * crate::eval::ranking::TOP as f64 / crate::eval::ranking::CANDIDATES as f64,
    );
    let mut tr = Table { name: "critic_ranking".into(), header: vec!["Model".into()], rows: vec![] };
    for d in lab_ds.iter().chain(&sim_ds) {
        tr.header.extend([
            format!("rate {d}"),
            format!("oracle {d}"),
            format!("command {d}"),
            format!("gap closed {d}"),
            format!("heading error {d}"),
            format!("correlation {d}"),
        ]);
    }
    let ranking = |r: &Record| policy_of(r).and_then(|p| p.ranking.clone());
    for m in models_of(&recs) {
        let label = m.label.as_str();
        let all: Vec<&Record> = lab_ds.iter().chain(&sim_ds).flat_map(|d| row_runs(&recs, &m, d)).collect();
        if !all.iter().any(|r| ranking(r).is_some()) {
            continue;
        }
        let mut row = vec![label.to_string()];
        for d in lab_ds.iter().chain(&sim_ds) {
            let runs = row_runs(&recs, &m, d);
            row.push(rate_cell(&runs, |r| ranking(r).map(|k| k.model)));
            let na = |cell: String| needs_futures(&runs, cell);
            row.push(na(rate_cell(&runs, |r| ranking(r).and_then(|k| k.oracle))));
            row.push(rate_cell(&runs, |r| ranking(r).and_then(|k| k.command)));
            row.push(gap_closed(&runs, &ranking));
            let h = cell_mean(&runs, |r| ranking(r).map(|k| pair(&k.heading_error_deg.model)), 1);
            let random = cell_mean(&runs, |r| ranking(r).map(|k| (k.heading_error_deg.random.mean, 0.0)), 1);
            row.push(if h == NO_DATA { h } else { format!("{h} [{}]", random.split(' ').next().unwrap_or("")) });
            row.push(na(cell_mean(
                &runs,
                |r| ranking(r).and_then(|k| k.within_state_correlation).map(|c| pair(&c)),
                2,
            )));
        }
        tr.rows.push(row);
    }
    let _ = writeln!(md, "{}", tr.markdown());
    tables.push(tr);
    ranking_by_target_view(&mut md, &mut tables, &recs, lab_ds.iter().chain(&sim_ds));
    ranking_cues(&mut md, &mut tables, &recs, lab_ds.iter().chain(&sim_ds));
    // Which settings each critic row trained with.
    let _ = writeln!(md, "### Critic training settings\n");
    let _ = writeln!(
        md,
        "As resolved in each run's config (the first dataset's run where datasets differ). Paper text: target true-next, \
         uniform candidates over +-30 degrees, L1; the official code: target predicted-expert, the expert plus 15 within \
         +-10 degrees, lr 2e-3, the best held-out checkpoint. Centred L1 and listwise losses, the run-time step length, \
         chord geometry and states off the expert's path are fisx extensions. Off path (simulator only): an expert state \
         moved sideways within ±{lat} m and turned within ±{turn}°, its view rendered there, the target the rendered view \
         after the expert's noise-free command from there (as the privileged policy steers), the candidates at the \
         run-time step.\n",
        lat = crate::models::futures::OFF_PATH_LATERAL_M,
        turn = crate::models::futures::OFF_PATH_HEADING_DEG,
    );
    let mut ts = Table { name: "critic_settings".into(), header: vec![], rows: vec![] };
    ts.header = [
        "Model",
        "target",
        "candidates",
        "loss",
        "step",
        "geometry",
        "steps x batch",
        "lr",
        "cached states",
        "drives with",
    ]
    .map(String::from)
    .to_vec();
    for m in models_of(&recs) {
        let label = m.label.as_str();
        let Some(r) = recs.iter().find(|r| m.holds(r) && matches!(r.kind, Kind::Critic | Kind::Handcrafted)) else {
            continue;
        };
        let (Some(t), Some(e)) = (r.config.train(), r.config.eval()) else { continue };
        ts.rows.push(vec![
            label.to_string(),
            if r.kind == Kind::Handcrafted { "-|dtheta - dtheta_expert|".into() } else { kebab(&t.critic_target) },
            format!("{} {} ±{}°", t.candidates, kebab(&t.candidate_mode), t.candidate_max_deg),
            kebab(&t.critic_loss),
            kebab(&t.candidate_step),
            kebab(&e.candidates.geometry),
            format!("{} x {}", t.steps, t.batch),
            format!("{:e}", t.lr),
            match (r.kind, t.off_path_states) {
                (Kind::Handcrafted, _) => "-".into(),
                (_, 0) => t.cache_states.to_string(),
                (_, off) => format!("{} + {off} off path", t.cache_states),
            },
            if r.kind == Kind::Handcrafted { "last".into() } else { kebab(&t.keep) },
        ]);
    }
    if !ts.rows.is_empty() {
        let _ = writeln!(md, "{}", ts.markdown());
        tables.push(ts);
    }
    // Tables 2 and 3: success.
    let mut comparisons: Vec<paper::SuccessComparison> = Vec::new();
    for (preset, title, dsets) in [
        ("lab", "Target approach success (paper Table 2)", &lab_ds),
        ("sim", "Obstacle avoidance success (paper Table 3)", &sim_ds),
    ] {
        for d in dsets.iter() {
            let _ = writeln!(md, "## {title}: `{d}`\n");
            let eval = trial_config(&recs, d);
            let classes: Vec<String> = eval.map(|e| e.classes.clone()).unwrap_or_default();
            let area = match eval.map(|e| e.task_area) {
                Some(TaskArea::Fenced) if preset == "sim" => format!(
                    "Task area: fenced, an invisible fence {} m past the box around start and target (a fisx option, \
                     stricter than the paper: leaving it is out of bounds). ",
                    crate::sim::world::FENCE_PAD_M
                ),
                _ => "Task area: the room, as the paper (out of bounds is \"hitting a wall or running into a table\", \
                      counted here as a collision). "
                    .to_string(),
            };
            let _ = writeln!(
                md,
                "Closed-loop trials in held-out scenarios (the same for every model): success within 0.5 m with the target in view \
                 and within 30 steps. {area}Cells: rate [Wilson 95% interval] (successes/trials). Paper values beside (its classes \
                 are its own targets/obstacles, matched by position).\n"
            );
            let mut t = Table { name: format!("success_{d}"), header: vec!["Model".into()], rows: vec![] };
            for c in &classes {
                t.header.push(c.clone());
            }
            t.header.push("Mean".into());
            let pcols = if preset == "lab" {
                vec!["paper Targ1", "paper Targ2", "paper Targ3", "paper Mean"]
            } else {
                vec!["paper Obst.1", "paper Obst.2", "paper Mean"]
            };
            t.header.extend(pcols.iter().map(|s| s.to_string()));
            for m in models_of(&recs) {
                let (key, label) = (m.model, m.label.as_str());
                let runs = row_runs(&recs, &m, d);
                let mut row = vec![label.to_string()];
                for c in &classes {
                    row.push(rate_cell(&runs, |r| {
                        policy_of(r)?.closed_loop.per_class.iter().find(|(name, _)| name == c).map(|(_, x)| x.clone())
                    }));
                }
                let mean = |r: &Record| policy_of(r).map(|p| p.closed_loop.success.clone());
                row.push(rate_cell(&runs, mean));
                let paper_values = paper::success(preset, key);
                row.extend(paper_values.iter().map(|v| paper::percent_cell(*v)));
                if let (Some((k, n, _)), Some(Some(p))) = (pooled(&runs, &mean), paper_values.last()) {
                    comparisons.push(paper::SuccessComparison {
                        model: label.to_string(),
                        dataset: d.clone(),
                        successes: k,
                        trials: n,
                        paper: *p,
                    });
                }
                t.rows.push(row);
            }
            let _ = writeln!(md, "{}", t.markdown());
            tables.push(t);
        }
    }
    efficiency::section(&mut md, &mut tables, &recs);
    // How the trials that failed ended.
    let _ = writeln!(md, "## How trials end\n");
    let _ = writeln!(
        md,
        "Every closed-loop trial of the success tables by how it ended: success, collision (the robot touched a wall or an object), \
         out of bounds (left the task area), or timeout (30 steps without reaching the target). Counts pooled \
         over seeds.\n"
    );
    for d in lab_ds.iter().chain(sim_ds.iter()) {
        let t = outcome_table(format!("outcomes_{d}"), &recs, d, |p| Some(&p.closed_loop));
        let _ = writeln!(md, "`{d}`:\n\n{}", t.markdown());
        tables.push(t);
    }
    steering_section(&mut md, &mut tables, &recs, lab_ds.iter().chain(sim_ds.iter()));
    shadow_section(&mut md, &mut tables, &recs, lab_ds.iter().chain(sim_ds.iter()));
    // The paper's orderings, scenario by scenario.
    let _ = writeln!(md, "## Paired comparisons: the paper's orderings\n");
    let _ = writeln!(
        md,
        "Every model drives the same held-out scenarios (per seed), so two models are compared scenario by scenario: \
         A only / B only count the scenarios only one of them succeeded in, and the difference of their success rates \
         has Newcombe's paired 95% interval (method 10, Wilson-based). \"as the paper\" means the interval lies on the \
         paper's side of zero, \"reversed\" on the other, \"not separated\" that it spans zero. The held-out scenarios \
         are the same for every training seed, so with several seeds a pair is a scenario under one seed's models: the \
         interval counts the seeds' variation but treats a scenario's repeats as independent, so it is narrower than one \
         over as many new scenarios. Below the orderings, the sweep's other future-similarity rows (labelled extensions \
         and the controls on true futures) against BC, then every model against the straight-ahead floor.\n"
    );
    for d in lab_ds.iter().chain(sim_ds.iter()) {
        let rows = models_of(&recs);
        let (t, sentences) = paired::table(d, TrialProtocol::Standard, &rows, |row| row_runs(&recs, row, d));
        if t.rows.is_empty() {
            let _ = writeln!(md, "`{d}`: {NO_DATA} (no two models drove its trials)\n");
            continue;
        }
        let _ = writeln!(md, "`{d}`:\n\n{}", t.markdown());
        for s in sentences {
            let _ = writeln!(md, "- {s}.");
        }
        let _ = writeln!(md);
        tables.push(t);
    }
    hard_protocol_section(&mut md, &mut tables, &recs, lab_ds.iter().chain(&sim_ds));
    // Table 4: DTW, distractors, latency.
    let _ = writeln!(md, "## Trajectory similarity to the expert (paper Table 4)\n");
    let _ = writeln!(
        md,
        "Exact DTW (sum of Euclidean point distances along the optimal warp path) between each model's rollout and the expert's \
         from the same start, both resampled every 0.1 m of path; mean ± std over placements. The paper's scale is its own \
         (its sampling of the paths is not stated), so compare orderings, not magnitudes.\n"
    );
    let mut t4 = Table { name: "dtw".into(), header: vec!["Model".into()], rows: vec![] };
    let all_ds: Vec<String> = lab_ds.iter().chain(&sim_ds).cloned().collect();
    for d in &all_ds {
        t4.header.push(format!("fisx {d}"));
    }
    for d in &lab_ds {
        t4.header.push(format!("distractor {d}: DTW"));
        t4.header.push(format!("distractor {d}: success"));
    }
    t4.header.push("paper (lab)".into());
    let mut lat = Table { name: "latency".into(), header: vec!["Model".into()], rows: vec![] };
    for d in &all_ds {
        lat.header.push(format!("{d}: median ms"));
        lat.header.push(format!("{d}: p90 ms"));
    }
    for m in models_of(&recs) {
        let (key, label) = (m.model, m.label.as_str());
        let mut row = vec![label.to_string()];
        let mut lrow = vec![label.to_string()];
        for d in &all_ds {
            let runs = row_runs(&recs, &m, d);
            row.push(cell_mean(&runs, |r| policy_of(r).map(|p| pair(&p.closed_loop.dtw)), 2));
            lrow.push(
                cell_mean(&runs, |r| policy_of(r).map(|p| (p.closed_loop.decision_ms_median, 0.0)), 1)
                    .replace(" ± 0.0", ""),
            );
            lrow.push(
                cell_mean(&runs, |r| policy_of(r).map(|p| (p.closed_loop.decision_ms_p90, 0.0)), 1)
                    .replace(" ± 0.0", ""),
            );
        }
        for d in &lab_ds {
            let runs = row_runs(&recs, &m, d);
            row.push(cell_mean(&runs, |r| policy_of(r)?.closed_loop.distractor_dtw.as_ref().map(pair), 2));
            row.push(rate_cell(&runs, |r| policy_of(r)?.closed_loop.distractor_success.clone()));
        }
        row.push(paper::dtw(key).into());
        t4.rows.push(row);
        lat.rows.push(lrow);
    }
    let _ = writeln!(md, "{}", t4.markdown());
    tables.push(t4);
    let _ = writeln!(md, "## Decision latency\n");
    let _ = writeln!(
        md,
        "Wall time of one closed-loop decision (the critic policies predict and score all candidates in one batch; Enc runs \
         once), over all decisions of all trials, on the machine above with the run's share of its cores. The paper reports \
         under 30 ms on a Titan X GPU.\n\n{}",
        lat.markdown()
    );
    tables.push(lat);
    // Figures.
    let figs = figures::write_all(&recs, out)?;
    if !figs.is_empty() {
        let _ = writeln!(md, "## Figures\n");
        for (file, caption) in &figs {
            let _ = writeln!(md, "**{caption}**\n\n![{caption}]({file})\n");
        }
    }
    // Honest notes.
    let _ = writeln!(md, "## Notes\n");
    let missing: Vec<String> = recs
        .iter()
        .filter(|r| r.state != RunState::Done)
        .map(|r| format!("`{}` ({:?})", r.config.name, r.state))
        .collect();
    if missing.is_empty() {
        let _ = writeln!(md, "- Every run of the sweep finished.");
    } else {
        let _ = writeln!(md, "- Not finished, so their cells say \"{NO_DATA}\": {}.", missing.join(", "));
    }
    let _ = writeln!(md, "{}", paper::comparison_notes(&comparisons));
    crate::atomic::write_file(&out.join("report.md"), md.as_bytes())?;
    for t in &tables {
        crate::atomic::write_file(&out.join(format!("{}.csv", t.name)), t.csv().as_bytes())?;
    }
    let runs: Vec<Value> = recs
        .iter()
        .map(|r| json!({"id": r.id, "name": r.config.name, "kind": r.kind.name(), "model": r.model, "dataset": r.dataset, "seed": r.seed, "state": r.state, "results": r.results.as_ref().map(|x| serde_json::to_value(x).expect("results serialise"))}))
        .collect();
    let tables_json: BTreeMap<String, &Table> = tables.iter().map(|t| (t.name.clone(), t)).collect();
    let run_machines_json: Vec<Value> =
        machines.iter().map(|(m, n)| json!({"cpu": m.cpu, "kernels": m.kernels, "runs": n})).collect();
    crate::atomic::write_file(
        &out.join("report.json"),
        serde_json::to_string_pretty(
            &json!({"sweep": sweep, "runs_folder": folder, "config_hash": hash, "machine": writer_machine(), "run_machines": run_machines_json, "tables": tables_json, "runs": runs}),
        )?
        .as_bytes(),
    )?;
    Ok(out.join("report.md"))
}

/// The evaluation settings the closed-loop runs on `dataset` drove with (the first one's; a
/// sweep gives every driving run of a dataset the same classes and task area).
fn trial_config<'a>(recs: &'a [Record], dataset: &str) -> Option<&'a crate::eval::EvalConfig> {
    recs.iter().find(|r| r.dataset == dataset && r.kind.drives()).and_then(|r| r.config.eval())
}

/// How the trials of each model on `dataset` ended (counts pooled over seeds), from the
/// closed-loop result `of` picks.
fn outcome_table(
    name: String,
    recs: &[Record],
    dataset: &str,
    of: impl Fn(&PolicyResults) -> Option<&crate::eval::ClosedLoopResult>,
) -> Table {
    let mut t = Table {
        name,
        header: ["Model", "trials", "success", "collision", "out of bounds", "timeout"].map(String::from).to_vec(),
        rows: vec![],
    };
    for m in models_of(recs) {
        let runs = row_runs(recs, &m, dataset);
        let mut counts = [0usize; 4];
        for r in &runs {
            for (o, n) in policy_of(r).and_then(&of).map(|c| c.outcomes.clone()).unwrap_or_default() {
                let column = match o {
                    crate::sim::Outcome::Success => 0,
                    crate::sim::Outcome::Collision => 1,
                    crate::sim::Outcome::OutOfBounds => 2,
                    crate::sim::Outcome::Timeout => 3,
                };
                counts[column] += n;
            }
        }
        let total: usize = counts.iter().sum();
        let mut row = vec![m.label.clone()];
        if total == 0 {
            row.extend(std::iter::repeat_n(NO_DATA.to_string(), 5));
        } else {
            row.push(total.to_string());
            row.extend(counts.iter().map(|&c| format!("{c} ({:.0}%)", 100.0 * c as f64 / total as f64)));
        }
        t.rows.push(row);
    }
    t
}

/// Every closed-loop decision against the privileged policy's from the same pose, for the
/// datasets where some run recorded its decisions: whether a model that ranks the expert's
/// action well on the expert's states also steers well on the states it reaches itself.
fn steering_section<'a>(
    md: &mut String,
    tables: &mut Vec<Table>,
    recs: &[Record],
    datasets: impl Iterator<Item = &'a String>,
) {
    use crate::eval::steering::{
        wrong_edge_turns, LostTarget, Steering, SteeringError, EDGE_DEG, ON_COURSE_DEG, WRONG_DEG,
    };
    let steering = |r: &Record| policy_of(r).and_then(|p| p.closed_loop.steering.clone());
    let with: Vec<&String> =
        datasets.filter(|d| recs.iter().any(|r| r.dataset == **d && steering(r).is_some())).collect();
    if with.is_empty() {
        return;
    }
    let _ = writeln!(md, "## Steering on the model's own states\n");
    let _ = writeln!(
        md,
        "The ranking diagnostic scores a model on the expert's states; in the closed loop it decides on the states it \
         reaches itself. Here every decision of the standard trials is compared with the privileged policy's from the same \
         pose (the candidate nearest the bearing of where the expert steers, the ceiling's rule): error = |heading change \
         chosen - privileged choice| in degrees, pooled over the trials' decisions (and seeds); on course: within {ON_COURSE_DEG:.0} \
         degrees [Wilson 95%]; split by whether the decision's frame showed the target. Beside it, the heading error on the \
         expert's held-out states from the ranking table (against the expert's own noisy action, so it includes the \
         expert's noise, about the command row's). A model whose error grows from the expert's states to its own drifts \
         off the demonstrations' distribution; one that is off on both has not learned where to steer. Lost the target: \
         the trials whose frames stopped showing the target after a decision that showed it (of those that showed it at \
         all), and at the first such decision the robot's distance to the target's centre and which decision it was (0: \
         the first), mean ± std: far and early is a wrong turn, close and late is driving past it. Read it against the \
         privileged row: on `sim` the expert's route passes behind the obstacle, which hides the target, so there \
         losing it is part of the task. Wrong turns to the edge: trials with a decision, the target in view, that chose \
         a candidate within {edge:.0} degree of the range's edge more than {wrong:.0} degrees from the privileged choice (a \
         critic's scores are least reliable at the extremes of its candidates).\n",
        edge = EDGE_DEG,
        wrong = WRONG_DEG,
    );
    // One split of a row's runs pooled, None when no run recorded steering.
    let pool = |parts: &[Steering], split: fn(&Steering) -> &SteeringError| -> Option<SteeringError> {
        (!parts.is_empty()).then(|| SteeringError::pool(parts.iter().map(split)))
    };
    let degrees = |e: &Option<SteeringError>| match e {
        Some(e) if e.decisions > 0 => format!("{:.1} ({})", e.mean_abs_deg, e.decisions),
        Some(_) => "no decisions".to_string(),
        None => NO_DATA.to_string(),
    };
    for d in with {
        let max_deg =
            trial_config(recs, d).map_or(crate::models::CandidateConfig::default().max_deg, |e| e.candidates.max_deg);
        let mut t = Table {
            name: format!("steering_{d}"),
            header: [
                "Model",
                "success",
                "error on expert states",
                "error on own states (decisions)",
                "on course",
                "target in view: error (decisions)",
                "target out of view: error (decisions)",
                "lost the target",
                "where: distance (m)",
                "where: decision",
                "wrong turns to the edge",
            ]
            .map(String::from)
            .to_vec(),
            rows: vec![],
        };
        for m in models_of(recs) {
            let runs = row_runs(recs, &m, d);
            let parts: Vec<Steering> = runs.iter().filter_map(|r| steering(r)).collect();
            let all = pool(&parts, |s| &s.all);
            let mut row = vec![
                m.label.clone(),
                rate_cell(&runs, |r| policy_of(r).map(|p| p.closed_loop.success.clone())),
                if all.is_some() && runs.iter().all(|r| policy_of(r).is_none_or(|p| p.ranking.is_none())) {
                    // Forward consistency and the reference policies have no ranking diagnostic.
                    "n/a (not ranked)".to_string()
                } else {
                    cell_mean(&runs, |r| policy_of(r)?.ranking.as_ref().map(|k| pair(&k.heading_error_deg.model)), 1)
                },
                degrees(&all),
                all.as_ref().map_or(NO_DATA.to_string(), |e| e.on_course.cell()),
                degrees(&pool(&parts, |s| &s.target_in_view)),
                degrees(&pool(&parts, |s| &s.target_out_of_view)),
            ];
            let trials: Vec<crate::eval::Trial> = runs.iter().flat_map(|r| r.trials(TrialProtocol::Standard)).collect();
            if all.is_none() || trials.iter().all(|t| t.decisions.is_empty()) {
                row.extend(std::iter::repeat_n(NO_DATA.to_string(), 4));
            } else {
                let lost = LostTarget::of(trials.iter().map(|t| (&t.decisions[..], &t.path[..], t.target)));
                let ms = |m: &crate::eval::MeanStd, digits: usize| {
                    if m.n == 0 {
                        "-".to_string()
                    } else {
                        format!("{:.digits$} ± {:.digits$}", m.mean, m.std)
                    }
                };
                let edge = wrong_edge_turns(trials.iter().map(|t| &t.decisions[..]), max_deg);
                row.extend([lost.trials.cell(), ms(&lost.distance_m, 2), ms(&lost.decision, 1), edge.cell()]);
            }
            t.rows.push(row);
        }
        let _ = writeln!(md, "`{d}`:\n\n{}", t.markdown());
        tables.push(t);
    }
}

/// "every 4th decision" for 4, "every decision" for 1 (0 is off: no decision is shadowed).
fn every_nth_decision(n: usize) -> String {
    match n {
        0 | 1 => "every decision".to_string(),
        2 => "every 2nd decision".to_string(),
        3 => "every 3rd decision".to_string(),
        n => format!("every {n}th decision"),
    }
}

/// The critics on predicted futures deciding again, from every state they reached, on the
/// rendered true futures (`eval::steering::Shadow`): whether the predictor or the critic
/// limits the policy where it actually drives.
fn shadow_section<'a>(
    md: &mut String,
    tables: &mut Vec<Table>,
    recs: &[Record],
    datasets: impl Iterator<Item = &'a String>,
) {
    use crate::eval::steering::{ShadowSteering, SteeringError};
    let trials_of = |runs: &[&Record]| -> Vec<crate::eval::Trial> {
        runs.iter().flat_map(|r| r.trials(TrialProtocol::Standard)).collect()
    };
    let mut found = Vec::new();
    for d in datasets {
        let max_deg =
            trial_config(recs, d).map_or(crate::models::CandidateConfig::default().max_deg, |e| e.candidates.max_deg);
        let rows: Vec<(String, ShadowSteering)> = models_of(recs)
            .into_iter()
            .filter_map(|m| {
                let trials = trials_of(&row_runs(recs, &m, d));
                Some((m.label.clone(), ShadowSteering::of(trials.iter().flat_map(|t| &t.decisions), max_deg)?))
            })
            .collect();
        if !rows.is_empty() {
            found.push((d, rows));
        }
    }
    if found.is_empty() {
        return;
    }
    let _ = writeln!(md, "### The same critic on the rendered futures\n");
    let _ = writeln!(
        md,
        "At {every} of the standard trials above (from the first; `[eval] shadow_every`), a critic on \
         predicted futures also scored the candidates' true next views, rendered by the simulator from the same state, \
         and chose again, outside the timed decision (the trial drove on with its predicted futures' choice). Its \
         predictions were also matched against the rendered view of the privileged choice: the oracle takes the \
         candidate whose predicted future is nearest it (L1), whatever the critic makes of them. All three are scored \
         against the same privileged choice as above. An oracle near the privileged choice means the predictions on \
         the policy's own states still tell where to steer, so a critic that errs there is at fault; a rendered choice \
         much nearer than the driven one means the predictions mislead it (the critic was trained on predictions, so \
         rendered views are new to it: a rendered choice no better does not clear the predictor). Rendered nearer / \
         farther: shadowed decisions whose rendered choice is more than half a degree nearer or farther than the driven \
         one. L1: mean |predicted - rendered| per pixel over the 60 candidates; sensitivity: mean |I(+15) - I(-15)| per \
         pixel between the candidates nearest ±15 degrees at the closed loop's step, predicted / rendered (ratio), on \
         the policy's own states: compare the counterfactual section's ratio on the expert's states.\n",
        every = found
            .iter()
            .find_map(|(d, _)| trial_config(recs, d).map(|e| every_nth_decision(e.shadow_every)))
            .unwrap_or_else(|| "some decisions".to_string()),
    );
    let deg = |e: &SteeringError| {
        if e.decisions == 0 {
            "no decisions".to_string()
        } else {
            format!("{:.1}", e.mean_abs_deg)
        }
    };
    for (d, rows) in found {
        let mut t = Table {
            name: format!("shadow_{d}"),
            header: [
                "Model",
                "decisions",
                "error: predicted (driven)",
                "error: rendered",
                "error: oracle on predictions",
                "on course: predicted",
                "on course: rendered",
                "on course: oracle",
                "target in view: error predicted / rendered (decisions)",
                "rendered nearer / farther",
                "L1 predicted vs rendered",
                "sensitivity",
            ]
            .map(String::from)
            .to_vec(),
            rows: vec![],
        };
        for (label, s) in rows {
            let ratio = if s.true_sensitivity.mean > 0.0 {
                format!(" ({:.0}%)", 100.0 * s.sensitivity.mean / s.true_sensitivity.mean)
            } else {
                String::new()
            };
            t.rows.push(vec![
                label,
                s.predicted.all.decisions.to_string(),
                deg(&s.predicted.all),
                deg(&s.rendered.all),
                deg(&s.oracle.all),
                s.predicted.all.on_course.cell(),
                s.rendered.all.on_course.cell(),
                s.oracle.all.on_course.cell(),
                format!(
                    "{} / {} ({})",
                    deg(&s.predicted.target_in_view),
                    deg(&s.rendered.target_in_view),
                    s.predicted.target_in_view.decisions
                ),
                format!("{} / {}", s.rendered_nearer, s.rendered_farther),
                format!("{:.3} ± {:.3}", s.l1.mean, s.l1.std),
                format!("{:.4} / {:.4}{ratio}", s.sensitivity.mean, s.true_sensitivity.mean),
            ]);
        }
        let _ = writeln!(md, "`{d}`:\n\n{}", t.markdown());
        tables.push(t);
    }
}

/// The hard protocol's trials (a fisx extension), for the datasets where some run drove them:
/// success beside the standard protocol's, how the trials ended, and the paper's orderings
/// scenario by scenario.
fn hard_protocol_section<'a>(
    md: &mut String,
    tables: &mut Vec<Table>,
    recs: &[Record],
    datasets: impl Iterator<Item = &'a String>,
) {
    let hard = |r: &Record| policy_of(r).and_then(|p| p.hard.clone());
    let with: Vec<&String> = datasets.filter(|d| recs.iter().any(|r| r.dataset == **d && hard(r).is_some())).collect();
    if with.is_empty() {
        return;
    }
    let w = crate::sim::world::ActuationNoise::HARD;
    let _ = writeln!(md, "## Hard protocol (fisx extension)\n");
    let _ = writeln!(
        md,
        "The same models on harder held-out trials than the demonstrations show, to see which method generalises (the \
         paper's claim for future similarity over BC): the target up to {:.0} degrees off the start heading (standard: \
         lab 18, sim 10; still inside the 60 degree view), lab targets up to {:.1} m away (standard 3.2), lab clutter \
         allowed within {:.1} m of the straight approach (standard: 1 m away), and every executed step perturbed (step \
         length ±{:.0}%, heading ±{:.0} degrees, uniform, seeded by the scenario, so every model meets the same errors). The \
         same trial counts and success rule as the standard tables; the scenarios are the same for every model and seed. \
         Cells: rate [Wilson 95%] (successes/trials); the standard protocol's mean beside it.\n",
        crate::sim::world::HARD_BEARING_DEG,
        crate::sim::world::HARD_LAB_MAX_DIST_M,
        crate::sim::world::HARD_CLUTTER_PATH_M,
        100.0 * w.step_frac,
        w.heading_deg,
    );
    for d in with {
        let classes: Vec<String> = trial_config(recs, d).map(|e| e.classes.clone()).unwrap_or_default();
        let mut t = Table { name: format!("success_hard_{d}"), header: vec!["Model".into()], rows: vec![] };
        t.header.extend(classes.iter().cloned());
        t.header.extend(["Mean (hard)".to_string(), "Mean (standard)".to_string()]);
        for m in models_of(recs) {
            let runs = row_runs(recs, &m, d);
            let mut row = vec![m.label.clone()];
            for c in &classes {
                row.push(rate_cell(&runs, |r| {
                    hard(r)?.per_class.iter().find(|(name, _)| name == c).map(|(_, x)| x.clone())
                }));
            }
            row.push(rate_cell(&runs, |r| hard(r).map(|h| h.success)));
            row.push(rate_cell(&runs, |r| policy_of(r).map(|p| p.closed_loop.success.clone())));
            t.rows.push(row);
        }
        let _ = writeln!(md, "### Hard protocol: `{d}`\n\n{}", t.markdown());
        tables.push(t);
        let o = outcome_table(format!("outcomes_hard_{d}"), recs, d, |p| p.hard.as_ref());
        let _ = writeln!(md, "How the hard trials ended:\n\n{}", o.markdown());
        tables.push(o);
        let rows = models_of(recs);
        let (p, sentences) = paired::table(d, TrialProtocol::Hard, &rows, |row| row_runs(recs, row, d));
        if !p.rows.is_empty() {
            let _ = writeln!(md, "Paired comparisons on the hard trials (as above):\n\n{}", p.markdown());
            for s in sentences {
                let _ = writeln!(md, "- {s}.");
            }
            let _ = writeln!(md);
            tables.push(p);
        }
    }
}

/// The ranking diagnostic split by whether the state's current frame shows the target, for the
/// datasets where some states do not (on `sim` the obstacle hides the barrel at the start and
/// the expert looks past it while going round).
fn ranking_by_target_view<'a>(
    md: &mut String,
    tables: &mut Vec<Table>,
    recs: &[Record],
    datasets: impl Iterator<Item = &'a String>,
) {
    let split = |r: &Record| policy_of(r).and_then(|p| p.ranking.clone()).and_then(|k| k.by_target_view);
    let hidden: Vec<&String> = datasets
        .filter(|d| recs.iter().any(|r| r.dataset == **d && split(r).is_some_and(|v| v.out_of_view.model.trials > 0)))
        .collect();
    if hidden.is_empty() {
        return;
    }
    let _ = writeln!(md, "### Where the target is out of view\n");
    let _ = writeln!(
        md,
        "The same rates over the held-out states whose current frame shows the target and over those that do not (by the \
         renderer's mask, the success rule's threshold). Out of view, an image-only critic sees neither the target nor, often, \
         where the expert steers; the command row shows what knowing the route would reach there.\n"
    );
    let mut t = Table { name: "critic_ranking_by_view".into(), header: vec!["Model".into()], rows: vec![] };
    for d in &hidden {
        for side in ["in view", "out of view"] {
            t.header.extend([
                format!("rate {d}, {side}"),
                format!("oracle {d}, {side}"),
                format!("command {d}, {side}"),
            ]);
        }
    }
    for m in models_of(recs) {
        let runs_of = |d: &String| row_runs(recs, &m, d);
        if !hidden.iter().any(|d| runs_of(d).iter().any(|r| split(r).is_some())) {
            continue;
        }
        let mut row = vec![m.label.clone()];
        for d in &hidden {
            let runs = runs_of(d);
            for out in [false, true] {
                let side = |r: &Record| split(r).map(|v| if out { v.out_of_view } else { v.in_view });
                row.push(rate_cell(&runs, |r| side(r).map(|v| v.model)));
                row.push(needs_futures(&runs, rate_cell(&runs, |r| side(r).and_then(|v| v.oracle))));
                row.push(rate_cell(&runs, |r| side(r).and_then(|v| v.command)));
            }
        }
        t.rows.push(row);
    }
    let _ = writeln!(md, "{}", t.markdown());
    tables.push(t);
}

/// What the critics' scores follow besides the true distance (`eval::ranking::ScoreCues`):
/// the control that says why an L1 critic can rank below chance.
fn ranking_cues<'a>(
    md: &mut String,
    tables: &mut Vec<Table>,
    recs: &[Record],
    datasets: impl Iterator<Item = &'a String>,
) {
    let cues = |r: &Record| policy_of(r).and_then(|p| p.ranking.clone()).and_then(|k| k.cues);
    let datasets: Vec<&String> = datasets.collect();
    let rows: Vec<Row> = models_of(recs)
        .into_iter()
        .filter(|m| datasets.iter().any(|d| row_runs(recs, m, d).iter().any(|r| cues(r).is_some())))
        .collect();
    if rows.is_empty() {
        return;
    }
    let _ = writeln!(md, "### What the critic's scores follow\n");
    let _ = writeln!(
        md,
        "On the same states and candidates. Distance between states: the share of the true distance's variance (what an \
         L1 critic regresses) that lies between the states' means, so that a regression can be won by telling hard views from \
         easy ones without telling the actions apart; scores between states: the same share of the critic's scores; \
         score ~ distance across states: the correlation of a state's mean score with its mean true distance (how \
         closely the critic follows its target between states; a centred critic's level in each state is free, so for \
         it these two say nothing). \
         Sharpness is a future's mean absolute difference between adjacent pixels; distance ~ sharpness across states: \
         the correlation of the expert's future's distance with its sharpness over states (positive: detailed views are \
         harder to predict); sharpness ~ offset: its correlation \
         within a state with |heading change - the expert's| (where a critic on true futures is in the table, its row is \
         the rendered futures' own: a predictor's value beyond it is a cue in its futures that is not the task); \
         score ~ sharpness: the critic's scores against it \
         (positive: sharper futures scored as farther); blurriest first: the ranking rate of the blurriest future first \
         (chance {:.0}%). Correlations are mean ± std over states.\n",
        100.0 * crate::eval::ranking::TOP as f64 / crate::eval::ranking::CANDIDATES as f64,
    );
    let mut t = Table { name: "critic_ranking_cues".into(), header: vec!["Model".into()], rows: vec![] };
    for d in &datasets {
        t.header.extend([
            format!("distance between states {d}"),
            format!("scores between states {d}"),
            format!("score ~ distance across states {d}"),
            format!("distance ~ sharpness across states {d}"),
            format!("sharpness ~ offset {d}"),
            format!("score ~ sharpness {d}"),
            format!("blurriest first {d}"),
        ]);
    }
    let percent = |x: f64| format!("{:.0}%", 100.0 * x);
    let plain = |x: f64| format!("{x:.2}");
    for m in rows {
        let mut row = vec![m.label.clone()];
        for d in &datasets {
            let runs = row_runs(recs, &m, d);
            row.push(value_cell(&runs, |r| cues(r).map(|c| c.distance_between_states), percent));
            row.push(value_cell(&runs, |r| cues(r).map(|c| c.score_between_states), percent));
            row.push(value_cell(&runs, |r| cues(r).map(|c| c.score_vs_distance_across_states), plain));
            row.push(value_cell(&runs, |r| cues(r).map(|c| c.distance_vs_sharpness_across_states), plain));
            row.push(cell_mean(&runs, |r| cues(r).map(|c| pair(&c.sharpness_vs_offset)), 2));
            row.push(cell_mean(&runs, |r| cues(r).map(|c| pair(&c.score_vs_sharpness)), 2));
            row.push(rate_cell(&runs, |r| cues(r).map(|c| c.blurriest_first)));
        }
        t.rows.push(row);
    }
    let _ = writeln!(md, "{}", t.markdown());
    tables.push(t);
}
