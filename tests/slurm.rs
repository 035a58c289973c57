//! `fisx sweep --launcher slurm` against a real single-node Slurm that each test brings up
//! with tests/slurm/cluster.sh (and takes down, jobs and all, when it ends). Needs Debian's
//! slurm-wlm and munge: the script installs them when run as root (as `.ci/run` is).

mod common;
use common::*;
use std::fs;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

struct Cluster {
    dir: tempfile::TempDir,
}

impl Cluster {
    fn up() -> Cluster {
        let dir = tempfile::tempdir().unwrap();
        let o = Command::new(script()).arg("up").arg(dir.path()).output().expect("tests/slurm/cluster.sh runs");
        assert!(
            o.status.success(),
            "the test cluster did not come up (tests/slurm/cluster.sh up):\n{}\n{}",
            stdout(&o),
            stderr(&o)
        );
        Cluster { dir }
    }

    fn conf(&self) -> PathBuf {
        self.dir.path().join("slurm.conf")
    }

    /// fisx in `cwd`, talking to this cluster.
    fn fisx(&self, cwd: &Path) -> Command {
        let mut c = fisx();
        c.current_dir(cwd).env("SLURM_CONF", self.conf());
        c
    }

    fn run(&self, cwd: &Path, args: &[&str]) -> Output {
        self.fisx(cwd).args(args).output().unwrap()
    }

    fn squeue(&self, job: &str) -> String {
        let o = Command::new("squeue")
            .env("SLURM_CONF", self.conf())
            .args(["--states=all", "-h", "-o", "%T|%r", "-j", job])
            .output()
            .unwrap();
        stdout(&o).trim().to_string()
    }
}

impl Drop for Cluster {
    fn drop(&mut self) {
        let _ = Command::new(script()).arg("down").arg(self.dir.path()).output();
    }
}

fn script() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/slurm/cluster.sh")
}

fn json(path: &Path) -> serde_json::Value {
    serde_json::from_str(&fs::read_to_string(path).unwrap_or_else(|_| "null".into())).unwrap_or_default()
}

fn wait_for(what: &str, secs: u64, mut cond: impl FnMut() -> bool) {
    let t0 = Instant::now();
    while !cond() {
        assert!(t0.elapsed() < Duration::from_secs(secs), "timed out waiting for {what}");
        std::thread::sleep(Duration::from_millis(200));
    }
}

/// The run folder whose config.toml names `needle`, once it is written.
fn find_run(root: &Path, needle: &str) -> Option<PathBuf> {
    fs::read_dir(root)
        .ok()?
        .flatten()
        .map(|e| e.path())
        .find(|p| fs::read_to_string(p.join("config.toml")).unwrap_or_default().contains(needle))
}

fn run_named(root: &Path, needle: &str) -> PathBuf {
    find_run(root, needle).unwrap_or_else(|| panic!("no run with `{needle}` in {}", root.display()))
}

/// A tiny behavioral-cloning sweep; `launcher` is its [launcher] table.
fn bc_spec(name: &str, variant: &str, steps: u64, launcher: &str) -> String {
    format!(
        r#"name = "{name}"
seeds = [1]
[launcher]
{launcher}
[datasets.lab]
preset = "lab"
trajectories = 2
test = 1
[defaults.train]
steps = {steps}
batch = 8
log_every = 5
eval_every = 100000
eval_batches = 1
checkpoint_every = 20
[defaults.trunk]
nf = 8
[defaults.eval]
trials_per_class = 1
classes = ["cone"]
dtw_placements = 1
distractor_placements = 0
candidates = {{ count = 4 }}
[variants.{variant}]
kind = "bc"
"#
    )
}

/// Keys whose values measure the machine (wall clock, the process's peak memory, the time the
/// hypervisor took): they differ between any two runs.
const TIMING: &[&str] = &[
    "decision_ms_median",
    "decision_ms_p90",
    "eval_s",
    "seconds",
    "train_s",
    "samples_per_s",
    "time_s",
    "peak_memory_mib",
    "stolen_share",
];

fn strip_timing(v: &mut serde_json::Value) {
    match v {
        serde_json::Value::Object(m) => {
            m.retain(|k, _| !TIMING.contains(&k.as_str()));
            m.values_mut().for_each(strip_timing);
        }
        serde_json::Value::Array(a) => a.iter_mut().for_each(strip_timing),
        _ => {}
    }
}

