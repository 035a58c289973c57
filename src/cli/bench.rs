//! `fisx bench`: timings of the hot paths on this machine. Speed is measured here, never
//! asserted in tests.

use crate::data::SequenceBatch;
use crate::models::futures::Futures;
use crate::models::policy::CriticPolicy;
use crate::models::trunk::TrunkHead;
use crate::models::{CandidateConfig, Predictor, PredictorConfig, StateKind, TrunkConfig};
use crate::nn::gemm::flops_done;
use crate::nn::loss::{distance, Distance};
use crate::nn::params::ParamStore;
use crate::nn::tensor::*;
use crate::nn::{conv, Act, Adam, ConvGeom};
use crate::rundir::machine::CpuTimes;
use crate::rundir::results::process_peak_memory_mib;
use crate::sim::{demonstrate, Preset, Renderer, Scenario, ScenarioSpec};
use anyhow::{bail, Result};
use clap::{Args, ValueEnum};
use dfdx::prelude::*;
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use std::time::Instant;

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum ModelArg {
    DetConv,
    DetLinear,
    StochConv,
    StochLinear,
    /// The official code's VGG predictor; `--nf` sets its first block's width (official 64).
    PaperArch,
    /// The critic V_hat (the BC policy's trunk with one output): one training step on
    /// `--batch` random images (use the critic's 128: 16 states x 8 candidates), in images/s.
    Critic,
}

impl ModelArg {
    /// The predictor to time and the width to report as `nf`; the critic is not a predictor.
    fn config(self, nf: Option<usize>, fuse_kernel: usize, mix_kernel: usize) -> Result<(PredictorConfig, usize)> {
        let variant = |state, stochastic| {
            let nf = nf.unwrap_or(16);
            (PredictorConfig { nf, ..PredictorConfig::variant(state, stochastic) }, nf)
        };
        let (c, nf) = match self {
            ModelArg::DetConv => variant(StateKind::Conv, false),
            ModelArg::DetLinear => variant(StateKind::Linear, false),
            ModelArg::StochConv => variant(StateKind::Conv, true),
            ModelArg::StochLinear => variant(StateKind::Linear, true),
            ModelArg::PaperArch => {
                let mut c = PredictorConfig::paper_arch();
                c.vgg.width = nf.unwrap_or(c.vgg.width);
                let width = c.vgg.width;
                (c, width)
            }
            ModelArg::Critic => {
                bail!("--decision times a predictor and the critic together: name the predictor with --model")
            }
        };
        let c = PredictorConfig { fuse_kernel, mix_kernel, ..c };
        if let Err((key, why)) = c.check() {
            bail!("--{}: {why}", key.replace('_', "-"));
        }
        Ok((c, nf))
    }
}

#[derive(Args, Debug)]
pub struct BenchArgs {
    /// Which predictor to time: one training iteration (forward over the sequence, backward,
    /// Adam step) on random data, after a warm-up.
    #[arg(long, value_enum, default_value = "stoch-conv")]
    model: ModelArg,
    /// Base width of the networks [default: 16; paper-arch: 64].
    #[arg(long)]
    nf: Option<usize>,
    /// Side of Fuse's kernels (the predictor key `fuse_kernel`; conv state): 3 for the
    /// ablation's conv-state predictors.
    #[arg(long, default_value_t = 1)]
    fuse_kernel: usize,
    /// Side of Mix's kernels (the predictor key `mix_kernel`; linear state, 0 for none): 3 for
    /// the ablation's linear-state predictors.
    #[arg(long, default_value_t = 0)]
    mix_kernel: usize,
    #[arg(long, default_value_t = 32)]
    batch: usize,
    /// Frames per training sequence (T).
    #[arg(long, default_value_t = 5)]
    frames: usize,
    /// Worker threads.
    #[arg(long, default_value_t = 2)]
    threads: usize,
    /// Timed iterations after the warm-up.
    #[arg(long, default_value_t = 5)]
    iters: usize,
    /// Per-layer forward and backward GFLOP/s of the predictor's layers instead.
    #[arg(long)]
    ops: bool,
    /// One closed-loop decision of the future-similarity policy instead: Enc once, Dec and
    /// V_hat over the 60 candidates as one batch (`--model` picks the predictor), in ms.
    #[arg(long)]
    decision: bool,
    /// Renderer frames/s instead (one thread, both presets): views along expert paths, and a
    /// decision's 60 candidate views from one state (what true futures and shadows render).
    #[arg(long)]
    render: bool,
    /// One JSON line per result.
    #[arg(long)]
    json: bool,
}

