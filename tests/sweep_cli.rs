//! `fisx sweep` end to end: strict spec errors, the plan, interrupt and resume, the lock.

mod common;
use common::*;
use std::fs;
use std::path::Path;
use std::time::{Duration, Instant};

fn write(dir: &Path, name: &str, text: &str) {
    fs::write(dir.join(name), text).unwrap();
}

const BASE: &str = r#"name = "t"
seeds = [1]
[datasets.lab]
preset = "lab"
trajectories = 2
test = 1
"#;

#[test]
fn spec_errors_name_file_line_column_and_suggest() {
    let d = tempfile::tempdir().unwrap();
    let cases = [
        (
            format!("{BASE}[variants.bc]\nkind = \"bc\"\ntrain = {{ stepz = 3 }}\n"),
            "s.toml:9:11: unknown key `stepz` in [variants.bc.train]; did you mean `steps`?",
        ),
        (format!("seed = [1]\n{BASE}"), "s.toml:1:1: unknown key `seed` at the top level; did you mean `seeds`?"),
        (format!("{BASE}[variants.bc]\nkind = \"bcc\"\n"), "s.toml:8:1: unknown kind `bcc`; did you mean `bc`?"),
        (
            format!("{BASE}[variants.bc]\nkind = \"bc\"\ntrain = {{ steps = \"many\" }}\n"),
            "s.toml:9:11: bad value for `steps`",
        ),
        (
            format!("{BASE}[variants.x]\nkind = \"critic\"\npredictor = {{ state = \"conv\", stochastik = true }}\n"),
            "unknown key `stochastik` in [variants.x.predictor]; did you mean `stochastic`?",
        ),
        (
            format!("{BASE}[variants.bc]\nkind = \"bc\"\n[variants.bc.eval]\ntrials = 3\n"),
            "s.toml:10:1: unknown key `trials` in [variants.bc.eval]; did you mean `trials_per_class`?",
        ),
        (
            format!("{BASE}[variants.t]\nkind = \"critic\"\npredictor = {{ arch = \"simulator\", nf = 8 }}\n"),
            "s.toml:9:35: the simulator predictor takes no other keys",
        ),
        (
            format!("{BASE}[variants.t]\nkind = \"predictor\"\npredictor = {{ arch = \"simulator\" }}\n"),
            "the simulator renders true futures and is not trained: use it in a critic variant",
        ),
        (
            format!("{BASE}[variants.c]\nkind = \"critic\"\ntrain = {{ critic_loss = \"centered-l1\" }}\n"),
            "s.toml:9:11: bad value for `critic_loss`: unknown variant `centered-l1`",
        ),
        (
            format!("{BASE}[variants.p]\nkind = \"predictor\"\npredictor_train = {{ steps = 3 }}\n"),
            "s.toml:9:21: a predictor variant trains with its `train` table",
        ),
        (format!("{BASE}expert = \"robot\"\n[variants.bc]\nkind = \"bc\"\n"), "s.toml:7:1: `expert` must be \"human\""),
        (
            format!("{BASE}distractor = \"yes\"\n[variants.bc]\nkind = \"bc\"\n"),
            "s.toml:7:1: `distractor` must be true or false",
        ),
    ];
    for (text, want) in cases {
        write(d.path(), "s.toml", &text);
        let o = run(d.path(), &["sweep", "s.toml", "--no-tui"]);
        assert!(!o.status.success());
        assert!(stderr(&o).contains(want), "expected `{want}` in:\n{}", stderr(&o));
        assert!(!d.path().join("runs").exists(), "a bad spec wrote runs/");
    }
}

#[test]
fn dry_run_prints_the_plan_and_shares_stages() {
    let d = tempfile::tempdir().unwrap();
    let spec = format!(
        "{BASE}[variants.a]\nkind = \"critic\"\npredictor = {{ state = \"conv\", stochastic = false }}\n\
         [variants.b]\nkind = \"critic\"\npredictor = {{ state = \"conv\", stochastic = false }}\ntrain = {{ steps = 5 }}\n"
    );
    write(d.path(), "s.toml", &spec);
    let out = ok(d.path(), &["sweep", "s.toml", "--dry-run"]);
    // One dataset, one predictor shared by both critics, two critics.
    assert!(out.contains("4 runs"), "{out}");
    assert_eq!(out.matches(" predictor ").count(), 1, "{out}");
    assert!(out.contains("estimated time"), "{out}");
    assert!(!d.path().join("runs").exists(), "--dry-run writes nothing");
}

