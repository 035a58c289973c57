//! The paper's models through the library: shapes, learning on a handful of samples, the
//! Policy interface in the simulator, checkpoint round trips.

#[path = "common/runs.rs"]
mod runs;
use dfdx::prelude::*;
use fisx::data::{Dataset, Split};
use fisx::models::futures::{sample_states, CandidateDraw, CandidateSet, Futures};
use fisx::models::policy::{BcPolicy, CriticPolicy, GoalConditionedPolicy, HandcraftedPolicy};
use fisx::models::predictor::VggWidths;
use fisx::models::trunk::{GoalPolicy, HandcraftedCritic, TrunkHead};
use fisx::models::{CandidateConfig, Policy, Predictor, PredictorConfig, StateKind, TrunkConfig};
use fisx::nn::params::ParamStore;
use fisx::nn::{dims, Mode};
use fisx::rundir::Kind;
use fisx::sim::{Env, Preset, Scenario, ScenarioSpec};
use fisx::train::objectives::{candidate_draw, Batches, BcObjective, CriticObjective, PredictorObjective};
use fisx::train::Objective;
use rand::rngs::StdRng;
use rand::SeedableRng;

fn small() -> PredictorConfig {
    PredictorConfig { nf: 8, cs: 16, g: 32, ac: 4, zc: 4, hid: 16, ..Default::default() }
}

fn dataset() -> (tempfile::TempDir, Dataset) {
    let d = tempfile::tempdir().unwrap();
    runs::small_lab(&d.path().join("lab"));
    let ds = Dataset::load(&d.path().join("lab")).unwrap();
    (d, ds)
}

#[test]
fn every_model_has_the_documented_shapes() {
    let (_d, ds) = dataset();
    let mut rng = StdRng::seed_from_u64(0);
    let batches = Batches::new(&ds, 3, 8, 2).unwrap();
    let (b, _) = batches.draw(&ds, Split::Train, 1);
    let skipless = |state| PredictorConfig { state, stochastic: false, skips: false, ..small() };
    let mut configs: Vec<PredictorConfig> =
        [(StateKind::Conv, false), (StateKind::Conv, true), (StateKind::Linear, false), (StateKind::Linear, true)]
            .into_iter()
            .map(|(state, stochastic)| PredictorConfig { state, stochastic, ..small() })
            .collect();
    configs.extend([skipless(StateKind::Conv), skipless(StateKind::Linear)]);
    for cfg in configs {
        let stochastic = cfg.stochastic;
        let mut ps = ParamStore::new(1);
        let p = Predictor::new(&mut ps.scope("pred"), &cfg);
        let (loss, parts) = p.sequence_loss(&mut ps, &b, 1e-4, fisx::nn::loss::Distance::L1, &mut rng, Mode::Train);
        assert!(loss.array().is_finite() && parts.recon > 0.0);
        assert_eq!(parts.kl > 0.0, stochastic, "{}: KL only for stochastic models", cfg.name());
        assert_every_trainable_tensor_has_a_gradient(&ps, &mut loss.backward());
        let x = fisx::nn::tensor(ps.device(), b.frames_at(0).to_vec(), [3, 2, 64, 64]);
        let acts = CandidateConfig { count: 5, ..Default::default() }.actions();
        let acts: Vec<f32> = acts.iter().chain(acts.iter()).copied().collect();
        let out = p.predict_candidates(&mut ps, x, &acts, 5, &mut rng, Mode::Eval);
        assert_eq!(dims(&out), [3, 10, 64, 64], "{}", cfg.name());
        assert!(fisx::nn::data(&out).iter().all(|v| (0.0..=1.0).contains(v)), "sigmoid output");
    }
    let mut ps = ParamStore::new(2);
    let t = TrunkConfig { nf: 8, ..Default::default() };
    let x = || fisx::nn::tensor(&Cpu::default(), b.frames_at(0).to_vec(), [3, 2, 64, 64]);
    let v = TrunkHead::new(&mut ps.scope("v"), &t, 1);
    assert_eq!(dims(&v.forward(&mut ps, x(), Mode::Train)), [1, 2, 1, 1]);
    let bc = TrunkHead::new(&mut ps.scope("bc"), &t, 3);
    assert_eq!(dims(&bc.forward(&mut ps, x(), Mode::Train)), [3, 2, 1, 1]);
    let q = HandcraftedCritic::new(&mut ps.scope("q"), &t);
    let a = fisx::models::predictor::actions_tensor(&Cpu::default(), &[0.2f32; 3 * 8], 8);
    assert_eq!(dims(&q.forward(&mut ps, x(), a, 4, Mode::Train)), [1, 8, 1, 1]);
    let g = GoalPolicy::new(&mut ps.scope("g"), &t);
    assert_eq!(dims(&g.forward(&mut ps, x(), x(), Mode::Train)), [3, 2, 1, 1]);
}

