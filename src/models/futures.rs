//! Candidate futures: for expert states of a dataset, candidate actions and the image each
//! one leads to, from a frozen predictor or from the simulator (the true future). The critic
//! trains on them and the ranking diagnostic scores them; both are computed once, kept as
//! bytes, because the predictor does not change while the critic learns.

use super::policy::{action_at, Geometry};
use super::predictor::Predictor;
use crate::data::loader::hwc_into_cnhw;
use crate::data::truth::Replay;
use crate::data::{Dataset, SequenceBatch, Split};
use crate::nn::layers::Mode;
use crate::nn::params::ParamStore;
use crate::nn::tensor::*;
use crate::sim::world::ROBOT_RADIUS;
use crate::sim::{Pose, Renderer, World};
use anyhow::Result;
use rand::rngs::StdRng;
use rand::seq::SliceRandom;
use rand::{Rng, SeedableRng};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// How the candidates' headings are drawn around each expert state.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum CandidateMode {
    /// The paper's text: headings uniform in [-max_deg, +max_deg].
    Uniform,
    /// The official code: the expert action plus candidates within +-max_deg of its heading.
    ExpertNeighbourhood,
}

/// The step length of training candidates.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum CandidateStep {
    /// The official code: the expert's translation over the pair (near 0 where it stops).
    #[default]
    Expert,
    /// The run-time step R of the closed loop (an extension: training sees what driving does).
    RunTime,
}

/// Where candidate futures come from. One per run, never in a collection, so the size of
/// the learned variant does not matter.
#[allow(clippy::large_enum_variant)]
pub enum Futures {
    /// A trained predictor, frozen.
    Predicted { predictor: Predictor, ps: ParamStore },
    /// The simulator renders each candidate's true future (generated datasets only).
    Simulated,
}

/// How to draw one state's candidates.
#[derive(Clone, Copy, Debug)]
pub struct CandidateDraw {
    pub k: usize,
    pub mode: CandidateMode,
    pub max_deg: f32,
    /// The step length: None for the expert's.
    pub step_m: Option<f32>,
    pub geometry: Geometry,
    /// Candidate 0 is the expert's own action.
    pub expert_first: bool,
    /// Other candidates are at least this far (degrees) from the expert's heading change, so
    /// that no near-twin of the expert's action competes with it (0: no exclusion).
    pub exclude_deg: f32,
}

impl CandidateDraw {
    /// Candidate 0 is the expert's action: asked for, or implied by the expert's neighbourhood.
    pub fn has_expert_first(&self) -> bool {
        self.expert_first || self.mode == CandidateMode::ExpertNeighbourhood
    }

    /// `k` rows of 3 for the state whose expert action is `e`.
    pub fn draw(&self, e: [f32; 3], rng: &mut StdRng) -> Vec<f32> {
        let r = self.step_m.unwrap_or((e[0] * e[0] + e[1] * e[1]).sqrt());
        let mut out = Vec::with_capacity(self.k * 3);
        let first = self.has_expert_first();
        if first {
            out.extend_from_slice(&e);
        }
        let centre = match self.mode {
            CandidateMode::Uniform => 0.0,
            CandidateMode::ExpertNeighbourhood => e[2],
        };
        let max = self.max_deg.to_radians();
        let exclude = self.exclude_deg.to_radians();
        while out.len() < self.k * 3 {
            let phi = centre + rng.gen_range(-max..=max);
            // Rejection keeps the rest uniform; give up on exclusion if the range is all twin.
            if first && (phi - e[2]).abs() < exclude && exclude < max {
                continue;
            }
            out.extend_from_slice(&action_at(r, phi, self.geometry));
        }
        out
    }
}

/// How far a critic's off-path training states lie from the expert's (see
/// [`CandidateSet::off_path`]): sideways uniform within this many metres...
pub const OFF_PATH_LATERAL_M: f32 = 0.4;
/// ...and turned uniform within this many degrees (the candidates' range).
pub const OFF_PATH_HEADING_DEG: f32 = 30.0;

