//! The run kinds, one file each: what a kind's run builds, trains, evaluates and writes, its
//! paper defaults and its cost estimate. [`execute`] runs any run folder (`fisx run RUN_DIR`);
//! the functions below it are the one place where kinds are registered.
//!
//! Adding a kind: its file here; its config section in `rundir/config.rs` (a [`KindConfig`]
//! variant) and its results in `rundir/results.rs` (a `Measured` variant); one arm in each
//! match of this file; how a sweep variant becomes its config in `sweep/plan.rs`; its rows in
//! the report. Every one of those is an exhaustive match, so the compiler lists what is left.

mod bc;
mod critic;
mod dataset;
mod forward_consistency;
mod handcrafted;
mod predictor;
mod reference;

use crate::data::{Dataset, Split};
use crate::eval::ranking::Ranking;
use crate::eval::{evaluate_closed_loop, trial_count, ClosedLoop, ClosedLoopResult, EvalConfig};
use crate::models::futures::{sample_states, CandidateDraw, CandidateSet, Futures};
use crate::models::Policy;
use crate::nn::params::ParamStore;
use crate::rundir::results::PolicyResults;
use crate::rundir::{self, Inputs, Kind, KindConfig, Measured, Results, RunConfig, RunDir, RunState, Status};
use crate::sim::{ExpertStyle, Outcome, Preset};
use crate::train::objectives::candidate_draw;
use crate::train::objectives::Batches;
use crate::train::{train_loop, Ended, Objective, Sink, TrainConfig};
use anyhow::{bail, Context, Result};
use std::path::Path;
use std::sync::atomic::AtomicBool;
use std::sync::Arc;
use std::time::Instant;

/// Executes the run in `dir`, start to finish or from where it stopped. Returns the state it
/// ended in ([`rundir::exit::code`] maps it to the exit code).
pub fn execute(dir: &Path, stop: Arc<AtomicBool>) -> Result<RunState> {
    let cfg = RunConfig::read(dir)?;
    if let Some(st) = Status::read(dir) {
        if st.state == RunState::Done {
            println!("{} is done already ({})", dir.display(), st.message);
            if let Some(was) = Inputs::read(dir) {
                let changes = was.changes(&Inputs::now(dir, &cfg));
                if !changes.is_empty() {
                    eprintln!(
                        "warning: its results come from other inputs than it has now: {}; remove the folder to run it again",
                        changes.join("; ")
                    );
                }
            }
            return Ok(RunState::Done);
        }
    }
    let _lock = crate::atomic::PidLock::take(&dir.join(rundir::LOCK), |pid| {
        format!("{} is being run by process {pid}; wait for it or stop it first", dir.display())
    })?;
    let run = RunDir::new(dir, stop);
    std::fs::create_dir_all(dir.join(rundir::CHECKPOINTS))?;
    run.log(&crate::rundir::machine::start_line(&cfg.id(), &cfg.name, cfg.kind().name()));
    let started = Instant::now();
    let result = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| execute_kind(&run, &cfg)));
    let outcome = match result {
        Ok(r) => r,
        Err(p) => Err(anyhow::anyhow!(
            "panicked: {}",
            p.downcast_ref::<String>()
                .cloned()
                .or_else(|| p.downcast_ref::<&str>().map(|s| s.to_string()))
                .unwrap_or_default()
        )),
    };
    match outcome {
        Ok(Ended::Finished) => {
            let message = format!("finished in {:.1} s", started.elapsed().as_secs_f64());
            run.update_status(|st| {
                st.state = RunState::Done;
                st.stage = "done".into();
                st.step = st.total_steps;
                st.eta_s = Some(0.0);
                st.message = message.clone();
            })?;
            run.log(&message);
            Ok(RunState::Done)
        }
        Ok(Ended::Stopped) => Ok(RunState::Stopped),
        Err(e) => {
            run.update_status(|st| {
                st.state = RunState::Failed;
                st.message = format!("{e:#}");
            })?;
            run.log(&format!("failed: {e:#}"));
            Err(e)
        }
    }
}

fn execute_kind(run: &RunDir, cfg: &RunConfig) -> Result<Ended> {
    check_inputs(run, cfg)?;
    match &cfg.spec {
        KindConfig::Dataset(c) => dataset::execute(run, cfg, c),
        KindConfig::Predictor(c) => predictor::execute(run, cfg, c),
        KindConfig::Critic(c) => critic::execute(run, cfg, c),
        KindConfig::Bc(c) => bc::execute(run, cfg, c),
        KindConfig::Handcrafted(c) => handcrafted::execute(run, cfg, c),
        KindConfig::ForwardConsistency(c) => forward_consistency::execute(run, cfg, c),
        KindConfig::Reference(c) => reference::execute(run, cfg, c),
    }
}

