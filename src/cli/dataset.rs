//! `fisx dataset ...`

use crate::data::{self, generate::GenerateOptions, import::Layout};
use crate::progress::Progress;
use crate::sim::{ExpertStyle, Preset};
use anyhow::Result;
use clap::{Args, Subcommand};
use std::path::PathBuf;

#[derive(Subcommand, Debug)]
pub enum DatasetCommand {
    /// Render expert demonstrations in the embedded simulator (paper-sized by default).
    Generate(GenerateArgs),
    /// Convert the paper's own data layout (frame JPEGs plus ROS odometry text) to the native format.
    Import(ImportArgs),
    /// Verify a dataset: frames, poses, counts and checksum. Exits non-zero on any problem.
    Check {
        /// The dataset folder (holding dataset.toml).
        dir: PathBuf,
    },
    /// Write a contact sheet of frames and a top-down map of the trajectories to a PNG.
    Show {
        dir: PathBuf,
        /// Output image [default: DIR/show.png]
        #[arg(long)]
        out: Option<PathBuf>,
    },
}

#[derive(Args, Debug)]
pub struct GenerateArgs {
    /// lab: approach one of seven objects in an office; sim: go around an obstacle to a barrel.
    #[arg(long, value_enum)]
    preset: Preset,
    /// Output folder [default: datasets/<preset>]
    #[arg(long)]
    out: Option<PathBuf>,
    /// Generator seed; the same seed gives the same dataset.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Trajectories per class (target for lab, obstacle type for sim) [default: lab 35, sim 100]
    #[arg(long)]
    trajectories: Option<usize>,
    /// How many of each class's trajectories form the test split [default: lab 3, sim 9]
    #[arg(long)]
    test: Option<usize>,
    /// Lab only: add a look-alike of the target about as far from the robot.
    #[arg(long)]
    distractor: bool,
    /// How the expert drives: human (smooth, the paper's teleoperated demonstrations) or
    /// recovering (swerves and the recoveries from them)
    #[arg(long, value_enum, default_value = "human")]
    expert: ExpertStyle,
    /// Replace an existing dataset at the output folder.
    #[arg(long)]
    force: bool,
    /// Worker threads [default: all cores]
    #[arg(long)]
    threads: Option<usize>,
}

#[derive(Args, Debug)]
pub struct ImportArgs {
    #[arg(long, value_enum)]
    layout: Layout,
    /// The source tree (holding train/ and test/).
    src: PathBuf,
    #[arg(long)]
    out: PathBuf,
    #[arg(long)]
    force: bool,
}

pub fn run(cmd: DatasetCommand) -> Result<i32> {
    match cmd {
        DatasetCommand::Generate(a) => {
            let mut opts = GenerateOptions::paper_defaults(a.preset);
            opts.seed = a.seed;
            if let Some(n) = a.trajectories {
                // Keep the paper's test fraction (lab 3/35, sim 9/100), at least one.
                let frac = opts.test_per_class as f64 / opts.per_class as f64;
                opts.per_class = n;
                opts.test_per_class = ((n as f64 * frac).round() as usize).max(1).min(n.saturating_sub(1));
            }
            if let Some(t) = a.test {
                opts.test_per_class = t;
            }
            opts.distractor = a.distractor;
            opts.expert = a.expert;
            opts.force = a.force;
            if let Some(o) = a.out {
                opts.out = o;
            }
            let pool = rayon::ThreadPoolBuilder::new().num_threads(a.threads.unwrap_or(0)).build()?;
            let total = (opts.per_class * data::generate::classes(opts.preset).len()) as u64;
            let s = pool.install(|| data::generate::generate(&opts, Progress::new("generating", total)))?;
            let c = &s.manifest.counts;
            let g = s.manifest.generation.as_ref().unwrap();
            let frames = c.train_frames + c.test_frames;
            println!(
                "wrote {}: {} train / {} test trajectories, {frames} frames in {:.1} s ({:.0} frames/s); \
                 expert succeeded in {}/{} scenarios ({:.1}%)",
                s.path.display(),
                c.train_trajectories,
                c.test_trajectories,
                s.seconds,
                frames as f64 / s.seconds,
                g.expert_successes,
                g.expert_attempts,
                100.0 * g.expert_successes as f64 / g.expert_attempts as f64
            );
            if let Some(v) = &g.views {
                println!("  {}", v.describe(opts.preset == crate::sim::Preset::Sim));
            }
            Ok(0)
        }
        DatasetCommand::Import(a) => {
            let m = data::import::import(&a.src, a.layout, &a.out, a.force)?;
            println!(
                "wrote {}: {} train / {} test trajectories, {} frames",
                a.out.display(),
                m.counts.train_trajectories,
                m.counts.test_trajectories,
                m.counts.train_frames + m.counts.test_frames
            );
            Ok(0)
        }
        DatasetCommand::Check { dir } => {
            let r = data::check::check(&dir)?;
            for p in &r.problems {
                println!("{p}");
            }
            println!(
                "{}: {} trajectories, {} good frames, {} problem{}",
                dir.display(),
                r.trajectories,
                r.frames,
                r.problems.len(),
                if r.problems.len() == 1 { "" } else { "s" }
            );
            Ok(if r.ok() { 0 } else { 1 })
        }
        DatasetCommand::Show { dir, out } => {
            let ds = data::Dataset::load(&dir)?;
            let out = out.unwrap_or_else(|| dir.join("show.png"));
            data::show::show(&ds, &out)?;
            println!("wrote {}", out.display());
            Ok(0)
        }
    }
}
