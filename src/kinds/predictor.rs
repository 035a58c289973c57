//! A predictor run: trains a future image predictor F(I_t, a_t) -> I_t+1 on expert sequences,
//! then measures SSIM and PSNR of its predictions on test pairs.

use crate::data::{Dataset, Split};
use crate::eval::EvalConfig;
use crate::eval::{counterfactual, evaluate_ssim};
use crate::models::futures::{sample_states, CandidateDraw, CandidateMode, CandidateSet, Futures};
use crate::models::predictor::Architecture;
use crate::models::{Predictor, StateKind};
use crate::nn::params::ParamStore;
use crate::rundir::config::PredictorRun;
use crate::rundir::results::PredictorResults;
use crate::rundir::{Measured, Results, RunConfig, RunDir};
use crate::sim::seeds::mix64;
use crate::sim::Preset;
use crate::train::objectives::{Batches, PredictorObjective, PredictorProbe};
use crate::train::{Ended, Sink, TrainConfig};
use anyhow::{Context, Result};
use std::time::Instant;

/// The paper's predictor training: 60,000 iterations on sequences of 5 frames.
pub fn train_defaults(preset: Preset) -> TrainConfig {
    TrainConfig { steps: 60_000, seq_len: 5, ..TrainConfig::paper(preset) }
}

pub fn execute(run: &RunDir, cfg: &RunConfig, c: &PredictorRun) -> Result<Ended> {
    let (ds, preset) = super::load_dataset(run, &c.dataset)?;
    let (pc, tc, ec) = (&c.predictor, &c.train, &c.eval);
    let mut ps = ParamStore::new(cfg.seed);
    let model = Predictor::new(&mut ps.scope("pred"), pc);
    let batches = Batches::new(&ds, tc.seq_len, tc.skip, tc.batch)?;
    let counterfactual = counterfactual_pool(run, &ds, tc, ec, cfg.seed)?;
    let probe = curve_probe(run, &ds, tc.skip, ec.counterfactual_curve_states);
    let mut obj = PredictorObjective { model, batches, cfg: tc.clone(), counterfactual, probe, done: 0 };
    let Some(train_s) = super::train(run, tc, cfg.seed, &mut ps, &ds, &mut obj)? else {
        return Ok(Ended::Stopped);
    };
    run.begin_stage("evaluate", ec.ssim_pairs as u64)?;
    let t1 = Instant::now();
    let ssim = evaluate_ssim(&obj.model, &mut ps, &ds, tc.skip, ec.ssim_pairs, cfg.seed ^ 0x551)?;
    run.log(&format!(
        "SSIM {:.4} +- {:.4} over {} test pairs (copy the current frame: {:.4})",
        ssim.ssim.mean, ssim.ssim.std, ssim.ssim.n, ssim.copy_ssim.mean
    ));
    let params = ps.trainable_count();
    let (counterfactual, counterfactual_skipped) = if ec.counterfactual_states == 0 {
        (None, Some("counterfactual_states = 0".to_string()))
    } else {
        let mut futures = Futures::Predicted { predictor: obj.model, ps };
        match counterfactual::evaluate(&mut futures, &ds, tc.skip, ec.counterfactual_states) {
            Ok(c) => {
                let (p, copy) = c.mean_ssim();
                run.log(&format!(
                    "counterfactual SSIM {p:.4} over turns of -30..30 deg (copy {copy:.4}); action sensitivity {:.4} (true {:.4}); \
                     image shift slope {:.2}",
                    c.sensitivity.mean,
                    c.true_sensitivity.mean,
                    c.shift_slope()
                ));
                (Some(c), None)
            }
            // Imported data has no world to render; that is a gap in the table, not a failure.
            Err(e) => {
                run.log(&format!("counterfactual quality not measured: {e:#}"));
                (None, Some(format!("{e:#}")))
            }
        }
    };
    let measured = PredictorResults {
        model: pc.name(),
        preset,
        params,
        ssim,
        counterfactual,
        counterfactual_skipped,
        train_s,
        eval_s: t1.elapsed().as_secs_f64(),
    };
    run.write_results(Results::new(&cfg.name, Measured::Predictor(measured)))?;
    Ok(Ended::Finished)
}

