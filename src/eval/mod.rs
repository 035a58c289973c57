//! Evaluation: SSIM of predicted futures, closed-loop trials in the simulator (success rates,
//! DTW to the expert, decision latency). An evaluation is a stage of a run: it writes
//! per-trial records and aggregates into the run directory.

pub mod counterfactual;
pub mod metrics;
pub mod paper;
pub mod ranking;
pub mod reference;
pub mod steering;

use crate::data::{Dataset, SequenceSampler, Split};
use crate::models::{CandidateConfig, Policy, Predictor};
use crate::nn::layers::Mode;
use crate::nn::params::ParamStore;
use crate::nn::tensor::*;
use crate::sim::seeds::{scenario_seed, SeedPurpose};
use crate::sim::task::target_in_view;
use crate::sim::{
    Env, ExpertStyle, ObstacleKind, Outcome, Preset, Scenario, ScenarioSpec, TargetKind, TaskArea, TrialProtocol,
};
use anyhow::{bail, Result};
use metrics::{dtw, resample, ssim, wilson, SsimConvention};
use rand::rngs::StdRng;
use rand::SeedableRng;
use serde::{Deserialize, Serialize};
use std::time::Instant;

/// Evaluation settings; the defaults are the paper's trial counts.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EvalConfig {
    /// (I_t, expert a_t, I_t+1) test pairs for SSIM (predictors).
    pub ssim_pairs: usize,
    /// Closed-loop trials per class (target for lab, obstacle for sim).
    pub trials_per_class: usize,
    /// Which classes are tried (lab: the paper tried 3 targets; sim: both obstacles).
    pub classes: Vec<String>,
    /// Start placements compared with the expert by DTW.
    pub dtw_placements: usize,
    /// Lab only: placements with a look-alike distractor (success and DTW).
    pub distractor_placements: usize,
    /// Held-out states whose candidates' predicted futures are scored against the
    /// simulator's rendering (predictors on generated data; 0 skips it).
    pub counterfactual_states: usize,
    /// Base of the evaluation scenario seeds (a stream disjoint from the datasets').
    pub seed: u64,
    pub candidates: CandidateConfig,
    /// Arc-length spacing, metres, at which paths are resampled before DTW.
    pub dtw_spacing_m: f64,
    /// Where a trial may drive: `room` (the paper: out of bounds is hitting a wall or a table)
    /// or, on `sim`, `fenced` (an invisible fence 1.5 m past the start-target box).
    pub task_area: TaskArea,
    /// Which trial protocols are run, each with `trials_per_class` trials per class: `standard`
    /// (the demonstrations' placements, always) and optionally `hard` (wider bearings, farther
    /// targets, clutter near the path, actuation noise; see `sim::TrialProtocol`). Written only
    /// when it is not the paper's standard alone, so that the ids of runs without hard trials
    /// stay what they were before protocols existed.
    #[serde(default = "standard_only", skip_serializing_if = "is_standard_only")]
    pub protocols: Vec<TrialProtocol>,
    /// Held-out states whose counterfactual quality (mean SSIM over turns, pan slope, action
    /// sensitivity against the truth's) a predictor measures at each of its test evaluations,
    /// so that its curve shows whether it is still learning turns when training stops (generated
    /// data only; 0: off). It changes no other number; written only when not the default, so
    /// that the ids of runs planned before it existed stay what they were.
    #[serde(default = "curve_states", skip_serializing_if = "is_curve_states")]
    pub counterfactual_curve_states: usize,
    /// Critics on predicted futures: every this many closed-loop decisions of a standard trial
    /// (from its first; 0: never), the decision is made again, outside the timed decision, on
    /// the candidates' rendered true futures, and the predictions are matched against the
    /// rendered view of the privileged choice (`steering::Shadow`), so the report can tell the
    /// predictor's share of the steering error on the policy's own states from the critic's.
    /// About 60 renders a shadowed decision (the default keeps the main job's budget); it
    /// changes no trial. The distractor and hard trials take none: the report's steering
    /// tables read the standard trials only, and there the renders were a quarter of a critic
    /// run's time. Written only when not the default, so that the ids of runs planned before
    /// it existed stay what they were.
    #[serde(default = "shadow_every", skip_serializing_if = "is_shadow_every")]
    pub shadow_every: usize,
}

