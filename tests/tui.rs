//! Dashboard snapshots (ratatui's TestBackend, insta) of each view at 80x24 and 120x40, built
//! from a fixture runs folder; and a tmux-driven test that starts the real TUI and reads the
//! screen.

mod common;
use crossterm::event::{KeyCode, KeyEvent, KeyModifiers};
use fisx::eval::EvalConfig;
use fisx::models::TrunkConfig;
use fisx::rundir::config::TrunkRun;
use fisx::rundir::{JobEnd, JobRecord, KindConfig, RunConfig, RunState, Status};
use fisx::sim::Preset;
use fisx::sweep::slurm::QueueEntry;
use fisx::train::TrainConfig;
use fisx::tui::{view, App};
use ratatui::backend::TestBackend;
use ratatui::Terminal;
use std::path::Path;

fn fixture(root: &Path) {
    let runs = [
        ("aaaaaaaaaaaa", "lab/bc/seed1", RunState::Done, 1500, 1500, Some(0.0342)),
        ("bbbbbbbbbbbb", "lab/handcrafted/seed1", RunState::Running, 600, 1200, Some(0.1873)),
        ("cccccccccccc", "sim/bc/seed1", RunState::Failed, 40, 1500, Some(f64::NAN)),
        ("dddddddddddd", "sim/handcrafted/seed1", RunState::Pending, 0, 1200, None),
    ];
    for (i, (id, name, state, step, total, loss)) in runs.iter().enumerate() {
        let dir = root.join(id);
        std::fs::create_dir_all(&dir).unwrap();
        let body = TrunkRun {
            dataset: "../data".into(),
            trunk: TrunkConfig::default(),
            train: TrainConfig::paper(Preset::Lab),
            eval: EvalConfig::paper(Preset::Lab),
        };
        let (model, spec) = if name.contains("handcrafted") {
            ("handcrafted", KindConfig::Handcrafted(body))
        } else {
            ("bc", KindConfig::Bc(body))
        };
        let cfg = RunConfig::new(name.to_string(), 1, &name[..3], model, spec);
        std::fs::write(dir.join("config.toml"), cfg.to_toml()).unwrap();
        if *state == RunState::Pending {
            continue;
        }
        let st = Status {
            state: *state,
            stage: if *state == RunState::Done { "done".into() } else { "train".into() },
            step: *step,
            total_steps: *total,
            last_loss: loss.filter(|l| l.is_finite()),
            eta_s: if *state == RunState::Running { Some(95.0) } else { None },
            started_s: 0.0,
            updated_s: 0.0,
            pid: 1,
            host: "fixture".into(),
            message: if *state == RunState::Failed {
                "step 40: loss term `loss` is not finite (NaN)".into()
            } else {
                String::new()
            },
            process: None,
        };
        std::fs::write(dir.join("status.json"), serde_json::to_string(&st).unwrap()).unwrap();
        let mut m = String::new();
        for s in (10..=*step).step_by(10) {
            let l = 1.0 / (1.0 + s as f64 / 50.0) + 0.01 * i as f64;
            m.push_str(&format!("{{\"step\":{s},\"split\":\"train\",\"loss\":{l}}}\n"));
            if s % 100 == 0 {
                m.push_str(&format!("{{\"step\":{s},\"split\":\"test\",\"loss\":{}}}\n", l * 1.1));
            }
        }
        std::fs::write(dir.join("metrics.jsonl"), m).unwrap();
        std::fs::write(dir.join("log.txt"), format!("[0] run {id} ({name}) starting\n[1] loading dataset\n")).unwrap();
    }
}

/// The screen as text, with the fixture's temporary folder written as RUNS (it differs per run).
fn render(app: &App, w: u16, h: u16) -> String {
    let mut t = Terminal::new(TestBackend::new(w, h)).unwrap();
    t.draw(|f| view::draw(f, app)).unwrap();
    format!("{}", t.backend()).replace(&app.root.display().to_string(), "RUNS")
}

fn key(app: &mut App, code: KeyCode) {
    app.on_key(KeyEvent::new(code, KeyModifiers::NONE));
}