pub fn run(a: BenchArgs) -> Result<i32> {
    if a.render {
        for preset in [Preset::Lab, Preset::Sim] {
            for (views, fps) in
                [("path", render_fps(preset, 3000, false)), ("candidates", render_fps(preset, 3000, true))]
            {
                if a.json {
                    println!(
                        "{}",
                        serde_json::json!({"bench": "render", "preset": preset.name(), "views": views, "size": 64, "supersampling": 2, "threads": 1, "frames_per_s": fps})
                    );
                } else {
                    let what =
                        if views == "path" { "views along expert paths" } else { "a decision's candidate views" };
                    println!(
                        "render {}: {fps:.0} frames/s on one thread (64x64, 2x2 supersampling; {what})",
                        preset.name()
                    );
                }
            }
        }
        return Ok(0);
    }
    if !a.json {
        println!("{}", crate::nn::isa::describe());
    }
    let pool = rayon::ThreadPoolBuilder::new().num_threads(a.threads).build()?;
    pool.install(|| match (a.ops, a.decision, a.model) {
        (true, _, _) => bench_ops(&a),
        (false, true, _) => bench_decision(&a),
        (false, false, ModelArg::Critic) => bench_critic(&a),
        (false, false, _) => bench_predictor(&a),
    })
}

/// The process's peak resident memory so far (what a run of that shape needs beside its dataset).
fn peak_memory_text() -> String {
    process_peak_memory_mib().map_or("peak memory unknown".into(), |m| format!("peak memory {m:.0} MiB"))
}

/// Median and fastest of `iters` timed calls of `step`, after one warm-up call, and the
/// share of the CPU time the hypervisor took meanwhile (see [`stolen_text`]).
fn time_steps(iters: usize, mut step: impl FnMut()) -> (f64, f64, Option<f64>) {
    let mut times = Vec::new();
    let mut cpu0 = None;
    for it in 0..=iters {
        if it == 1 {
            cpu0 = CpuTimes::now();
        }
        let t0 = Instant::now();
        step();
        if it > 0 {
            times.push(t0.elapsed().as_secs_f64());
        }
    }
    times.sort_by(f64::total_cmp);
    (times[times.len() / 2], times[0], stolen_since(cpu0))
}

/// The share of the CPU time wanted since `cpu0` that the hypervisor gave to other machines.
fn stolen_since(cpu0: Option<CpuTimes>) -> Option<f64> {
    cpu0?.stolen_share(&CpuTimes::now()?)
}

/// Stolen time, for a timing's line: on a shared host a neighbour's load takes processor
/// time from this machine, and a timing then measures the neighbour too.
fn stolen_text(stolen: Option<f64>) -> String {
    match stolen {
        None => "stolen time unknown".into(),
        Some(s) if s > 0.05 => format!(
            "{:.0}% of the CPU time stolen by the hypervisor: this timing is not this machine's alone, repeat it",
            s * 100.0
        ),
        Some(s) => format!("{:.0}% stolen by the hypervisor", s * 100.0),
    }
}