#[test]
fn seeds_and_name_from_the_command_line_extend_a_spec_and_share_its_runs() {
    let d = tempfile::tempdir().unwrap();
    write(d.path(), "s.toml", &format!("{BASE}[variants.a]\nkind = \"bc\"\n"));
    let one = ok(d.path(), &["sweep", "s.toml", "--dry-run"]);
    let three = ok(d.path(), &["sweep", "s.toml", "--dry-run", "--seeds", "1,2,3", "--name", "more"]);
    assert!(three.contains("runs/more") && three.contains("4 runs"), "{three}");
    assert!(three.contains("lab/a/seed2") && three.contains("lab/a/seed3"), "{three}");
    // The seed-1 run is the same run (same id) whichever sweep plans it.
    let id = |out: &str| {
        out.lines().find(|l| l.contains("lab/a/seed1")).map(|l| l.split_whitespace().next().unwrap().to_string())
    };
    assert_eq!(id(&one), id(&three));
    let e = stderr(&run(d.path(), &["sweep", "s.toml", "--dry-run", "--name", "a/b"]));
    assert!(e.contains("--name `a/b` must be letters, digits"), "{e}");
}

const SMALL: &str = r#"name = "small"
seeds = [1]
[datasets.lab]
preset = "lab"
trajectories = 2
test = 1
[defaults.train]
batch = 4
log_every = 2
eval_every = 20
eval_batches = 1
checkpoint_every = 5
[defaults.eval]
ssim_pairs = 4
trials_per_class = 1
classes = ["cone"]
dtw_placements = 1
distractor_placements = 0
candidates = { count = 4 }
[variants.bc]
kind = "bc"
train = { steps = 4 }
[variants.handcrafted]
kind = "handcrafted"
train = { steps = 1500, candidates = 4 }
"#;

fn status_of(dir: &Path) -> serde_json::Value {
    serde_json::from_str(&fs::read_to_string(dir.join("status.json")).unwrap_or_else(|_| "null".into())).unwrap()
}

#[test]
fn interrupted_sweeps_resume_without_retraining() {
    let d = tempfile::tempdir().unwrap();
    write(d.path(), "s.toml", SMALL);
    let mut child = fisx()
        .current_dir(d.path())
        .args(["sweep", "s.toml", "--no-tui", "--no-report"])
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    // Wait until bc is done and the long handcrafted run has checkpointed.
    let root = d.path().join("runs/small");
    let t0 = Instant::now();
    let (mut bc, mut hc) = (None, None);
    loop {
        assert!(t0.elapsed() < Duration::from_secs(120), "the sweep did not get going");
        std::thread::sleep(Duration::from_millis(100));
        for e in fs::read_dir(&root).into_iter().flatten().flatten() {
            let cfg = fs::read_to_string(e.path().join("config.toml")).unwrap_or_default();
            if cfg.contains("kind = \"bc\"") {
                bc = Some(e.path());
            }
            if cfg.contains("kind = \"handcrafted\"") {
                hc = Some(e.path());
            }
        }
        let (Some(b), Some(h)) = (&bc, &hc) else { continue };
        if status_of(b)["state"] == "done" && status_of(h)["step"].as_u64().unwrap_or(0) >= 10 {
            break;
        }
    }
    let (bc, hc) = (bc.unwrap(), hc.unwrap());
    unsafe { libc_kill(child.id()) };
    let code = child.wait().unwrap();
    assert!(!code.success(), "an interrupted sweep exits non-zero");
    assert_eq!(status_of(&hc)["state"], "stopped");
    let bc_metrics = fs::read_to_string(bc.join("metrics.jsonl")).unwrap();
    let bc_status = fs::read_to_string(bc.join("status.json")).unwrap();
    // Run the same spec again: the stopped run resumes where it stopped.
    let stopped_at = status_of(&hc)["step"].as_u64().unwrap();
    let o = fisx().current_dir(d.path()).args(["sweep", "s.toml", "--no-tui", "--no-report"]).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stdout));
    // The dataset and bc were done before; only the stopped run ran again.
    assert!(stdout(&o).contains("1 run(s) done now, 2 done before"), "{}", stdout(&o));
    assert_eq!(fs::read_to_string(bc.join("metrics.jsonl")).unwrap(), bc_metrics, "the finished run was retrained");
    assert_eq!(fs::read_to_string(bc.join("status.json")).unwrap(), bc_status);
    let log = fs::read_to_string(hc.join("log.txt")).unwrap();
    assert!(log.contains(&format!("at step {stopped_at}")), "{log}");
    assert_eq!(status_of(&hc)["state"], "done");
}