/// A module whose output does not reach the loss trains silently on nothing; this catches it.
fn assert_every_trainable_tensor_has_a_gradient(ps: &ParamStore, g: &mut fisx::nn::tensor::Grads) {
    for e in ps.entries().iter().filter(|e| e.kind == fisx::nn::params::Kind::Trainable) {
        let grad = fisx::nn::tensor::grad_mut(g, &e.tensor);
        assert!(grad.iter().any(|v| *v != 0.0), "{} gets no gradient", e.name);
    }
}

/// Critic, handcrafted critic and goal policy; the predictors are checked in
/// `every_model_has_the_documented_shapes`.
#[test]
fn every_trainable_tensor_of_the_trunk_models_gets_a_gradient() {
    let (_d, ds) = dataset();
    let batches = Batches::new(&ds, 3, 8, 2).unwrap();
    let (b, _) = batches.draw(&ds, Split::Train, 1);
    let t = TrunkConfig { nf: 8, ..Default::default() };
    let dev = Cpu::default();
    let x = || fisx::nn::tensor(&dev, b.frames_at(0).to_vec(), [3, 2, 64, 64]).leaky_traced();
    let sum = |y: fisx::nn::tensor::T4<OwnedTape<f32, Cpu>>| y.sum::<Rank0, _>();
    let mut ps = ParamStore::new(2);
    let v = TrunkHead::new(&mut ps.scope("v"), &t, 1);
    let loss = sum(v.forward(&mut ps, x(), Mode::Train));
    assert_every_trainable_tensor_has_a_gradient(&ps, &mut loss.backward());
    let mut ps = ParamStore::new(3);
    let q = HandcraftedCritic::new(&mut ps.scope("q"), &t);
    let a = fisx::models::predictor::actions_tensor(
        &dev,
        &[0.2f32, 0.1, -0.3, 0.1, -0.2, 0.4, 0.2, 0.0, 0.1, -0.1, 0.1, 0.2],
        4,
    );
    let loss = sum(q.forward(&mut ps, x(), a.leaky_traced(), 2, Mode::Train));
    assert_every_trainable_tensor_has_a_gradient(&ps, &mut loss.backward());
    let mut ps = ParamStore::new(4);
    let g = GoalPolicy::new(&mut ps.scope("g"), &t);
    let loss = sum(g.forward(&mut ps, x(), x(), Mode::Train));
    assert_every_trainable_tensor_has_a_gradient(&ps, &mut loss.backward());
}

/// Trains on one fixed batch and returns (first loss, last loss).
fn overfit(obj: &mut dyn Objective, ps: &mut ParamStore, ds: &Dataset, steps: usize, lr: f32) -> (f32, f32) {
    let mut adam = fisx::nn::Adam::new(lr);
    let (mut first, mut last) = (0.0, 0.0);
    for i in 0..steps {
        let (loss, _) = obj.loss(ps, ds, Split::Train, 7, true);
        if i == 0 {
            first = loss.array();
        }
        last = loss.array();
        let mut g = loss.backward();
        adam.update(ps, &mut g);
    }
    (first, last)
}

#[test]
fn models_overfit_a_handful_of_samples() {
    let (_d, ds) = dataset();
    let mut ps = ParamStore::new(3);
    let net = TrunkHead::new(&mut ps.scope("bc"), &TrunkConfig { nf: 8, ..Default::default() }, 3);
    let mut bc = BcObjective { net, batches: Batches::new(&ds, 2, 8, 4).unwrap() };
    let (a, b) = overfit(&mut bc, &mut ps, &ds, 120, 1e-3);
    assert!(b < a / 3.0, "bc: {a} -> {b}");
    let mut ps = ParamStore::new(4);
    let cfg = PredictorConfig { state: StateKind::Conv, stochastic: false, ..small() };
    let model = Predictor::new(&mut ps.scope("pred"), &cfg);
    let mut tc = fisx::kinds::train_defaults(Kind::Predictor, Preset::Lab);
    tc.seq_len = 2;
    let mut pred = PredictorObjective {
        model,
        batches: Batches::new(&ds, 2, 8, 4).unwrap(),
        cfg: tc,
        counterfactual: None,
        probe: None,
        done: 0,
    };
    let (a, b) = overfit(&mut pred, &mut ps, &ds, 80, 3e-3);
    println!("predictor overfit: {a} -> {b}");
    assert!(b < a / 2.5, "predictor: {a} -> {b}");
}

