//! Paired comparisons of closed-loop success: every model drives the same held-out scenarios
//! (per seed), so two models are compared scenario by scenario, which separates them far
//! better than two independent intervals do. Stated in words, with Newcombe's interval.

use super::collect::{Record, Row};
use super::Table;
use crate::eval::metrics::paired_difference;
use crate::sim::{Outcome, TrialProtocol};
use std::collections::HashMap;

/// The paper's orderings, each as (better, worse) by model key: the future-similarity critics
/// over behavioral cloning (Tables 2-3), stochastic over deterministic and conv over linear
/// state (its ablation).
pub const ORDERINGS: [(&str, &str, &str); 8] = [
    ("stoch-conv", "bc", "future similarity over BC"),
    ("det-conv", "bc", "future similarity over BC"),
    ("stoch-linear", "bc", "future similarity over BC"),
    ("det-linear", "bc", "future similarity over BC"),
    ("stoch-conv", "det-conv", "stochastic over deterministic"),
    ("stoch-linear", "det-linear", "stochastic over deterministic"),
    ("det-conv", "det-linear", "conv over linear state"),
    ("stoch-conv", "stoch-linear", "conv over linear state"),
];

/// Success of each trial of `protocol` that counts towards its success rate, keyed by (run
/// seed, scenario).
fn outcomes(runs: &[&Record], protocol: TrialProtocol) -> HashMap<(u64, u64), bool> {
    let mut out = HashMap::new();
    for r in runs {
        for t in r.trials(protocol) {
            out.insert((r.seed, t.scenario_seed), t.outcome == Outcome::Success);
        }
    }
    out
}

/// Two models over the scenarios both drove.
#[derive(Clone, Debug, PartialEq)]
pub struct Paired {
    pub pairs: usize,
    pub only_a: usize,
    pub only_b: usize,
    /// Success rate of a minus b, and its 95% interval.
    pub diff: f64,
    pub lo: f64,
    pub hi: f64,
    pub seeds: usize,
}

pub fn compare(a: &[&Record], b: &[&Record], protocol: TrialProtocol) -> Option<Paired> {
    let (oa, ob) = (outcomes(a, protocol), outcomes(b, protocol));
    let (mut both, mut only_a, mut only_b, mut neither) = (0, 0, 0, 0);
    let mut seeds: Vec<u64> = Vec::new();
    for (key, &sa) in &oa {
        let Some(&sb) = ob.get(key) else { continue };
        seeds.push(key.0);
        match (sa, sb) {
            (true, true) => both += 1,
            (true, false) => only_a += 1,
            (false, true) => only_b += 1,
            (false, false) => neither += 1,
        }
    }
    seeds.sort_unstable();
    seeds.dedup();
    let pairs = both + only_a + only_b + neither;
    (pairs > 0).then(|| {
        let (diff, lo, hi) = paired_difference(both, only_a, only_b, neither);
        Paired { pairs, only_a, only_b, diff, lo, hi, seeds: seeds.len() }
    })
}

fn points(x: f64) -> String {
    format!("{:+.0}", 100.0 * x)
}

impl Paired {
    /// "A beats B by 20 points [4, 35]", "A trails B by ...", or "A and B are not separated".
    pub fn sentence(&self, a: &str, b: &str) -> String {
        let iv = format!("[{}, {}]", points(self.lo), points(self.hi));
        let d = (100.0 * self.diff).abs();
        if self.lo > 0.0 {
            format!("{a} beats {b} by {d:.0} points {iv}")
        } else if self.hi < 0.0 {
            format!("{a} trails {b} by {d:.0} points {iv}")
        } else {
            format!("{a} and {b} are not separated: {} points {iv}", points(self.diff))
        }
    }

    /// Against a claim that a is better: agrees, reverses, or cannot tell.
    pub fn verdict(&self) -> &'static str {
        if self.lo > 0.0 {
            "as the paper"
        } else if self.hi < 0.0 {
            "reversed"
        } else {
            "not separated"
        }
    }
}

/// The row of a model key that stands for it in the orderings: its paper-default variant
/// (named as the model), else its only one.
fn row_for<'a>(rows: &'a [Row], model: &str) -> Option<&'a Row> {
    let of: Vec<&Row> = rows.iter().filter(|r| r.model == model).collect();
    of.iter().find(|r| r.variant.as_deref().is_none_or(|v| v == model)).or(of.first()).copied()
}

/// The paired comparisons of one dataset's `protocol` trials: the paper's orderings (also as
/// sentences), then every critic and baseline against the straight-ahead floor. `runs_of`
/// gives a row's finished runs.
pub fn table<'a>(
    dataset: &str,
    protocol: TrialProtocol,
    rows: &[Row],
    runs_of: impl Fn(&Row) -> Vec<&'a Record>,
) -> (Table, Vec<String>) {
    let name = match protocol {
        TrialProtocol::Standard => format!("paired_{dataset}"),
        TrialProtocol::Hard => format!("paired_hard_{dataset}"),
    };
    let mut t = Table {
        name,
        header: ["comparison", "claim", "pairs (training seeds)", "A only / B only", "A - B, points [95%]", "verdict"]
            .map(String::from)
            .to_vec(),
        rows: vec![],
    };
    let mut sentences = Vec::new();
    let mut push = |a: &Row, b: &Row, claim: &str, say: bool| {
        let Some(p) = compare(&runs_of(a), &runs_of(b), protocol) else { return };
        t.rows.push(vec![
            format!("{} vs {}", a.label, b.label),
            claim.to_string(),
            format!("{} ({})", p.pairs, p.seeds),
            format!("{} / {}", p.only_a, p.only_b),
            format!("{} [{}, {}]", points(p.diff), points(p.lo), points(p.hi)),
            p.verdict().to_string(),
        ]);
        if say {
            sentences.push(p.sentence(&a.label, &b.label));
        }
    };
    for (a, b, claim) in ORDERINGS {
        if let (Some(ra), Some(rb)) = (row_for(rows, a), row_for(rows, b)) {
            push(ra, rb, claim, true);
        }
    }
    if let Some(floor) = row_for(rows, "straight-ahead") {
        let controls = ["straight-ahead", "random-candidate", "privileged-heading"];
        for r in rows.iter().filter(|r| !controls.contains(&r.model)) {
            push(r, floor, "beats the floor", false);
        }
    }
    (t, sentences)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn p(lo: f64, hi: f64) -> Paired {
        Paired { pairs: 54, only_a: 0, only_b: 0, diff: (lo + hi) / 2.0, lo, hi, seeds: 1 }
    }

    #[test]
    fn sentences_say_which_way_and_whether_it_is_separated() {
        assert_eq!(p(0.05, 0.35).sentence("A", "B"), "A beats B by 20 points [+5, +35]");
        assert_eq!(p(-0.35, -0.05).sentence("A", "B"), "A trails B by 20 points [-35, -5]");
        assert_eq!(p(-0.1, 0.3).sentence("A", "B"), "A and B are not separated: +10 points [-10, +30]");
        assert_eq!((p(0.05, 0.35).verdict(), p(-0.3, -0.1).verdict()), ("as the paper", "reversed"));
    }
}
