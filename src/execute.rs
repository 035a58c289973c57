//! `fisx run RUN_DIR`: executes the run a folder describes, start to finish or from where it
//! stopped: train (or generate), then evaluate, writing everything into the folder.

use crate::data::generate::{generate, GenerateOptions};
use crate::data::Dataset;
use crate::eval::{evaluate_closed_loop, evaluate_ssim};
use crate::models::policy::{BcPolicy, CriticPolicy, GoalConditionedPolicy, HandcraftedPolicy};
use crate::models::trunk::{GoalPolicy, HandcraftedCritic, TrunkHead};
use crate::models::{Policy, Predictor};
use crate::nn::checkpoint;
use crate::nn::params::ParamStore;
use crate::progress::Progress;
use crate::rundir::{self, Kind, RunConfig, RunDir, RunState, Status};
use crate::sim::Preset;
use crate::train::objectives::*;
use crate::train::{train_loop, Ended};
use anyhow::{bail, Context, Result};
use rand::rngs::StdRng;
use rand::SeedableRng;
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;
use std::sync::Arc;
use std::time::Instant;

/// Executes the run in `dir`. Returns the state it ended in.
pub fn execute(dir: &Path, stop: Arc<AtomicBool>) -> Result<RunState> {
    let cfg = RunConfig::read(dir)?;
    if let Some(st) = Status::read(dir) {
        if st.state == RunState::Done {
            println!("{} is done already ({})", dir.display(), st.message);
            return Ok(RunState::Done);
        }
    }
    let _lock = crate::atomic::PidLock::take(&dir.join(".lock"), |pid| {
        format!("{} is being run by process {pid}; wait for it or stop it first", dir.display())
    })?;
    let run = RunDir::new(dir, stop);
    std::fs::create_dir_all(dir.join(rundir::CHECKPOINTS))?;
    run.log(&format!("run {} ({}) starting: {}", cfg.id(), cfg.name, cfg.kind.name()));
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
    let mut st = Status::read(dir).unwrap_or_else(|| Status::new("train", 0));
    match outcome {
        Ok(Ended::Finished) => {
            st.state = RunState::Done;
            st.stage = "done".into();
            st.eta_s = Some(0.0);
            st.message = format!("finished in {:.1} s", started.elapsed().as_secs_f64());
            run.write_status(&st)?;
            run.log(&st.message);
            Ok(RunState::Done)
        }
        Ok(Ended::Stopped) => Ok(RunState::Stopped),
        Err(e) => {
            st.state = RunState::Failed;
            st.message = format!("{e:#}");
            run.write_status(&st)?;
            run.log(&format!("failed: {e:#}"));
            Err(e)
        }
    }
}

fn dataset_path(run: &RunDir, cfg: &RunConfig) -> Result<PathBuf> {
    let p = cfg.dataset.as_ref().context("no dataset")?;
    Ok(RunConfig::resolve(&run.path, p))
}

fn load_dataset(run: &RunDir, cfg: &RunConfig) -> Result<Dataset> {
    let p = dataset_path(run, cfg)?;
    run.log(&format!("loading dataset {}", p.display()));
    Dataset::load(&p).with_context(|| format!("dataset of run {}", run.path.display()))
}

fn preset_of(ds: &Dataset) -> Result<Preset> {
    Preset::parse(&ds.manifest.preset)
        .with_context(|| format!("dataset preset `{}` is neither lab nor sim", ds.manifest.preset))
}

/// Loads the final weights of a finished run into `ps`.
fn load_weights(run: &Path, ps: &mut ParamStore) -> Result<()> {
    let ck = run.join(rundir::CHECKPOINTS).join("last.safetensors");
    checkpoint::load(&ck, ps, None).map(|_| ())
}