/// SIGINT to a process (what Ctrl-C sends).
unsafe fn libc_kill(pid: u32) {
    extern "C" {
        fn kill(pid: i32, sig: i32) -> i32;
    }
    unsafe {
        kill(pid as i32, 2);
    }
}

#[test]
fn a_second_sweep_on_the_same_runs_folder_is_refused() {
    let d = tempfile::tempdir().unwrap();
    write(d.path(), "s.toml", SMALL);
    let root = d.path().join("runs/small");
    fs::create_dir_all(&root).unwrap();
    // A live process holds the lock (as a lock records it: pid, start time, boot).
    let mut holder = std::process::Command::new("sleep").arg("30").spawn().unwrap();
    let owner = fisx::process::ProcessId::of(holder.id()).unwrap();
    fs::write(root.join(".sweep.lock"), owner.to_line()).unwrap();
    let o = run(d.path(), &["sweep", "s.toml", "--no-tui"]);
    holder.kill().unwrap();
    let _ = holder.wait();
    assert!(!o.status.success());
    assert!(
        stderr(&o).contains(&format!("another sweep (process {}) is running in runs/small", holder.id())),
        "{}",
        stderr(&o)
    );
    // A stale lock (its process gone) is taken over.
    write(d.path(), "s2.toml", &SMALL.replace("steps = 1500", "steps = 4"));
    let o = run(d.path(), &["sweep", "s2.toml", "--no-tui", "--no-report"]);
    assert!(o.status.success(), "{}\n{}", stdout(&o), stderr(&o));
}

#[test]
fn the_smoke_sweep_runs_every_model_and_writes_its_report() {
    let d = tempfile::tempdir().unwrap();
    let spec = Path::new(env!("CARGO_MANIFEST_DIR")).join("experiments/smoke.toml");
    let o = fisx().current_dir(d.path()).arg("sweep").arg(&spec).arg("--no-tui").output().unwrap();
    assert!(o.status.success(), "{}\n{}", stdout(&o), stderr(&o));
    assert!(stdout(&o).contains("26 run(s) done now, 0 done before, 0 stopped, 0 failed"), "{}", stdout(&o));
    let md = fs::read_to_string(d.path().join("reports/smoke/report.md")).unwrap();
    for label in [
        "Behavioral Cloning",
        "Forward Consistency",
        "Critic Learning-Hand",
        "Det. Linear State",
        "Det. Conv State",
        "Stoch. Linear State",
        "Stoch. Conv State",
        "Critic on true futures (control)",
    ] {
        let rows: Vec<&str> = md.lines().filter(|l| l.starts_with(&format!("| {label} |"))).collect();
        assert!(rows.len() >= 3, "{label}: {rows:?}");
        assert!(rows.iter().all(|r| !r.contains("no data")), "{label} has an empty cell: {rows:?}");
    }
}