#[test]
fn checkpoints_round_trip_to_identical_predictions() {
    let (d, ds) = dataset();
    let cfg = PredictorConfig { state: StateKind::Conv, stochastic: true, ..small() };
    let mut a = ParamStore::new(5);
    let p = Predictor::new(&mut a.scope("pred"), &cfg);
    let batches = Batches::new(&ds, 3, 8, 2).unwrap();
    let (b, mut rng) = batches.draw(&ds, Split::Train, 1);
    // A train pass so that the BatchNorm running statistics differ from their start.
    let _ = p.sequence_loss(&mut a, &b, 1e-4, fisx::nn::loss::Distance::L1, &mut rng, Mode::Train);
    let path = d.path().join("ck.safetensors");
    fisx::nn::checkpoint::save(&path, &a, None, &Default::default()).unwrap();
    let mut c = ParamStore::new(6);
    let q = Predictor::new(&mut c.scope("pred"), &cfg);
    fisx::nn::checkpoint::load(&path, &mut c, None).unwrap();
    let x = || fisx::nn::tensor(&Cpu::default(), b.frames_at(0).to_vec(), [3, 2, 64, 64]);
    let acts = [0.2f32, 0.0, 0.0, 0.2, 0.01, 0.1];
    let ya = p.predict_candidates(&mut a, x(), &acts, 1, &mut StdRng::seed_from_u64(9), Mode::Eval).as_vec();
    let yc = q.predict_candidates(&mut c, x(), &acts, 1, &mut StdRng::seed_from_u64(9), Mode::Eval).as_vec();
    assert_eq!(ya, yc);
}

#[test]
fn every_policy_drives_the_simulator() {
    let cand = CandidateConfig { count: 7, ..Default::default() };
    let t = TrunkConfig { nf: 8, ..Default::default() };
    let mut ps_pred = ParamStore::new(7);
    let predictor = Predictor::new(&mut ps_pred.scope("pred"), &small());
    let mut ps_c = ParamStore::new(8);
    let critic = TrunkHead::new(&mut ps_c.scope("critic"), &t, 1);
    let mut ps = [ParamStore::new(9), ParamStore::new(10), ParamStore::new(11)];
    let bc = TrunkHead::new(&mut ps[0].scope("bc"), &t, 3);
    let hand = HandcraftedCritic::new(&mut ps[1].scope("h"), &t);
    let goal = GoalPolicy::new(&mut ps[2].scope("g"), &t);
    let [p0, p1, p2] = ps;
    let mut policies: Vec<(&str, Box<dyn Policy>)> = vec![
        (
            "critic",
            Box::new(CriticPolicy::new(
                Futures::Predicted { predictor, ps: ps_pred },
                critic,
                ps_c,
                cand,
                StdRng::seed_from_u64(1),
            )),
        ),
        ("bc", Box::new(BcPolicy { net: bc, ps: p0 })),
        ("handcrafted", Box::new(HandcraftedPolicy { net: hand, ps: p1, candidates: cand })),
        ("forward-consistency", Box::new(GoalConditionedPolicy { net: goal, ps: p2 })),
    ];
    let cands = cand.actions();
    for (name, p) in policies.iter_mut() {
        let scn = Scenario::generate(Preset::Lab, 4, ScenarioSpec::default());
        let goal = scn.goal_image();
        let mut env = Env::new(scn);
        for _ in 0..3 {
            let a = p.act(&env.observe().rgb, Some(&goal.rgb));
            assert!(a.iter().all(|v| v.is_finite()), "{name}: {a:?}");
            if *name == "critic" || *name == "handcrafted" {
                assert!(cands.chunks(3).any(|c| c == a), "{name} picks one of its candidates");
            }
            if env.step(a).is_some() {
                break;
            }
        }
        assert!(env.steps() >= 1);
    }
}

/// A narrow paper-arch predictor (the official network at 1/16 of its widths).
fn tiny_paper_arch() -> PredictorConfig {
    let mut c = PredictorConfig::paper_arch();
    c.vgg = VggWidths { width: 4, state: 8, action: 2, latent: 2, hidden: 16 };
    c
}