fn execute_kind(run: &RunDir, cfg: &RunConfig) -> Result<Ended> {
    match cfg.kind {
        Kind::Dataset => {
            let g = cfg.generate.as_ref().unwrap();
            let out = run.path.join("dataset");
            if out.join(crate::data::format::MANIFEST).exists() {
                run.log("dataset already generated");
                return Ok(Ended::Finished);
            }
            let mut st = Status::new("generate", (g.per_class * crate::data::generate::classes(g.preset).len()) as u64);
            run.write_status(&st)?;
            let opts = GenerateOptions {
                preset: g.preset,
                seed: g.seed,
                per_class: g.per_class,
                test_per_class: g.test_per_class,
                distractor: g.distractor,
                out,
                force: false,
            };
            let s = generate(&opts, Progress::new("generating", st.total_steps))?;
            st.step = st.total_steps;
            run.write_status(&st)?;
            run.write_json(
                rundir::RESULTS,
                &serde_json::json!({"kind": "dataset", "name": cfg.name, "manifest": s.manifest, "seconds": s.seconds}),
            )?;
            run.log(&format!(
                "generated {} frames in {:.1} s",
                s.manifest.counts.train_frames + s.manifest.counts.test_frames,
                s.seconds
            ));
            Ok(Ended::Finished)
        }
        Kind::Predictor => {
            let ds = load_dataset(run, cfg)?;
            let (pc, tc, ec) = (cfg.predictor.clone().unwrap(), cfg.train.clone().unwrap(), cfg.eval.clone().unwrap());
            let mut ps = ParamStore::new(cfg.seed);
            let model = Predictor::new(&mut ps.scope("pred"), &pc);
            let batches = Batches::new(&ds, tc.seq_len, tc.skip, tc.batch)?;
            let t0 = Instant::now();
            let mut obj = PredictorObjective { model, batches, cfg: tc.clone() };
            if train_loop(run, &tc, cfg.seed, &mut ps, &ds, &mut obj)? == Ended::Stopped {
                return Ok(Ended::Stopped);
            }
            let train_s = t0.elapsed().as_secs_f64();
            stage(run, "evaluate", ec.ssim_pairs as u64)?;
            let t1 = Instant::now();
            let ssim = evaluate_ssim(&obj.model, &mut ps, &ds, tc.skip, ec.ssim_pairs, cfg.seed ^ 0x551)?;
            run.log(&format!("SSIM {:.4} +- {:.4} over {} test pairs", ssim.ssim.mean, ssim.ssim.std, ssim.ssim.n));
            run.write_json(
                rundir::RESULTS,
                &serde_json::json!({"kind": "predictor", "name": cfg.name, "model": pc.name(), "preset": ds.manifest.preset,
                    "params": ps.trainable_count(), "ssim": ssim, "train_s": train_s, "eval_s": t1.elapsed().as_secs_f64()}),
            )?;
            Ok(Ended::Finished)
        }
        Kind::Critic | Kind::Bc | Kind::Handcrafted | Kind::ForwardConsistency => train_and_drive(run, cfg),
    }
}

fn stage(run: &RunDir, name: &str, total: u64) -> Result<()> {
    let mut st = Status::read(&run.path).unwrap_or_else(|| Status::new(name, total));
    st.stage = name.into();
    st.step = 0;
    st.total_steps = total;
    st.state = RunState::Running;
    st.eta_s = None;
    st.updated_s = crate::rundir::status::now_s();
    run.write_status(&st)
}

