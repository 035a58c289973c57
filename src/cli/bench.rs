//! `fisx bench`: timings of the hot paths, measured here, never asserted in tests.

use crate::sim::{demonstrate, Preset, Renderer, Scenario, ScenarioSpec};
use anyhow::Result;
use clap::Args;
use std::time::Instant;

#[derive(Args, Debug)]
pub struct BenchArgs {
    /// Frames to render per preset.
    #[arg(long, default_value_t = 3000)]
    frames: usize,
    /// Print one JSON line per preset instead of text.
    #[arg(long)]
    json: bool,
}

pub fn run(a: BenchArgs) -> Result<i32> {
    for preset in [Preset::Lab, Preset::Sim] {
        let fps = render_fps(preset, a.frames);
        if a.json {
            println!(
                "{}",
                serde_json::json!({"bench": "render", "preset": preset.name(), "size": 64, "supersampling": 2, "threads": 1, "frames_per_s": fps})
            );
        } else {
            println!("render {}: {fps:.0} frames/s on one thread (64x64, 2x2 supersampling)", preset.name());
        }
    }
    Ok(0)
}

/// Frames per second on the calling thread over views along expert paths of 20 scenarios.
fn render_fps(preset: Preset, frames: usize) -> f64 {
    let mut views = Vec::new();
    for seed in 0..20 {
        let scn = Scenario::generate(preset, 900 + seed, ScenarioSpec::default());
        let demo = demonstrate(&scn, seed, false);
        let step = (demo.poses.len() / 10).max(1);
        for p in demo.poses.iter().step_by(step) {
            views.push((scn.clone(), *p));
        }
    }
    let mut r = Renderer::new();
    for (scn, p) in views.iter().take(20) {
        r.render(&scn.world, *p, 0); // warm-up
    }
    let t = Instant::now();
    for i in 0..frames {
        let (scn, p) = &views[i % views.len()];
        std::hint::black_box(r.render(&scn.world, *p, i as u32));
    }
    frames as f64 / t.elapsed().as_secs_f64()
}