/// Records what the run starts from, or, when it started before, refuses to go on from
/// inputs other than those its checkpoint and logs came from.
fn check_inputs(run: &RunDir, cfg: &RunConfig) -> Result<()> {
    let now = Inputs::now(&run.path, cfg);
    match Inputs::read(&run.path) {
        None => now.write(&run.path),
        Some(was) => {
            let changes = was.changes(&now);
            if changes.is_empty() {
                return Ok(());
            }
            bail!(
                "{} started from other inputs: {}. Its checkpoint and logs come from those; remove the run folder to \
                 start it afresh (a sweep does so with --rerun-changed)",
                run.path.display(),
                changes.join("; ")
            )
        }
    }
}

/// The paper's training hyperparameters for a kind on a preset.
pub fn train_defaults(kind: Kind, preset: Preset) -> TrainConfig {
    match kind {
        Kind::Predictor => predictor::train_defaults(preset),
        Kind::Critic => critic::train_defaults(preset),
        Kind::Dataset | Kind::Bc | Kind::Handcrafted | Kind::ForwardConsistency | Kind::Reference => {
            TrainConfig::paper(preset)
        }
    }
}

/// A rough cost estimate of a run in seconds on a 2-core machine, from rates measured in the
/// ablation sweep's runs; labelled an estimate wherever shown.
pub fn estimate_s(cfg: &RunConfig) -> f64 {
    match &cfg.spec {
        KindConfig::Dataset(c) => dataset::estimate_s(c),
        KindConfig::Predictor(c) => predictor::estimate_s(c),
        KindConfig::Critic(c) => critic::estimate_s(c),
        KindConfig::Bc(c) => bc::estimate_s(c),
        KindConfig::Handcrafted(c) => handcrafted::estimate_s(c),
        KindConfig::ForwardConsistency(c) => forward_consistency::estimate_s(c),
        KindConfig::Reference(c) => reference::estimate_s(c),
    }
}

/// Decisions a closed-loop trial takes on average, for estimates.
const DECISIONS_PER_TRIAL: f64 = 20.0;

/// Loads the dataset a run names and its preset.
fn load_dataset(run: &RunDir, rel: &Path) -> Result<(Dataset, Preset)> {
    let p = run.resolve(rel);
    run.log(&format!("loading dataset {}", p.display()));
    let ds = Dataset::load(&p).with_context(|| format!("dataset of run {}", run.path.display()))?;
    // Frames changed since the manifest was written would train silently on other data.
    let sum = crate::data::format::checksum(&p)?;
    if sum != ds.manifest.checksum {
        bail!(
            "{}: the dataset's files no longer match its checksum (a frame or pose file was changed, added or \
             removed); `fisx dataset check {}` lists what it can find; regenerate or re-import it",
            p.join(crate::data::format::MANIFEST).display(),
            p.display()
        );
    }
    let preset = Preset::parse(&ds.manifest.preset)
        .with_context(|| format!("dataset preset `{}` is neither lab nor sim", ds.manifest.preset))?;
    Ok((ds, preset))
}

/// The ranking diagnostic's held-out states and candidates for a model trained with `tc` and
/// driven with `ec`: the same states for every model of a dataset, candidates drawn as in
/// training (see [`crate::eval::ranking`]); with `futures`, each candidate's future.
fn diagnostic_set(
    ds: &Dataset,
    tc: &TrainConfig,
    ec: &EvalConfig,
    futures: Option<&mut Futures>,
) -> Result<(CandidateSet, Split)> {
    use crate::eval::ranking as rk;
    let split = if ds.test.is_empty() { Split::Train } else { Split::Test };
    let states = sample_states(ds, split, tc.skip, rk::STATES, rk::SEED);
    if states.is_empty() {
        bail!("{}: no {split:?} state has a next frame {} frames later", ds.root.display(), tc.skip);
    }
    let draw = CandidateDraw {
        k: rk::CANDIDATES,
        exclude_deg: rk::EXCLUDE_DEG,
        ..candidate_draw(tc, ec.candidates.geometry, ec.candidates.step_m, true)
    };
    let set = CandidateSet::build(futures, ds, split, states, tc.skip, &draw, rk::SEED ^ 1, &mut |_, _| {})?;
    Ok((set, split))
}