fn bench_critic(a: &BenchArgs) -> Result<i32> {
    let cfg = TrunkConfig { nf: a.nf.unwrap_or(16), ..TrunkConfig::default() };
    let mut ps = ParamStore::new(0);
    let net = TrunkHead::new(&mut ps.scope("critic"), &cfg, 1);
    let mut adam = Adam::new(1e-3);
    let mut rng = StdRng::seed_from_u64(0);
    let dev = Dev::default();
    let n = a.batch;
    let images = tensor(&dev, (0..3 * n * 64 * 64).map(|_| rng.gen::<f32>()).collect(), [3, n, 64, 64]);
    let target = tensor(&dev, (0..n).map(|_| rng.gen::<f32>()).collect(), [1, n, 1, 1]);
    let f0 = flops_done();
    let (median, min, stolen) = time_steps(a.iters, || {
        let v = net.forward(&mut ps, images.clone().leaky_traced(), crate::nn::Mode::Train);
        let mut grads = distance(v, &target, Distance::L1).backward();
        adam.update(&mut ps, &mut grads);
    });
    let per_step = (flops_done() - f0) as f64 / (a.iters + 1) as f64;
    let images_s = n as f64 / median;
    if a.json {
        println!(
            "{}",
            serde_json::json!({
                "model": "critic", "nf": cfg.nf, "batch": n, "threads": a.threads,
                "kernels": crate::nn::isa::isa().name(), "params": ps.trainable_count(),
                "iteration_s_median": median, "iteration_s_min": min, "images_per_s": images_s,
                "gflops": per_step / median / 1e9, "gemm_gflop_per_iteration": per_step / 1e9,
                "peak_memory_mib": process_peak_memory_mib(), "stolen_share": stolen,
            })
        );
    } else {
        println!(
            "critic: nf {} batch {n} threads {}: {} parameters; one step {median:.4} s median, {min:.4} s min; \
             {images_s:.0} images/s (forward, backward, Adam); {:.1} GFLOP/s of gemm work; {}; {}",
            cfg.nf,
            a.threads,
            ps.trainable_count(),
            per_step / median / 1e9,
            peak_memory_text(),
            stolen_text(stolen)
        );
    }
    Ok(0)
}

/// The predictor's name, with the kernel options it is timed with when they are not
/// architecture.md's.
fn model_label(c: &PredictorConfig) -> String {
    let mut label = c.name();
    if c.fuse_kernel != 1 {
        label += &format!(" (fuse_kernel {})", c.fuse_kernel);
    }
    if c.mix_kernel != 0 {
        label += &format!(" (mix_kernel {})", c.mix_kernel);
    }
    label
}

/// A decision on a random frame with untrained networks: the time does not depend on the
/// weights, only on the shapes.
fn bench_decision(a: &BenchArgs) -> Result<i32> {
    let (pc, nf) = a.model.config(a.nf, a.fuse_kernel, a.mix_kernel)?;
    let mut ps = ParamStore::new(0);
    let predictor = Predictor::new(&mut ps.scope("pred"), &pc);
    let mut critic_ps = ParamStore::new(1);
    let critic = TrunkHead::new(&mut critic_ps.scope("critic"), &TrunkConfig::default(), 1);
    let candidates = CandidateConfig::default();
    let k = candidates.count;
    let futures = Futures::Predicted { predictor, ps };
    let mut policy = CriticPolicy::new(futures, critic, critic_ps, candidates, StdRng::seed_from_u64(0));
    let mut rng = StdRng::seed_from_u64(1);
    let frame: Vec<u8> = (0..64 * 64 * 3).map(|_| rng.gen()).collect();
    let f0 = flops_done();
    let (median, min, stolen) = time_steps(a.iters, || {
        policy.scores(&frame);
    });
    let per_decision = (flops_done() - f0) as f64 / (a.iters + 1) as f64;
    // The least time the decision's products could take here: at the machine's 1024^3 product
    // rate on the same threads. A decision cannot beat it by faster kernels, only by fewer FLOPs.
    let rate = matmul_rate(1024, 3);
    let floor_ms = per_decision / (rate * 1e9) * 1e3;
    if a.json {
        println!(
            "{}",
            serde_json::json!({
                "bench": "decision", "model": pc.name(), "fuse_kernel": pc.fuse_kernel, "mix_kernel": pc.mix_kernel, "nf": nf, "candidates": k, "threads": a.threads,
                "kernels": crate::nn::isa::isa().name(), "decision_ms_median": median * 1e3,
                "decision_ms_min": min * 1e3, "gflop": per_decision / 1e9, "matmul_gflops": rate,
                "products_at_matmul_rate_ms": floor_ms, "peak_memory_mib": process_peak_memory_mib(),
                "stolen_share": stolen,
            })
        );
    } else {
        println!(
            "decision: {} predictor and critic, nf {nf}, {k} candidates, threads {}: {:.1} ms median, {:.1} ms min; \
             {:.2} GFLOP of gemm work at {:.1} GFLOP/s, {floor_ms:.1} ms at this machine's 1024^3 product rate \
             ({rate:.1} GFLOP/s); {}; {}",
            model_label(&pc),
            a.threads,
            median * 1e3,
            min * 1e3,
            per_decision / 1e9,
            per_decision / median / 1e9,
            peak_memory_text(),
            stolen_text(stolen)
        );
    }
    Ok(0)
}

