//! `fisx bench` end to end: it times the networks the spec's keys build, and refuses the
//! combinations a spec would refuse, naming the flag.

mod common;
use common::*;

#[test]
fn bench_times_the_main_jobs_wider_predictors_and_refuses_what_a_spec_refuses() {
    let dir = tempfile::tempdir().unwrap();
    let out = ok(
        dir.path(),
        &["bench", "--decision", "--model", "det-linear", "--mix-kernel", "3", "--iters", "1", "--json"],
    );
    let line: serde_json::Value = serde_json::from_str(out.lines().last().unwrap()).unwrap();
    assert_eq!(line["model"], "det-linear");
    assert_eq!(line["mix_kernel"], 3);
    assert_eq!(line["fuse_kernel"], 1);
    for (model, flag) in [("det-conv", "--mix-kernel"), ("det-linear", "--fuse-kernel"), ("paper-arch", "--mix-kernel")]
    {
        let o = run(dir.path(), &["bench", "--decision", "--model", model, flag, "3", "--iters", "1"]);
        assert!(!o.status.success(), "{model} {flag} 3 ran");
        assert!(stderr(&o).contains(flag), "{model} {flag}: {}", stderr(&o));
    }
}