/// A JSON file (or each line of a JSON-lines file) without its timings.
fn measured(path: &Path) -> Vec<serde_json::Value> {
    let text = fs::read_to_string(path).unwrap_or_default();
    if path.extension().is_some_and(|e| e == "json") {
        let mut v: serde_json::Value = serde_json::from_str(&text).unwrap();
        strip_timing(&mut v);
        return vec![v];
    }
    text.lines()
        .filter(|l| !l.trim().is_empty())
        .map(|l| {
            let mut v: serde_json::Value = serde_json::from_str(l).unwrap();
            strip_timing(&mut v);
            v
        })
        .collect()
}

/// A safetensors file's metadata (as a map) and tensor bytes.
fn tensors(path: &Path) -> (serde_json::Value, Vec<u8>) {
    let b = fs::read(path).unwrap();
    let n = u64::from_le_bytes(b[..8].try_into().unwrap()) as usize;
    (serde_json::from_slice(&b[8..8 + n]).unwrap(), b[8 + n..].to_vec())
}

#[test]
fn the_smoke_sweep_through_slurm_gives_the_local_results_bit_for_bit() {
    let c = Cluster::up();
    let d = tempfile::tempdir().unwrap();
    let spec = Path::new(env!("CARGO_MANIFEST_DIR")).join("experiments/smoke.toml");
    let spec = spec.to_str().unwrap();
    ok(d.path(), &["sweep", spec, "--no-tui", "--threads", "2", "--runs", "local", "--no-report"]);
    let o = c.run(d.path(), &["sweep", spec, "--launcher", "slurm", "--no-tui", "--runs", "cluster"]);
    let out = stdout(&o);
    assert!(o.status.success(), "{out}\n{}", stderr(&o));
    assert!(out.contains("queued   lab/dataset: Slurm job"), "{out}");
    assert!(out.contains("report: reports/smoke/report.md"), "{out}");
    let (local, cluster) = (d.path().join("local/smoke"), d.path().join("cluster/smoke"));
    let mut compared = 0;
    for e in fs::read_dir(&local).unwrap().flatten().filter(|e| e.path().join("config.toml").exists()) {
        let id = e.file_name();
        let (a, b) = (local.join(&id), cluster.join(&id));
        let job = json(&b.join("job.json"));
        assert_eq!(job["ended"]["state"], "COMPLETED", "{}: {job}", b.display());
        assert_eq!(json(&b.join("status.json"))["state"], "done");
        for f in ["results.json", "metrics.jsonl", "trials.jsonl"] {
            assert_eq!(measured(&a.join(f)), measured(&b.join(f)), "{} of {}", f, id.to_string_lossy());
        }
        let ck = Path::new("checkpoints/last.safetensors");
        if a.join(ck).exists() {
            assert_eq!(tensors(&a.join(ck)), tensors(&b.join(ck)), "{}", id.to_string_lossy());
        }
        compared += 1;
    }
    assert_eq!(compared, 26, "the smoke sweep has 26 runs");
}

