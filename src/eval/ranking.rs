//! Does a trained critic prefer the expert's action? On training states, the expert action
//! and `k - 1` others at its step length go through the predictor and V_hat; the expert's
//! rank among them is compared with chance and with the oracle that ranks by the true
//! distance to the next frame (what V_hat regresses). A critic at chance while the oracle is
//! well above it has not learned the within-state ordering; an oracle at chance means the
//! predictor does not tell the actions apart.

use super::{MeanStd, Rate};
use crate::data::{Dataset, SequenceSampler, Split};
use crate::models::trunk::TrunkHead;
use crate::models::Predictor;
use crate::nn::loss::per_sample_l1;
use crate::nn::params::ParamStore;
use crate::nn::{data, Mode};
use anyhow::Result;
use rand::rngs::StdRng;
use rand::SeedableRng;
use serde::{Deserialize, Serialize};

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Ranking {
    /// Candidates per state (the expert's first) and their heading spread around the expert's.
    pub candidates: usize,
    pub spread_deg: f32,
    /// "Top" means among the `top` lowest scores; ties count against the expert.
    pub top: usize,
    #[serde(with = "super::nan_as_null")]
    pub chance: f64,
    /// V_hat ranks the expert in the top.
    pub critic: Rate,
    /// The true distance of each prediction to the next frame ranks the expert in the top.
    pub oracle: Rate,
    /// Per state, the correlation between V_hat and that true distance, over states.
    pub within_state_correlation: MeanStd,
}

/// The expert's rank on `states` training states drawn with `seed`.
#[allow(clippy::too_many_arguments)]
pub fn critic_ranking(
    predictor: &Predictor,
    predictor_ps: &mut ParamStore,
    critic: &TrunkHead,
    critic_ps: &mut ParamStore,
    ds: &Dataset,
    skip: usize,
    states: usize,
    spread_deg: f32,
    seed: u64,
) -> Result<Ranking> {
    let (k, top) = (16, 3);
    let sampler = SequenceSampler::new(ds, Split::Train, 2, skip, 0)?;
    let mut rng = StdRng::seed_from_u64(seed);
    let b = sampler.sample(ds, states, &mut rng);
    let (n, px) = (b.batch, b.size * b.size);
    let mut cands = Vec::with_capacity(n * k * 3);
    for s in 0..n {
        let e = &b.actions_at(0)[3 * s..3 * s + 3];
        let r = (e[0] * e[0] + e[1] * e[1]).sqrt();
        cands.extend_from_slice(e);
        for j in 0..k - 1 {
            let phi = e[2] + (-spread_deg + 2.0 * spread_deg * j as f32 / (k - 2) as f32).to_radians();
            cands.extend_from_slice(&[r * phi.cos(), r * phi.sin(), phi]);
        }
    }
    let x = crate::models::predictor::sequence_frames(predictor_ps.device(), &b, 0, 1);
    let imgs = predictor.predict_candidates(predictor_ps, x, &cands, k, &mut rng, Mode::Eval);
    // The true distance of every prediction to its state's next frame.
    let truth = per_sample_l1(data(&imgs), b.frames_at(1), n * k, k, px);
    let v = data(&critic.forward(critic_ps, imgs, Mode::Eval)).to_vec();
    let in_top = |scores: &[f32]| scores[1..].iter().filter(|&&o| o <= scores[0]).count() < top;
    let (mut hits, mut oracle_hits, mut corr) = (0, 0, Vec::with_capacity(n));
    for s in 0..n {
        let truth = &truth[s * k..(s + 1) * k];
        let vs = &v[s * k..(s + 1) * k];
        hits += in_top(vs) as usize;
        oracle_hits += in_top(truth) as usize;
        corr.push(correlation(vs, truth));
    }
    Ok(Ranking {
        candidates: k,
        spread_deg,
        top,
        chance: top as f64 / k as f64,
        critic: Rate::of(hits, n),
        oracle: Rate::of(oracle_hits, n),
        within_state_correlation: MeanStd::of(&corr),
    })
}

/// Pearson correlation; 0 when either side is constant.
fn correlation(a: &[f32], b: &[f32]) -> f64 {
    let n = a.len() as f64;
    let (ma, mb) = (a.iter().map(|&x| x as f64).sum::<f64>() / n, b.iter().map(|&x| x as f64).sum::<f64>() / n);
    let (mut cov, mut va, mut vb) = (0.0, 0.0, 0.0);
    for (&x, &y) in a.iter().zip(b) {
        let (dx, dy) = (x as f64 - ma, y as f64 - mb);
        cov += dx * dy;
        va += dx * dx;
        vb += dy * dy;
    }
    if va == 0.0 || vb == 0.0 {
        0.0
    } else {
        cov / (va * vb).sqrt()
    }
}

#[cfg(test)]
mod tests {
    use super::correlation;

    #[test]
    fn correlation_of_known_series() {
        assert!((correlation(&[1.0, 2.0, 3.0], &[2.0, 4.0, 6.0]) - 1.0).abs() < 1e-12);
        assert!((correlation(&[1.0, 2.0, 3.0], &[3.0, 2.0, 1.0]) + 1.0).abs() < 1e-12);
        assert_eq!(correlation(&[1.0, 1.0, 1.0], &[1.0, 2.0, 3.0]), 0.0);
    }
}