/// `p` moved sideways and turned, uniformly within the off-path ranges, where the robot fits
/// (clear of walls and solids by its radius and 5 cm); `p` itself if 20 draws do not fit.
fn displaced(world: &World, p: Pose, rng: &mut StdRng) -> Pose {
    for _ in 0..20 {
        let d = rng.gen_range(-OFF_PATH_LATERAL_M..=OFF_PATH_LATERAL_M);
        let h = rng.gen_range(-OFF_PATH_HEADING_DEG..=OFF_PATH_HEADING_DEG).to_radians();
        let q = p.apply([0.0, d, h]);
        if world.inside(q.x, q.y) && world.clearance(q.x, q.y, &[]) > ROBOT_RADIUS + 0.05 {
            return q;
        }
    }
    p
}

/// One split's sampled states, their candidates and every candidate's future.
pub struct CandidateSet {
    pub k: usize,
    pub size: usize,
    pub expert_first: bool,
    /// (trajectory, frame) of each state; its next frame is `skip` later. An off-path state
    /// ([`CandidateSet::off_path`]) names the expert state it was displaced from.
    pub states: Vec<(usize, usize)>,
    /// Per state, the expert's action over the pair.
    pub expert: Vec<[f32; 3]>,
    /// Per state, the heading change that faces the expert's aim (NaN without a replay).
    pub aim: Vec<f32>,
    /// Per state, whether its current frame shows the target (by the renderer's mask, the
    /// success rule's threshold); None without replays.
    pub target_in_view: Option<Vec<bool>>,
    /// `states * k` rows of 3.
    pub actions: Vec<f32>,
    /// `states * k` images, each 3 planes of `size * size` bytes.
    pub images: Vec<u8>,
    /// Per candidate, the mean absolute difference of its future to the true next frame.
    pub to_next: Vec<f32>,
    /// Per candidate, the same to the future of the expert's action (candidate 0); NaN
    /// when candidate 0 is not the expert's.
    pub to_expert: Vec<f32>,
}

/// Candidate actions given per state.
pub struct Candidates {
    pub k: usize,
    /// Candidate 0 of each state is the expert's own action.
    pub expert_first: bool,
    /// `states * k` rows of 3.
    pub actions: Vec<f32>,
}

/// The expert's action over each state's pair (`skip` frames on).
pub fn expert_actions(ds: &Dataset, split: Split, states: &[(usize, usize)], skip: usize) -> Vec<[f32; 3]> {
    let trajs = ds.split(split);
    states.iter().map(|&(ti, s)| trajs[ti].poses[s].action_to(trajs[ti].poses[s + skip])).collect()
}

/// At most `count` distinct states of `split` (all of them when it has fewer), seeded.
pub fn sample_states(ds: &Dataset, split: Split, skip: usize, count: usize, seed: u64) -> Vec<(usize, usize)> {
    let mut all: Vec<(usize, usize)> = ds
        .split(split)
        .iter()
        .enumerate()
        .flat_map(|(ti, t)| (0..t.len().saturating_sub(skip)).map(move |s| (ti, s)))
        .collect();
    all.shuffle(&mut StdRng::seed_from_u64(seed));
    all.truncate(count);
    all
}

/// The current frames of `states` of `split` as one (3, n, size, size) tensor.
pub fn state_frames(ds: &Dataset, split: Split, states: &[(usize, usize)], dev: &Dev) -> T4 {
    let size = ds.image_size();
    let frames: Vec<&[u8]> = states.iter().map(|&(ti, s)| ds.split(split)[ti].frame(s, size)).collect();
    frames_tensor(&frames, size, dev)
}

/// HWC frames as one (3, n, size, size) tensor in [0, 1].
fn frames_tensor(frames: &[&[u8]], size: usize, dev: &Dev) -> T4 {
    let (n, px) = (frames.len(), size * size);
    let mut x = vec![0f32; 3 * n * px];
    for (b, f) in frames.iter().enumerate() {
        hwc_into_cnhw(f, &mut x, n, b, px);
    }
    tensor(dev, x, [3, n, size, size])
}