#[test]
fn a_cancelled_sweep_resumes_when_run_again() {
    // Long enough to be stopped mid-run after its first checkpoint on any of these CPUs.
    let total = bc_steps_lasting(15.0, 1500);
    let c = Cluster::up();
    let d = tempfile::tempdir().unwrap();
    fs::write(d.path().join("s.toml"), bc_spec("c", "bc", total, "kind = \"slurm\"\ncpus_per_task = 1")).unwrap();
    let sweep = c
        .fisx(d.path())
        .args(["sweep", "s.toml", "--no-tui"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let root = d.path().join("runs/c");
    wait_for("bc to pass its first checkpoint", 120, || {
        find_run(&root, "kind = \"bc\"")
            .is_some_and(|bc| json(&bc.join("status.json"))["step"].as_u64().unwrap_or(0) > 40)
    });
    let bc = run_named(&root, "kind = \"bc\"");
    let job = json(&bc.join("job.json"))["job_id"].as_str().unwrap().to_string();
    unsafe { libc_kill(sweep.id() as i32, 2) };
    let o = sweep.wait_with_output().unwrap();
    let out = stdout(&o);
    assert!(out.contains("cancelling ") && out.contains(" job(s); running runs checkpoint"), "{out}\n{}", stderr(&o));
    assert!(out.contains("stopped  lab/bc/seed1"), "{out}");
    assert_eq!(json(&bc.join("status.json"))["state"], "stopped");
    assert_eq!(json(&bc.join("job.json"))["ended"]["state"], "CANCELLED");
    assert!(c.squeue(&job).starts_with("CANCELLED"), "{}", c.squeue(&job));
    let stopped_at = json(&bc.join("status.json"))["step"].as_u64().unwrap();
    // Run again: the stopped run is submitted anew and resumes from its checkpoint.
    let o = c.run(d.path(), &["sweep", "s.toml", "--no-tui"]);
    let out = stdout(&o);
    assert!(o.status.success(), "{out}\n{}", stderr(&o));
    assert!(out.contains("1 run(s) done now, 1 done before"), "{out}");
    let new_job = json(&bc.join("job.json"))["job_id"].as_str().unwrap().to_string();
    assert_ne!(new_job, job);
    let log = fs::read_to_string(bc.join("log.txt")).unwrap();
    assert!(log.contains("resuming from the last checkpoint"), "{log}");
    let steps: Vec<u64> = measured(&bc.join("metrics.jsonl"))
        .iter()
        .filter(|m| m["split"] == "train")
        .map(|m| m["step"].as_u64().unwrap())
        .collect();
    let mut unique = steps.clone();
    unique.dedup();
    assert_eq!(steps, unique, "each step logged once across the cancel (stopped at {stopped_at})");
    assert!(stopped_at < total, "stopped at {stopped_at} of {total}: mid-run");
    assert_eq!(steps.last(), Some(&total));
}

#[test]
fn submitted_jobs_are_left_to_the_cluster_then_cancelled_from_the_sweep() {
    // Still running after the second sweep, the local one and the watch (a few seconds each).
    let total = bc_steps_lasting(60.0, 3000);
    let c = Cluster::up();
    let d = tempfile::tempdir().unwrap();
    fs::write(d.path().join("s.toml"), bc_spec("n", "bc", total, "kind = \"slurm\"\ncpus_per_task = 1")).unwrap();
    let out = stdout(&c.run(d.path(), &["sweep", "s.toml", "--no-wait"]));
    assert!(out.contains("2 Slurm job(s) stay on the cluster"), "{out}");
    let root = d.path().join("runs/n");
    wait_for("bc to run under Slurm", 120, || {
        find_run(&root, "kind = \"bc\"")
            .is_some_and(|bc| json(&bc.join("status.json"))["step"].as_u64().unwrap_or(0) > 40)
    });
    let bc = run_named(&root, "kind = \"bc\"");
    let job = json(&bc.join("job.json"))["job_id"].as_str().unwrap().to_string();
    // Neither a second Slurm sweep nor a local one touches a run its live job holds.
    let again = stdout(&c.run(d.path(), &["sweep", "s.toml", "--no-wait"]));
    assert!(again.contains(&format!("already Slurm job {job}, RUNNING; left to it")), "{again}");
    let local = c.run(d.path(), &["sweep", "s.toml", "--launcher", "local", "--no-tui", "--no-report"]);
    assert!(stdout(&local).contains(&format!("already Slurm job {job}, RUNNING; left to it")), "{}", stdout(&local));
    assert_eq!(json(&bc.join("job.json"))["job_id"], job.as_str(), "not submitted twice");
    let w = stdout(&c.run(d.path(), &["watch", "runs/n", "--no-tui"]));
    assert!(w.contains(&format!("Slurm job {job}: RUNNING")), "{w}");
    let cancel = c.run(d.path(), &["sweep", "s.toml", "--cancel"]);
    let out = stdout(&cancel);
    assert!(out.contains("stopped  lab/bc/seed1") && out.contains("CANCELLED"), "{out}\n{}", stderr(&cancel));
    assert_eq!(json(&bc.join("status.json"))["state"], "stopped");
    assert!(!d.path().join("reports/n").exists(), "no report for a cancelled sweep");
}

extern "C" {
    #[link_name = "kill"]
    fn libc_kill(pid: i32, sig: i32) -> i32;
}

/// Steps of [`bc_spec`]'s behavioral cloning that train for about `secs` seconds on one thread
/// of this machine, and never fewer than `least`. The tests that stop a job mid-run need it
/// still running when they act, and the CPUs this runs on differ fourfold on this model
/// (15,000 steps took 90 s on one, 23 s on a Zen 5), so the rate is timed once per test binary
/// on a local run of 2,000 steps.
fn bc_steps_lasting(secs: f64, least: u64) -> u64 {
    static STEPS_PER_S: std::sync::OnceLock<f64> = std::sync::OnceLock::new();
    let rate = *STEPS_PER_S.get_or_init(|| {
        let d = tempfile::tempdir().unwrap();
        fs::write(d.path().join("s.toml"), bc_spec("cal", "bc", 2000, "kind = \"local\"")).unwrap();
        ok(d.path(), &["sweep", "s.toml", "--no-tui", "--no-report", "--jobs", "1", "--threads", "1"]);
        let results = json(&run_named(&d.path().join("runs/cal"), "kind = \"bc\"").join("results.json"));
        let train_s = find_key(&results, "train_s").and_then(|v| v.as_f64()).expect("results.json gives train_s");
        2000.0 / train_s.max(1e-3)
    });
    ((secs * rate).ceil() as u64).max(least)
}

/// The first value under `key` anywhere in `v`.
fn find_key<'a>(v: &'a serde_json::Value, key: &str) -> Option<&'a serde_json::Value> {
    match v {
        serde_json::Value::Object(m) => m.get(key).or_else(|| m.values().find_map(|x| find_key(x, key))),
        serde_json::Value::Array(a) => a.iter().find_map(|x| find_key(x, key)),
        _ => None,
    }
}

