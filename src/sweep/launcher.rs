//! The sweep TOML's `[launcher]` table: where the runs execute. `local` (the default) runs
//! them as child processes here; `slurm` submits each as one `sbatch` job.
//!
//! ```toml
//! [launcher]
//! kind = "slurm"            # or "local"; `fisx sweep --launcher` overrides it
//! partition = "cpu"
//! time = "2:00:00"          # Slurm's formats: M, M:S, H:M:S, D-H, D-H:M, D-H:M:S
//! cpus_per_task = 2         # the run's threads
//! mem = "8G"
//! account = "lab"
//! qos = "normal"
//! requeue = true            # at the time-limit warning: checkpoint, requeue, resume
//! signal_s = 300            # how long before the limit the warning comes
//! extra_args = ["--constraint=avx2"]
//! [launcher.predictor]      # per-kind overrides of any key above but `kind`
//! time = "12:00:00"
//! ```
//!
//! The launcher is not part of a run's identity: where a run executes does not change what it
//! computes.

use super::parser::{Parser, SpecError};
use crate::rundir::Kind;
use std::collections::BTreeMap;

#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum LauncherKind {
    /// Child processes on this machine.
    Local,
    /// One `sbatch` job per run, with dependencies mirroring the plan.
    Slurm,
}

impl LauncherKind {
    pub fn name(self) -> &'static str {
        match self {
            LauncherKind::Local => "local",
            LauncherKind::Slurm => "slurm",
        }
    }
}

/// A Slurm time limit as written, with its length.
#[derive(Clone, Debug, PartialEq)]
pub struct TimeLimit {
    pub text: String,
    pub seconds: u64,
}

impl TimeLimit {
    /// Slurm's `--time` formats; None for anything else.
    pub fn parse(s: &str) -> Option<TimeLimit> {
        let num = |x: &str| -> Option<u64> {
            (!x.is_empty() && x.chars().all(|c| c.is_ascii_digit())).then(|| x.parse().ok()).flatten()
        };
        let (days, rest) = match s.split_once('-') {
            Some((d, r)) => (Some(num(d)?), r),
            None => (None, s),
        };
        let parts: Vec<u64> = rest.split(':').map(num).collect::<Option<Vec<_>>>()?;
        let seconds = match (days, parts.as_slice()) {
            (None, [m]) => m * 60,
            (None, [m, s]) => m * 60 + s,
            (None, [h, m, s]) => h * 3600 + m * 60 + s,
            (Some(d), [h]) => d * 86400 + h * 3600,
            (Some(d), [h, m]) => d * 86400 + h * 3600 + m * 60,
            (Some(d), [h, m, s]) => d * 86400 + h * 3600 + m * 60 + s,
            _ => return None,
        };
        (seconds > 0).then(|| TimeLimit { text: s.to_string(), seconds })
    }
}

/// Slurm settings; every field optional so that per-kind tables override only what they name.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SlurmOptions {
    pub partition: Option<String>,
    pub time: Option<TimeLimit>,
    pub cpus_per_task: Option<usize>,
    pub mem: Option<String>,
    pub account: Option<String>,
    pub qos: Option<String>,
    pub requeue: Option<bool>,
    pub signal_s: Option<u64>,
    pub extra_args: Option<Vec<String>>,
}

/// Defaults where the spec is silent.
pub const DEFAULT_CPUS: usize = 2;
pub const DEFAULT_SIGNAL_S: u64 = 300;

impl SlurmOptions {
    /// `over` on top of `self`.
    fn overlay(&self, over: &SlurmOptions) -> SlurmOptions {
        SlurmOptions {
            partition: over.partition.clone().or_else(|| self.partition.clone()),
            time: over.time.clone().or_else(|| self.time.clone()),
            cpus_per_task: over.cpus_per_task.or(self.cpus_per_task),
            mem: over.mem.clone().or_else(|| self.mem.clone()),
            account: over.account.clone().or_else(|| self.account.clone()),
            qos: over.qos.clone().or_else(|| self.qos.clone()),
            requeue: over.requeue.or(self.requeue),
            signal_s: over.signal_s.or(self.signal_s),
            extra_args: over.extra_args.clone().or_else(|| self.extra_args.clone()),
        }
    }

    pub fn cpus(&self) -> usize {
        self.cpus_per_task.unwrap_or(DEFAULT_CPUS)
    }

    /// Requeue at the warning (on unless turned off).
    pub fn requeues(&self) -> bool {
        self.requeue.unwrap_or(true)
    }

    pub fn signal(&self) -> u64 {
        self.signal_s.unwrap_or(DEFAULT_SIGNAL_S)
    }
}

/// `sbatch` options fisx sets itself: an `extra_args` entry may not set them.
const OWN_ARGS: &[(&str, &str)] = &[
    ("--output", "the job writes console.txt in its run folder"),
    ("--error", "the job writes console.txt in its run folder"),
    ("--chdir", "the job runs in its run folder"),
    ("--dependency", "the dependencies mirror the plan"),
    ("--job-name", "jobs are named after their runs"),
    ("--parsable", "fisx reads the job id"),
    ("--signal", "set `signal_s`"),
    ("--requeue", "set `requeue`"),
    ("--no-requeue", "set `requeue`"),
    ("--cpus-per-task", "set `cpus_per_task`"),
    ("--open-mode", "console.txt is appended to"),
    ("--wrap", "fisx gives the job its command"),
    ("--array", "one job per run"),
];