/// The counterfactual curve: quality on `states` held-out states at each test evaluation, as
/// the terms `cf_ssim` (mean over turns), `cf_pan_slope` and `cf_sensitivity` (predicted over
/// true). None when it is off or the data has no world to render (logged).
fn curve_probe(run: &RunDir, ds: &Dataset, skip: usize, states: usize) -> Option<PredictorProbe> {
    if states == 0 {
        return None;
    }
    let probe = match counterfactual::Probe::new(ds, skip, states) {
        Ok(p) => p,
        Err(e) => {
            run.log(&format!("no counterfactual curve: {e:#}"));
            return None;
        }
    };
    Some(Box::new(move |model, ps, ds| {
        // The same z at every evaluation, so that the curve compares like with like.
        let c = probe.measure(model, ps, ds, counterfactual::SEED ^ 0x3);
        let terms = [
            ("cf_ssim", c.mean_ssim().0),
            ("cf_pan_slope", c.shift_slope()),
            ("cf_sensitivity", c.sensitivity.mean / c.true_sensitivity.mean),
        ];
        // A metrics row holds numbers (JSON has no NaN): an undefined slope is left out.
        terms.into_iter().filter(|t| t.1.is_finite()).collect()
    }))
}

/// The extension's rendered pairs (see [`TrainConfig::counterfactual_pairs`]): one turn of
/// the candidates' range per state of `cache_states` training states; None when it is off.
fn counterfactual_pool(
    run: &RunDir,
    ds: &Dataset,
    tc: &TrainConfig,
    ec: &EvalConfig,
    seed: u64,
) -> Result<Option<CandidateSet>> {
    if tc.counterfactual_pairs == 0 {
        return Ok(None);
    }
    let t0 = Instant::now();
    let states = sample_states(ds, Split::Train, tc.skip, tc.cache_states, mix64(seed ^ 0xcf9a));
    let draw = CandidateDraw {
        k: 1,
        mode: CandidateMode::Uniform,
        max_deg: 30.0,
        step_m: None,
        geometry: ec.candidates.geometry,
        expert_first: false,
        exclude_deg: 0.0,
    };
    let pool = CandidateSet::build(
        Some(&mut Futures::Simulated),
        ds,
        Split::Train,
        states,
        tc.skip,
        &draw,
        mix64(seed ^ 0xcf9b),
        &mut |_, _| {},
    )
    .context("train.counterfactual_pairs renders true futures, which needs a dataset generated by this fisx")?;
    run.log(&format!(
        "{} counterfactual pairs rendered in {:.1} s ({:.0} MiB); {} of them join each training batch",
        pool.len(),
        t0.elapsed().as_secs_f64(),
        pool.image_bytes() as f64 / (1 << 20) as f64,
        tc.counterfactual_pairs
    ));
    Ok(Some(pool))
}

/// Seconds per sequence step at the reference widths (ablation runs, 2 threads; paper-arch
/// from `fisx bench`); convolution work grows with the square of the width.
pub fn estimate_s(c: &PredictorRun) -> f64 {
    let (t, pc) = (&c.train, &c.predictor);
    let (per_step, width) = match (pc.arch, pc.state, pc.stochastic) {
        (Architecture::PaperArch, _, _) => (0.25, pc.vgg.width as f64 / 64.0),
        (_, StateKind::Conv, false) => (0.00118, pc.nf as f64 / 16.0),
        (_, StateKind::Conv, true) => (0.00225, pc.nf as f64 / 16.0),
        (_, StateKind::Linear, false) => (0.00146, pc.nf as f64 / 16.0),
        (_, StateKind::Linear, true) => (0.00189, pc.nf as f64 / 16.0),
    };
    let per_seq = per_step * width * width * (t.seq_len as f64 - 1.0);
    // The extension's pairs: one step each, and rendering the pool once.
    let counterfactual = if t.counterfactual_pairs == 0 {
        0.0
    } else {
        t.steps as f64 * t.counterfactual_pairs as f64 * per_step * width * width + t.cache_states as f64 * 0.0015
    };
    t.steps as f64 * t.batch as f64 * per_seq
        + counterfactual
        + c.eval.ssim_pairs as f64 * 0.002
        + c.eval.counterfactual_states as f64 * 0.05
}