#[test]
fn a_job_at_its_time_limit_is_requeued_and_resumes_from_its_checkpoint() {
    // One minute of limit, the warning at most 10 s (plus Slurm's up to 60 s of slack) before
    // it, and about two minutes of training at 1 thread: the job must be warned, requeued and
    // resumed.
    let steps = bc_steps_lasting(120.0, 15000);
    let c = Cluster::up();
    let d = tempfile::tempdir().unwrap();
    let launcher = "kind = \"slurm\"\ncpus_per_task = 1\ntime = \"1\"\nsignal_s = 10\nrequeue = true";
    fs::write(d.path().join("s.toml"), bc_spec("t", "bc", steps, launcher)).unwrap();
    let o = c.run(d.path(), &["sweep", "s.toml", "--no-tui", "--no-report"]);
    let out = stdout(&o);
    assert!(o.status.success(), "{out}\n{}", stderr(&o));
    assert!(out.contains("requeued lab/bc/seed1"), "{out}");
    assert!(out.contains("done     lab/bc/seed1"), "{out}");
    let bc = run_named(&d.path().join("runs/t"), "kind = \"bc\"");
    let log = fs::read_to_string(bc.join("log.txt")).unwrap();
    assert!(log.contains("checkpointed at the time-limit warning; Slurm requeues job"), "{log}");
    assert!(log.contains("resuming from the last checkpoint"), "{log}");
    assert_eq!(json(&bc.join("job.json"))["ended"]["state"], "COMPLETED");
    // Every attempt's output is kept: the job's output is appended across requeues (a slow
    // machine may need more than one). Slurm's own "DUE TO JOB REQUEUE" line appears only when
    // the step is still alive to be told, so it is not asserted.
    let console = fs::read_to_string(bc.join("console.txt")).unwrap();
    assert!(console.matches("starting: bc").count() >= 2, "{console}");
}