/// The diagnostic's line in the run's log.
fn log_ranking(run: &RunDir, r: &Ranking) {
    let pct = |x: &Option<crate::eval::Rate>| x.as_ref().map_or("n/a".into(), |x| format!("{:.0}%", 100.0 * x.rate));
    let h = &r.heading_error_deg;
    run.log(&format!(
        "expert action in the top {} of {} on {} {} states: model {:.0}%, oracle {}, noise-free command {}, chance {:.0}%; \
         heading error {:.1} deg (random candidate {:.1})",
        r.top,
        r.candidates,
        r.states,
        r.split,
        100.0 * r.model.rate,
        pct(&r.oracle),
        pct(&r.command),
        100.0 * r.chance,
        h.model.mean,
        h.random.mean
    ));
}

/// Batches of (I_t, a_t, I_t+1) pairs, what every model but the predictor learns from.
fn pairs(ds: &Dataset, tc: &TrainConfig) -> Result<Batches> {
    Batches::new(ds, 2, tc.skip, tc.batch)
}

/// The training stage: trains (or resumes) `obj`; `None` when it stopped on request, else
/// the seconds it took.
fn train(
    run: &RunDir,
    tc: &TrainConfig,
    seed: u64,
    ps: &mut ParamStore,
    ds: &Dataset,
    obj: &mut dyn Objective,
) -> Result<Option<f64>> {
    let t0 = Instant::now();
    run.begin_stage("train", tc.steps)?;
    Ok(match train_loop(run, tc, seed, ps, ds, obj)? {
        Ended::Stopped => None,
        Ended::Finished => Some(t0.elapsed().as_secs_f64()),
    })
}

/// What training produced, for a driving kind's results.
struct Trained {
    model: String,
    params: usize,
    train_s: f64,
    ranking: Option<Ranking>,
}

/// The end of every driving kind: closed-loop trials with `policy`, then results.json.
fn drive_and_report(
    run: &RunDir,
    cfg: &RunConfig,
    policy: &mut dyn Policy,
    (preset, expert): (Preset, ExpertStyle),
    ec: &EvalConfig,
    trained: Trained,
    wrap: fn(PolicyResults) -> Measured,
) -> Result<Ended> {
    let t1 = Instant::now();
    let (closed_loop, hard) = drive(run, policy, preset, expert, ec)?;
    let Trained { model, params, train_s, ranking } = trained;
    let eval_s = t1.elapsed().as_secs_f64();
    let measured = PolicyResults { model, preset, params, closed_loop, hard, ranking, train_s, eval_s };
    run.write_results(Results::new(&cfg.name, wrap(measured)))?;
    Ok(Ended::Finished)
}

/// The closed-loop stage every driving kind ends with: trials in held-out scenarios, one
/// line per trial in trials.jsonl, progress in status.json. Returns the standard protocol's
/// result and the hard one's where it ran.
fn drive(
    run: &RunDir,
    policy: &mut dyn Policy,
    preset: Preset,
    expert: ExpertStyle,
    ec: &EvalConfig,
) -> Result<(ClosedLoopResult, Option<ClosedLoopResult>)> {
    run.begin_stage("evaluate", trial_count(ec, preset) as u64)?;
    let mut trial_lines = String::new();
    let mut successes = 0;
    let ClosedLoop { standard: result, hard, .. } =
        evaluate_closed_loop(policy, preset, expert, ec, &mut |done, total, t| {
            if t.outcome == Outcome::Success {
                successes += 1;
            }
            trial_lines.push_str(&serde_json::to_string(t).expect("trials serialise"));
            trial_lines.push('\n');
            let _ = run.update_status(|st| {
                st.step = done as u64;
                st.total_steps = total as u64;
                st.message = format!("{successes}/{done} successes");
            });
        })?;
    run.write_trials(&trial_lines)?;
    run.log(&format!(
        "success {}/{} ({:.0}%), DTW {:.2}, decision {:.1} ms median",
        result.success.successes,
        result.success.trials,
        100.0 * result.success.rate,
        result.dtw.mean,
        result.decision_ms_median
    ));
    if let Some(h) = &hard {
        run.log(&format!(
            "hard protocol: success {}/{} ({:.0}%)",
            h.success.successes,
            h.success.trials,
            100.0 * h.success.rate
        ));
    }
    Ok((result, hard))
}
