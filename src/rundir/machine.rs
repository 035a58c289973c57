//! Where a run ran: its CPU and the kernel set its products used. Numbers agree bit for bit
//! only on one machine and one kernel set (the sets sum in different orders, and gemm sizes its
//! blocks from the CPU's caches), so each run records both and a report states the machines its
//! runs used, not the one it is written on.

use serde::{Deserialize, Serialize};
use std::path::Path;

#[derive(Clone, Debug, PartialEq, Eq, PartialOrd, Ord, Serialize, Deserialize)]
pub struct Machine {
    /// The CPU as [`describe_cpu`] names it.
    pub cpu: String,
    /// The kernel set in use and why (`nn::isa::describe`).
    pub kernels: String,
}

impl Machine {
    /// This process's machine.
    pub fn here() -> Machine {
        Machine { cpu: cpu_here(), kernels: crate::nn::isa::describe() }
    }

    /// What a run folder says of its machine: results.json's record, or for runs that predate
    /// it the kernel set its log's start line names, with the CPU unrecorded.
    pub fn of_run(dir: &Path, recorded: Option<&Machine>) -> Option<Machine> {
        if let Some(m) = recorded {
            return Some(m.clone());
        }
        let log = std::fs::read_to_string(dir.join(super::LOG)).ok()?;
        let kernels = log.lines().rev().find_map(kernels_of_start_line)?;
        Some(Machine { cpu: "CPU not recorded".into(), kernels })
    }
}

/// The line a run writes to log.txt as it starts (read back by [`Machine::of_run`]).
pub fn start_line(id: &str, name: &str, kind: &str) -> String {
    format!("run {id} ({name}) starting: {kind}; {}", crate::nn::isa::describe())
}

fn kernels_of_start_line(line: &str) -> Option<String> {
    let (_, rest) = line.split_once(") starting: ")?;
    let (_, kernels) = rest.split_once("; ")?;
    kernels.starts_with("kernels ").then(|| kernels.trim().to_string())
}

/// This machine's CPU, from /proc/cpuinfo.
pub fn cpu_here() -> String {
    std::fs::read_to_string("/proc/cpuinfo").map(|t| describe_cpu(&t)).unwrap_or_else(|_| "unknown CPU".into())
}

/// The first processor of `/proc/cpuinfo`: its model name, family and model, clock, and whether
/// it has AMX. Virtual machines often show only "Intel(R) Xeon(R) Processor", and two such
/// machines can differ 2x in speed (PyTorch's oneDNN also uses AMX where it exists).
pub fn describe_cpu(cpuinfo: &str) -> String {
    let field = |key: &str| {
        cpuinfo.lines().find_map(|l| {
            let (k, v) = l.split_once(':')?;
            (k.trim() == key).then(|| v.trim().to_string())
        })
    };
    let mut parts = Vec::new();
    if let (Some(f), Some(m)) = (field("cpu family"), field("model")) {
        parts.push(format!("family {f} model {m}"));
    }
    if let Some(mhz) = field("cpu MHz").and_then(|v| v.parse::<f64>().ok()) {
        parts.push(format!("{mhz:.0} MHz"));
    }
    if let Some(flags) = field("flags") {
        parts.push(if flags.split_whitespace().any(|f| f == "amx_tile") { "AMX" } else { "no AMX" }.to_string());
    }
    let name = field("model name").unwrap_or_else(|| "unknown CPU".into());
    if parts.is_empty() {
        name
    } else {
        format!("{name} ({})", parts.join(", "))
    }
}

/// The whole system's processor time so far, in clock ticks (`/proc/stat`'s first line): what
/// the processors ran, and what the hypervisor gave to other machines while they wanted to run
/// ("steal"). A virtual machine's timings drift with its neighbours; the stolen share says
/// when a timing measured them rather than fisx.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct CpuTimes {
    /// user + nice + system + irq + softirq.
    pub busy: u64,
    pub steal: u64,
}

impl CpuTimes {
    /// Now, or None where the system has no `/proc/stat`.
    pub fn now() -> Option<CpuTimes> {
        CpuTimes::parse(&std::fs::read_to_string("/proc/stat").ok()?)
    }