fn shadow_every() -> usize {
    4
}

fn is_shadow_every(n: &usize) -> bool {
    *n == shadow_every()
}

fn curve_states() -> usize {
    16
}

fn is_curve_states(n: &usize) -> bool {
    *n == curve_states()
}

/// The standard protocol alone: the default, and what runs without closed-loop trials carry.
pub fn standard_only() -> Vec<TrialProtocol> {
    vec![TrialProtocol::Standard]
}

fn is_standard_only(p: &[TrialProtocol]) -> bool {
    p == [TrialProtocol::Standard]
}

impl EvalConfig {
    /// Keys a config writes only when they are not the default (see `protocols`).
    pub const OPTIONAL_KEYS: &'static [&'static str] = &["protocols", "counterfactual_curve_states", "shadow_every"];

    pub fn paper(preset: Preset) -> Self {
        let (trials, classes) = match preset {
            Preset::Lab => (18, vec!["trash-can".into(), "cone".into(), "volleyball".into()]),
            Preset::Sim => (27, ObstacleKind::ALL.iter().map(|o| o.name().to_string()).collect()),
        };
        EvalConfig {
            ssim_pairs: 2000,
            trials_per_class: trials,
            classes,
            dtw_placements: 10,
            distractor_placements: if preset == Preset::Lab { 10 } else { 0 },
            counterfactual_states: 128,
            seed: 2019,
            candidates: CandidateConfig::default(),
            dtw_spacing_m: 0.1,
            task_area: TaskArea::Room,
            protocols: standard_only(),
            counterfactual_curve_states: curve_states(),
            shadow_every: shadow_every(),
        }
    }
}

/// serde for measured `f64`s: JSON has no NaN, so serde_json writes it as `null`; read
/// `null` back as NaN (a mean over nothing, a rate of no trials).
pub mod nan_as_null {
    use serde::{Deserialize, Deserializer, Serializer};

    pub fn serialize<S: Serializer>(v: &f64, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_f64(*v)
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
        Ok(Option::<f64>::deserialize(d)?.unwrap_or(f64::NAN))
    }
}

/// `(f64, f64)` with [`nan_as_null`] on both.
mod nan_pair_as_null {
    use serde::{Deserialize, Deserializer, Serialize, Serializer};

    pub fn serialize<S: Serializer>(v: &(f64, f64), s: S) -> Result<S::Ok, S::Error> {
        v.serialize(s)
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<(f64, f64), D::Error> {
        let (a, b) = <(Option<f64>, Option<f64>)>::deserialize(d)?;
        Ok((a.unwrap_or(f64::NAN), b.unwrap_or(f64::NAN)))
    }
}

#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct MeanStd {
    #[serde(with = "nan_as_null")]
    pub mean: f64,
    #[serde(with = "nan_as_null")]
    pub std: f64,
    pub n: usize,
}

impl MeanStd {
    pub fn of(v: &[f64]) -> MeanStd {
        let n = v.len();
        if n == 0 {
            return MeanStd { mean: f64::NAN, std: f64::NAN, n };
        }
        let mean = v.iter().sum::<f64>() / n as f64;
        let var = v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n as f64;
        MeanStd { mean, std: var.sqrt(), n }
    }

    /// Not measured (a results file from before the field existed).
    pub fn missing() -> MeanStd {
        MeanStd::of(&[])
    }
}

#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct SsimResult {
    pub convention: SsimConvention,
    pub ssim: MeanStd,
    /// The same pairs under the convention the paper's numbers most likely used (SVG's
    /// `eval_seq`: old scikit-image `compare_ssim` per channel with its defaults, which for
    /// float images means a data range of 2).
    #[serde(default = "MeanStd::missing")]
    pub ssim_svg: MeanStd,
    pub psnr: MeanStd,
    /// Copy-the-current-frame on the same pairs: SSIM (Wang, SVG) and PSNR of I_t against
    /// I_t+1. A predictor must beat "nothing moves".
    #[serde(default = "MeanStd::missing")]
    pub copy_ssim: MeanStd,
    #[serde(default = "MeanStd::missing")]
    pub copy_ssim_svg: MeanStd,
    #[serde(default = "MeanStd::missing")]
    pub copy_psnr: MeanStd,
    /// How much the prediction depends on the action: mean |I_hat(+15 deg) - I_hat(-15 deg)|
    /// per pixel, both at the expert's step length from the same frame and z. Near zero means
    /// the predictor ignores the action, and a critic on it cannot tell candidates apart.
    pub action_sensitivity: MeanStd,
}