/// A frozen predictor's futures of `k` candidates per state (`actions`: `k` rows of 3 per
/// state) as u8 planes, state after state; `rng` draws the stochastic predictors' z. A borrowed
/// predictor, so that training can measure its model between steps.
#[allow(clippy::too_many_arguments)]
pub fn predicted_images(
    predictor: &Predictor,
    ps: &mut ParamStore,
    ds: &Dataset,
    split: Split,
    states: &[(usize, usize)],
    actions: &[f32],
    k: usize,
    rng: &mut StdRng,
    progress: &mut dyn FnMut(usize, usize),
) -> Vec<u8> {
    let size = ds.image_size();
    let frames: Vec<&[u8]> = states.iter().map(|&(ti, s)| ds.split(split)[ti].frame(s, size)).collect();
    predicted_from_frames(predictor, ps, &frames, size, actions, k, rng, progress)
}

/// [`predicted_images`] from given current frames (HWC bytes of `size` x `size`).
#[allow(clippy::too_many_arguments)]
fn predicted_from_frames(
    predictor: &Predictor,
    ps: &mut ParamStore,
    frames: &[&[u8]],
    size: usize,
    actions: &[f32],
    k: usize,
    rng: &mut StdRng,
    progress: &mut dyn FnMut(usize, usize),
) -> Vec<u8> {
    let px = size * size;
    let mut images = vec![0u8; frames.len() * k * 3 * px];
    let dev = ps.device().clone();
    let chunk = 8;
    for (c, idx) in frames.chunks(chunk).enumerate() {
        let n = idx.len();
        let x = frames_tensor(idx, size, &dev);
        let from = c * chunk;
        let a = &actions[from * k * 3..(from + n) * k * 3];
        let pred = predictor.predict_candidates(ps, x, a, k, rng, Mode::Eval);
        let p = data(&pred);
        let m = n * k;
        for i in 0..m {
            let out = &mut images[(from * k + i) * 3 * px..(from * k + i + 1) * 3 * px];
            for ch in 0..3 {
                let src = &p[(ch * m + i) * px..(ch * m + i + 1) * px];
                for (o, &v) in out[ch * px..(ch + 1) * px].iter_mut().zip(src) {
                    *o = (v.clamp(0.0, 1.0) * 255.0).round() as u8;
                }
            }
        }
        progress(from + n, frames.len());
    }
    images
}

impl CandidateSet {
    /// Draws the candidates of `states` and predicts (or renders) their futures; without
    /// `futures` only the candidates (for policies that score actions, not images).
    #[allow(clippy::too_many_arguments)]
    pub fn build(
        futures: Option<&mut Futures>,
        ds: &Dataset,
        split: Split,
        states: Vec<(usize, usize)>,
        skip: usize,
        draw: &CandidateDraw,
        seed: u64,
        progress: &mut dyn FnMut(usize, usize),
    ) -> Result<CandidateSet> {
        let mut rng = StdRng::seed_from_u64(seed);
        let actions: Vec<f32> =
            expert_actions(ds, split, &states, skip).into_iter().flat_map(|e| draw.draw(e, &mut rng)).collect();
        let given = Candidates { k: draw.k, expert_first: draw.has_expert_first(), actions };
        Self::with_candidates(futures, ds, split, states, skip, given, &mut rng, progress)
    }