const KEYS: &[&str] =
    &["partition", "time", "cpus_per_task", "mem", "account", "qos", "requeue", "signal_s", "extra_args"];

#[derive(Clone, Debug, PartialEq)]
pub struct LauncherSpec {
    pub kind: LauncherKind,
    pub slurm: SlurmOptions,
    pub per_kind: BTreeMap<&'static str, SlurmOptions>,
}

impl Default for LauncherSpec {
    fn default() -> Self {
        LauncherSpec { kind: LauncherKind::Local, slurm: SlurmOptions::default(), per_kind: BTreeMap::new() }
    }
}

impl LauncherSpec {
    /// The Slurm settings of a run of `kind`.
    pub fn slurm_for(&self, kind: Kind) -> SlurmOptions {
        match self.per_kind.get(kind.name()) {
            Some(over) => self.slurm.overlay(over),
            None => self.slurm.clone(),
        }
    }

    /// Parses `[launcher]` (absent: local, no Slurm settings).
    pub fn parse(p: &Parser, t: Option<&toml::Table>) -> Result<LauncherSpec, SpecError> {
        let Some(t) = t else { return Ok(LauncherSpec::default()) };
        let kinds: Vec<&str> = Kind::ALL.iter().map(|k| k.name()).collect();
        let mut valid: Vec<&str> = vec!["kind"];
        valid.extend(KEYS);
        valid.extend(&kinds);
        p.check_keys(t, &["launcher"], &valid)?;
        let kind = match t.get("kind") {
            None => LauncherKind::Local,
            Some(toml::Value::String(s)) if s == "local" => LauncherKind::Local,
            Some(toml::Value::String(s)) if s == "slurm" => LauncherKind::Slurm,
            Some(v) => {
                return Err(p.err(&["launcher", "kind"], format!("unknown launcher `{v}`; use \"local\" or \"slurm\"")))
            }
        };
        let slurm = options(p, t, &["launcher"])?;
        let mut per_kind = BTreeMap::new();
        for k in Kind::ALL {
            let Some(v) = t.get(k.name()) else { continue };
            let path = ["launcher", k.name()];
            let sub = v.as_table().ok_or_else(|| p.err(&path, format!("[launcher.{}] must be a table", k.name())))?;
            p.check_keys(sub, &path, KEYS)?;
            let over = options(p, sub, &path)?;
            check_signal(p, &slurm.overlay(&over), sub, &path)?;
            per_kind.insert(k.name(), over);
        }
        check_signal(p, &slurm, t, &["launcher"])?;
        Ok(LauncherSpec { kind, slurm, per_kind })
    }
}

/// The warning must come before the limit.
fn check_signal(p: &Parser, o: &SlurmOptions, t: &toml::Table, path: &[&str]) -> Result<(), SpecError> {
    if let (Some(limit), true) = (&o.time, o.requeues() || o.signal_s.is_some()) {
        if o.signal() >= limit.seconds {
            let key = if t.contains_key("signal_s") { "signal_s" } else { "time" };
            let mut at = path.to_vec();
            at.push(key);
            return Err(p.err(
                &at,
                format!(
                    "the time-limit warning ({} s before the limit, `signal_s`) must come before the limit ({} s, \
                     `time = \"{}\"`); lower `signal_s`",
                    o.signal(),
                    limit.seconds,
                    limit.text
                ),
            ));
        }
    }
    Ok(())
}