/// SSIM and PSNR between the frame predicted from (I_t, expert a_t) and the true I_t+1 over
/// `pairs` test pairs (`skip` frames apart); stochastic predictors sample z from the prior.
pub fn evaluate_ssim(
    pred: &Predictor,
    ps: &mut ParamStore,
    ds: &Dataset,
    skip: usize,
    pairs: usize,
    seed: u64,
) -> Result<SsimResult> {
    let split = if ds.test.is_empty() { Split::Train } else { Split::Test };
    let sampler = SequenceSampler::new(ds, split, 2, skip, 0)?;
    let mut rng = StdRng::seed_from_u64(seed);
    // z has its own stream, so that every predictor (and the copy baseline) sees the same pairs.
    let mut z_rng = StdRng::seed_from_u64(seed ^ 0x2);
    let dev = ps.device().clone();
    let (mut s, mut p, mut sens) = (Vec::new(), Vec::new(), Vec::new());
    let (mut s_svg, mut copy, mut copy_svg, mut copy_p) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    let chunk = 50;
    let mut left = pairs;
    while left > 0 {
        let n = left.min(chunk);
        left -= n;
        let b = sampler.sample(ds, n, &mut rng);
        let px = b.size * b.size;
        let x = crate::models::predictor::sequence_frames(&dev, &b, 0, 1);
        let out = pred.predict_candidates(ps, x, b.actions_at(0), 1, &mut z_rng, Mode::Eval);
        let (o, t, cur) = (data(&out), b.frames_at(1), b.frames_at(0));
        for i in 0..n {
            let gather = |buf: &[f32]| -> Vec<f64> {
                (0..3).flat_map(|c| buf[(c * n + i) * px..(c * n + i + 1) * px].iter().map(|&v| v as f64)).collect()
            };
            let (a, bb, c) = (gather(o), gather(t), gather(cur));
            s.push(ssim(&a, &bb, 3, b.size, b.size, SsimConvention::Wang, 1.0));
            s_svg.push(ssim(&a, &bb, 3, b.size, b.size, SsimConvention::Skimage, 2.0));
            p.push(metrics::psnr(&a, &bb, 1.0));
            copy.push(ssim(&c, &bb, 3, b.size, b.size, SsimConvention::Wang, 1.0));
            copy_svg.push(ssim(&c, &bb, 3, b.size, b.size, SsimConvention::Skimage, 2.0));
            copy_p.push(metrics::psnr(&c, &bb, 1.0));
        }
        // The same frames under a 15 degree turn either way.
        let turns: Vec<f32> = (0..n)
            .flat_map(|i| {
                let e = &b.actions_at(0)[3 * i..3 * i + 3];
                let r = (e[0] * e[0] + e[1] * e[1]).sqrt();
                let phi = 15f32.to_radians();
                [r * phi.cos(), -r * phi.sin(), -phi, r * phi.cos(), r * phi.sin(), phi]
            })
            .collect();
        let x = crate::models::predictor::sequence_frames(&dev, &b, 0, 1);
        let out = pred.predict_candidates(ps, x, &turns, 2, &mut z_rng, Mode::Eval);
        let o = data(&out);
        for i in 0..n {
            let (l, r) = (2 * i, 2 * i + 1);
            let d: f64 = (0..3)
                .map(|c| {
                    let pl = &o[(c * 2 * n + l) * px..(c * 2 * n + l + 1) * px];
                    let pr = &o[(c * 2 * n + r) * px..(c * 2 * n + r + 1) * px];
                    pl.iter().zip(pr).map(|(a, b)| (a - b).abs() as f64).sum::<f64>()
                })
                .sum();
            sens.push(d / (3 * px) as f64);
        }
    }
    Ok(SsimResult {
        convention: SsimConvention::Wang,
        ssim: MeanStd::of(&s),
        ssim_svg: MeanStd::of(&s_svg),
        psnr: MeanStd::of(&p),
        copy_ssim: MeanStd::of(&copy),
        copy_ssim_svg: MeanStd::of(&copy_svg),
        copy_psnr: MeanStd::of(&copy_p),
        action_sensitivity: MeanStd::of(&sens),
    })
}