    /// The futures of candidates given per state (`k` rows of 3 each); `rng` draws the
    /// stochastic predictors' z.
    #[allow(clippy::too_many_arguments)]
    pub fn with_candidates(
        futures: Option<&mut Futures>,
        ds: &Dataset,
        split: Split,
        states: Vec<(usize, usize)>,
        skip: usize,
        given: Candidates,
        rng: &mut StdRng,
        progress: &mut dyn FnMut(usize, usize),
    ) -> Result<CandidateSet> {
        let Candidates { k, expert_first, actions } = given;
        assert_eq!(actions.len(), states.len() * k * 3, "k candidates of 3 values per state");
        let size = ds.image_size();
        let px = size * size;
        let trajs = ds.split(split);
        let expert = expert_actions(ds, split, &states, skip);
        // Replays exist for generated data; the simulator needs them, the aim uses them if present.
        let replays = replays_of(ds, split, &states);
        let replay_of = |ti: usize| replay_in(&replays, ti);
        let aim: Vec<f32> = states
            .iter()
            .map(|&(ti, s)| replay_of(ti).as_ref().map(|r| r.aim_heading(trajs[ti].poses[s], s)).unwrap_or(f32::NAN))
            .collect();
        let target_in_view: Option<Vec<bool>> = states
            .par_iter()
            .map_init(Renderer::new, |renderer, &(ti, s)| {
                let r = replay_of(ti).as_ref().ok()?;
                Some(crate::sim::task::target_in_view(&r.render(renderer, trajs[ti].poses[s], [0.0; 3], s)))
            })
            .collect();
        let Some(futures) = futures else {
            let none = vec![f32::NAN; states.len() * k];
            return Ok(CandidateSet {
                k,
                size,
                expert_first,
                states,
                expert,
                aim,
                target_in_view,
                actions,
                images: vec![],
                to_next: none.clone(),
                to_expert: none,
            });
        };
        let images = match futures {
            Futures::Simulated => {
                let mut images = vec![0u8; states.len() * k * 3 * px];
                for (_, r) in &replays {
                    if let Err(e) = r {
                        anyhow::bail!("true futures: {e:#}");
                    }
                }
                let poses: Vec<Pose> = states.iter().map(|&(ti, s)| trajs[ti].poses[s]).collect();
                let replay = |ti: usize| replay_of(ti).as_ref().unwrap();
                render_futures(&mut images, &replay, &states, &poses, &actions, k, skip, px);
                progress(states.len(), states.len());
                images
            }
            Futures::Predicted { predictor, ps } => {
                predicted_images(predictor, ps, ds, split, &states, &actions, k, rng, progress)
            }
        };
        let n_img = states.len() * k;
        let to_next: Vec<f32> = (0..n_img)
            .into_par_iter()
            .map(|i| {
                let (ti, s) = states[i / k];
                mean_abs_planes_hwc(&images[i * 3 * px..(i + 1) * 3 * px], trajs[ti].frame(s + skip, size), px)
            })
            .collect();
        let to_expert = to_first_candidate(&images, k, px, expert_first);
        Ok(CandidateSet {
            k,
            size,
            expert_first,
            states,
            expert,
            aim,
            target_in_view,
            actions,
            images,
            to_next,
            to_expert,
        })
    }