fn options(p: &Parser, t: &toml::Table, path: &[&str]) -> Result<SlurmOptions, SpecError> {
    let at = |k: &'static str| {
        let mut v = path.to_vec();
        v.push(k);
        v
    };
    let string = |k: &'static str| -> Result<Option<String>, SpecError> {
        match t.get(k) {
            None => Ok(None),
            Some(toml::Value::String(s)) if !s.trim().is_empty() => Ok(Some(s.clone())),
            Some(_) => Err(p.err(&at(k), format!("`{k}` must be a non-empty string"))),
        }
    };
    let time = match string("time")? {
        None => None,
        Some(s) => Some(TimeLimit::parse(&s).ok_or_else(|| {
            p.err(
                &at("time"),
                format!("`time = \"{s}\"` is not a Slurm time limit; use minutes (\"90\"), \"H:M:S\" or \"D-H:M:S\""),
            )
        })?),
    };
    let mem = string("mem")?;
    if let Some(m) = &mem {
        let digits = m.trim_end_matches(['K', 'M', 'G', 'T']);
        if digits.is_empty() || !digits.chars().all(|c| c.is_ascii_digit()) || m.len() - digits.len() > 1 {
            return Err(
                p.err(&at("mem"), format!("`mem = \"{m}\"` is not a Slurm memory size; use e.g. \"8G\" or \"500M\""))
            );
        }
    }
    let positive = |k: &'static str, what: &str| -> Result<Option<u64>, SpecError> {
        match t.get(k) {
            None => Ok(None),
            Some(v) => v
                .as_integer()
                .filter(|c| *c >= 1)
                .map(|c| Some(c as u64))
                .ok_or_else(|| p.err(&at(k), format!("`{k}` must be a positive {what}"))),
        }
    };
    let cpus_per_task = positive("cpus_per_task", "integer")?.map(|c| c as usize);
    let signal_s = positive("signal_s", "number of seconds")?;
    let requeue = match t.get("requeue") {
        None => None,
        Some(v) => Some(v.as_bool().ok_or_else(|| p.err(&at("requeue"), "`requeue` must be true or false"))?),
    };
    let extra_args = match t.get("extra_args") {
        None => None,
        Some(toml::Value::Array(a)) => {
            let args: Vec<String> = a
                .iter()
                .map(|v| v.as_str().map(String::from))
                .collect::<Option<Vec<_>>>()
                .ok_or_else(|| p.err(&at("extra_args"), "`extra_args` must be a list of strings"))?;
            for arg in &args {
                let flag = arg.split('=').next().unwrap_or("");
                if let Some((own, why)) = OWN_ARGS.iter().find(|(o, _)| *o == flag) {
                    return Err(p.err(&at("extra_args"), format!("`{own}` in `extra_args` is set by fisx ({why})")));
                }
            }
            Some(args)
        }
        Some(_) => return Err(p.err(&at("extra_args"), "`extra_args` must be a list of strings")),
    };
    Ok(SlurmOptions {
        partition: string("partition")?,
        time,
        cpus_per_task,
        mem,
        account: string("account")?,
        qos: string("qos")?,
        requeue,
        signal_s,
        extra_args,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::Path;

    fn parse(text: &str) -> Result<LauncherSpec, SpecError> {
        let p = Parser::new(Path::new("s.toml"), text).unwrap();
        let root: toml::Table = toml::from_str(text).unwrap();
        LauncherSpec::parse(&p, root.get("launcher").and_then(|v| v.as_table()))
    }

    #[test]
    fn time_limits_in_every_slurm_format() {
        let s = |t: &str| TimeLimit::parse(t).map(|l| l.seconds);
        assert_eq!(s("90"), Some(5400));
        assert_eq!(s("1:30"), Some(90));
        assert_eq!(s("2:00:00"), Some(7200));
        assert_eq!(s("1-2"), Some(93600));
        assert_eq!(s("1-0:30"), Some(88200));
        assert_eq!(s("1-0:0:5"), Some(86405));
        for bad in ["", "0", "1h", "1:2:3:4", "-1", "a-1", "1-", "1-1:2:3:4"] {
            assert_eq!(s(bad), None, "{bad}");
        }
    }

    #[test]
    fn per_kind_tables_override_the_base() {
        let l = parse(
            "[launcher]\nkind = \"slurm\"\npartition = \"cpu\"\ntime = \"1:00:00\"\n[launcher.predictor]\ntime = \"12:00:00\"\ncpus_per_task = 4\n",
        )
        .unwrap();
        assert_eq!(l.kind, LauncherKind::Slurm);
        let p = l.slurm_for(Kind::Predictor);
        assert_eq!((p.partition.as_deref(), p.time.as_ref().unwrap().seconds, p.cpus()), (Some("cpu"), 43200, 4));
        let b = l.slurm_for(Kind::Bc);
        assert_eq!((b.time.as_ref().unwrap().seconds, b.cpus(), b.requeues()), (3600, DEFAULT_CPUS, true));
        assert_eq!(parse("name = 1\n").unwrap(), LauncherSpec::default());
    }

    #[test]
    fn bad_values_name_their_line_and_column() {
        let e = |t: &str| parse(t).unwrap_err().to_string();
        assert_eq!(
            e("[launcher]\nkind = \"pbs\"\n"),
            "s.toml:2:1: unknown launcher `\"pbs\"`; use \"local\" or \"slurm\""
        );
        assert!(e("[launcher]\npartiton = \"x\"\n")
            .starts_with("s.toml:2:1: unknown key `partiton` in [launcher]; did you mean `partition`?"));
        assert!(e("[launcher]\ntime = \"2h\"\n").starts_with("s.toml:2:1: `time = \"2h\"` is not a Slurm time limit"));
        assert!(e("[launcher]\nmem = \"8GB\"\n").starts_with("s.toml:2:1: `mem = \"8GB\"` is not a Slurm memory size"));
        assert!(e("[launcher]\ncpus_per_task = 0\n").contains("positive integer"));
        assert!(e("[launcher]\nextra_args = [\"--output=x\"]\n").contains("`--output` in `extra_args` is set by fisx"));
        assert!(
            e("[launcher]\ntime = \"5\"\nsignal_s = 300\n").starts_with("s.toml:3:1: the time-limit warning (300 s")
        );
        assert!(e("[launcher]\n[launcher.predictor]\ntime = \"1\"\n").starts_with("s.toml:3:1: the time-limit warning"));
        assert!(e("[launcher]\n[launcher.predictr]\n").contains("did you mean `predictor`?"));
    }
}