/// One closed-loop trial.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Trial {
    pub preset: Preset,
    pub class: String,
    pub scenario_seed: u64,
    pub distractor: bool,
    /// Trials written before protocols existed are standard ones.
    #[serde(default)]
    pub protocol: TrialProtocol,
    pub outcome: Outcome,
    pub steps: usize,
    /// The robot's poses (x, y, theta), start included.
    pub path: Vec<[f32; 3]>,
    /// The expert's path from the same start (x, y), for DTW trials.
    pub expert_path: Option<Vec<[f32; 2]>>,
    pub target: [f32; 2],
    pub dtw: Option<f64>,
    /// Median wall time of one decision in this trial, milliseconds.
    pub decision_ms_median: f64,
    /// Every decision against the privileged policy's from the same pose (empty in trials
    /// recorded before it was measured).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub decisions: Vec<steering::Decision>,
}

#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct Rate {
    pub successes: usize,
    pub trials: usize,
    #[serde(with = "nan_as_null")]
    pub rate: f64,
    #[serde(with = "nan_pair_as_null")]
    pub ci95: (f64, f64),
}

impl Rate {
    pub fn of(k: usize, n: usize) -> Rate {
        Rate { successes: k, trials: n, rate: if n > 0 { k as f64 / n as f64 } else { f64::NAN }, ci95: wilson(k, n) }
    }

    /// `93% [78–98] (28/30)`, as the report's and the dashboard's cells print a rate.
    pub fn cell(&self) -> String {
        self.cell_note("")
    }

    /// The cell with a note inside its parentheses: `93% [78–98] (28/30, ...)`.
    pub fn cell_note(&self, note: &str) -> String {
        format!(
            "{:.0}% [{:.0}–{:.0}] ({}/{}{note})",
            100.0 * self.rate,
            100.0 * self.ci95.0,
            100.0 * self.ci95.1,
            self.successes,
            self.trials
        )
    }
}

#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct ClosedLoopResult {
    pub success: Rate,
    pub per_class: Vec<(String, Rate)>,
    pub outcomes: Vec<(Outcome, usize)>,
    pub dtw: MeanStd,
    pub distractor_success: Option<Rate>,
    pub distractor_dtw: Option<MeanStd>,
    #[serde(with = "nan_as_null")]
    pub decision_ms_median: f64,
    #[serde(with = "nan_as_null")]
    pub decision_ms_p90: f64,
    /// Heading changes against the privileged policy's on the states this policy reached
    /// (none in results written before it was measured).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub steering: Option<steering::Steering>,
}

fn spec_for(
    preset: Preset,
    class: &str,
    distractor: bool,
    expert: ExpertStyle,
    protocol: TrialProtocol,
) -> Result<ScenarioSpec> {
    Ok(match preset {
        Preset::Lab => ScenarioSpec {
            target: Some(TargetKind::parse(class).ok_or_else(|| anyhow::anyhow!("unknown lab target `{class}`"))?),
            obstacle: None,
            distractor,
            expert,
            protocol,
        },
        Preset::Sim => ScenarioSpec {
            target: None,
            obstacle: Some(
                ObstacleKind::parse(class).ok_or_else(|| anyhow::anyhow!("unknown sim obstacle `{class}`"))?,
            ),
            distractor: false,
            expert,
            protocol,
        },
    })
}

/// The world a recorded trial drove in, rebuilt from its seed, class and protocol (for
/// drawing it).
pub fn trial_scenario(t: &Trial) -> Result<Scenario> {
    // The world does not depend on the expert's style.
    let spec = spec_for(t.preset, &t.class, t.distractor, ExpertStyle::Human, t.protocol)?;
    Ok(Scenario::generate(t.preset, t.scenario_seed, spec))
}