/// The fixture as a Slurm sweep left it: the done run's job completed, the failed one's failed,
/// the running one's and the pending one's still in the queue.
fn cluster_fixture(root: &Path) -> Vec<(&'static str, QueueEntry)> {
    fixture(root);
    let end = |state: &str, reason: &str| JobEnd { state: state.into(), reason: reason.into(), seen_s: 0.0 };
    for (id, job, ended) in [
        ("aaaaaaaaaaaa", "101", Some(end("COMPLETED", "None"))),
        ("bbbbbbbbbbbb", "102", None),
        ("cccccccccccc", "103", Some(end("FAILED", "NonZeroExitCode"))),
        ("dddddddddddd", "104", None),
    ] {
        let mut r = JobRecord::new("slurm", job, vec![]);
        r.ended = ended;
        r.write(&root.join(id)).unwrap();
    }
    let q = |state: &str, reason: &str| QueueEntry { state: state.into(), reason: reason.into() };
    vec![("102", q("RUNNING", "None")), ("104", q("PENDING", "Dependency"))]
}

#[test]
fn snapshots_of_a_sweep_on_slurm() {
    let d = tempfile::tempdir().unwrap();
    let live = cluster_fixture(d.path());
    for (w, h) in [(80u16, 24u16), (120, 40)] {
        let mut app = App::new(d.path().to_path_buf(), "fisx sweep fixture".into(), true);
        app.cluster = true;
        // What squeue would say (the test has no cluster; tests/slurm.rs has real ones).
        app.jobs = live.iter().map(|(id, q)| (id.to_string(), q.clone())).collect();
        // The selection follows the running run (lab/handcrafted, the second).
        assert_eq!(app.selected, 1);
        insta::assert_snapshot!(format!("slurm_main_{w}x{h}"), render(&app, w, h));
        key(&mut app, KeyCode::Enter);
        insta::assert_snapshot!(format!("slurm_details_{w}x{h}"), render(&app, w, h));
        key(&mut app, KeyCode::Esc);
        key(&mut app, KeyCode::Char('q'));
        insta::assert_snapshot!(format!("slurm_quit_{w}x{h}"), render(&app, w, h));
    }
}

#[test]
fn snapshots_of_each_view() {
    let d = tempfile::tempdir().unwrap();
    fixture(d.path());
    for (w, h) in [(80u16, 24u16), (120, 40)] {
        let mut app = App::new(d.path().to_path_buf(), "fisx sweep fixture".into(), true);
        assert_eq!(app.selected, 1, "the selection follows the running run");
        app.push_event("started  lab/handcrafted/seed1 (bbbbbbbbbbbb)".into());
        insta::assert_snapshot!(format!("main_{w}x{h}"), render(&app, w, h));
        key(&mut app, KeyCode::Char('l'));
        insta::assert_snapshot!(format!("log_scale_{w}x{h}"), render(&app, w, h));
        key(&mut app, KeyCode::Enter);
        insta::assert_snapshot!(format!("details_{w}x{h}"), render(&app, w, h));
        key(&mut app, KeyCode::Esc);
        key(&mut app, KeyCode::Char('?'));
        insta::assert_snapshot!(format!("help_{w}x{h}"), render(&app, w, h));
        key(&mut app, KeyCode::Esc);
        key(&mut app, KeyCode::Char('q'));
        insta::assert_snapshot!(format!("quit_{w}x{h}"), render(&app, w, h));
        key(&mut app, KeyCode::Char('b'));
        assert_eq!(app.exit, Some(fisx::tui::Exit::Background));
    }
}

/// Results for the fixture's done run, as a run writes them.
fn fixture_results(root: &Path) {
    let rate = |k: u64, n: u64| serde_json::json!({"successes": k, "trials": n, "rate": k as f64 / n as f64, "ci95": [0.5, 0.9]});
    let res = serde_json::json!({"format_version": 2, "name": "lab/bc/seed1", "kind": "bc", "model": "bc", "preset": "lab", "params": 100,
        "closed_loop": {"success": rate(28, 30), "per_class": [], "outcomes": [["success", 28]], "dtw": {"mean": 12.5, "std": 1.0, "n": 4},
            "distractor_success": null, "distractor_dtw": null, "decision_ms_median": 21.5, "decision_ms_p90": 30.0},
        "train_s": 10.0, "eval_s": 2.0});
    std::fs::write(root.join("aaaaaaaaaaaa/results.json"), res.to_string()).unwrap();
}