#[test]
fn the_paper_arch_predictor_matches_the_official_network_and_trains() {
    // Counts of the same layers built with PyTorch (nn.Conv2d, nn.BatchNorm2d, nn.LSTMCell, ...)
    // less one of nn.LSTMCell's two gate biases per cell (fisx's cells have one, as
    // architecture.md says): 21,026,659 - 2 x 1,024 and 84,031 - 2 x 64.
    let mut ps = ParamStore::new(1);
    let _ = Predictor::new(&mut ps.scope("pred"), &PredictorConfig::paper_arch());
    assert_eq!(ps.trainable_count(), 21_024_611);
    let mut ps = ParamStore::new(1);
    let cfg = tiny_paper_arch();
    let p = Predictor::new(&mut ps.scope("pred"), &cfg);
    assert_eq!(ps.trainable_count(), 83_903);
    assert_eq!(cfg.name(), "paper-arch");

    // Forward and backward over a sequence: every trainable tensor gets a gradient, and Adam
    // lowers the loss on a fixed batch.
    let (d, ds) = dataset();
    let batches = Batches::new(&ds, 3, 8, 4).unwrap();
    let (b, _) = batches.draw(&ds, Split::Train, 1);
    let mut adam = fisx::nn::Adam::new(3e-3);
    let mut losses = vec![];
    for step in 0..40 {
        let mut rng = StdRng::seed_from_u64(step);
        let (loss, parts) = p.sequence_loss(&mut ps, &b, 1e-4, fisx::nn::loss::Distance::L1, &mut rng, Mode::Train);
        assert!(parts.kl > 0.0);
        losses.push(parts.recon);
        let mut g = loss.backward();
        if step == 0 {
            assert_every_trainable_tensor_has_a_gradient(&ps, &mut g);
        }
        adam.update(&mut ps, &mut g);
    }
    println!("paper-arch overfit: {:?}", losses);
    assert!(losses[39] < losses[0] / 2.0, "paper-arch: {} -> {}", losses[0], losses[39]);

    // Save and load: identical predictions for candidate actions.
    let path = d.path().join("vgg.safetensors");
    fisx::nn::checkpoint::save(&path, &ps, None, &Default::default()).unwrap();
    let mut ps2 = ParamStore::new(99);
    let q = Predictor::new(&mut ps2.scope("pred"), &cfg);
    fisx::nn::checkpoint::load(&path, &mut ps2, None).unwrap();
    let x = || fisx::nn::tensor(&Cpu::default(), b.frames_at(0).to_vec(), [3, 4, 64, 64]);
    let acts = CandidateConfig { count: 3, ..Default::default() }.actions().repeat(4);
    let ya = p.predict_candidates(&mut ps, x(), &acts, 3, &mut StdRng::seed_from_u64(9), Mode::Eval);
    let yb = q.predict_candidates(&mut ps2, x(), &acts, 3, &mut StdRng::seed_from_u64(9), Mode::Eval);
    assert_eq!(dims(&ya), [3, 12, 64, 64]);
    assert_eq!(ya.as_vec(), yb.as_vec());
}

/// Trains on freshly drawn batches (seed = step) and returns the last loss.
fn train(obj: &mut dyn Objective, ps: &mut ParamStore, ds: &Dataset, steps: usize, lr: f32) -> f32 {
    let mut adam = fisx::nn::Adam::new(lr);
    let mut last = 0.0;
    for step in 0..steps {
        let (loss, _) = obj.loss(ps, ds, Split::Train, step as u64, true);
        last = loss.array();
        let mut g = loss.backward();
        adam.update(ps, &mut g);
    }
    last
}

