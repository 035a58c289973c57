//! The paper's reported values (its Tables 1-4, appendix versions with the handcrafted critic),
//! shown beside fisx's, and the comparison notes.

use super::Table;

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

/// Success rates per class and mean (lab: 3 targets; sim: 2 obstacles). The sim table
/// reports only linear-state future similarity models ("Deterministic/Stochastic State").
pub fn success(preset: &str, model: &str) -> Vec<&'static str> {
    match (preset, model) {
        ("lab", "bc") => vec!["50%", "33%", "28%", "37%"],
        ("lab", "forward-consistency") => vec!["50%", "39%", "28%", "39%"],
        ("lab", "handcrafted") => vec!["67%", "61%", "50%", "59%"],
        ("lab", "det-linear") => vec!["67%", "56%", "56%", "59%"],
        ("lab", "det-conv") => vec!["78%", "78%", "67%", "74%"],
        ("lab", "stoch-linear") => vec!["94%", "89%", "89%", "91%"],
        ("lab", "stoch-conv") => vec!["100%", "89%", "94%", "94%"],
        ("sim", "bc") => vec!["41%", "48%", "44%"],
        ("sim", "forward-consistency") => vec!["37%", "41%", "39%"],
        ("sim", "handcrafted") => vec!["59%", "52%", "55%"],
        ("sim", "det-linear") => vec!["44%", "37%", "41%"],
        ("sim", "stoch-linear") => vec!["67%", "59%", "63%"],
        ("sim", _) => vec!["not reported"; 3],
        _ => vec!["not reported"; 4],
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

fn percent(s: &str) -> Option<f64> {
    s.split('%').next()?.trim().parse::<f64>().ok().map(|v| v / 100.0)
}

/// Interval [lo–hi] of a fisx success cell.
fn interval(s: &str) -> Option<(f64, f64)> {
    let inner = s.split('[').nth(1)?.split(']').next()?;
    let mut it = inner.split('–');
    Some((it.next()?.parse::<f64>().ok()? / 100.0, it.next()?.parse::<f64>().ok()? / 100.0))
}

/// One line per success mean whose paper value lies outside fisx's 95% interval.
pub fn comparison_notes(tables: &[Table]) -> String {
    let mut notes = Vec::new();
    for t in tables.iter().filter(|t| t.name.starts_with("success_")) {
        let Some(mean_col) = t.header.iter().position(|h| h == "Mean") else { continue };
        let Some(paper_col) = t.header.iter().position(|h| h == "paper Mean") else { continue };
        for r in &t.rows {
            let (Some((lo, hi)), Some(p)) = (interval(&r[mean_col]), percent(&r[paper_col])) else { continue };
            if p < lo || p > hi {
                notes.push(format!(
                    "- {} on `{}`: fisx measures {} where the paper reports {}; the paper's value is outside fisx's 95% interval.",
                    r[0],
                    t.name.trim_start_matches("success_"),
                    r[mean_col].split(' ').next().unwrap_or(""),
                    r[paper_col]
                ));
            }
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
