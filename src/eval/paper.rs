//! The paper's reported values (its Tables 1-4, appendix versions with the handcrafted critic),
//! shown beside fisx's by the report and the dashboard, and the comparison notes.

/// (lab, sim) SSIM of a predictor.
pub fn ssim(model: &str) -> (&'static str, &'static str) {
    match model {
        "det-linear" => ("0.7029 ± 0.0086", "0.8856 ± 0.0036"),
        "det-conv" => ("0.7211 ± 0.0082", "0.8983 ± 0.0037"),
        "stoch-linear" => ("0.7255 ± 0.0145", "0.9251 ± 0.0083"),
        "stoch-conv" => ("0.7436 ± 0.0153", "0.9220 ± 0.0091"),
        _ => ("-", "-"),
    }
}

/// Success rates per class and mean (lab: 3 targets; sim: 2 obstacles), as fractions; `None`
/// where the paper reports none. The sim table reports only linear-state future similarity
/// models ("Deterministic/Stochastic State").
pub fn success(preset: &str, model: &str) -> Vec<Option<f64>> {
    let pct = |v: &[u32]| v.iter().map(|p| Some(*p as f64 / 100.0)).collect();
    match (preset, model) {
        ("lab", "bc") => pct(&[50, 33, 28, 37]),
        ("lab", "forward-consistency") => pct(&[50, 39, 28, 39]),
        ("lab", "handcrafted") => pct(&[67, 61, 50, 59]),
        ("lab", "det-linear") => pct(&[67, 56, 56, 59]),
        ("lab", "det-conv") => pct(&[78, 78, 67, 74]),
        ("lab", "stoch-linear") => pct(&[94, 89, 89, 91]),
        ("lab", "stoch-conv") => pct(&[100, 89, 94, 94]),
        ("sim", "bc") => pct(&[41, 48, 44]),
        ("sim", "forward-consistency") => pct(&[37, 41, 39]),
        ("sim", "handcrafted") => pct(&[59, 52, 55]),
        ("sim", "det-linear") => pct(&[44, 37, 41]),
        ("sim", "stoch-linear") => pct(&[67, 59, 63]),
        ("sim", _) => vec![None; 3],
        _ => vec![None; 4],
    }
}

/// A paper success value as its table cell.
pub fn percent_cell(v: Option<f64>) -> String {
    match v {
        Some(p) => format!("{:.0}%", 100.0 * p),
        None => "not reported".into(),
    }
}

/// The paper's lab DTW (appendix table; FutureSim-Det/Stoch taken as the conv-state models).
pub fn dtw(model: &str) -> &'static str {
    match model {
        "bc" => "28.26",
        "forward-consistency" => "18.36",
        "handcrafted" => "9.97",
        "det-conv" => "11.22 (FutureSim-Det)",
        "stoch-conv" => "5.98 (FutureSim-Stoch)",
        _ => "not reported",
    }
}

/// A model's measured success mean beside the paper's, for the comparison notes.
pub struct SuccessComparison {
    pub model: String,
    pub dataset: String,
    pub successes: usize,
    pub trials: usize,
    /// The paper's mean success, a fraction.
    pub paper: f64,
}

/// One line per success mean whose paper value lies outside fisx's 95% interval.
pub fn comparison_notes(measured: &[SuccessComparison]) -> String {
    let mut notes = Vec::new();
    for m in measured {
        let (lo, hi) = crate::eval::metrics::wilson(m.successes, m.trials);
        if m.paper < lo || m.paper > hi {
            notes.push(format!(
                "- {} on `{}`: fisx measures {:.0}% where the paper reports {}; the paper's value is outside fisx's 95% interval.",
                m.model,
                m.dataset,
                100.0 * m.successes as f64 / m.trials as f64,
                percent_cell(Some(m.paper))
            ));
        }
    }
    if notes.is_empty() {
        notes.push("- No success mean with data disagrees with the paper beyond fisx's 95% interval.".into());
    }
    notes.push(
        "- Why fisx and the paper may differ: fisx's data comes from its own simulator (ray-cast rooms, a scripted expert), \
         not the paper's office robot and Gazebo; training budgets in a sweep may be far below the paper's 60,000 predictor \
         iterations; trial scenarios are fisx's held-out seeds."
            .into(),
    );
    notes.join("\n")
}