#[test]
fn reference_policies_run_the_same_trials_and_get_their_own_report_rows() {
    let d = tempfile::tempdir().unwrap();
    let spec = format!(
        "{BASE}[defaults.eval]\ntrials_per_class = 2\nclasses = [\"cone\"]\ndtw_placements = 1\ndistractor_placements = 0\n\
         [variants.straight]\nkind = \"reference\"\npolicy = \"straight-ahead\"\n\
         [variants.random]\nkind = \"reference\"\npolicy = \"random-candidate\"\n\
         [variants.privileged]\nkind = \"reference\"\npolicy = \"privileged-heading\"\n"
    );
    write(d.path(), "s.toml", &spec);
    let out = ok(d.path(), &["sweep", "s.toml", "--no-tui"]);
    assert!(out.contains("4 run(s) done now"), "{out}");
    let md = fs::read_to_string(d.path().join("reports/t/report.md")).unwrap();
    for label in ["Straight ahead (floor)", "Random candidate (floor)", "Privileged heading (ceiling)"] {
        let row =
            md.lines().find(|l| l.starts_with(&format!("| {label} |"))).unwrap_or_else(|| panic!("{label}:\n{md}"));
        assert!(row.contains("(2 trials)") || row.contains("/2)"), "{row}");
    }
    // Every trial was one of the held-out scenarios every model meets.
    let seeds = |policy: &str| -> Vec<u64> {
        let root = d.path().join("runs/t");
        let dir = fs::read_dir(&root)
            .unwrap()
            .flatten()
            .map(|e| e.path())
            .find(|p| {
                fs::read_to_string(p.join("config.toml"))
                    .unwrap_or_default()
                    .contains(&format!("policy = \"{policy}\""))
            })
            .unwrap();
        fs::read_to_string(dir.join("trials.jsonl"))
            .unwrap()
            .lines()
            .map(|l| serde_json::from_str::<serde_json::Value>(l).unwrap()["scenario_seed"].as_u64().unwrap())
            .collect()
    };
    assert_eq!(seeds("straight-ahead"), seeds("privileged-heading"));
    assert_eq!(seeds("straight-ahead"), seeds("random-candidate"));
    // A reference variant names its policy; a typo is caught with a suggestion.
    write(d.path(), "bad.toml", &format!("{BASE}[variants.r]\nkind = \"reference\"\npolicy = \"privileged\"\n"));
    let o = run(d.path(), &["sweep", "bad.toml", "--dry-run"]);
    assert!(
        stderr(&o).contains("unknown reference policy `privileged`; did you mean `privileged-heading`?"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn rendered_turns_join_a_predictors_training_and_the_report_names_them() {
    let d = tempfile::tempdir().unwrap();
    let spec = format!(
        "{BASE}[defaults.predictor_train]\nsteps = 4\nbatch = 4\nlog_every = 2\neval_every = 4\neval_batches = 1\n\
         checkpoint_every = 4\ncache_states = 24\n\
         [defaults.eval]\nssim_pairs = 8\ncounterfactual_states = 4\n\
         [variants.p]\nkind = \"predictor\"\npredictor = {{ state = \"conv\", stochastic = false }}\n\
         train = {{ counterfactual_pairs = 3 }}\n"
    );
    write(d.path(), "s.toml", &spec);
    let out = ok(d.path(), &["sweep", "s.toml", "--no-tui"]);
    assert!(out.contains("2 run(s) done now"), "{out}");
    let root = d.path().join("runs/t");
    let run = fs::read_dir(&root)
        .unwrap()
        .flatten()
        .map(|e| e.path())
        .find(|p| fs::read_to_string(p.join("config.toml")).unwrap_or_default().contains("kind = \"predictor\""))
        .unwrap();
    let log = fs::read_to_string(run.join("log.txt")).unwrap();
    assert!(
        log.contains("24 counterfactual pairs rendered") && log.contains("3 of them join each training batch"),
        "{log}"
    );
    let metrics = fs::read_to_string(run.join("metrics.jsonl")).unwrap();
    let rows: Vec<serde_json::Value> = metrics.lines().map(|l| serde_json::from_str(l).unwrap()).collect();
    // Training rows carry the extension's term; held-out rows stay the paper's loss.
    assert!(rows.iter().filter(|r| r["split"] == "train").all(|r| r["counterfactual_recon"].as_f64().is_some()));
    assert!(rows.iter().filter(|r| r["split"] == "test").all(|r| r.get("counterfactual_recon").is_none()));
    let md = fs::read_to_string(d.path().join("reports/t/report.md")).unwrap();
    assert!(md.contains("3 rendered turns of +-30 degrees per batch from 24 states (counterfactual_pairs)"), "{md}");
}
