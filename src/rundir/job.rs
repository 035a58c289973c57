//! job.json: the cluster job that executes a run, when a scheduler (Slurm) runs it rather than
//! a local sweep. The launcher writes it when it submits the job and again when it sees the
//! job end, so that any watcher (on any login node, long after Slurm forgot the job) can tell a
//! run whose job died from one that is still going.

use serde::{Deserialize, Serialize};
use std::path::Path;

/// One submitted job and, once seen, how it ended.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct JobRecord {
    /// `slurm`.
    pub launcher: String,
    pub job_id: String,
    pub submitted_s: f64,
    /// The job ids this one waits for (`afterok`), as submitted.
    #[serde(default)]
    pub after: Vec<String>,
    /// The scheduler's final word, once the launcher saw the job end.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ended: Option<JobEnd>,
}

/// How the scheduler says a job ended: its state (`COMPLETED`, `FAILED`, `TIMEOUT`,
/// `CANCELLED`, ...) and reason (`NonZeroExitCode`, `DependencyNeverSatisfied`, ...).
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct JobEnd {
    pub state: String,
    pub reason: String,
    pub seen_s: f64,
}

impl JobRecord {
    pub fn new(launcher: &str, job_id: &str, after: Vec<String>) -> Self {
        JobRecord {
            launcher: launcher.into(),
            job_id: job_id.into(),
            submitted_s: super::status::now_s(),
            after,
            ended: None,
        }
    }

    /// The run's job record, if a launcher submitted it.
    pub fn read(run: &Path) -> Option<JobRecord> {
        let text = std::fs::read_to_string(run.join(super::JOB)).ok()?;
        serde_json::from_str(&text).ok()
    }

    pub fn write(&self, run: &Path) -> anyhow::Result<()> {
        crate::atomic::write_file(&run.join(super::JOB), serde_json::to_string_pretty(self)?.as_bytes())
    }

    /// `job 123` or `job 123 (ended TIMEOUT: TimeLimit)`.
    pub fn describe(&self) -> String {
        match &self.ended {
            None => format!("job {}", self.job_id),
            Some(e) if e.reason.is_empty() || e.reason == "None" => format!("job {} (ended {})", self.job_id, e.state),
            Some(e) => format!("job {} (ended {}: {})", self.job_id, e.state, e.reason),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_record_round_trips_and_describes_its_end() {
        let d = tempfile::tempdir().unwrap();
        let mut r = JobRecord::new("slurm", "42", vec!["41".into()]);
        r.write(d.path()).unwrap();
        assert_eq!(JobRecord::read(d.path()), Some(r.clone()));
        assert_eq!(r.describe(), "job 42");
        r.ended = Some(JobEnd { state: "TIMEOUT".into(), reason: "TimeLimit".into(), seen_s: 1.0 });
        assert_eq!(r.describe(), "job 42 (ended TIMEOUT: TimeLimit)");
    }
}