/// The seed of trial `i` of class `ci` under `protocol`: standard trials keep the stream they
/// always had; hard ones draw from their own, so adding them changes no standard trial.
fn trial_seed(cfg: &EvalConfig, protocol: TrialProtocol, ci: usize, i: usize) -> u64 {
    match protocol {
        TrialProtocol::Standard => scenario_seed(SeedPurpose::Evaluation, cfg.seed, ci, i),
        TrialProtocol::Hard => scenario_seed(SeedPurpose::Evaluation, cfg.seed ^ 0x4a4d, ci, i),
    }
}

/// Runs one trial with `policy` and returns its record and every decision's latency. Shadowed
/// decisions (see [`EvalConfig::shadow_every`]; none in a distractor or hard trial) are matched
/// against the privileged choice clamped to the candidates' range.
fn run_trial(
    policy: &mut dyn Policy,
    scn: Scenario,
    class: &str,
    with_dtw: bool,
    cfg: &EvalConfig,
) -> (Trial, Vec<f64>) {
    let (spacing, shadow_every, max_deg) = (cfg.dtw_spacing_m, cfg.shadow_every, cfg.candidates.max_deg);
    let goal = scn.goal_image();
    let expert = with_dtw.then(|| scn.expert_rollout().poses.iter().map(|p| [p.x, p.y]).collect::<Vec<[f32; 2]>>());
    let (preset, seed, distractor, protocol) = (scn.preset, scn.seed, scn.distractor.is_some(), scn.protocol);
    let shadow_every = if distractor || protocol != TrialProtocol::Standard { 0 } else { shadow_every };
    let target = scn.target_footprint.center();
    let route = scn.expert_route();
    let mut passed = false;
    let mut env = Env::new(scn);
    let mut lat = Vec::new();
    let mut decisions = Vec::new();
    let mut outcome = None;
    while outcome.is_none() {
        // Observing is part of deciding: a critic on true futures renders them here.
        let t = Instant::now();
        policy.observe_state(&env);
        let a = policy.act(&env.observe().rgb, Some(&goal.rgb));
        lat.push(t.elapsed().as_secs_f64() * 1e3);
        // Where the privileged policy would steer from here (outside the timed decision).
        let p = env.pose();
        let aim_deg = p.bearing_to(route.aim(p, &mut passed)).to_degrees();
        let due = shadow_every > 0 && decisions.len() % shadow_every == 0;
        decisions.push(steering::Decision {
            aim_deg,
            chosen_deg: a[2].to_degrees(),
            target_in_view: target_in_view(env.observe()),
            shadow: if due { policy.shadow(&env, aim_deg.clamp(-max_deg, max_deg)) } else { None },
        });
        outcome = env.step(a);
    }
    let path: Vec<[f32; 3]> = env.path().iter().map(|p| [p.x, p.y, p.theta]).collect();
    let dtw_v = expert.as_ref().map(|e| {
        let to64 = |v: &[[f32; 2]]| v.iter().map(|p| [p[0] as f64, p[1] as f64]).collect::<Vec<_>>();
        let a = resample(&to64(&path.iter().map(|p| [p[0], p[1]]).collect::<Vec<_>>()), spacing);
        let b = resample(&to64(e), spacing);
        dtw(&a, &b)
    });
    let mut sorted = lat.clone();
    sorted.sort_by(f64::total_cmp);
    let trial = Trial {
        preset,
        class: class.to_string(),
        scenario_seed: seed,
        distractor,
        protocol,
        outcome: outcome.unwrap(),
        steps: env.steps(),
        path,
        expert_path: expert,
        target: [target.0, target.1],
        dtw: dtw_v,
        decision_ms_median: sorted[sorted.len() / 2],
        decisions,
    };
    (trial, lat)
}

/// What the closed-loop trials of a policy measured: the standard protocol's result (the
/// paper's tables), the hard one's where it ran, and every trial.
pub struct ClosedLoop {
    pub standard: ClosedLoopResult,
    pub hard: Option<ClosedLoopResult>,
    pub trials: Vec<Trial>,
}