    /// Training states off the expert's path, an extension only a simulator allows. Each of
    /// `states` is displaced sideways and turned (uniform within [`OFF_PATH_LATERAL_M`] and
    /// [`OFF_PATH_HEADING_DEG`], where the robot fits) and its view rendered there; the target
    /// is the rendered view after the expert's noise-free command from there: the heading that
    /// faces the expert's aim, within the candidates' range, at step `step_m`, as the
    /// privileged policy steers. The candidates are drawn around that command as `draw` says
    /// (candidate 0 is the command when `draw` puts the expert first), at `step_m`, and their
    /// futures predicted from the rendered view (or rendered). A critic trained on expert
    /// states alone never sees the states its own driving reaches; these show it what to
    /// prefer there (DAgger's state coverage, with the simulator as the expert).
    #[allow(clippy::too_many_arguments)]
    pub fn off_path(
        futures: &mut Futures,
        ds: &Dataset,
        split: Split,
        states: Vec<(usize, usize)>,
        skip: usize,
        draw: &CandidateDraw,
        step_m: f32,
        seed: u64,
        progress: &mut dyn FnMut(usize, usize),
    ) -> Result<CandidateSet> {
        let (size, k) = (ds.image_size(), draw.k);
        let px = size * size;
        let trajs = ds.split(split);
        let replays: Vec<(usize, Replay)> =
            replays_of(ds, split, &states).into_iter().map(|(ti, r)| r.map(|r| (ti, r))).collect::<Result<_>>()?;
        let replay_of = |ti: usize| replay_in(&replays, ti);
        // Poses, commands and candidates are drawn in order, so no thread decides them.
        let mut rng = StdRng::seed_from_u64(seed);
        let draw = CandidateDraw { step_m: Some(step_m), ..*draw };
        let max = draw.max_deg.to_radians();
        let (mut poses, mut aim, mut expert) = (vec![], vec![], vec![]);
        let mut actions = Vec::with_capacity(states.len() * k * 3);
        for &(ti, s) in &states {
            let r = replay_of(ti);
            let p = displaced(&r.scenario.world, trajs[ti].poses[s], &mut rng);
            let phi = r.aim_heading(p, s);
            let command = action_at(step_m, phi.clamp(-max, max), draw.geometry);
            actions.extend(draw.draw(command, &mut rng));
            poses.push(p);
            aim.push(phi);
            expert.push(command);
        }
        // The view from each displaced pose and the one after the command, as the dataset's
        // frames have them (the sensor noise of frames s and s + skip).
        let views: Vec<(Vec<u8>, Vec<u8>, bool)> = states
            .par_iter()
            .zip(poses.par_iter())
            .zip(expert.par_iter())
            .map_init(Renderer::new, |renderer, ((&(ti, s), &p), &command)| {
                let r = replay_of(ti);
                let now = r.render(renderer, p, [0.0; 3], s);
                let target = r.render(renderer, p, command, s + skip);
                let in_view = crate::sim::task::target_in_view(&now);
                (now.rgb, target.rgb, in_view)
            })
            .collect();
        let images = match futures {
            Futures::Simulated => {
                let mut images = vec![0u8; states.len() * k * 3 * px];
                render_futures(&mut images, &replay_of, &states, &poses, &actions, k, skip, px);
                progress(states.len(), states.len());
                images
            }
            Futures::Predicted { predictor, ps } => {
                let frames: Vec<&[u8]> = views.iter().map(|v| v.0.as_slice()).collect();
                predicted_from_frames(predictor, ps, &frames, size, &actions, k, &mut rng, progress)
            }
        };
        let n_img = states.len() * k;
        let to_next: Vec<f32> = (0..n_img)
            .into_par_iter()
            .map(|i| mean_abs_planes_hwc(&images[i * 3 * px..(i + 1) * 3 * px], &views[i / k].1, px))
            .collect();
        let expert_first = draw.has_expert_first();
        let to_expert = to_first_candidate(&images, k, px, expert_first);
        Ok(CandidateSet {
            k,
            size,
            expert_first,
            states,
            expert,
            aim,
            target_in_view: Some(views.iter().map(|v| v.2).collect()),
            actions,
            images,
            to_next,
            to_expert,
        })
    }

    /// Appends `other`'s states; both have the same candidates per state, image size and
    /// candidate 0.
    pub fn extend(&mut self, other: CandidateSet) {
        assert_eq!((self.k, self.size, self.expert_first), (other.k, other.size, other.expert_first));
        self.states.extend(other.states);
        self.expert.extend(other.expert);
        self.aim.extend(other.aim);
        self.target_in_view = match (self.target_in_view.take(), other.target_in_view) {
            (Some(mut a), Some(b)) => {
                a.extend(b);
                Some(a)
            }
            _ => None,
        };
        self.actions.extend(other.actions);
        self.images.extend(other.images);
        self.to_next.extend(other.to_next);
        self.to_expert.extend(other.to_expert);
    }

    pub fn len(&self) -> usize {
        self.states.len()
    }
    pub fn is_empty(&self) -> bool {
        self.states.is_empty()
    }

    /// The futures of states `picks` as one (3, picks * k, size, size) tensor in [0, 1].
    pub fn tensor(&self, dev: &Dev, picks: &[usize]) -> T4 {
        let (k, px) = (self.k, self.size * self.size);
        let n = picks.len() * k;
        let mut v = vec![0f32; 3 * n * px];
        for (b, &s) in picks.iter().enumerate() {
            for j in 0..k {
                planes_into_cnhw(
                    &self.images[(s * k + j) * 3 * px..(s * k + j + 1) * 3 * px],
                    &mut v,
                    n,
                    b * k + j,
                    px,
                );
            }
        }
        tensor(dev, v, [3, n, self.size, self.size])
    }