fn random_batch(n: usize, frames: usize, rng: &mut StdRng) -> SequenceBatch {
    let size = 64;
    SequenceBatch {
        seq_len: frames,
        batch: n,
        size,
        frames: (0..frames * n * 3 * size * size).map(|_| rng.gen::<f32>()).collect(),
        actions: (0..(frames - 1) * n * 3).map(|_| rng.sample::<f32, _>(rand_distr::StandardNormal) * 0.1).collect(),
    }
}

fn bench_predictor(a: &BenchArgs) -> Result<i32> {
    let (cfg, nf) = a.model.config(a.nf, a.fuse_kernel, a.mix_kernel)?;
    let mut ps = ParamStore::new(0);
    let model = Predictor::new(&mut ps.scope("pred"), &cfg);
    let mut adam = Adam::new(1e-3);
    let mut rng = StdRng::seed_from_u64(0);
    let batch = random_batch(a.batch, a.frames, &mut rng);
    let f0 = flops_done();
    let (median, min, stolen) = time_steps(a.iters, || {
        let (loss, _) = model.sequence_loss(&mut ps, &batch, 1e-4, Distance::L1, &mut rng, crate::nn::Mode::Train);
        let mut grads = loss.backward();
        adam.update(&mut ps, &mut grads);
    });
    let flops = (flops_done() - f0) / (a.iters as u64 + 1);
    let gflops = flops as f64 / median / 1e9;
    if a.json {
        println!(
            "{}",
            serde_json::json!({
                "model": cfg.name(), "fuse_kernel": cfg.fuse_kernel, "mix_kernel": cfg.mix_kernel, "nf": nf, "batch": a.batch, "frames": a.frames, "threads": a.threads,
                "kernels": crate::nn::isa::isa().name(),
                "params": ps.trainable_count(), "iteration_s_median": median, "iteration_s_min": min,
                "gflops": gflops, "gemm_gflop_per_iteration": flops as f64 / 1e9,
                "peak_memory_mib": process_peak_memory_mib(), "stolen_share": stolen,
            })
        );
    } else {
        println!(
            "{}: nf {} batch {} frames {} threads {}: {} parameters; one iteration {:.3} s median, {:.3} s min; \
             {:.1} GFLOP of gemm work at {gflops:.1} GFLOP/s; {}; {}",
            model_label(&cfg),
            nf,
            a.batch,
            a.frames,
            a.threads,
            ps.trainable_count(),
            median,
            min,
            flops as f64 / 1e9,
            peak_memory_text(),
            stolen_text(stolen)
        );
    }
    Ok(0)
}

