//! `fisx run RUN_DIR` end to end: resume after a stop request, determinism, non-finite guard.

mod common;
#[path = "common/runs.rs"]
mod runs;
use common::*;
use std::fs;
use std::time::{Duration, Instant};

fn status(dir: &std::path::Path) -> serde_json::Value {
    serde_json::from_str(&fs::read_to_string(dir.join("status.json")).unwrap_or_else(|_| "null".into()))
        .unwrap_or_default()
}

/// The metric lines without their timing fields.
fn losses(dir: &std::path::Path) -> Vec<String> {
    fs::read_to_string(dir.join("metrics.jsonl"))
        .unwrap()
        .lines()
        .map(|l| {
            let mut v: serde_json::Value = serde_json::from_str(l).unwrap();
            v.as_object_mut().unwrap().retain(|k, _| k != "time_s" && k != "samples_per_s");
            v.to_string()
        })
        .collect()
}

#[test]
fn a_stopped_run_resumes_from_its_checkpoint() {
    let d = tempfile::tempdir().unwrap();
    runs::small_lab(&d.path().join("data"));
    let run_dir = d.path().join("run");
    runs::write_run(&run_dir, &runs::bc_config(&d.path().join("data"), 600, 1e-3));
    let mut child =
        fisx().arg("run").arg(&run_dir).arg("--threads").arg("1").stdout(std::process::Stdio::null()).spawn().unwrap();
    let t0 = Instant::now();
    while status(&run_dir)["step"].as_u64().unwrap_or(0) < 20 {
        assert!(t0.elapsed() < Duration::from_secs(60), "the run did not start");
        std::thread::sleep(Duration::from_millis(50));
    }
    unsafe { kill(child.id() as i32, 15) };
    let code = child.wait().unwrap();
    assert_eq!(code.code(), Some(3), "a stop request exits with 3");
    let st = status(&run_dir);
    assert_eq!(st["state"], "stopped");
    let stopped_at = st["step"].as_u64().unwrap();
    assert!(run_dir.join("checkpoints/last.safetensors").exists());
    // A config edited after the run started is refused: its checkpoint came from the old one.
    let original = fs::read_to_string(run_dir.join("config.toml")).unwrap();
    fs::write(run_dir.join("config.toml"), original.replace("steps = 600", "steps = 610")).unwrap();
    let o = run(d.path(), &["run", run_dir.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("started from other inputs: its config.toml changed"), "{}", stderr(&o));
    assert!(status(&run_dir)["message"].as_str().unwrap().contains("its config.toml changed"));
    // Restored, it resumes from the checkpoint's step.
    fs::write(run_dir.join("config.toml"), original).unwrap();
    let out = ok(d.path(), &["run", run_dir.to_str().unwrap()]);
    assert!(out.contains(&format!("at step {stopped_at}")), "{out}");
    assert_eq!(status(&run_dir)["state"], "done");
    // Each step is logged once: the rows past the checkpoint were dropped on resume.
    let steps: Vec<u64> = losses(&run_dir)
        .iter()
        .map(|l| serde_json::from_str::<serde_json::Value>(l).unwrap())
        .filter(|v| v["split"] == "train")
        .map(|v| v["step"].as_u64().unwrap())
        .collect();
    assert!(steps.windows(2).all(|w| w[0] < w[1]), "{steps:?}");
    assert_eq!(steps.last(), Some(&600), "{steps:?}");
    assert!(run_dir.join("results.json").exists() && run_dir.join("trials.jsonl").exists());
    // Running a finished run again does nothing.
    let again = ok(d.path(), &["run", run_dir.to_str().unwrap()]);
    assert!(again.contains("done already"), "{again}");
}

extern "C" {
    fn kill(pid: i32, sig: i32) -> i32;
}

#[test]
fn the_same_config_and_seed_give_the_same_numbers() {
    let d = tempfile::tempdir().unwrap();
    runs::small_lab(&d.path().join("data"));
    let cfg = runs::bc_config(&d.path().join("data"), 20, 1e-3);
    for name in ["a", "b"] {
        runs::write_run(&d.path().join(name), &cfg);
        ok(d.path(), &["run", name, "--threads", "2"]);
    }
    assert_eq!(losses(&d.path().join("a")), losses(&d.path().join("b")));
    let ra: serde_json::Value =
        serde_json::from_str(&fs::read_to_string(d.path().join("a/results.json")).unwrap()).unwrap();
    let rb: serde_json::Value =
        serde_json::from_str(&fs::read_to_string(d.path().join("b/results.json")).unwrap()).unwrap();
    assert_eq!(ra["closed_loop"]["success"], rb["closed_loop"]["success"]);
    assert_eq!(ra["closed_loop"]["dtw"], rb["closed_loop"]["dtw"]);
    // Each run records where it ran, since its numbers hold bit for bit only there.
    assert!(ra["machine"]["kernels"].as_str().is_some_and(|k| k.starts_with("kernels ")), "{ra}");
    assert!(ra["machine"]["cpu"].as_str().is_some_and(|c| !c.is_empty()), "{ra}");
    // And how much of the machine's time a hypervisor took meanwhile (Linux has the counters).
    assert!(ra["stolen_share"].as_f64().is_some_and(|s| (0.0..=1.0).contains(&s)), "{ra}");
}

#[test]
fn a_non_finite_loss_fails_the_run_naming_step_and_term() {
    let d = tempfile::tempdir().unwrap();
    runs::small_lab(&d.path().join("data"));
    runs::write_run(&d.path().join("r"), &runs::bc_config(&d.path().join("data"), 200, 1e30));
    let o = run(d.path(), &["run", "r"]);
    assert_eq!(o.status.code(), Some(1));
    let st = status(&d.path().join("r"));
    assert_eq!(st["state"], "failed");
    let msg = st["message"].as_str().unwrap();
    assert!(msg.starts_with("step ") && msg.contains("loss term `") && msg.contains("is not finite"), "{msg}");
}