/// The short predictor tells the actions apart (the true-distance oracle on its futures is far
/// above chance: 71% against 19%), and after brief training a critic with the per-state-centred
/// L1 on the simulator's true futures scores held-out candidates in the order of their true
/// distance (within-state correlation 0.17, n = 256, 5.7 standard errors above 0, on an
/// AVX-512 Xeon). Its top-3 rate is printed, not asserted: it sits near chance and moves with
/// the CPU's floating-point kernels (38% on one machine, 23% on another, chance 19%).
#[test]
fn after_brief_training_the_critic_scores_follow_the_true_distance() {
    // Six demonstrations per target by the recovering expert, and 8 frames (about 0.2 m)
    // between the frames of a pair: enough turning that the short predictor schedule learns
    // what an action does. (On the smooth human-style expert's data it does not: its oracle
    // ranking was 8%, below chance; experiments/expert-style.toml measures that.)
    let d = tempfile::tempdir().unwrap();
    let mut o = fisx::data::generate::GenerateOptions::paper_defaults(Preset::Lab);
    (o.per_class, o.test_per_class, o.out) = (6, 1, d.path().join("lab"));
    o.expert = fisx::sim::ExpertStyle::Recovering;
    fisx::data::generate::generate(&o, fisx::progress::Progress::quiet()).unwrap();
    let ds = Dataset::load(&o.out).unwrap();
    let skip = 8;
    let mut pps = ParamStore::new(21);
    let cfg = PredictorConfig { state: StateKind::Conv, stochastic: false, ..small() };
    let model = Predictor::new(&mut pps.scope("pred"), &cfg);
    let mut tc = fisx::kinds::train_defaults(Kind::Predictor, Preset::Lab);
    tc.seq_len = 2;
    let mut pred = PredictorObjective {
        model,
        batches: Batches::new(&ds, 2, skip, 16).unwrap(),
        cfg: tc,
        counterfactual: None,
        probe: None,
        done: 0,
    };
    train(&mut pred, &mut pps, &ds, 800, 2e-3);

    let mut tc = fisx::kinds::train_defaults(Kind::Critic, Preset::Lab);
    (tc.candidates, tc.lr, tc.batch, tc.skip) = (16, 1e-3, 16, skip);
    tc.critic_loss = fisx::nn::loss::CandidateLoss::CentredL1;
    let geometry = fisx::models::policy::Geometry::Heading;
    let draw = candidate_draw(&tc, geometry, 0.2, false);
    let held_draw = CandidateDraw { expert_first: true, exclude_deg: 1.0, ..draw };
    let mut sources =
        [("predicted", Futures::Predicted { predictor: pred.model, ps: pps }), ("true", Futures::Simulated)];
    for (what, futures) in sources.iter_mut() {
        // The predicted futures are checked for telling the actions apart; the critic learns on the true ones.
        let predicted = *what == "predicted";
        let build = |futures: &mut Futures, split, n, draw: &CandidateDraw, seed| {
            let states = sample_states(&ds, split, skip, n, seed);
            CandidateSet::build(Some(futures), &ds, split, states, skip, draw, seed, &mut |_, _| {}).unwrap()
        };
        let train_set = build(futures, Split::Train, 1024, &draw, 3);
        let held_out = build(futures, Split::Test, 256, &held_draw, 4);
        let mut cps = ParamStore::new(22);
        let critic = TrunkHead::new(&mut cps.scope("critic"), &TrunkConfig { nf: 8, ..Default::default() }, 1);
        let mut obj = CriticObjective { critic, train_set, held_out, cfg: tc.clone() };
        train(&mut obj, &mut cps, &ds, if predicted { 0 } else { 600 }, tc.lr);
        let idx: Vec<usize> = (0..obj.held_out.len()).collect();
        let v: Vec<f32> = idx
            .chunks(16)
            .flat_map(|c| obj.critic.forward(&mut cps, obj.held_out.tensor(&Cpu::default(), c), Mode::Eval).as_vec())
            .collect();
        let r = fisx::eval::ranking::diagnose(&obj.held_out, Split::Test, tc.candidate_mode, 30.0, &v);
        println!("{what} futures: {r:?}");
        let oracle = r.oracle.unwrap();
        assert!(oracle.rate > 2.0 * r.chance, "{what}: oracle {:.2}, chance {:.2}", oracle.rate, r.chance);
        if predicted {
            continue;
        }
        let c = r.within_state_correlation.unwrap();
        let se = c.std / (c.n as f64).sqrt();
        assert!(c.mean > 3.0 * se, "{what}: within-state correlation {:.3}, standard error {se:.3}", c.mean);
    }
}

