//! `fisx bench` end to end: it times the networks the spec's keys build, says how much of the
//! time the hypervisor took, and refuses the combinations a spec would refuse, naming the flag.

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
    // The decision's products at the machine's 1024^3 product rate: the least time they take.
    let (gflop, rate, floor) =
        (line["gflop"].as_f64(), line["matmul_gflops"].as_f64(), line["products_at_matmul_rate_ms"].as_f64());
    let (gflop, rate, floor) = (gflop.unwrap(), rate.unwrap(), floor.unwrap());
    assert!(gflop > 1.0 && rate > 0.0, "{line}");
    assert!((floor - gflop / rate * 1e3).abs() < 1e-6 * floor, "floor {floor} ms for {gflop} GFLOP at {rate} GFLOP/s");
    // The hypervisor's share of the time, a fraction, or null when too little ran to tell.
    let stolen = line.get("stolen_share").expect("the JSON line has stolen_share");
    assert!(stolen.is_null() || stolen.as_f64().is_some_and(|s| (0.0..=1.0).contains(&s)), "stolen_share {stolen}");
    let text = ok(dir.path(), &["bench", "--decision", "--model", "det-conv", "--iters", "2"]);
    assert!(text.contains("stolen"), "the text line names the stolen time: {text}");
    assert!(text.contains("at this machine's 1024^3 product rate"), "the text line gives the products' floor: {text}");
    for (model, flag) in [("det-conv", "--mix-kernel"), ("det-linear", "--fuse-kernel"), ("paper-arch", "--mix-kernel")]
    {
        let o = run(dir.path(), &["bench", "--decision", "--model", model, flag, "3", "--iters", "1"]);
        assert!(!o.status.success(), "{model} {flag} 3 ran");
        assert!(stderr(&o).contains(flag), "{model} {flag}: {}", stderr(&o));
    }
}

/// `--ops` names each layer's kernel set and how its forward product runs: straight from the
/// input (the direct kernels, where the CPU has AVX2 and the rows fill vectors; by output phase
/// for the transposed convolutions) or through im2col and gemm, the linear state's layers too,
/// and how its input and weight gradients run: from the phases where the inputs lie, or
/// through im2col.
#[test]
fn ops_names_the_kernels_and_the_forward_path_of_each_layer() {
    let dir = tempfile::tempdir().unwrap();
    let out = ok(dir.path(), &["bench", "--ops", "--batch", "2", "--iters", "1", "--json"]);
    let lines: Vec<serde_json::Value> = out.lines().filter_map(|l| serde_json::from_str(l).ok()).collect();
    let layer = |prefix: &str| {
        lines
            .iter()
            .find(|l| l["layer"].as_str().is_some_and(|n| n.starts_with(prefix)))
            .unwrap_or_else(|| panic!("no {prefix} line in {out}"))
    };
    let (e1, d1) = (layer("enc.e1"), layer("dec.d1"));
    let (want_e1, want_d1) = match e1["kernels"].as_str().unwrap() {
        "avx512" => ("direct, 16 lanes", "direct by phase, 16 lanes"),
        "avx2" => ("direct, 8 lanes", "direct by phase, 8 lanes"),
        _ => ("im2col + gemm", "im2col + gemm"),
    };
    assert_eq!(e1["forward_path"], want_e1, "{e1}");
    // d1's output phases have rows of 32: whole vectors at either width.
    assert_eq!(d1["forward_path"], want_d1, "{d1}");
    // e3's output rows are 8 long: 16 lanes over pairs of rows with AVX-512, else 8 lanes.
    let want_e3 = match e1["kernels"].as_str().unwrap() {
        "avx512" => "direct, 16 lanes over pairs of rows",
        "avx2" => "direct, 8 lanes",
        _ => "im2col + gemm",
    };
    assert_eq!(layer("enc.e3")["forward_path"], want_e3);
    // The encoder head's weight gradient (32 channels, rows of 8) is summed from the phases
    // wherever there are vector kernels; lin.g's (rows of one) never is.
    let want_head_dw = if e1["kernels"] == "portable" { "im2col + product" } else { "direct" };
    assert_eq!(layer("enc.head")["weight_grad_path"], want_head_dw);
    assert_eq!(layer("lin.g")["weight_grad_path"], "im2col + product");
    // e2's weight gradient (32 rows, rows of 16, a chunk of 256 pixels or more) reads its
    // rows where they lie; so does d2's, whose input gradient is the direct product, and d3's
    // (96 channels, chunks under 256 pixels) is summed from dZ's phases.
    let vector = e1["kernels"] != "portable";
    let (d2, d3) = (layer("dec.d2"), layer("dec.d3"));
    let want = |v: &'static str| if vector { v } else { "im2col + product" };
    assert_eq!(layer("enc.e2")["weight_grad_path"], want("product over windows"));
    assert_eq!(d2["weight_grad_path"], want("product over windows"), "{d2}");
    assert_eq!(d3["weight_grad_path"], want("direct"), "{d3}");
    let want_d2_dx = match e1["kernels"].as_str().unwrap() {
        "avx512" => "direct, 16 lanes",
        "avx2" => "direct, 8 lanes",
        _ => "im2col + product",
    };
    assert_eq!(d2["input_grad_path"], want_d2_dx, "{d2}");
    assert_eq!(e1["input_grad_path"], "none", "the first layer's input is data: {e1}");
    // The linear state's 4x4 map to its vector: rows of one, so im2col and gemm on every CPU.
    assert_eq!(layer("lin.g")["forward_path"], "im2col + gemm");
    let text = ok(dir.path(), &["bench", "--ops", "--batch", "2", "--iters", "1"]);
    assert!(text.contains("(forward: "), "the text names the forward path: {text}");
}
