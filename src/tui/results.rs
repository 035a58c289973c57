//! The results view's rows: what each finished run measured, formatted as the report prints a
//! single run's cells, with the paper's value beside, sortable by any measured column.

use crate::eval::paper;
use crate::rundir::{Results, RunState, RunView};

/// The columns the results view sorts by.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SortBy {
    Name,
    Ssim,
    Success,
    Dtw,
    Latency,
    Ranking,
}

impl SortBy {
    pub const ALL: [SortBy; 6] =
        [SortBy::Name, SortBy::Ssim, SortBy::Success, SortBy::Dtw, SortBy::Latency, SortBy::Ranking];

    pub fn name(self) -> &'static str {
        match self {
            SortBy::Name => "name",
            SortBy::Ssim => "SSIM",
            SortBy::Success => "success",
            SortBy::Dtw => "DTW",
            SortBy::Latency => "ms",
            SortBy::Ranking => "top-3",
        }
    }

    pub fn next(self) -> SortBy {
        let i = SortBy::ALL.iter().position(|s| *s == self).unwrap_or(0);
        SortBy::ALL[(i + 1) % SortBy::ALL.len()]
    }
}

/// One finished run's numbers: the value to sort by and the cell to print, per column.
#[derive(Clone, Debug, PartialEq)]
pub struct ResultRow {
    pub name: String,
    pub dataset: String,
    pub ssim: Option<(f64, String)>,
    pub success: Option<(f64, String)>,
    pub dtw: Option<(f64, String)>,
    pub latency: Option<(f64, String)>,
    pub ranking: Option<(f64, String)>,
    /// The paper's value of the run's headline number (SSIM for a predictor, mean success
    /// for a policy), or "-" where it reports none.
    pub paper: String,
}

impl ResultRow {
    fn of(run: &RunView, res: &Results) -> ResultRow {
        let mut row = ResultRow {
            name: run.name.clone(),
            dataset: run.dataset.clone(),
            ssim: None,
            success: None,
            dtw: None,
            latency: None,
            ranking: None,
            paper: "-".into(),
        };
        if let Some(p) = res.predictor() {
            let s = &p.ssim.ssim;
            row.ssim = Some((s.mean, format!("{:.3}", s.mean)));
            let (lab, sim) = paper::ssim(&p.model);
            row.paper = match p.preset.name() {
                "lab" => lab.into(),
                _ => sim.into(),
            };
            // The paper's mean, to the digits fisx's cell shows.
            row.paper = row
                .paper
                .split(' ')
                .next()
                .and_then(|v| v.parse::<f64>().ok())
                .map(|v| format!("{v:.3}"))
                .unwrap_or_else(|| "-".into());
        }
        if let Some(p) = res.policy() {
            let c = &p.closed_loop;
            row.success = Some((c.success.rate, c.success.cell()));
            if c.dtw.n > 0 {
                row.dtw = Some((c.dtw.mean, format!("{:.2}", c.dtw.mean)));
            }
            row.latency = Some((c.decision_ms_median, format!("{:.1}", c.decision_ms_median)));
            if let Some(k) = &p.ranking {
                row.ranking = Some((k.model.rate, format!("{:.0}%", 100.0 * k.model.rate)));
            }
            row.paper = paper::success(p.preset.name(), &p.model)
                .last()
                .copied()
                .flatten()
                .map(|v| format!("{:.0}%", 100.0 * v))
                .unwrap_or_else(|| "-".into());
        }
        row
    }

    fn key(&self, by: SortBy) -> Option<f64> {
        let v = match by {
            SortBy::Name => return None,
            SortBy::Ssim => &self.ssim,
            SortBy::Success => &self.success,
            SortBy::Dtw => &self.dtw,
            SortBy::Latency => &self.latency,
            SortBy::Ranking => &self.ranking,
        };
        v.as_ref().map(|x| x.0).filter(|x| x.is_finite())
    }
}

/// The rows of the finished runs that measured something, sorted (rows without the sort
/// column's value last, whichever the direction).
pub fn rows(runs: &[RunView], by: SortBy, descending: bool) -> Vec<ResultRow> {
    let mut out: Vec<ResultRow> = runs
        .iter()
        .filter(|r| r.state() == RunState::Done)
        .filter_map(|r| Results::read(&r.dir).ok().flatten().map(|res| ResultRow::of(r, &res)))
        .filter(|r| r.ssim.is_some() || r.success.is_some())
        .collect();
    out.sort_by(|a, b| {
        let ord = match (a.key(by), b.key(by)) {
            (Some(x), Some(y)) => {
                let o = x.total_cmp(&y);
                if descending {
                    o.reverse()
                } else {
                    o
                }
            }
            (Some(_), None) => std::cmp::Ordering::Less,
            (None, Some(_)) => std::cmp::Ordering::Greater,
            (None, None) => std::cmp::Ordering::Equal,
        };
        let by_name = if by == SortBy::Name && descending { b.name.cmp(&a.name) } else { a.name.cmp(&b.name) };
        ord.then(by_name)
    });
    out
}
