//! Which process is which: a pid with its start time and the boot it belongs to, so that a
//! lock or a status left by a dead process is not taken for a live one when the pid has been
//! reused (by another program, or after a reboot).

use serde::{Deserialize, Serialize};

#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct ProcessId {
    pub pid: u32,
    /// Start time in clock ticks since boot (`/proc/PID/stat`, field 22).
    pub start_ticks: u64,
    /// `/proc/sys/kernel/random/boot_id`.
    pub boot_id: String,
}

fn start_ticks(pid: u32) -> Option<u64> {
    let stat = std::fs::read_to_string(format!("/proc/{pid}/stat")).ok()?;
    // The command name (field 2) is in parentheses and may hold spaces: count after it.
    let rest = &stat[stat.rfind(')')? + 1..];
    rest.split_whitespace().nth(19)?.parse().ok()
}

fn boot_id() -> String {
    std::fs::read_to_string("/proc/sys/kernel/random/boot_id").map(|s| s.trim().to_string()).unwrap_or_default()
}

impl ProcessId {
    pub fn current() -> ProcessId {
        let pid = std::process::id();
        ProcessId { pid, start_ticks: start_ticks(pid).unwrap_or(0), boot_id: boot_id() }
    }

    /// The identity of a running process, if there is one with that pid.
    pub fn of(pid: u32) -> Option<ProcessId> {
        Some(ProcessId { pid, start_ticks: start_ticks(pid)?, boot_id: boot_id() })
    }

    /// True while this very process runs (not merely some process with its pid).
    pub fn is_alive(&self) -> bool {
        self.boot_id == boot_id() && start_ticks(self.pid) == Some(self.start_ticks)
    }

    /// `pid start_ticks boot_id`, the form lock files hold.
    pub fn to_line(&self) -> String {
        format!("{} {} {}", self.pid, self.start_ticks, self.boot_id)
    }

    /// Parses [`Self::to_line`]; a bare pid (older locks, or one written by hand) has no start
    /// time and never counts as alive.
    pub fn parse_line(s: &str) -> Option<ProcessId> {
        let mut it = s.split_whitespace();
        let pid = it.next()?.parse().ok()?;
        let start_ticks = it.next().and_then(|t| t.parse().ok()).unwrap_or(u64::MAX);
        Some(ProcessId { pid, start_ticks, boot_id: it.next().unwrap_or_default().to_string() })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn this_process_is_alive_and_a_reused_pid_is_not() {
        let me = ProcessId::current();
        assert!(me.start_ticks > 0 && me.is_alive());
        assert_eq!(ProcessId::parse_line(&me.to_line()), Some(me.clone()));
        // pid 1 is alive, but it is not the process that wrote a bare "1".
        assert!(!ProcessId::parse_line("1").unwrap().is_alive());
        let other_start = ProcessId { start_ticks: me.start_ticks + 1, ..me.clone() };
        assert!(!other_start.is_alive());
        let other_boot = ProcessId { boot_id: "another-boot".into(), ..me };
        assert!(!other_boot.is_alive());
    }
}