#[test]
fn snapshots_of_the_management_views() {
    let d = tempfile::tempdir().unwrap();
    fixture(d.path());
    fixture_results(d.path());
    for (w, h) in [(80u16, 24u16), (120, 40)] {
        let mut app = App::new(d.path().to_path_buf(), "fisx sweep fixture".into(), true);
        // Up to the first run (the selection stops following the running one).
        key(&mut app, KeyCode::Up);
        key(&mut app, KeyCode::Char('r'));
        insta::assert_snapshot!(format!("results_{w}x{h}"), render(&app, w, h));
        key(&mut app, KeyCode::Esc);
        key(&mut app, KeyCode::Char('g'));
        key(&mut app, KeyCode::Char(' '));
        key(&mut app, KeyCode::Char(' '));
        insta::assert_snapshot!(format!("grouped_marked_{w}x{h}"), render(&app, w, h));
        key(&mut app, KeyCode::Char('c'));
        insta::assert_snapshot!(format!("compare_{w}x{h}"), render(&app, w, h));
        key(&mut app, KeyCode::Esc);
        key(&mut app, KeyCode::Char('o'));
        insta::assert_snapshot!(format!("log_{w}x{h}"), render(&app, w, h));
        key(&mut app, KeyCode::Esc);
        key(&mut app, KeyCode::Char('f'));
        key(&mut app, KeyCode::Char('f'));
        insta::assert_snapshot!(format!("filtered_{w}x{h}"), render(&app, w, h));
        key(&mut app, KeyCode::Char('X'));
        insta::assert_snapshot!(format!("restart_confirm_{w}x{h}"), render(&app, w, h));
        key(&mut app, KeyCode::Char('n'));
        assert!(app.confirm.is_none());
        // Back to all states, then a text: only the runs whose name or kind has it.
        for _ in 0..3 {
            key(&mut app, KeyCode::Char('f'));
        }
        for c in "/handcrafted".chars() {
            key(&mut app, KeyCode::Char(c));
        }
        key(&mut app, KeyCode::Enter);
        assert_eq!(app.visible.len(), 2);
        insta::assert_snapshot!(format!("text_filter_{w}x{h}"), render(&app, w, h));
        key(&mut app, KeyCode::Char('/'));
        key(&mut app, KeyCode::Esc);
        assert_eq!(app.visible.len(), 4);
    }
}

#[test]
fn the_compare_view_lists_only_the_config_keys_that_differ() {
    let d = tempfile::tempdir().unwrap();
    fixture(d.path());
    let mut app = App::new(d.path().to_path_buf(), "t".into(), true);
    // lab/bc/seed1 and sim/bc/seed1: the same kind, on another dataset.
    app.marked.insert("aaaaaaaaaaaa".into());
    app.marked.insert("cccccccccccc".into());
    key(&mut app, KeyCode::Char('c'));
    assert_eq!(app.view, fisx::tui::app::View::Compare);
    let keys: Vec<&str> = app.config_diff.iter().map(|(k, _)| k.as_str()).collect();
    assert_eq!(keys, ["dataset_name"], "{:?}", app.config_diff);
    assert_eq!(app.config_diff[0].1, ["\"lab\"", "\"sim\""]);
}

/// Rewrites a fixture run's status with another state (as the run itself would).
fn set_state(root: &Path, id: &str, state: RunState) {
    let path = root.join(id).join("status.json");
    let mut st: Status = match std::fs::read_to_string(&path) {
        Ok(text) => serde_json::from_str(&text).unwrap(),
        Err(_) => {
            serde_json::from_str(&std::fs::read_to_string(root.join("bbbbbbbbbbbb/status.json")).unwrap()).unwrap()
        }
    };
    st.state = state;
    std::fs::write(path, serde_json::to_string(&st).unwrap()).unwrap();
}