    /// Candidates `picks` (indices over every state's k candidates) as 2-frame training
    /// sequences: the state's current frame, the candidate's action and its future.
    pub fn pairs(&self, ds: &Dataset, split: Split, picks: &[usize]) -> SequenceBatch {
        let (size, px, n) = (self.size, self.size * self.size, picks.len());
        let mut frames = vec![0f32; 2 * 3 * n * px];
        let mut actions = vec![0f32; 3 * n];
        let (now, next) = frames.split_at_mut(3 * n * px);
        for (b, &i) in picks.iter().enumerate() {
            let (ti, s) = self.states[i / self.k];
            hwc_into_cnhw(ds.split(split)[ti].frame(s, size), now, n, b, px);
            planes_into_cnhw(&self.images[i * 3 * px..(i + 1) * 3 * px], next, n, b, px);
            actions[b * 3..b * 3 + 3].copy_from_slice(&self.actions[i * 3..i * 3 + 3]);
        }
        SequenceBatch { seq_len: 2, batch: n, size, frames, actions }
    }

    /// Bytes held by the images.
    pub fn image_bytes(&self) -> usize {
        self.images.len()
    }
}

/// Each trajectory that `states` come from, rebuilt once (in parallel), by trajectory index.
fn replays_of(ds: &Dataset, split: Split, states: &[(usize, usize)]) -> Vec<(usize, Result<Replay>)> {
    let mut used: Vec<usize> = states.iter().map(|s| s.0).collect();
    used.sort_unstable();
    used.dedup();
    used.par_iter().map(|&ti| (ti, Replay::of(ds, split, ti))).collect()
}

/// Trajectory `ti`'s entry of a list made by [`replays_of`].
fn replay_in<T>(replays: &[(usize, T)], ti: usize) -> &T {
    &replays[replays.binary_search_by_key(&ti, |r| r.0).unwrap()].1
}

/// The simulator's future of every candidate into `images` (`k` per state, 3 planes of `px`
/// bytes each): state `i`'s candidates taken from `poses[i]`, with the sensor noise of the
/// frame `skip` after the state's.
#[allow(clippy::too_many_arguments)]
fn render_futures<'a>(
    images: &mut [u8],
    replay: &(dyn Fn(usize) -> &'a Replay + Sync),
    states: &[(usize, usize)],
    poses: &[Pose],
    actions: &[f32],
    k: usize,
    skip: usize,
    px: usize,
) {
    images.par_chunks_mut(k * 3 * px).zip(states.par_iter().zip(poses.par_iter())).enumerate().for_each_init(
        Renderer::new,
        |renderer, (i, (out, (&(ti, s), &p)))| {
            let r = replay(ti);
            for j in 0..k {
                let a = &actions[(i * k + j) * 3..(i * k + j) * 3 + 3];
                let f = r.render(renderer, p, [a[0], a[1], a[2]], s + skip);
                hwc_into_planes(&f.rgb, &mut out[j * 3 * px..(j + 1) * 3 * px], px);
            }
        },
    );
}

/// Per candidate, the mean absolute difference of its future to its state's candidate 0's;
/// NaN when candidate 0 is not the expert's.
fn to_first_candidate(images: &[u8], k: usize, px: usize, expert_first: bool) -> Vec<f32> {
    (0..images.len() / (3 * px))
        .into_par_iter()
        .map(|i| {
            if !expert_first {
                return f32::NAN;
            }
            let e = (i / k) * k;
            mean_abs(&images[i * 3 * px..(i + 1) * 3 * px], &images[e * 3 * px..(e + 1) * 3 * px])
        })
        .collect()
}