/// Times one layer: forward, then backward through a cheap L1 probe.
fn time_layer(f: &dyn Fn(T4<Taped>) -> T4<Taped>, x: &T4, reps: usize) -> (f64, f64, f64, f64) {
    let (mut fwd, mut bwd) = (Vec::new(), Vec::new());
    let (mut ffl, mut bfl) = (0, 0);
    for r in 0..=reps {
        let f0 = flops_done();
        let t0 = Instant::now();
        let y = f(x.clone().leaky_traced());
        let t1 = Instant::now();
        let f1 = flops_done();
        let target = zeros(x.device(), dims(&y));
        let loss = distance(y, &target, Distance::L1);
        let t2 = Instant::now();
        let _g = loss.backward();
        let t3 = Instant::now();
        if r > 0 {
            fwd.push((t1 - t0).as_secs_f64());
            bwd.push((t3 - t2).as_secs_f64());
            ffl = f1 - f0;
            bfl = flops_done() - f1;
        }
    }
    fwd.sort_by(f64::total_cmp);
    bwd.sort_by(f64::total_cmp);
    let (tf, tb) = (fwd[fwd.len() / 2], bwd[bwd.len() / 2]);
    (tf, tb, ffl as f64 / tf / 1e9, bfl as f64 / tb / 1e9)
}

fn bench_ops(a: &BenchArgs) -> Result<i32> {
    let nf = a.nf.unwrap_or(16);
    let n = a.batch;
    let dev = Dev::default();
    let mut rng = StdRng::seed_from_u64(1);
    let mut rand = |d: [usize; 4]| tensor(&dev, (0..numel(d)).map(|_| rng.gen::<f32>() - 0.5).collect(), d);
    let down = ConvGeom::new(4, 2, 1);
    // (name, cin, cout, input size, geometry, transposed)
    let layers = [
        ("enc.e1 conv 4x4/2 (no dx)", 3, nf, 64, down, false),
        ("enc.e2 conv 4x4/2", nf, 2 * nf, 32, down, false),
        ("enc.e3 conv 4x4/2", 2 * nf, 4 * nf, 16, down, false),
        ("enc.head conv 3x3", 4 * nf, 32, 8, ConvGeom::new(3, 1, 1), false),
        ("convlstm gates 3x3", 64, 128, 8, ConvGeom::new(3, 1, 1), false),
        ("dec.d3 convT 4x4/2", 32 + 4 * nf, 2 * nf, 8, down, true),
        ("dec.d2 convT 4x4/2", 4 * nf, nf, 16, down, true),
        ("dec.d1 convT 4x4/2", 2 * nf, 3, 32, down, true),
        // The linear state's own layers (architecture.md's widths, g 128), and Mix's first
        // convolution (`mix_kernel = 3`).
        ("lin.e4 conv 4x4/2", 4 * nf, 8 * nf, 8, down, false),
        ("lin.g conv 4x4 valid", 8 * nf, 128, 4, ConvGeom::new(4, 1, 0), false),
        ("lin.stem convT 4x4 valid", 128, 8 * nf, 1, ConvGeom::new(4, 1, 0), true),
        ("lin.up convT 4x4/2", 8 * nf, 4 * nf, 4, down, true),
        ("lin.mix conv 3x3", 8 * nf, 4 * nf, 8, ConvGeom::new(3, 1, 1), false),
    ];
    let cpu0 = CpuTimes::now();
    // The machine's fp32 matrix-product rate through the same kernels: what a layer's rate is
    // read against.
    let (peak, side) = (matmul_rate(1024, a.iters.max(3)), 1024);
    if a.json {
        println!(
            "{}",
            serde_json::json!({"layer": "matmul", "m": side, "n": side, "k": side, "threads": a.threads, "gflops": peak})
        );
    } else {
        println!("matmul {side}x{side}x{side} (this machine's fp32 rate, for reference): {peak:.1} GFLOP/s");
    }
    for (name, cin, cout, hw, g, transposed) in layers {
        let x = rand([cin, n, hw, hw]);
        let b = rand([cout, 1, 1, 1]);
        // As in the predictor: the first layer's input is data, so it has no input gradient.
        let input_grad = cin != 3;
        let (path, dx_path, dw_path) = if transposed {
            let (dx, dw) = conv::transposed_backward_path(cin, cout, g, n, hw, hw);
            (conv::transposed_forward_path(cin, cout, g, n, hw, hw), dx, dw)
        } else {
            let dx = if input_grad { conv::input_grad_path(cin, cout, g, n, hw, hw) } else { "none".into() };
            (
                conv::forward_path(cin, cout, g, g.out(hw), g.out(hw)),
                dx,
                conv::weight_grad_path(cin, cout, g, n, hw, hw),
            )
        };
        let (tf, tb, gf, gb) = if transposed {
            let w = rand([cin, cout, g.k, g.k]);
            time_layer(&|x| conv::conv_transpose2d(x, &w, &b, g, Act::Identity), &x, a.iters.max(3))
        } else {
            let w = rand([cout, cin, g.k, g.k]);
            time_layer(&|x| conv::conv2d(x, &w, &b, g, Act::Identity, input_grad), &x, a.iters.max(3))
        };
        if a.json {
            println!(
                "{}",
                serde_json::json!({"layer": name, "cin": cin, "cout": cout, "input_hw": hw, "batch": n, "threads": a.threads,
                    "kernels": crate::nn::isa::isa().name(), "forward_path": path, "input_grad_path": dx_path, "weight_grad_path": dw_path,
                    "forward_s": tf, "backward_s": tb, "forward_gflops": gf, "backward_gflops": gb})
            );
        } else {
            println!(
                "{name:<26} {cin:>3}->{cout:<3} at {hw:>2}x{hw:<2} batch {n}: forward {:6.2} ms {gf:5.1} GFLOP/s, backward {:6.2} ms {gb:5.1} GFLOP/s (forward: {path}; dX: {dx_path}; dW: {dw_path})",
                tf * 1e3,
                tb * 1e3
            );
        }
    }
    let stolen = stolen_since(cpu0);
    if a.json {
        println!("{}", serde_json::json!({"bench": "ops", "threads": a.threads, "stolen_share": stolen}));
    } else {
        println!("over these timings: {}", stolen_text(stolen));
    }
    Ok(0)
}