    /// The `cpu` line of a `/proc/stat` text: user nice system idle iowait irq softirq steal ...
    /// (kernels before 2.6.11 have no steal column: None).
    pub fn parse(stat: &str) -> Option<CpuTimes> {
        let line = stat.lines().find(|l| l.split_whitespace().next() == Some("cpu"))?;
        let v: Vec<u64> = line.split_whitespace().skip(1).map(|f| f.parse().ok()).collect::<Option<_>>()?;
        let at = |i: usize| v.get(i).copied();
        Some(CpuTimes { busy: at(0)? + at(1)? + at(2)? + at(5)? + at(6)?, steal: at(7)? })
    }

    /// Of the processor time wanted between `self` and `later`, the share the hypervisor
    /// took: steal / (busy + steal). None when nothing ran in between.
    pub fn stolen_share(&self, later: &CpuTimes) -> Option<f64> {
        let busy = later.busy.saturating_sub(self.busy);
        let steal = later.steal.saturating_sub(self.steal);
        (busy + steal > 0).then(|| steal as f64 / (busy + steal) as f64)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_cpu_is_described_by_model_clock_and_amx() {
        let xeon = "processor\t: 0\nvendor_id\t: GenuineIntel\ncpu family\t: 6\nmodel\t\t: 167\n\
                    model name\t: Intel(R) Xeon(R) Processor\ncpu MHz\t\t: 2599.998\nflags\t\t: fpu avx2 amx_bf16 amx_tile\n\
                    processor\t: 1\nmodel name\t: Something Else\n";
        assert_eq!(describe_cpu(xeon), "Intel(R) Xeon(R) Processor (family 6 model 167, 2600 MHz, AMX)");
        let epyc = "model name\t: AMD EPYC 7B13\nflags\t\t: fpu avx2 fma\n";
        assert_eq!(describe_cpu(epyc), "AMD EPYC 7B13 (no AMX)");
        assert_eq!(describe_cpu(""), "unknown CPU");
    }

    /// The counters come from the `cpu` line, and the stolen share is of the time wanted.
    #[test]
    fn stolen_time_is_read_from_proc_stat() {
        let before = "cpu  100 5 20 900 3 1 4 10 0 0\ncpu0 50 2 10 450 1 0 2 5 0 0\n";
        let after = "cpu  160 5 30 950 3 1 4 80 0 0\ncpu0 80 2 15 475 1 0 2 40 0 0\n";
        let (a, b) = (CpuTimes::parse(before).unwrap(), CpuTimes::parse(after).unwrap());
        assert_eq!(a, CpuTimes { busy: 130, steal: 10 });
        // 70 ticks busy and 70 stolen in between: half of the time wanted.
        assert_eq!(a.stolen_share(&b), Some(0.5));
        assert_eq!(a.stolen_share(&a), None);
        assert_eq!(CpuTimes::parse("cpu  1 2 3 4\n"), None, "no steal column");
        assert_eq!(CpuTimes::parse("intr 5\n"), None);
        assert!(CpuTimes::now().is_some(), "this system has /proc/stat");
    }

    /// A run without a recorded machine is read from its log's last start line (a resumed run
    /// starts again); a recorded one wins over the log.
    #[test]
    fn a_runs_machine_comes_from_its_record_or_its_log() {
        let dir = tempfile::tempdir().unwrap();
        assert_eq!(Machine::of_run(dir.path(), None), None);
        let log = "[1] run abc (lab/bc/seed1) starting: bc; kernels avx512 on a CPU with avx512\n[2] step 10\n\
                   [3] run abc (lab/bc/seed1) starting: bc; kernels avx2 on a CPU with avx512 (FISX_ISA=avx2 caps it)\n";
        std::fs::write(dir.path().join(super::super::LOG), log).unwrap();
        let from_log = Machine::of_run(dir.path(), None).unwrap();
        assert_eq!(from_log.kernels, "kernels avx2 on a CPU with avx512 (FISX_ISA=avx2 caps it)");
        assert_eq!(from_log.cpu, "CPU not recorded");
        let here = Machine::here();
        assert_eq!(Machine::of_run(dir.path(), Some(&here)), Some(here.clone()));
        assert!(start_line("abc", "lab/bc/seed1", "bc").ends_with(&here.kernels));
        assert_eq!(kernels_of_start_line(&start_line("abc", "lab/bc/seed1", "bc")), Some(here.kernels));
    }
}
