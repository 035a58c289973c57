//! results.json: what a finished run measured, typed per run kind. The run writes it once at
//! the end; the dashboard, `watch`, the report and any external tool read it through these
//! types. Keys are written sorted (a canonical form that diffs well).

use crate::data::format::Manifest;
use crate::eval::counterfactual::Counterfactual;
use crate::eval::ranking::Ranking;
use crate::eval::{ClosedLoopResult, SsimResult};
use crate::sim::Preset;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// Bumped when a field changes meaning or disappears.
pub const RESULTS_FORMAT_VERSION: u32 = 2;

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Results {
    pub format_version: u32,
    /// The run's name (as in its config).
    pub name: String,
    /// The run process's peak resident memory in MiB (Linux's VmHWM, read when the results
    /// are written; a resumed run's counts its last process only). Absent where unknown.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub peak_memory_mib: Option<f64>,
    /// The CPU and kernel set the run used (absent in runs that predate it).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub machine: Option<super::Machine>,
    /// Of the processor time the whole system wanted while the run's last process ran, the
    /// share a hypervisor gave to other machines (steal, [`super::machine::CpuTimes`]): above a
    /// few percent the run's timings measured its neighbours too. Absent where unknown.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stolen_share: Option<f64>,
    #[serde(flatten)]
    pub measured: Measured,
}

/// This process's peak resident memory in MiB so far: VmHWM from /proc/self/status, None where
/// the system has no such file.
pub fn process_peak_memory_mib() -> Option<f64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    peak_from_status(&status)
}

/// The VmHWM line of a /proc/<pid>/status text ("VmHWM:  123456 kB"), in MiB.
fn peak_from_status(status: &str) -> Option<f64> {
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kib: f64 = line.trim_start_matches("VmHWM:").trim().trim_end_matches("kB").trim().parse().ok()?;
    Some(kib / 1024.0)
}

