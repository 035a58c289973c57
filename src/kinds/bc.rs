//! Behavioral cloning: the trunk regresses the expert's action from the current frame, then
//! drives by it.

use super::Trained;
use crate::eval::ranking::action_heading_error;
use crate::eval::ranking::diagnose;
use crate::models::futures::state_frames;
use crate::models::policy::BcPolicy;
use crate::models::trunk::TrunkHead;
use crate::nn::layers::Mode;
use crate::nn::params::ParamStore;
use crate::rundir::config::TrunkRun;
use crate::rundir::{Measured, RunConfig, RunDir};
use crate::train::objectives::BcObjective;
use crate::train::Ended;
use anyhow::Result;

pub fn execute(run: &RunDir, cfg: &RunConfig, c: &TrunkRun) -> Result<Ended> {
    let (ds, preset) = super::load_dataset(run, &c.dataset)?;
    let mut ps = ParamStore::new(cfg.seed);
    let net = TrunkHead::new(&mut ps.scope("bc"), &c.trunk, 3);
    let mut obj = BcObjective { net, batches: super::pairs(&ds, &c.train)? };
    let Some(train_s) = super::train(run, &c.train, cfg.seed, &mut ps, &ds, &mut obj)? else {
        return Ok(Ended::Stopped);
    };
    // The diagnostic ranks candidates by closeness to BC's heading; its heading error is BC's own.
    let (set, split) = super::diagnostic_set(&ds, &c.train, &c.eval, None)?;
    let dev = ps.device().clone();
    let mut predicted = Vec::with_capacity(set.len());
    for chunk in set.states.chunks(64) {
        let a = obj.net.forward(&mut ps, state_frames(&ds, split, chunk, &dev), Mode::Eval).as_vec();
        let n = chunk.len();
        predicted.extend((0..n).map(|b| [a[b], a[n + b], a[2 * n + b]]));
    }
    let k = set.k;
    let v: Vec<f32> = (0..set.len() * k).map(|i| (set.actions[i * 3 + 2] - predicted[i / k][2]).abs()).collect();
    let mut r = diagnose(&set, split, c.train.candidate_mode, c.train.candidate_max_deg, &v);
    r.heading_error_deg.model = action_heading_error(&set.expert, &predicted);
    super::log_ranking(run, &r);
    let trained = Trained { model: cfg.model.clone(), params: ps.trainable_count(), train_s, ranking: Some(r) };
    let mut policy = BcPolicy { net: obj.net, ps };
    super::drive_and_report(run, cfg, &mut policy, (preset, ds.expert_style()), &c.eval, trained, Measured::Bc)
}

pub fn estimate_s(c: &TrunkRun) -> f64 {
    let t = &c.train;
    t.steps as f64 * t.batch as f64 * 0.00067
        + crate::eval::trial_count(&c.eval, crate::sim::Preset::Lab) as f64 * super::DECISIONS_PER_TRIAL * 0.001
}