#[test]
fn a_failed_jobs_dependents_are_reported_as_not_run() {
    let c = Cluster::up();
    let d = tempfile::tempdir().unwrap();
    ok(d.path(), &["dataset", "generate", "--preset", "lab", "--out", "data", "--trajectories", "2", "--test", "1"]);
    // A frame changed after the checksum: the predictor refuses the dataset and fails.
    let frame = fs::read_dir(d.path().join("data/train"))
        .unwrap()
        .flatten()
        .flat_map(|t| fs::read_dir(t.path()).unwrap().flatten())
        .map(|e| e.path())
        .find(|p| p.extension().is_some_and(|x| x == "png"))
        .unwrap();
    let mut img = image::open(&frame).unwrap().to_rgb8();
    img.get_pixel_mut(3, 3).0[0] ^= 1;
    img.save(&frame).unwrap();
    let spec = r#"name = "f"
[launcher]
kind = "slurm"
cpus_per_task = 1
[datasets.lab]
path = "data"
[variants.det-linear]
kind = "critic"
predictor = { state = "linear", stochastic = false }
predictor_train = { steps = 4, batch = 4, seq_len = 3, eval_every = 4, eval_batches = 1 }
train = { steps = 4, batch = 4, eval_every = 4, eval_batches = 1 }
"#;
    fs::write(d.path().join("s.toml"), spec).unwrap();
    let o = c.run(d.path(), &["sweep", "s.toml", "--no-tui"]);
    let out = stdout(&o);
    assert_eq!(o.status.code(), Some(1), "{out}\n{}", stderr(&o));
    assert!(out.contains("failed   lab/predictor-det-linear/seed1"), "{out}");
    assert!(out.contains("no longer match its checksum"), "{out}");
    assert!(
        out.contains("blocked  lab/det-linear/seed1: its dependency lab/predictor-det-linear/seed1 failed"),
        "{out}"
    );
    assert!(out.contains("1 failed, 1 blocked by a failed dependency"), "{out}");
    let critic = run_named(&d.path().join("runs/f"), "kind = \"critic\"");
    assert!(!critic.join("status.json").exists(), "the critic never ran");
    let job = json(&critic.join("job.json"));
    assert_eq!(job["ended"]["reason"], "DependencyNeverSatisfied", "{job}");
}

#[test]
fn no_name_path_or_setting_of_the_spec_reaches_a_shell() {
    let c = Cluster::up();
    let d = tempfile::tempdir().unwrap();
    let launcher = "kind = \"slurm\"\ncpus_per_task = 1\nextra_args = [\"--comment=$(touch pwned-arg)\"]";
    let spec = bc_spec("q", "\"x$(touch pwned-name)`touch pwned-tick`\"", 10, launcher);
    fs::write(d.path().join("s.toml"), spec).unwrap();
    let runs = "it's a \"quoted\" dir; $(touch pwned-path) 100%";
    let o = c.run(d.path(), &["sweep", "s.toml", "--no-tui", "--runs", runs]);
    let out = stdout(&o);
    assert!(o.status.success(), "{out}\n{}", stderr(&o));
    assert!(out.contains("done     lab/x$(touch pwned-name)`touch pwned-tick`/seed1"), "{out}");
    let root = d.path().join(runs).join("q");
    let bc = run_named(&root, "kind = \"bc\"");
    assert_eq!(json(&bc.join("status.json"))["state"], "done");
    assert!(bc.join("console.txt").exists(), "the job's output went to its run folder");
    // Nothing named pwned* anywhere: not here, not in the runs, not where the job ran.
    let mut dirs = vec![d.path().to_path_buf(), std::env::temp_dir()];
    let mut seen = 0;
    while let Some(dir) = dirs.pop() {
        for e in fs::read_dir(&dir).into_iter().flatten().flatten() {
            let name = e.file_name().to_string_lossy().into_owned();
            assert!(!name.starts_with("pwned"), "{} was created", e.path().display());
            if e.path().starts_with(d.path()) && e.file_type().map(|t| t.is_dir()).unwrap_or(false) {
                dirs.push(e.path());
            }
            seen += 1;
        }
    }
    assert!(seen > 10);
    // Any login node reads the job state from the folder.
    let w = stdout(&c.run(d.path(), &["watch", root.to_str().unwrap(), "--no-tui"]));
    assert!(w.contains("Slurm job") && w.contains("(ended COMPLETED)"), "{w}");
}

#[test]
fn launcher_flags_of_the_other_launcher_are_refused() {
    let d = tempfile::tempdir().unwrap();
    fs::write(d.path().join("s.toml"), bc_spec("x", "bc", 10, "kind = \"slurm\"")).unwrap();
    let e = stderr(&run(d.path(), &["sweep", "s.toml", "--jobs", "2"]));
    assert!(e.contains("--jobs and --threads are for the local launcher"), "{e}");
    let e = stderr(&run(d.path(), &["sweep", "s.toml", "--launcher", "local", "--no-wait"]));
    assert!(e.contains("--no-wait and --cancel are for the slurm launcher"), "{e}");
    fs::write(d.path().join("b.toml"), bc_spec("x", "bc", 10, "kind = \"slurm\"\ntime = \"1:00\"")).unwrap();
    let e = stderr(&run(d.path(), &["sweep", "b.toml", "--dry-run"]));
    assert!(e.contains("b.toml:5:1: the time-limit warning (300 s"), "{e}");
}