/// GFLOP/s of a square fp32 product of side `n`, best of `reps`.
fn matmul_rate(n: usize, reps: usize) -> f64 {
    let a: Vec<f32> = (0..n * n).map(|i| (i % 7) as f32 * 0.1).collect();
    let mut c = vec![0f32; n * n];
    let mut best = f64::MAX;
    for _ in 0..=reps {
        let t0 = Instant::now();
        crate::nn::gemm::matmul(n, n, n, &a, false, &a, false, &mut c, false);
        best = best.min(t0.elapsed().as_secs_f64());
    }
    2.0 * (n * n * n) as f64 / best / 1e9
}

/// Frames per second on the calling thread over views along expert paths of 20 scenarios:
/// each view once, or (`candidates`) the views of a decision's 60 candidate actions from each,
/// which share their frame index as in [`crate::models::policy`]'s rendered futures.
fn render_fps(preset: Preset, frames: usize, candidates: bool) -> f64 {
    let mut views = Vec::new();
    for seed in 0..20 {
        let scn = Scenario::generate(preset, 900 + seed, ScenarioSpec::default());
        let demo = demonstrate(&scn, seed, false);
        let step = (demo.poses.len() / 10).max(1);
        for p in demo.poses.iter().step_by(step) {
            views.push((scn.clone(), *p));
        }
    }
    let actions = crate::models::policy::CandidateConfig::default().actions();
    let k = actions.len() / 3;
    let mut r = Renderer::new();
    for (scn, p) in views.iter().take(20) {
        r.render(&scn.world, *p, 0); // warm-up
    }
    let t = Instant::now();
    for i in 0..frames {
        let frame = if candidates {
            let (scn, p) = &views[i / k % views.len()];
            let a = &actions[i % k * 3..][..3];
            r.render(&scn.world, p.apply([a[0], a[1], a[2]]), (i / k) as u32)
        } else {
            let (scn, p) = &views[i % views.len()];
            r.render(&scn.world, *p, i as u32)
        };
        std::hint::black_box(frame);
    }
    frames as f64 / t.elapsed().as_secs_f64()
}