/// How many trials [`evaluate_closed_loop`] runs on `preset`.
pub fn trial_count(cfg: &EvalConfig, preset: Preset) -> usize {
    let distractors = if preset == Preset::Lab { cfg.distractor_placements } else { 0 };
    run_order(cfg).count() * cfg.classes.len() * cfg.trials_per_class + distractors
}

/// The protocols `cfg` asks for, each once, standard first whatever order the file lists them in
/// (see [`evaluate_closed_loop`]).
fn run_order(cfg: &EvalConfig) -> impl Iterator<Item = TrialProtocol> + '_ {
    TrialProtocol::ALL.into_iter().filter(|p| cfg.protocols.contains(p))
}

/// All closed-loop trials of a policy: per protocol, `trials_per_class` per class (the first
/// `dtw_placements` standard ones also compared with the expert, driving in the `expert` style
/// of the training data), with the distractor placements (standard) right after the standard
/// trials. A stochastic policy draws from one stream over its trials, so the hard protocol
/// comes last: adding it changes no standard or distractor trial. `progress` is told after
/// each trial.
pub fn evaluate_closed_loop(
    policy: &mut dyn Policy,
    preset: Preset,
    expert: ExpertStyle,
    cfg: &EvalConfig,
    progress: &mut dyn FnMut(usize, usize, &Trial),
) -> Result<ClosedLoop> {
    if cfg.classes.is_empty() {
        bail!("[eval] classes is empty: name at least one target (lab) or obstacle (sim)");
    }
    if !cfg.protocols.contains(&TrialProtocol::Standard) {
        bail!("[eval] protocols must include \"standard\" (the paper's placements, which every table reads)");
    }
    let total = trial_count(cfg, preset);
    let mut trials = Vec::new();
    let mut lat = Vec::new();
    let mut hard_lat = Vec::new();
    let mut placed = 0;
    for protocol in run_order(cfg) {
        for (ci, class) in cfg.classes.iter().enumerate() {
            let spec = spec_for(preset, class, false, expert, protocol)?;
            for i in 0..cfg.trials_per_class {
                let seed = trial_seed(cfg, protocol, ci, i);
                // DTW placements cycle through the classes.
                let with_dtw = protocol == TrialProtocol::Standard && i * cfg.classes.len() + ci < cfg.dtw_placements;
                let (t, l) = run_trial(
                    policy,
                    Scenario::generate(preset, seed, spec).within(cfg.task_area),
                    class,
                    with_dtw,
                    cfg,
                );
                if protocol == TrialProtocol::Standard { &mut lat } else { &mut hard_lat }.extend(l);
                trials.push(t);
                placed += 1;
                progress(placed, total, trials.last().unwrap());
            }
        }
        if protocol == TrialProtocol::Standard && preset == Preset::Lab {
            for i in 0..cfg.distractor_placements {
                let ci = i % cfg.classes.len();
                let class = &cfg.classes[ci];
                let seed = scenario_seed(SeedPurpose::Evaluation, cfg.seed ^ 0xd15, ci, i);
                let spec = spec_for(preset, class, true, expert, TrialProtocol::Standard)?;
                let (t, l) =
                    run_trial(policy, Scenario::generate(preset, seed, spec).within(cfg.task_area), class, true, cfg);
                lat.extend(l);
                trials.push(t);
                placed += 1;
                progress(placed, total, trials.last().unwrap());
            }
        }
    }
    let of = |p: TrialProtocol| trials.iter().filter(|t| t.protocol == p).cloned().collect::<Vec<Trial>>();
    let standard = aggregate(&of(TrialProtocol::Standard), &cfg.classes, cfg.candidates.max_deg, lat);
    let hard = cfg
        .protocols
        .contains(&TrialProtocol::Hard)
        .then(|| aggregate(&of(TrialProtocol::Hard), &cfg.classes, cfg.candidates.max_deg, hard_lat));
    Ok(ClosedLoop { standard, hard, trials })
}

