//! The handcrafted critic Q_hat(I, a): scores a candidate action from the current frame,
//! without a predictor; drives by the candidate it scores best.

use super::Trained;
use crate::eval::ranking::diagnose;
use crate::models::futures::state_frames;
use crate::models::policy::HandcraftedPolicy;
use crate::models::predictor::actions_tensor;
use crate::models::trunk::HandcraftedCritic;
use crate::nn::layers::Mode;
use crate::nn::params::ParamStore;
use crate::rundir::config::TrunkRun;
use crate::rundir::{Measured, RunConfig, RunDir};
use crate::train::objectives::{candidate_draw, HandcraftedObjective};
use crate::train::Ended;
use anyhow::Result;

pub fn execute(run: &RunDir, cfg: &RunConfig, c: &TrunkRun) -> Result<Ended> {
    let (ds, preset) = super::load_dataset(run, &c.dataset)?;
    let mut ps = ParamStore::new(cfg.seed);
    let net = HandcraftedCritic::new(&mut ps.scope("handcrafted"), &c.trunk);
    let (tc, ec) = (&c.train, &c.eval);
    let draw = candidate_draw(tc, ec.candidates.geometry, ec.candidates.step_m, false);
    let mut obj = HandcraftedObjective { net, batches: super::pairs(&ds, tc)?, cfg: tc.clone(), draw };
    let Some(train_s) = super::train(run, tc, cfg.seed, &mut ps, &ds, &mut obj)? else {
        return Ok(Ended::Stopped);
    };
    // The diagnostic ranks the same candidates by -Q_hat.
    let (set, split) = super::diagnostic_set(&ds, tc, ec, None)?;
    let dev = ps.device().clone();
    let mut v = Vec::with_capacity(set.len() * set.k);
    for (c, chunk) in set.states.chunks(16).enumerate() {
        let x = state_frames(&ds, split, chunk, &dev);
        let from = c * 16 * set.k;
        let acts = &set.actions[from * 3..(from + chunk.len() * set.k) * 3];
        let a = actions_tensor(&dev, acts, chunk.len() * set.k);
        v.extend(obj.net.forward(&mut ps, x, a, set.k, Mode::Eval).as_vec().into_iter().map(|q| -q));
    }
    let r = diagnose(&set, split, tc.candidate_mode, tc.candidate_max_deg, &v);
    super::log_ranking(run, &r);
    let trained = Trained { model: cfg.model.clone(), params: ps.trainable_count(), train_s, ranking: Some(r) };
    let mut policy = HandcraftedPolicy { net: obj.net, ps, candidates: c.eval.candidates };
    super::drive_and_report(run, cfg, &mut policy, (preset, ds.expert_style()), &c.eval, trained, Measured::Handcrafted)
}

/// As behavioral cloning, with the candidates' action branch on top.
pub fn estimate_s(c: &TrunkRun) -> f64 {
    let t = &c.train;
    t.steps as f64 * t.batch as f64 * 0.00067 * 1.6
        + crate::eval::trial_count(&c.eval, crate::sim::Preset::Lab) as f64 * super::DECISIONS_PER_TRIAL * 0.001
}
