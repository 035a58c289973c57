//! Paired comparisons of closed-loop success: every model drives the same held-out scenarios
//! (per seed), so two models are compared scenario by scenario, which separates them far
//! better than two independent intervals do. Stated in words, with Newcombe's interval.

use super::collect::{Record, Row, PREDICTORS};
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

/// The paired comparisons of one dataset's `protocol` trials: the paper's orderings, then the
/// other future-similarity rows against BC (all also as sentences), then every critic and
/// baseline against the straight-ahead floor. `runs_of`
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
    // The future-similarity rows the orderings leave out, against BC in words too: a model's
    // other variants (labelled extensions) and the critics on true futures (controls), so a
    // report says whether its best critic setting closes BC's lead.
    if let Some(bc) = row_for(rows, "bc") {
        let is_predictor = |model: &str| PREDICTORS.iter().any(|(key, _)| *key == model);
        let paper: Vec<&Row> = PREDICTORS.iter().filter_map(|(key, _)| row_for(rows, key)).collect();
        for r in rows.iter().filter(|r| !paper.iter().any(|p| std::ptr::eq(*p, *r))) {
            let claim = match r.model {
                "simulator" => "future similarity over BC (control)",
                m if is_predictor(m) => "future similarity over BC (extension)",
                _ => continue,
            };
            push(r, bc, claim, true);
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
    use crate::data::generate::GenerateSpec;
    use crate::rundir::config::DatasetRun;
    use crate::rundir::{Kind, KindConfig};
    use crate::sim::{ExpertStyle, Preset};

    /// A finished run of `model` whose trials.jsonl holds six standard scenarios, the first
    /// `wins` of them successes.
    fn run(dir: &std::path::Path, model: &str, variant: &str, wins: u64) -> Record {
        let dir = dir.join(variant);
        std::fs::create_dir_all(&dir).unwrap();
        let trials: String = (1..=6u64)
            .map(|seed| {
                let outcome = if seed <= wins { "success" } else { "collision" };
                let t = serde_json::json!({"preset": "lab", "class": "cone", "scenario_seed": seed, "distractor": false,
                    "outcome": outcome, "steps": 3, "path": [[0.0, 0.0, 0.0]], "expert_path": null, "target": [0.8, 0.1],
                    "dtw": null, "decision_ms_median": 20.0});
                format!("{t}\n")
            })
            .collect();
        std::fs::write(dir.join(crate::rundir::TRIALS), trials).unwrap();
        let generate = GenerateSpec {
            preset: Preset::Lab,
            seed: 1,
            per_class: 1,
            test_per_class: 1,
            distractor: false,
            expert: ExpertStyle::Human,
        };
        Record::finished(dir, Kind::Critic, model, "lab", variant, KindConfig::Dataset(DatasetRun { generate }))
    }

    /// Beside the paper's orderings, a model's other variant (an extension) and the critic on
    /// true futures (a control) are compared with BC in words; the paper-default variant is
    /// not compared twice, and the floor rows stay unspoken.
    #[test]
    fn extensions_and_controls_are_compared_with_bc() {
        let d = tempfile::tempdir().unwrap();
        let recs = [
            run(d.path(), "bc", "bc", 5),
            run(d.path(), "det-conv", "det-conv", 1),
            run(d.path(), "det-conv", "det-conv-turns-centred", 5),
            run(d.path(), "simulator", "true-futures", 6),
            run(d.path(), "straight-ahead", "straight-ahead", 0),
        ];
        let refs: Vec<&Record> = recs.iter().collect();
        let rows = crate::report::collect::rows(&refs);
        let (t, sentences) =
            table("lab", TrialProtocol::Standard, &rows, |row| refs.iter().copied().filter(|r| row.holds(r)).collect());
        let claims: Vec<(&str, &str)> = t.rows.iter().map(|r| (r[0].as_str(), r[1].as_str())).collect();
        let bc = "vs Behavioral Cloning";
        assert!(claims.contains(&(&format!("Det. Conv State: det-conv {bc}"), "future similarity over BC")));
        assert!(claims.contains(&(
            &format!("Det. Conv State: det-conv-turns-centred {bc}"),
            "future similarity over BC (extension)"
        )));
        assert!(claims
            .contains(&(&format!("Critic on true futures (control) {bc}"), "future similarity over BC (control)")));
        assert_eq!(claims.iter().filter(|c| c.0.ends_with(bc)).count(), 3, "{claims:?}");
        assert_eq!(sentences.len(), 3, "{sentences:?}");
        assert!(sentences
            .iter()
            .any(|s| s.starts_with("Det. Conv State: det-conv-turns-centred and Behavioral Cloning")));
    }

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
