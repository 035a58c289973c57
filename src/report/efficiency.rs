//! Data efficiency: where a sweep generated datasets that differ only in how many
//! demonstrations per class they train on, success against that count, per model. The
//! paper's argument for future similarity is that it generalises from few demonstrations
//! where behavioral cloning meets unseen states.

use super::collect::{Record, Row};
use super::{models_of, paired, policy_of, pooled, rate_cell, row_runs, Table, NO_DATA};
use crate::eval::metrics::wilson;
use crate::rundir::{Kind, KindConfig};
use crate::sim::TrialProtocol;
use std::fmt::Write as _;

/// Datasets of one preset that differ only in their train demonstrations per class.
#[derive(Clone, Debug, PartialEq)]
pub struct Study {
    pub preset: String,
    /// (train demonstrations per class, dataset name), fewest first.
    pub points: Vec<(usize, String)>,
}

/// The data-efficiency studies in `recs`: generated datasets grouped by everything but their
/// size (preset, generator seed, test split, distractor, expert), where a group holds two
/// sizes or more.
pub fn studies(recs: &[Record]) -> Vec<Study> {
    let mut groups: Vec<(String, Study)> = Vec::new();
    for r in recs.iter().filter(|r| r.kind == Kind::Dataset) {
        let KindConfig::Dataset(d) = &r.config.spec else { continue };
        let g = &d.generate;
        let key = format!("{:?}/{}/{}/{}/{:?}", g.preset, g.seed, g.test_per_class, g.distractor, g.expert);
        let point = (g.per_class - g.test_per_class, r.dataset.clone());
        match groups.iter_mut().find(|(k, _)| *k == key) {
            Some((_, s)) => s.points.push(point),
            None => groups.push((key, Study { preset: g.preset.name().to_string(), points: vec![point] })),
        }
    }
    let mut out: Vec<Study> = groups
        .into_iter()
        .map(|(_, mut s)| {
            s.points.sort();
            s.points.dedup_by_key(|p| p.0);
            s
        })
        .filter(|s| s.points.len() >= 2)
        .collect();
    out.sort_by(|a, b| a.preset.cmp(&b.preset));
    out
}

/// The rows of a study with closed-loop data on at least one of its datasets, each labelled
/// with its variant where that is not the model itself (a study of one variant, such as an
/// extension's settings, says which).
pub fn rows_with_data(recs: &[Record], study: &Study) -> Vec<Row> {
    let mut rows: Vec<Row> = models_of(recs)
        .into_iter()
        .filter(|m| study.points.iter().any(|(_, d)| !row_runs(recs, m, d).is_empty()))
        .collect();
    for row in rows.iter_mut().filter(|r| r.variant.is_none()) {
        let variant = study.points.iter().find_map(|(_, d)| row_runs(recs, row, d).first().map(|r| r.variant.clone()));
        if let Some(v) = variant.filter(|v| v != row.model) {
            row.label = format!("{}: {v}", row.label);
        }
    }
    rows
}

/// A model's success at one point of a study, trials pooled over seeds.
#[derive(Clone, Copy, Debug)]
pub struct Point {
    pub demos: usize,
    pub rate: f64,
    /// Wilson 95% interval.
    pub lo: f64,
    pub hi: f64,
}

/// One model's success at each point of a study; points without data are left out.
pub fn curve(recs: &[Record], study: &Study, row: &Row) -> Vec<Point> {
    let success = |r: &Record| policy_of(r).map(|p| p.closed_loop.success.clone());
    study
        .points
        .iter()
        .filter_map(|(n, d)| {
            let (k, trials, _) = pooled(&row_runs(recs, row, d), &success)?;
            let (lo, hi) = wilson(k, trials);
            Some(Point { demos: *n, rate: k as f64 / trials as f64, lo, hi })
        })
        .collect()
}

/// The report's data-efficiency section: a table per study (success per model at each
/// count), and the future-similarity critics against BC scenario by scenario at each count.
pub fn section(md: &mut String, tables: &mut Vec<Table>, recs: &[Record]) {
    let studies = studies(recs);
    if studies.is_empty() {
        return;
    }
    let _ = writeln!(md, "## Data efficiency: success against demonstrations\n");
    let _ = writeln!(
        md,
        "Datasets that differ only in how many demonstrations per target (lab) or obstacle (sim) they train on. The \
         closed-loop trials are the same scenarios at every count (standard protocol); each dataset's test split \
         (for SSIM and the ranking diagnostic) is its own. Cells: success pooled over seeds [Wilson 95%] \
         (successes/trials, ± std across seeds). The paper trains on 35 per target (lab) and 100 per obstacle (sim).\n"
    );
    for study in &studies {
        let mut t =
            Table { name: format!("data_efficiency_{}", study.preset), header: vec!["Model".into()], rows: vec![] };
        t.header.extend(study.points.iter().map(|(n, d)| format!("{n} demos (`{d}`)")));
        let rows = rows_with_data(recs, study);
        for m in &rows {
            let mut row = vec![m.label.clone()];
            for (_, d) in &study.points {
                row.push(rate_cell(&row_runs(recs, m, d), |r| policy_of(r).map(|p| p.closed_loop.success.clone())));
            }
            t.rows.push(row);
        }
        let _ = writeln!(md, "`{}`:\n\n{}", study.preset, t.markdown());
        tables.push(t);
        // Each future-similarity critic against BC at each count, on the same scenarios.
        let bc = rows.iter().find(|r| r.model == "bc");
        let critics = rows.iter().filter(|r| paired::ORDERINGS.iter().any(|(a, b, _)| *a == r.model && *b == "bc"));
        for (c, bc) in critics.filter_map(|c| bc.map(|bc| (c, bc))) {
            for (n, d) in &study.points {
                let said = paired::compare(&row_runs(recs, c, d), &row_runs(recs, bc, d), TrialProtocol::Standard)
                    .map(|p| format!("{} ({} pairs)", p.sentence(&c.label, &bc.label), p.pairs))
                    .unwrap_or_else(|| format!("{} vs {}: {NO_DATA}", c.label, bc.label));
                let _ = writeln!(md, "- {n} demonstrations: {said}.");
            }
        }
        let _ = writeln!(md);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::data::generate::GenerateSpec;
    use crate::rundir::config::DatasetRun;
    use crate::sim::{ExpertStyle, Preset};

    fn dataset(name: &str, per_class: usize, expert: ExpertStyle) -> Record {
        let generate =
            GenerateSpec { preset: Preset::Lab, seed: 1, per_class, test_per_class: 2, distractor: false, expert };
        let spec = KindConfig::Dataset(DatasetRun { generate });
        Record::finished(name.into(), Kind::Dataset, Kind::Dataset.name(), name, "dataset", spec)
    }

    /// Sizes of otherwise equal datasets form a study, fewest demonstrations first; a dataset
    /// that differs in another way (here the expert) is not a point of it.
    #[test]
    fn datasets_that_differ_only_in_size_form_a_study() {
        let recs = vec![
            dataset("lab-20", 22, ExpertStyle::Human),
            dataset("lab-05", 7, ExpertStyle::Human),
            dataset("lab-10", 12, ExpertStyle::Human),
            dataset("recovering", 22, ExpertStyle::Recovering),
        ];
        let s = studies(&recs);
        assert_eq!(s.len(), 1, "{s:?}");
        assert_eq!(s[0].preset, "lab");
        assert_eq!(s[0].points, [(5, "lab-05".into()), (10, "lab-10".into()), (20, "lab-20".into())]);
        assert!(studies(&recs[3..]).is_empty(), "one size is no study");
    }
}