/// Trains a policy model, then runs its closed-loop trials.
fn train_and_drive(run: &RunDir, cfg: &RunConfig) -> Result<Ended> {
    let ds = load_dataset(run, cfg)?;
    let preset = preset_of(&ds)?;
    let (tc, ec, trunk) = (cfg.train.clone().unwrap(), cfg.eval.clone().unwrap(), cfg.trunk.clone().unwrap());
    let batches = Batches::new(&ds, 2, tc.skip, tc.batch)?;
    let mut ps = ParamStore::new(cfg.seed);
    let t0 = Instant::now();
    let mut model_name = cfg.kind.name().to_string();
    let mut ranking = None;
    let (ended, params, mut policy): (Ended, usize, Box<dyn Policy>) = match cfg.kind {
        Kind::Critic => {
            let pred_dir = RunConfig::resolve(&run.path, cfg.predictor_run.as_ref().unwrap());
            let pred_cfg = RunConfig::read(&pred_dir).context("the critic's predictor run")?;
            if Status::read(&pred_dir).map(|s| s.state) != Some(RunState::Done) {
                bail!("predictor run {} has not finished", pred_dir.display());
            }
            let pc = pred_cfg.predictor.clone().context("predictor run without [predictor]")?;
            model_name = pc.name();
            let mut pred_ps = ParamStore::new(pred_cfg.seed);
            let predictor = Predictor::new(&mut pred_ps.scope("pred"), &pc);
            load_weights(&pred_dir, &mut pred_ps)?;
            let critic = TrunkHead::new(&mut ps.scope("critic"), &trunk, 1);
            let mut obj = CriticObjective { predictor, predictor_ps: pred_ps, critic, batches, cfg: tc.clone() };
            let ended = train_loop(run, &tc, cfg.seed, &mut ps, &ds, &mut obj)?;
            let params = ps.trainable_count();
            let CriticObjective { predictor, mut predictor_ps, critic, .. } = obj;
            if ended == Ended::Finished {
                let r = crate::eval::ranking::critic_ranking(
                    &predictor,
                    &mut predictor_ps,
                    &critic,
                    &mut ps,
                    &ds,
                    tc.skip,
                    64,
                    tc.candidate_max_deg,
                    cfg.seed ^ 0x4a4e,
                )?;
                run.log(&format!(
                    "expert action in the top {} of {} on training states: critic {:.0}%, oracle {:.0}%, chance {:.0}%",
                    r.top,
                    r.candidates,
                    100.0 * r.critic.rate,
                    100.0 * r.oracle.rate,
                    100.0 * r.chance
                ));
                ranking = Some(r);
            }
            let p = CriticPolicy {
                predictor,
                predictor_ps,
                critic,
                critic_ps: ps,
                candidates: ec.candidates,
                rng: StdRng::seed_from_u64(cfg.seed ^ 0xe7a1),
            };
            (ended, params, Box::new(p))
        }
        Kind::Bc => {
            let net = TrunkHead::new(&mut ps.scope("bc"), &trunk, 3);
            let mut obj = BcObjective { net, batches };
            let ended = train_loop(run, &tc, cfg.seed, &mut ps, &ds, &mut obj)?;
            (ended, ps.trainable_count(), Box::new(BcPolicy { net: obj.net, ps }))
        }
        Kind::Handcrafted => {
            let net = HandcraftedCritic::new(&mut ps.scope("handcrafted"), &trunk);
            let mut obj = HandcraftedObjective { net, batches, cfg: tc.clone() };
            let ended = train_loop(run, &tc, cfg.seed, &mut ps, &ds, &mut obj)?;
            (ended, ps.trainable_count(), Box::new(HandcraftedPolicy { net: obj.net, ps, candidates: ec.candidates }))
        }
        Kind::ForwardConsistency => {
            let pc = cfg.predictor.clone().unwrap();
            let policy = GoalPolicy::new(&mut ps.scope("policy"), &trunk);
            let forward = Predictor::new(&mut ps.scope("forward"), &pc);
            let mut obj = ForwardConsistencyObjective { policy, forward, batches, cfg: tc.clone() };
            let ended = train_loop(run, &tc, cfg.seed, &mut ps, &ds, &mut obj)?;
            (ended, ps.trainable_count(), Box::new(GoalConditionedPolicy { net: obj.policy, ps }))
        }
        _ => unreachable!(),
    };
    if ended == Ended::Stopped {
        return Ok(Ended::Stopped);
    }
    let train_s = t0.elapsed().as_secs_f64();
    let total =
        ec.classes.len() * ec.trials_per_class + if preset == Preset::Lab { ec.distractor_placements } else { 0 };
    stage(run, "evaluate", total as u64)?;
    let t1 = Instant::now();
    let mut st = Status::read(&run.path).unwrap();
    let mut trial_lines = String::new();
    let mut successes = 0;
    let (result, _trials) = evaluate_closed_loop(policy.as_mut(), preset, &ec, &mut |done, total, t| {
        if t.outcome == crate::sim::Outcome::Success {
            successes += 1;
        }
        trial_lines.push_str(&serde_json::to_string(t).unwrap());
        trial_lines.push('\n');
        st.step = done as u64;
        st.total_steps = total as u64;
        st.message = format!("{successes}/{done} successes");
        st.updated_s = crate::rundir::status::now_s();
        let _ = run.write_status(&st);
    })?;
    crate::atomic::write_file(&run.path.join(rundir::TRIALS), trial_lines.as_bytes())?;
    run.log(&format!(
        "success {}/{} ({:.0}%), DTW {:.2}, decision {:.1} ms median",
        result.success.successes,
        result.success.trials,
        100.0 * result.success.rate,
        result.dtw.mean,
        result.decision_ms_median
    ));
    let mut results = serde_json::json!({"kind": cfg.kind.name(), "name": cfg.name, "model": model_name,
        "preset": preset.name(), "params": params, "closed_loop": result, "train_s": train_s,
        "eval_s": t1.elapsed().as_secs_f64()});
    if let Some(r) = ranking {
        results["ranking"] = serde_json::json!(r);
    }
    run.write_json(rundir::RESULTS, &results)?;
    Ok(Ended::Finished)
}