/// Image `b` of a batch of `n`, kept as 3 planes of `px` bytes, into CNHW f32 in [0, 1].
fn planes_into_cnhw(planes: &[u8], dst: &mut [f32], n: usize, b: usize, px: usize) {
    for c in 0..3 {
        for (d, &x) in dst[(c * n + b) * px..(c * n + b + 1) * px].iter_mut().zip(&planes[c * px..(c + 1) * px]) {
            *d = x as f32 * (1.0 / 255.0);
        }
    }
}

/// An HWC frame as 3 planes of `px` bytes, the layout candidate images are kept in.
pub fn hwc_into_planes(rgb: &[u8], out: &mut [u8], px: usize) {
    for i in 0..px {
        for c in 0..3 {
            out[c * px + i] = rgb[i * 3 + c];
        }
    }
}

fn mean_abs(a: &[u8], b: &[u8]) -> f32 {
    let s: u32 = a.iter().zip(b).map(|(x, y)| x.abs_diff(*y) as u32).sum();
    s as f32 / (a.len() as f32 * 255.0)
}

/// `planes` (3 planes) against an HWC frame.
fn mean_abs_planes_hwc(planes: &[u8], hwc: &[u8], px: usize) -> f32 {
    let mut s = 0u32;
    for i in 0..px {
        for c in 0..3 {
            s += planes[c * px + i].abs_diff(hwc[i * 3 + c]) as u32;
        }
    }
    s as f32 / (3.0 * px as f32 * 255.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn draw(mode: CandidateMode, expert_first: bool, exclude_deg: f32) -> CandidateDraw {
        CandidateDraw {
            k: 16,
            mode,
            max_deg: 30.0,
            step_m: None,
            geometry: Geometry::Heading,
            expert_first,
            exclude_deg,
        }
    }

    /// One generated lab demonstration per target, all in train.
    fn lab_dataset(dir: &std::path::Path) -> Dataset {
        use crate::data::generate::{generate, GenerateOptions};
        let mut o = GenerateOptions::paper_defaults(crate::sim::Preset::Lab);
        (o.per_class, o.test_per_class, o.out) = (1, 0, dir.join("ds"));
        generate(&o, crate::progress::Progress::quiet()).unwrap();
        Dataset::load(&o.out).unwrap()
    }

    #[test]
    fn candidates_keep_the_expert_first_and_its_twins_out() {
        let e = [0.2, 0.01, 0.1];
        let mut rng = StdRng::seed_from_u64(3);
        for _ in 0..50 {
            let c = draw(CandidateMode::Uniform, true, 2.0).draw(e, &mut rng);
            assert_eq!(c.len(), 48);
            assert_eq!(&c[..3], &e);
            for j in 1..16 {
                let phi = c[3 * j + 2];
                assert!((phi - e[2]).abs() >= 2f32.to_radians() && phi.abs() <= 30f32.to_radians() + 1e-6);
                let r = (c[3 * j].powi(2) + c[3 * j + 1].powi(2)).sqrt();
                assert!((r - (0.2f32.powi(2) + 0.01f32.powi(2)).sqrt()).abs() < 1e-5);
            }
            let n = draw(CandidateMode::ExpertNeighbourhood, false, 0.0).draw(e, &mut rng);
            assert_eq!(&n[..3], &e);
            assert!((1..16).all(|j| (n[3 * j + 2] - e[2]).abs() <= 30f32.to_radians() + 1e-6));
            let u = draw(CandidateMode::Uniform, false, 0.0).draw(e, &mut rng);
            assert_ne!(&u[..3], &e);
        }
    }

    #[test]
    fn off_path_states_are_displaced_and_their_target_is_the_commands_rendered_future() {
        let d = tempfile::tempdir().unwrap();
        let ds = lab_dataset(d.path());
        let states = sample_states(&ds, Split::Train, 8, 12, 1);
        let draw = CandidateDraw { k: 4, ..draw(CandidateMode::Uniform, true, 0.0) };
        let build = || {
            CandidateSet::off_path(
                &mut Futures::Simulated,
                &ds,
                Split::Train,
                states.clone(),
                8,
                &draw,
                0.2,
                5,
                &mut |_, _| {},
            )
            .unwrap()
        };
        let set = build();
        assert_eq!((set.len(), set.images.len()), (12, 12 * 4 * 3 * 64 * 64));
        assert_eq!(set.images, build().images, "seeded: the same states, candidates and futures");
        let max = 30f32.to_radians();
        for i in 0..set.len() {
            // Candidate 0 is the command, at the run-time step, and its future is the target itself.
            let c = &set.actions[i * 12..i * 12 + 3];
            assert_eq!(c, &set.expert[i]);
            assert!(((c[0] * c[0] + c[1] * c[1]).sqrt() - 0.2).abs() < 1e-5 && c[2].abs() <= max);
            assert_eq!(c[2], set.aim[i].clamp(-max, max), "the command faces the aim, within range");
            assert_eq!(set.to_next[i * 4], 0.0);
            assert!((1..4).all(|j| set.to_next[i * 4 + j] > 0.0));
            assert_eq!(set.to_expert[i * 4], 0.0);
        }
        // The states are displaced: the command's future is not the recorded next frame.
        let trajs = ds.split(Split::Train);
        let px = 64 * 64;
        let moved = (0..set.len())
            .filter(|&i| {
                let (ti, s) = set.states[i];
                mean_abs_planes_hwc(&set.images[i * 4 * 3 * px..][..3 * px], trajs[ti].frame(s + 8, 64), px) > 0.01
            })
            .count();
        assert!(moved >= 10, "{moved} of 12 states moved");
        // Appended to an on-path set, the states follow its own.
        let mut on = CandidateSet::build(
            Some(&mut Futures::Simulated),
            &ds,
            Split::Train,
            states.clone(),
            8,
            &draw,
            2,
            &mut |_, _| {},
        )
        .unwrap();
        let n = on.len();
        on.extend(set);
        assert_eq!((on.len(), on.to_next.len(), on.target_in_view.as_ref().map(Vec::len)), (2 * n, 8 * n, Some(2 * n)));
        assert_eq!(on.to_next[4 * n], 0.0);
    }

    #[test]
    fn byte_distances() {
        assert_eq!(mean_abs(&[0, 255], &[255, 255]), 0.5);
        let planes = [10u8, 20, 30, 40, 50, 60]; // 2 pixels, 3 planes
        let hwc = [10u8, 30, 50, 20, 40, 60];
        assert_eq!(mean_abs_planes_hwc(&planes, &hwc, 2), 0.0);
    }

    #[test]
    fn rendered_pairs_are_the_state_the_turn_and_its_true_future() {
        let d = tempfile::tempdir().unwrap();
        let ds = lab_dataset(d.path());
        let states = sample_states(&ds, Split::Train, 8, 6, 1);
        let draw = CandidateDraw { k: 2, ..draw(CandidateMode::Uniform, false, 0.0) };
        let set =
            CandidateSet::build(Some(&mut Futures::Simulated), &ds, Split::Train, states, 8, &draw, 2, &mut |_, _| {})
                .unwrap();
        let picks = [5, 0, 3];
        let b = set.pairs(&ds, Split::Train, &picks);
        assert_eq!((b.seq_len, b.batch, b.actions.len()), (2, 3, 9));
        let px = set.size * set.size;
        let dev = Dev::default();
        for (j, &i) in picks.iter().enumerate() {
            assert_eq!(&b.actions_at(0)[j * 3..j * 3 + 3], &set.actions[i * 3..i * 3 + 3]);
            let (ti, s) = set.states[i / set.k];
            let now = state_frames(&ds, Split::Train, &[(ti, s)], &dev).as_vec();
            let next = set.tensor(&dev, &[i / set.k]).as_vec();
            for c in 0..3 {
                let plane = |t: usize| &b.frames_at(t)[(c * 3 + j) * px..(c * 3 + j + 1) * px];
                assert_eq!(plane(0), &now[c * px..(c + 1) * px], "pair {j}: the current frame");
                let k = i % set.k;
                assert_eq!(plane(1), &next[(c * set.k + k) * px..(c * set.k + k + 1) * px], "pair {j}: the future");
            }
        }
    }
}
