//! A progress line on stderr: redrawn in place on a terminal, a plain line every few seconds
//! otherwise (logs and CI stay readable).

use std::io::{IsTerminal, Write};
use std::time::{Duration, Instant};

pub struct Progress {
    label: String,
    total: u64,
    done: u64,
    start: Instant,
    last: Instant,
    tty: bool,
    quiet: bool,
}

impl Progress {
    pub fn new(label: &str, total: u64) -> Self {
        let now = Instant::now();
        Progress {
            label: label.to_string(),
            total,
            done: 0,
            start: now,
            last: now - Duration::from_secs(60),
            tty: std::io::stderr().is_terminal(),
            quiet: false,
        }
    }

    /// A progress that prints nothing (tests, library use).
    pub fn quiet() -> Self {
        let mut p = Progress::new("", 0);
        p.quiet = true;
        p
    }

    pub fn inc(&mut self, n: u64) {
        self.done += n;
        let every = if self.tty { Duration::from_millis(100) } else { Duration::from_secs(5) };
        if self.last.elapsed() >= every || self.done == self.total {
            self.last = Instant::now();
            self.draw();
        }
    }

    fn draw(&self) {
        if self.quiet {
            return;
        }
        let frac = if self.total > 0 { self.done as f64 / self.total as f64 } else { 1.0 };
        let secs = self.start.elapsed().as_secs_f64();
        let eta = if frac > 0.0 { secs / frac - secs } else { 0.0 };
        let width = 30;
        let filled = (frac * width as f64).round() as usize;
        let bar: String = "#".repeat(filled) + &"-".repeat(width - filled);
        let line =
            format!("{} [{bar}] {}/{} {:.0}s elapsed, {:.0}s left", self.label, self.done, self.total, secs, eta);
        let mut err = std::io::stderr().lock();
        if self.tty {
            let _ = write!(err, "\r{line}\x1b[K");
        } else {
            let _ = writeln!(err, "{line}");
        }
        let _ = err.flush();
    }

    pub fn finish(&self) {
        if !self.quiet && self.tty {
            eprintln!();
        }
    }
}
