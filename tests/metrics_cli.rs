//! `fisx metrics` against golden values computed by scikit-image 0.26 and fastdtw 0.3 for the
//! images and paths these tests build (the generating script is in the test's comments).
//!
//! ```python
//! # img(kind, w, h): channel c of pixel (x, y) is (7x + 3y + 40c [+ 3((xy + 13c) % 23) for kind 1]) % 256
//! ssim(a, b, data_range=1.0, channel_axis=2, gaussian_weights=True, sigma=1.5, use_sample_covariance=False)  # wang
//! ssim(a, b, data_range=1.0, channel_axis=2)                                                                # skimage
//! ssim(a, b, data_range=2.0, channel_axis=2)        # svg: what old compare_ssim assumed for float images
//! fastdtw.dtw(p, q, dist=scipy.spatial.distance.euclidean)[0]
//! ```

mod common;
use common::*;
use std::path::Path;

fn img(kind: u32, w: u32, h: u32, path: &Path) {
    let im = image::RgbImage::from_fn(w, h, |x, y| {
        let px = |c: u32| -> u8 {
            let mut v = x * 7 + y * 3 + c * 40;
            if kind == 1 {
                v += ((x * y + 13 * c) % 23) * 3;
            }
            (v % 256) as u8
        };
        image::Rgb([px(0), px(1), px(2)])
    });
    im.save(path).unwrap();
}

fn value(out: &str) -> f64 {
    out.trim().parse().unwrap_or_else(|_| panic!("not a number: {out}"))
}

#[test]
fn ssim_matches_scikit_image() {
    let d = tempfile::tempdir().unwrap();
    for (w, h, wang, sk, svg) in [
        (64, 64, 0.2342769812027088, 0.2919557746112089, 0.33746895403886107),
        (40, 24, 0.22094160841618105, 0.3002972066558622, 0.3465054798413729),
    ] {
        let (a, b) = (d.path().join(format!("a{w}.png")), d.path().join(format!("b{w}.png")));
        img(0, w, h, &a);
        img(1, w, h, &b);
        let (a, b) = (a.to_str().unwrap(), b.to_str().unwrap());
        let got = value(&ok(d.path(), &["metrics", "ssim", a, b]));
        assert!((got - wang).abs() < 1e-6, "wang {w}x{h}: {got} vs {wang}");
        let got = value(&ok(d.path(), &["metrics", "ssim", a, b, "--convention", "skimage"]));
        assert!((got - sk).abs() < 1e-6, "skimage {w}x{h}: {got} vs {sk}");
        let got = value(&ok(d.path(), &["metrics", "ssim", a, b, "--convention", "skimage", "--data-range", "2"]));
        assert!((got - svg).abs() < 1e-6, "svg {w}x{h}: {got} vs {svg}");
        // At least 8 decimals are printed.
        let out = ok(d.path(), &["metrics", "ssim", a, a]);
        assert_eq!(out.trim(), "1.0000000000");
    }
}

#[test]
fn dtw_matches_fastdtw_exact() {
    let d = tempfile::tempdir().unwrap();
    std::fs::write(d.path().join("p.csv"), "x,y\n0,0\n0.5,0.1\n1.0,0.4\n1.5,0.2\n2.2,0.9\n").unwrap();
    std::fs::write(
        d.path().join("q.csv"),
        "t,x,y\n0,0.1,0\n1,0.3,0.3\n2,0.9,0.2\n3,1.1,0.6\n4,1.7,0.1\n5,2.0,0.8\n6,2.4,1.0\n",
    )
    .unwrap();
    let got = value(&ok(d.path(), &["metrics", "dtw", "p.csv", "q.csv"]));
    assert!((got - 1.5008767012245137).abs() < 1e-6, "{got}");
}

#[test]
fn clear_errors_for_bad_inputs() {
    let d = tempfile::tempdir().unwrap();
    img(0, 64, 64, &d.path().join("a.png"));
    img(0, 40, 24, &d.path().join("b.png"));
    let o = run(d.path(), &["metrics", "ssim", "a.png", "b.png"]);
    assert!(!o.status.success());
    assert!(stderr(&o).contains("a.png is 64x64 but b.png is 40x24"), "{}", stderr(&o));
    let o = run(d.path(), &["metrics", "ssim", "a.png", "missing.png"]);
    assert!(stderr(&o).contains("cannot read image missing.png"), "{}", stderr(&o));
    std::fs::write(d.path().join("bad.csv"), "x,y\n0,0\n1,abc\n").unwrap();
    let o = run(d.path(), &["metrics", "dtw", "bad.csv", "bad.csv"]);
    assert!(stderr(&o).contains("bad.csv:3: y `abc` is not a finite number"), "{}", stderr(&o));
    std::fs::write(d.path().join("nohdr.csv"), "1,2\n").unwrap();
    let o = run(d.path(), &["metrics", "dtw", "nohdr.csv", "bad.csv"]);
    assert!(stderr(&o).contains("nohdr.csv:1: expected a header naming columns `x` and `y`"), "{}", stderr(&o));
}