/// Aggregates per-trial records.
pub fn aggregate(trials: &[Trial], classes: &[String], max_deg: f32, mut latencies: Vec<f64>) -> ClosedLoopResult {
    let main: Vec<&Trial> = trials.iter().filter(|t| !t.distractor).collect();
    let dis: Vec<&Trial> = trials.iter().filter(|t| t.distractor).collect();
    let ok = |v: &[&Trial]| v.iter().filter(|t| t.outcome == Outcome::Success).count();
    let per_class = classes
        .iter()
        .map(|c| {
            let v: Vec<&Trial> = main.iter().copied().filter(|t| &t.class == c).collect();
            (c.clone(), Rate::of(ok(&v), v.len()))
        })
        .collect();
    let outcomes = [Outcome::Success, Outcome::Collision, Outcome::OutOfBounds, Outcome::Timeout]
        .into_iter()
        .map(|o| (o, main.iter().filter(|t| t.outcome == o).count()))
        .collect();
    let dtws: Vec<f64> = main.iter().filter_map(|t| t.dtw).collect();
    latencies.sort_by(f64::total_cmp);
    let q =
        |f: f64| if latencies.is_empty() { f64::NAN } else { latencies[((latencies.len() - 1) as f64 * f) as usize] };
    ClosedLoopResult {
        success: Rate::of(ok(&main), main.len()),
        per_class,
        outcomes,
        dtw: MeanStd::of(&dtws),
        distractor_success: (!dis.is_empty()).then(|| Rate::of(ok(&dis), dis.len())),
        distractor_dtw: (!dis.is_empty()).then(|| MeanStd::of(&dis.iter().filter_map(|t| t.dtw).collect::<Vec<_>>())),
        decision_ms_median: q(0.5),
        decision_ms_p90: q(0.9),
        steering: main
            .iter()
            .any(|t| !t.decisions.is_empty())
            .then(|| steering::Steering::of(main.iter().flat_map(|t| &t.decisions), max_deg)),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Adding the hard protocol, listed first or last, changes no standard or distractor trial
    /// of a policy that draws at random, and hard trials rebuild their own world (the report's
    /// maps) and count apart.
    #[test]
    fn hard_trials_come_beside_the_standard_ones() {
        let mut cfg = EvalConfig::paper(Preset::Lab);
        (cfg.trials_per_class, cfg.dtw_placements, cfg.distractor_placements) = (2, 0, 1);
        cfg.classes.truncate(1);
        let drive = |cfg: &EvalConfig| {
            let mut random = reference::ReferencePolicy::RandomCandidate.build(cfg.candidates, 7);
            evaluate_closed_loop(random.as_mut(), Preset::Lab, ExpertStyle::Human, cfg, &mut |_, _, _| {}).unwrap()
        };
        let standard = drive(&cfg);
        assert!(standard.hard.is_none());
        assert_eq!(standard.trials.iter().filter(|t| t.distractor).count(), 1);
        cfg.protocols.insert(0, TrialProtocol::Hard);
        assert_eq!(trial_count(&cfg, Preset::Lab), 5);
        let both = drive(&cfg);
        let drove = |c: &ClosedLoop| {
            c.trials
                .iter()
                .filter(|t| t.protocol == TrialProtocol::Standard)
                .map(|t| (t.scenario_seed, t.path.clone(), t.outcome))
                .collect::<Vec<_>>()
        };
        assert_eq!(drove(&both), drove(&standard));
        assert_eq!(both.standard.success, standard.standard.success);
        assert_eq!(both.hard.as_ref().unwrap().success.trials, 2);
        let hard: Vec<&Trial> = both.trials.iter().filter(|t| t.protocol == TrialProtocol::Hard).collect();
        assert_eq!(hard.len(), 2);
        for t in hard {
            assert!(standard.trials.iter().all(|s| s.scenario_seed != t.scenario_seed));
            let scn = trial_scenario(t).unwrap();
            assert_eq!(scn.protocol, TrialProtocol::Hard);
            assert_eq!((scn.start.x, scn.start.y), (t.path[0][0], t.path[0][1]));
        }
    }

    /// Shadows are taken where the report reads them, every `shadow_every`th decision of a
    /// standard trial, and nowhere else: no distractor or hard trial pays for their renders.
    #[test]
    fn only_standard_trials_are_shadowed() {
        struct Shadowed(reference::StraightAhead);
        impl Policy for Shadowed {
            fn act(&mut self, frame: &[u8], goal: Option<&[u8]>) -> [f32; 3] {
                self.0.act(frame, goal)
            }
            fn shadow(&mut self, _env: &Env, privileged_deg: f32) -> Option<crate::models::policy::Shadow> {
                Some(crate::models::policy::Shadow {
                    chosen_deg: privileged_deg,
                    oracle_deg: privileged_deg,
                    l1: 0.0,
                    sensitivity: 0.0,
                    true_sensitivity: 0.0,
                })
            }
        }
        let mut cfg = EvalConfig::paper(Preset::Lab);
        (cfg.trials_per_class, cfg.dtw_placements, cfg.distractor_placements) = (1, 0, 1);
        cfg.classes.truncate(1);
        cfg.protocols.push(TrialProtocol::Hard);
        cfg.shadow_every = 3;
        let c = evaluate_closed_loop(
            &mut Shadowed(reference::StraightAhead),
            Preset::Lab,
            ExpertStyle::Human,
            &cfg,
            &mut |_, _, _| {},
        )
        .unwrap();
        assert_eq!(c.trials.len(), 3);
        for t in &c.trials {
            let standard = !t.distractor && t.protocol == TrialProtocol::Standard;
            assert!(t.decisions.len() > 3, "a trial of a few decisions tests nothing");
            for (i, d) in t.decisions.iter().enumerate() {
                assert_eq!(d.shadow.is_some(), standard && i % 3 == 0, "decision {i} of {t:?}");
            }
        }
    }

    /// The steering diagnostic measures against the privileged policy: that policy itself is
    /// on course at every decision (within half the candidates' spacing), on both presets,
    /// while straight ahead is off by the clamped aim.
    #[test]
    fn the_privileged_policy_steers_with_no_error() {
        for preset in [Preset::Lab, Preset::Sim] {
            let mut cfg = EvalConfig::paper(preset);
            (cfg.trials_per_class, cfg.dtw_placements, cfg.distractor_placements) = (2, 0, 0);
            let mut privileged = reference::ReferencePolicy::PrivilegedHeading.build(cfg.candidates, 1);
            let c =
                evaluate_closed_loop(privileged.as_mut(), preset, ExpertStyle::Human, &cfg, &mut |_, _, _| {}).unwrap();
            let s = c.standard.steering.expect("decisions recorded");
            assert_eq!(s.all.decisions, c.trials.iter().map(|t| t.steps).sum::<usize>());
            let half_spacing = 2.0 * cfg.candidates.max_deg as f64 / (cfg.candidates.count - 1) as f64 / 2.0;
            assert!(s.all.mean_abs_deg <= half_spacing + 1e-4, "{preset:?}: {}", s.all.mean_abs_deg);
            assert_eq!(s.all.on_course.successes, s.all.decisions);
            let straight = evaluate_closed_loop(
                &mut reference::StraightAhead,
                preset,
                ExpertStyle::Human,
                &cfg,
                &mut |_, _, _| {},
            )
            .unwrap();
            for t in &straight.trials {
                for d in &t.decisions {
                    assert_eq!(d.chosen_deg, 0.0);
                    assert_eq!(d.error_deg(30.0), d.aim_deg.abs().min(30.0) as f64);
                }
            }
        }
    }

    /// A recorded trial's world rebuilds from its seed and class: the same start, the same
    /// target and obstacle (what the report's maps draw).
    #[test]
    fn a_trial_rebuilds_the_world_it_drove_in() {
        let spec = spec_for(Preset::Sim, "crate", false, ExpertStyle::Human, TrialProtocol::Standard).unwrap();
        let scn = Scenario::generate(Preset::Sim, 41, spec);
        let (start, obstacle) = (scn.start, scn.obstacle.unwrap().1.center());
        let (t, _) = run_trial(&mut reference::StraightAhead, scn, "crate", false, &EvalConfig::paper(Preset::Sim));
        let again = trial_scenario(&t).unwrap();
        assert_eq!((again.start.x, again.start.y), (t.path[0][0], t.path[0][1]));
        assert_eq!((again.start.x, again.start.y), (start.x, start.y));
        assert_eq!(again.obstacle.unwrap().1.center(), obstacle);
        assert_eq!(again.target_footprint.center(), (t.target[0], t.target[1]));
    }
}
