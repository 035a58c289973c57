//! SWEEP/control.jsonl: requests to the process running a sweep, one JSON line each, from its
//! own dashboard or from `fisx watch` in another terminal. The sweep acts on them (it owns
//! its children); nobody else signals a run's process. Requests written while no sweep runs
//! are ignored by the next one (it starts reading at the file's end).

use serde::{Deserialize, Serialize};
use std::io::{Read, Seek, SeekFrom, Write};
use std::path::Path;

/// What to do with a run.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Action {
    /// Checkpoint and stop; the sweep does not start it again until resumed.
    Stop,
    /// Let a stopped (or held back) run go again; it resumes from its checkpoint.
    Resume,
    /// Run a failed run again (from its last checkpoint, as `--retry-failed`).
    Retry,
    /// Move the run's folder, and those of the runs built on it, aside and run them from scratch.
    Restart,
}

impl Action {
    pub fn name(self) -> &'static str {
        match self {
            Action::Stop => "stop",
            Action::Resume => "resume",
            Action::Retry => "retry",
            Action::Restart => "restart",
        }
    }
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Request {
    /// The run's id.
    pub run: String,
    pub action: Action,
    pub at_s: f64,
}

/// Appends a request for the sweep running in `root`.
pub fn send(root: &Path, run: &str, action: Action) -> anyhow::Result<()> {
    let req = Request { run: run.into(), action, at_s: super::status::now_s() };
    let mut f = std::fs::OpenOptions::new()
        .create(true)
        .append(true)
        .open(root.join(super::CONTROL))
        .map_err(|e| anyhow::anyhow!("cannot open {}: {e}", root.join(super::CONTROL).display()))?;
    // One short write of a whole line: concurrent writers do not interleave.
    f.write_all(format!("{}\n", serde_json::to_string(&req)?).as_bytes())?;
    Ok(())
}

/// Reads the requests appended since the last look.
pub struct Inbox {
    offset: u64,
}

impl Inbox {
    /// Starts at the file's current end: older requests were for an earlier sweep.
    pub fn open(root: &Path) -> Inbox {
        let offset = std::fs::metadata(root.join(super::CONTROL)).map(|m| m.len()).unwrap_or(0);
        Inbox { offset }
    }

    /// The whole lines appended since the last call (a line still being written waits).
    pub fn take(&mut self, root: &Path) -> Vec<Request> {
        let Ok(mut f) = std::fs::File::open(root.join(super::CONTROL)) else { return Vec::new() };
        if f.seek(SeekFrom::Start(self.offset)).is_err() {
            return Vec::new();
        }
        let mut text = String::new();
        if f.read_to_string(&mut text).is_err() {
            return Vec::new();
        }
        let complete = text.rfind('\n').map(|i| i + 1).unwrap_or(0);
        self.offset += complete as u64;
        text[..complete].lines().filter_map(|l| serde_json::from_str(l).ok()).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_inbox_sees_only_requests_sent_after_it_opened() {
        let d = tempfile::tempdir().unwrap();
        send(d.path(), "old", Action::Stop).unwrap();
        let mut inbox = Inbox::open(d.path());
        assert!(inbox.take(d.path()).is_empty());
        send(d.path(), "a", Action::Retry).unwrap();
        send(d.path(), "b", Action::Restart).unwrap();
        let got: Vec<(String, Action)> = inbox.take(d.path()).into_iter().map(|r| (r.run, r.action)).collect();
        assert_eq!(got, [("a".to_string(), Action::Retry), ("b".to_string(), Action::Restart)]);
        assert!(inbox.take(d.path()).is_empty());
        // A partial line waits for its end.
        std::fs::OpenOptions::new()
            .append(true)
            .open(d.path().join(crate::rundir::CONTROL))
            .unwrap()
            .write_all(b"{\"run\"")
            .unwrap();
        assert!(inbox.take(d.path()).is_empty());
    }
}