#[test]
fn the_selection_follows_the_running_run_until_the_user_moves_it() {
    let d = tempfile::tempdir().unwrap();
    fixture(d.path());
    let mut app = App::new(d.path().to_path_buf(), "fisx sweep fixture".into(), true);
    let selected = |app: &App| app.selected_run().unwrap().name.clone();
    assert_eq!(selected(&app), "lab/handcrafted/seed1");
    assert!(render(&app, 120, 40).contains("following the running run"));
    // It ends and the next one starts: the selection moves with the sweep, and the loss pane
    // shows the new run's curves.
    set_state(d.path(), "bbbbbbbbbbbb", RunState::Done);
    set_state(d.path(), "dddddddddddd", RunState::Running);
    app.refresh();
    assert_eq!(selected(&app), "sim/handcrafted/seed1");
    // The user moves: the selection stays where they put it.
    key(&mut app, KeyCode::Up);
    assert_eq!(selected(&app), "sim/bc/seed1");
    set_state(d.path(), "dddddddddddd", RunState::Done);
    set_state(d.path(), "bbbbbbbbbbbb", RunState::Running);
    app.refresh();
    assert_eq!(selected(&app), "sim/bc/seed1");
    assert!(!render(&app, 120, 40).contains("following the running run"));
    // `a` follows again.
    key(&mut app, KeyCode::Char('a'));
    assert_eq!(selected(&app), "lab/handcrafted/seed1");
}

#[test]
fn keys_move_the_selection_and_quit_when_watching() {
    let d = tempfile::tempdir().unwrap();
    fixture(d.path());
    let mut app = App::new(d.path().to_path_buf(), "watch".into(), false);
    assert_eq!(app.runs.len(), 4);
    for _ in 0..10 {
        key(&mut app, KeyCode::Down);
    }
    assert_eq!(app.selected, 3, "the selection stops at the last run");
    key(&mut app, KeyCode::Tab);
    assert_eq!(app.focus, fisx::tui::app::Pane::Chart);
    key(&mut app, KeyCode::Char('q'));
    assert_eq!(app.exit, Some(fisx::tui::Exit::Quit), "watching never asks to stop anything");
}

fn tmux(args: &[&str]) -> std::process::Output {
    std::process::Command::new("tmux").args(args).output().expect("tmux runs")
}

#[test]
fn tmux_drives_the_real_dashboard() {
    if std::process::Command::new("tmux").arg("-V").output().is_err() {
        panic!("tmux is needed for this test (.ci/run installs it)");
    }
    let d = tempfile::tempdir().unwrap();
    fixture(d.path());
    let session = format!("fisx-test-{}", std::process::id());
    let cmd = format!("{} watch {}", env!("CARGO_BIN_EXE_fisx"), d.path().display());
    assert!(tmux(&["new-session", "-d", "-s", &session, "-x", "100", "-y", "30", &cmd]).status.success());
    let screen = || String::from_utf8_lossy(&tmux(&["capture-pane", "-p", "-t", &session]).stdout).into_owned();
    let wait_for = |needle: &str| {
        let t0 = std::time::Instant::now();
        loop {
            let s = screen();
            if s.contains(needle) {
                return s;
            }
            assert!(t0.elapsed().as_secs() < 20, "`{needle}` never appeared:\n{s}");
            std::thread::sleep(std::time::Duration::from_millis(100));
        }
    };
    let s = wait_for("lab/handcrafted/seed1");
    assert!(s.contains("4 runs") && s.contains("running"), "{s}");
    tmux(&["send-keys", "-t", &session, "?"]);
    wait_for("this help");
    tmux(&["send-keys", "-t", &session, "Escape"]);
    tmux(&["resize-window", "-t", &session, "-x", "80", "-y", "24"]);
    tmux(&["send-keys", "-t", &session, "q"]);
    // The dashboard exits and restores the terminal: the session ends with the command.
    let t0 = std::time::Instant::now();
    while tmux(&["has-session", "-t", &session]).status.success() {
        assert!(t0.elapsed().as_secs() < 10, "the dashboard did not quit on q:\n{}", screen());
        std::thread::sleep(std::time::Duration::from_millis(100));
    }
}