/// The whole sequence loss of the stochastic predictors against central differences, for a
/// weight of each recurrent cell and of the encoder: gradients that cross steps (the carried
/// LSTM state, the posterior reading Enc(I_t)) arrive whole. PyTorch's init keeps them far
/// above f32 rounding; eval mode fixes BatchNorm, and z's noise is reseeded per evaluation.
#[test]
fn stochastic_sequence_gradients_match_finite_differences() {
    for state in [StateKind::Linear, StateKind::Conv] {
        let init = fisx::nn::params::WeightInit::Pytorch;
        let cfg = PredictorConfig {
            nf: 4,
            cs: 8,
            g: 16,
            ac: 2,
            zc: 2,
            hid: 8,
            init,
            ..PredictorConfig::variant(state, true)
        };
        let mut ps = ParamStore::new(3);
        let p = Predictor::new(&mut ps.scope("pred"), &cfg);
        let n = 3;
        let b = fisx::data::SequenceBatch {
            seq_len: 4,
            batch: n,
            size: 64,
            frames: (0..4 * n * 3 * 4096).map(|i| ((i * 7919) % 1000) as f32 / 1000.0).collect(),
            actions: (0..3 * n * 3).map(|i| (i as f32 * 0.37).sin() * 0.2).collect(),
        };
        let loss = |ps: &mut ParamStore| {
            let mut rng = StdRng::seed_from_u64(9);
            p.sequence_loss(ps, &b, 1.0, fisx::nn::loss::Distance::L1, &mut rng, Mode::Eval).0
        };
        let mut g = loss(&mut ps).backward();
        for name in ["pred.post.cell.gates.weight", "pred.prior.cell.gates.weight", "pred.enc.e2.conv.weight"] {
            let pid = ps.find(name).unwrap();
            let analytic = fisx::nn::tensor::grad_mut(&mut g, ps.get(pid)).clone();
            let i = (0..analytic.len()).max_by(|&a, &b| analytic[a].abs().total_cmp(&analytic[b].abs())).unwrap();
            let (orig, eps) = (ps.data(pid)[i], 1e-2);
            ps.data_mut(pid)[i] = orig + eps;
            let up = loss(&mut ps).array() as f64;
            ps.data_mut(pid)[i] = orig - eps;
            let down = loss(&mut ps).array() as f64;
            ps.data_mut(pid)[i] = orig;
            let numeric = (up - down) / (2.0 * eps as f64);
            let a = analytic[i] as f64;
            assert!((a - numeric).abs() <= 0.03 * a.abs().max(1e-4), "{state:?} {name}[{i}]: {a:e} vs {numeric:e}");
        }
    }
}

/// The shadow decision is the choice a critic on true futures makes from the same state with
/// the same weights, and it leaves the trial alone: the shadowed policy acts exactly as one
/// without it (a stochastic predictor, so a shadow that drew from the policy's rng would show).
#[test]
fn a_critics_shadow_is_the_true_futures_choice_and_changes_no_action() {
    let cand = CandidateConfig { count: 9, ..Default::default() };
    let t = TrunkConfig { nf: 8, ..Default::default() };
    let critic = |seed| {
        let mut ps = ParamStore::new(seed);
        let c = TrunkHead::new(&mut ps.scope("critic"), &t, 1);
        (c, ps)
    };
    let predicted = |shadow: bool| {
        let mut ps = ParamStore::new(7);
        let predictor = Predictor::new(&mut ps.scope("pred"), &PredictorConfig { stochastic: true, ..small() });
        let (c, cps) = critic(8);
        CriticPolicy::new(Futures::Predicted { predictor, ps }, c, cps, cand, StdRng::seed_from_u64(1))
            .with_shadow(shadow)
    };
    let (mut with, mut without) = (predicted(true), predicted(false));
    let (c, cps) = critic(8);
    let mut on_truth = CriticPolicy::new(Futures::Simulated, c, cps, cand, StdRng::seed_from_u64(1)).with_shadow(true);
    let mut env = Env::new(Scenario::generate(Preset::Lab, 4, ScenarioSpec::default()));
    for _ in 0..4 {
        let frame = env.observe().rgb.clone();
        let a = with.act(&frame, None);
        assert_eq!(a, without.act(&frame, None), "the shadow changes no action");
        assert!(without.shadow(&env, 0.0).is_none());
        let s = with.shadow(&env, 0.0).expect("a critic on predicted futures shadows its decisions");
        on_truth.observe_state(&env);
        let truth = on_truth.act(&frame, None);
        assert_eq!(s.chosen_deg, truth[2].to_degrees(), "the shadow is the true futures' choice");
        assert!(on_truth.shadow(&env, 0.0).is_none(), "a critic on true futures has nothing to shadow");
        assert!(s.l1 > 0.0 && s.l1 < 1.0 && s.true_sensitivity > 0.0, "{s:?}");
        assert!(cand.actions().chunks(3).any(|c| c[2].to_degrees() == s.oracle_deg), "{s:?}");
        if env.step(a).is_some() {
            break;
        }
    }
}