/// One shape per run kind; the kinds that drive share [`PolicyResults`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case")]
pub enum Measured {
    Dataset(DatasetResults),
    Predictor(PredictorResults),
    Critic(PolicyResults),
    Bc(PolicyResults),
    Handcrafted(PolicyResults),
    ForwardConsistency(PolicyResults),
    Reference(PolicyResults),
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct DatasetResults {
    pub manifest: Manifest,
    /// Generation wall time.
    pub seconds: f64,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PredictorResults {
    pub model: String,
    pub preset: Preset,
    pub params: usize,
    pub ssim: SsimResult,
    /// Futures of candidate turns against the simulator's rendering (eval::counterfactual).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub counterfactual: Option<Counterfactual>,
    /// Why it was not measured, when it was not.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub counterfactual_skipped: Option<String>,
    pub train_s: f64,
    pub eval_s: f64,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PolicyResults {
    pub model: String,
    pub preset: Preset,
    pub params: usize,
    /// The standard protocol's trials (the paper's tables).
    pub closed_loop: ClosedLoopResult,
    /// The hard protocol's trials, where `[eval] protocols` asked for them.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub hard: Option<ClosedLoopResult>,
    /// Learned policies: does the model prefer the expert's action (eval::ranking)?
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ranking: Option<Ranking>,
    pub train_s: f64,
    pub eval_s: f64,
}

/// Why a results.json cannot be used.
#[derive(Debug, thiserror::Error)]
pub enum ResultsError {
    #[error("cannot read {path}: {source}")]
    Read { path: PathBuf, source: std::io::Error },
    #[error("{path}: {source}")]
    Invalid { path: PathBuf, source: serde_json::Error },
    #[error("{path}: results format_version {found} is not {RESULTS_FORMAT_VERSION}; run it again with this fisx")]
    Version { path: PathBuf, found: u32 },
}

impl Results {
    pub fn new(name: &str, measured: Measured) -> Results {
        Results {
            format_version: RESULTS_FORMAT_VERSION,
            name: name.into(),
            peak_memory_mib: None,
            machine: None,
            stolen_share: None,
            measured,
        }
    }

    /// These results with the calling process's peak memory, as a run records them.
    pub fn with_peak_memory(mut self) -> Results {
        self.peak_memory_mib = process_peak_memory_mib();
        self
    }

    /// These results with the calling process's machine, as a run records them.
    pub fn with_machine(mut self) -> Results {
        self.machine = Some(super::Machine::here());
        self
    }

    pub fn with_stolen_share(mut self, stolen: Option<f64>) -> Results {
        self.stolen_share = stolen;
        self
    }

    /// Seconds spent training and evaluating (zero for what a kind does not do).
    pub fn wall_time(&self) -> (f64, f64) {
        match &self.measured {
            Measured::Dataset(d) => (d.seconds, 0.0),
            Measured::Predictor(p) => (p.train_s, p.eval_s),
            Measured::Critic(p)
            | Measured::Bc(p)
            | Measured::Handcrafted(p)
            | Measured::ForwardConsistency(p)
            | Measured::Reference(p) => (p.train_s, p.eval_s),
        }
    }

    pub fn predictor(&self) -> Option<&PredictorResults> {
        match &self.measured {
            Measured::Predictor(p) => Some(p),
            _ => None,
        }
    }

    /// The closed-loop results of a kind that drives.
    pub fn policy(&self) -> Option<&PolicyResults> {
        match &self.measured {
            Measured::Critic(p)
            | Measured::Bc(p)
            | Measured::Handcrafted(p)
            | Measured::ForwardConsistency(p)
            | Measured::Reference(p) => Some(p),
            _ => None,
        }
    }

    pub fn dataset(&self) -> Option<&DatasetResults> {
        match &self.measured {
            Measured::Dataset(d) => Some(d),
            _ => None,
        }
    }

    /// What a person wants to see first, a line each (the dashboard's details, `watch`).
    pub fn summary(&self) -> Vec<String> {
        let pct = |r: &crate::eval::Rate| {
            format!(
                "{}/{} ({:.0}%) [{:.0}-{:.0}% Wilson 95%]",
                r.successes,
                r.trials,
                100.0 * r.rate,
                100.0 * r.ci95.0,
                100.0 * r.ci95.1
            )
        };
        match &self.measured {
            Measured::Dataset(d) => vec![format!(
                "{} preset: {} train / {} test trajectories, {} + {} frames",
                d.manifest.preset,
                d.manifest.counts.train_trajectories,
                d.manifest.counts.test_trajectories,
                d.manifest.counts.train_frames,
                d.manifest.counts.test_frames
            )],
            Measured::Predictor(p) => vec![
                format!("{} on {}: {} parameters", p.model, p.preset.name(), p.params),
                format!("SSIM {:.4} ± {:.4} over {} test pairs", p.ssim.ssim.mean, p.ssim.ssim.std, p.ssim.ssim.n),
                format!("PSNR {:.2} ± {:.2} dB", p.ssim.psnr.mean, p.ssim.psnr.std),
                format!("action sensitivity {:.4}", p.ssim.action_sensitivity.mean),
            ],
            Measured::Critic(p)
            | Measured::Bc(p)
            | Measured::Handcrafted(p)
            | Measured::ForwardConsistency(p)
            | Measured::Reference(p) => {
                let c = &p.closed_loop;
                let mut v = vec![
                    format!("{} on {}: {} parameters", p.model, p.preset.name(), p.params),
                    format!("success {}", pct(&c.success)),
                    format!("DTW {:.2} ± {:.2} over {} placements", c.dtw.mean, c.dtw.std, c.dtw.n),
                    format!("decision {:.1} ms median, {:.1} ms p90", c.decision_ms_median, c.decision_ms_p90),
                ];
                if let Some(d) = &c.distractor_success {
                    v.push(format!("with a distractor: success {}", pct(d)));
                }
                if let Some(h) = &p.hard {
                    v.push(format!("hard protocol: success {}", pct(&h.success)));
                }
                if let Some(r) = &p.ranking {
                    let opt = |x: &Option<crate::eval::Rate>| x.as_ref().map_or("n/a".to_string(), pct);
                    v.push(format!(
                        "expert action in the top {} of {} ({} {} states): model {}, oracle {}, noise-free command {}, chance {:.0}%",
                        r.top,
                        r.candidates,
                        r.states,
                        r.split,
                        pct(&r.model),
                        opt(&r.oracle),
                        opt(&r.command),
                        100.0 * r.chance
                    ));
                    v.push(format!(
                        "heading error {:.1} ± {:.1} deg (random candidate {:.1})",
                        r.heading_error_deg.model.mean, r.heading_error_deg.model.std, r.heading_error_deg.random.mean
                    ));
                }
                v
            }
        }
    }

    pub fn to_json(&self) -> String {
        // Through a Value, whose maps are sorted: one canonical text for one result.
        let v = serde_json::to_value(self).expect("results serialise");
        serde_json::to_string_pretty(&v).expect("results serialise")
    }

    /// The run's results, or `None` when it has written none (not finished).
    pub fn read(run: &Path) -> Result<Option<Results>, ResultsError> {
        let path = run.join(super::RESULTS);
        let text = match std::fs::read_to_string(&path) {
            Ok(t) => t,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
            Err(source) => return Err(ResultsError::Read { path, source }),
        };
        #[derive(Deserialize)]
        struct Version {
            format_version: u32,
        }
        let v: Version =
            serde_json::from_str(&text).map_err(|source| ResultsError::Invalid { path: path.clone(), source })?;
        if v.format_version != RESULTS_FORMAT_VERSION {
            return Err(ResultsError::Version { path, found: v.format_version });
        }
        serde_json::from_str(&text).map(Some).map_err(|source| ResultsError::Invalid { path, source })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::eval::{MeanStd, Rate};
    use crate::sim::Outcome;

    fn policy() -> PolicyResults {
        PolicyResults {
            model: "bc".into(),
            preset: Preset::Lab,
            params: 12,
            closed_loop: ClosedLoopResult {
                success: Rate::of(3, 4),
                per_class: vec![("cone".into(), Rate::of(3, 4))],
                outcomes: vec![(Outcome::Success, 3), (Outcome::Timeout, 1)],
                // No DTW placements: a mean over nothing, written as null.
                dtw: MeanStd::of(&[]),
                distractor_success: Some(Rate::of(0, 0)),
                distractor_dtw: None,
                decision_ms_median: 1.5,
                decision_ms_p90: 2.25,
                // Every decision saw the target: the out-of-view split is empty (null mean).
                steering: Some(crate::eval::steering::Steering::of(
                    &[crate::eval::steering::Decision {
                        aim_deg: 3.0,
                        chosen_deg: -1.0,
                        target_in_view: true,
                        shadow: None,
                    }],
                    30.0,
                )),
            },
            hard: None,
            ranking: None,
            train_s: 1.0,
            eval_s: 2.0,
        }
    }

    #[test]
    fn results_round_trip_through_the_folder_with_nan_as_null() {
        let d = tempfile::tempdir().unwrap();
        let r = Results::new("lab/bc/seed1", Measured::Bc(policy()));
        let text = r.to_json();
        assert!(text.contains("\"kind\": \"bc\"") && text.contains("\"mean\": null"), "{text}");
        std::fs::write(d.path().join(super::super::RESULTS), &text).unwrap();
        let back = Results::read(d.path()).unwrap().unwrap();
        let p = back.policy().unwrap();
        assert!(p.closed_loop.dtw.mean.is_nan() && p.closed_loop.dtw.n == 0);
        assert!(p.closed_loop.distractor_success.as_ref().unwrap().rate.is_nan());
        assert_eq!(p.closed_loop.success, Rate::of(3, 4));
        assert_eq!(back.to_json(), text, "one canonical text");
    }

    #[test]
    fn peak_memory_is_read_from_the_vmhwm_line() {
        let status = "Name:\tfisx\nVmPeak:\t  900000 kB\nVmHWM:\t  524288 kB\nVmRSS:\t  1024 kB\n";
        assert_eq!(peak_from_status(status), Some(512.0));
        assert_eq!(peak_from_status("Name:\tfisx\n"), None);
        if cfg!(target_os = "linux") {
            let mib = process_peak_memory_mib().expect("Linux has /proc/self/status");
            assert!(mib > 1.0, "{mib}");
            let r = Results::new("x", Measured::Bc(policy())).with_peak_memory();
            assert!(r.to_json().contains("\"peak_memory_mib\""));
        }
        // Results written before the field existed read as unknown.
        assert!(!Results::new("x", Measured::Bc(policy())).to_json().contains("peak_memory_mib"));
    }

    #[test]
    fn a_missing_file_is_no_results_and_another_version_is_an_error() {
        let d = tempfile::tempdir().unwrap();
        assert!(Results::read(d.path()).unwrap().is_none());
        let text = Results::new("x", Measured::Bc(policy()))
            .to_json()
            .replace(&format!("\"format_version\": {RESULTS_FORMAT_VERSION}"), "\"format_version\": 9");
        std::fs::write(d.path().join(super::super::RESULTS), text).unwrap();
        let e = Results::read(d.path()).unwrap_err().to_string();
        assert!(e.contains(&format!("results format_version 9 is not {RESULTS_FORMAT_VERSION}")), "{e}");
    }
}