#[test]
fn a_failed_run_retried_from_the_dashboard_finishes() {
    let d = tempfile::tempdir().unwrap();
    let fisx = env!("CARGO_BIN_EXE_fisx");
    let gen = std::process::Command::new(fisx)
        .current_dir(d.path())
        .args(["dataset", "generate", "--preset", "lab", "--out", "data", "--trajectories", "2", "--test", "1"])
        .output()
        .unwrap();
    assert!(gen.status.success());
    // One frame changed after the checksum: the run fails until the frame is put back.
    let frame = std::fs::read_dir(d.path().join("data/train"))
        .unwrap()
        .flatten()
        .flat_map(|t| std::fs::read_dir(t.path()).unwrap().flatten())
        .map(|e| e.path())
        .find(|p| p.extension().is_some_and(|x| x == "png"))
        .unwrap();
    let original = std::fs::read(&frame).unwrap();
    let mut img = image::open(&frame).unwrap().to_rgb8();
    img.get_pixel_mut(3, 3).0[0] ^= 1;
    img.save(&frame).unwrap();
    let spec =
        "name = \"retry\"\n[datasets.lab]\npath = \"data\"\n[defaults.train]\nsteps = 10\nbatch = 4\nlog_every = 5\n\
                eval_every = 10\neval_batches = 1\ncheckpoint_every = 5\n[defaults.trunk]\nnf = 8\n[defaults.eval]\n\
                trials_per_class = 1\nclasses = [\"cone\"]\ndtw_placements = 1\ndistractor_placements = 0\n\
                candidates = { count = 4 }\n[variants.bc]\nkind = \"bc\"\n";
    std::fs::write(d.path().join("s.toml"), spec).unwrap();
    let session = format!("fisx-retry-{}", std::process::id());
    let cmd = format!("cd {} && {fisx} sweep s.toml --threads 1", d.path().display());
    assert!(tmux(&["new-session", "-d", "-s", &session, "-x", "120", "-y", "40", &cmd]).status.success());
    let screen = || String::from_utf8_lossy(&tmux(&["capture-pane", "-p", "-t", &session]).stdout).into_owned();
    let wait_for = |what: &str, cond: &dyn Fn(&str) -> bool| {
        let t0 = std::time::Instant::now();
        loop {
            let s = screen();
            if cond(&s) {
                return s;
            }
            assert!(t0.elapsed().as_secs() < 60, "{what} never happened:\n{s}");
            std::thread::sleep(std::time::Duration::from_millis(100));
        }
    };
    // The plan first; Enter starts the sweep.
    let plan = wait_for("the plan", &|s| s.contains("Enter start the sweep"));
    assert!(plan.contains("lab/bc/seed1") && plan.contains("estimated time"), "{plan}");
    tmux(&["send-keys", "-t", &session, "Enter"]);
    let failed = wait_for("the failure", &|s| s.contains("failed") && s.contains("nothing left to run"));
    assert!(failed.contains("no longer match its checksum"), "{failed}");
    std::fs::write(&frame, original).unwrap();
    tmux(&["send-keys", "-t", &session, "t"]);
    let done = wait_for("the retried run to finish", &|s| s.contains("1 runs, 1 done"));
    assert!(done.contains("retrying lab/bc/seed1"), "{done}");
    // Idle again: q leaves at once, and the report was written when the sweep went idle.
    wait_for("idle", &|s| s.matches("nothing left to run").count() >= 2);
    tmux(&["send-keys", "-t", &session, "q"]);
    let t0 = std::time::Instant::now();
    while tmux(&["has-session", "-t", &session]).status.success() {
        assert!(t0.elapsed().as_secs() < 20, "the dashboard did not quit on q:\n{}", screen());
        std::thread::sleep(std::time::Duration::from_millis(100));
    }
    let run = std::fs::read_dir(d.path().join("runs/retry"))
        .unwrap()
        .flatten()
        .find(|e| e.path().join("config.toml").exists());
    let status = std::fs::read_to_string(run.unwrap().path().join("status.json")).unwrap();
    assert!(status.contains("\"done\""), "{status}");
    assert!(d.path().join("reports/retry/report.md").exists());
}

#[test]
fn the_readme_lists_every_key_of_the_dashboard() {
    let readme = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("README.md")).unwrap();
    for (key, what) in view::KEYS {
        assert!(readme.contains(&format!("| {what} |")), "the README's dashboard keys lack `{key}`: {what}");
    }
}
