//! The dashboard's state and its update from keys and refreshes; drawing lives in view.rs.

use crate::rundir::{curves, log_tail, scan, Curves, Results, RunView};
use crate::sweep::slurm::{self, QueueEntry};
use crossterm::event::{KeyCode, KeyEvent, KeyModifiers};
use std::collections::{HashMap, VecDeque};
use std::path::PathBuf;
use std::time::{Duration, Instant};

/// How often the dashboard asks `squeue` (a cluster's controller is shared by everyone).
const QUEUE_POLL: Duration = Duration::from_secs(3);

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Pane {
    Runs,
    Chart,
    Events,
}

/// What the user asked for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Exit {
    /// Leave: the sweep (if this process runs one) is stopped, its runs checkpoint.
    StopSweep,
    /// Leave the sweep running without this dashboard (on a cluster: its jobs stay queued).
    Background,
    /// Watching only: just leave.
    Quit,
}

pub struct App {
    pub root: PathBuf,
    pub title: String,
    /// True when this process runs the sweep (q then asks what to do with it).
    pub controlling: bool,
    /// The sweep's runs are Slurm jobs (the quit prompt offers to cancel them or leave them).
    pub cluster: bool,
    /// What `squeue` last said about the runs' jobs, by job id.
    pub jobs: HashMap<String, QueueEntry>,
    last_queue_poll: Option<Instant>,
    pub runs: Vec<RunView>,
    pub selected: usize,
    pub focus: Pane,
    pub log_scale: bool,
    pub help: bool,
    pub details: bool,
    pub quit_prompt: bool,
    pub events: VecDeque<String>,
    pub curves: Curves,
    pub log: Vec<String>,
    /// The selected run's results (a line each) once it has written them, or why they cannot
    /// be read.
    pub results: Option<Vec<String>>,
    /// The selected run's config.toml as written.
    pub config_text: String,
    pub exit: Option<Exit>,
}

impl App {
    pub fn new(root: PathBuf, title: String, controlling: bool) -> Self {
        let mut app = App {
            root,
            title,
            controlling,
            cluster: false,
            jobs: HashMap::new(),
            last_queue_poll: None,
            runs: Vec::new(),
            selected: 0,
            focus: Pane::Runs,
            log_scale: false,
            help: false,
            details: false,
            quit_prompt: false,
            events: VecDeque::new(),
            curves: Curves::default(),
            log: Vec::new(),
            results: None,
            config_text: String::new(),
            exit: None,
        };
        app.refresh();
        app
    }

    /// Re-reads the runs folder.
    pub fn refresh(&mut self) {
        self.runs = scan(&self.root);
        if self.selected >= self.runs.len() {
            self.selected = self.runs.len().saturating_sub(1);
        }
        self.refresh_selected();
    }

    /// Asks `squeue` about the runs' open jobs, at most every few seconds.
    pub fn poll_queue(&mut self) {
        let open: Vec<String> = self
            .runs
            .iter()
            .filter_map(|r| r.job.as_ref())
            .filter(|j| j.ended.is_none())
            .map(|j| j.job_id.clone())
            .collect();
        if !open.is_empty() && self.last_queue_poll.is_none_or(|t| t.elapsed() >= QUEUE_POLL) {
            self.last_queue_poll = Some(Instant::now());
            match slurm::query(&open) {
                Ok(q) => self.jobs = q,
                Err(e) => {
                    let line = format!("cannot read the Slurm queue: {e}");
                    if self.events.back() != Some(&line) {
                        self.push_event(line);
                    }
                }
            }
        }
    }

    /// The Slurm job of a run and its state: live from the queue, else as last recorded.
    pub fn job_of(&self, r: &RunView) -> Option<(String, Option<QueueEntry>)> {
        let job = r.job.as_ref()?;
        let entry =
            self.jobs.get(&job.job_id).cloned().or_else(|| {
                job.ended.as_ref().map(|e| QueueEntry { state: e.state.clone(), reason: e.reason.clone() })
            });
        Some((job.job_id.clone(), entry))
    }

    pub fn refresh_selected(&mut self) {
        if let Some(r) = self.runs.get(self.selected) {
            self.curves = curves(&r.dir);
            self.log = log_tail(&r.dir, 50);
            self.results = match Results::read(&r.dir) {
                Ok(res) => res.map(|x| x.summary()),
                Err(e) => Some(vec![format!("cannot read: {e}")]),
            };
            self.config_text = r.config.to_toml();
        }
    }

    pub fn push_event(&mut self, line: String) {
        self.events.push_back(line);
        while self.events.len() > 200 {
            self.events.pop_front();
        }
    }

    pub fn on_key(&mut self, k: KeyEvent) {
        if k.code == KeyCode::Char('c') && k.modifiers.contains(KeyModifiers::CONTROL) {
            self.exit = Some(if self.controlling { Exit::StopSweep } else { Exit::Quit });
            return;
        }
        if self.quit_prompt {
            match k.code {
                KeyCode::Char('s') => self.exit = Some(Exit::StopSweep),
                KeyCode::Char('b') => self.exit = Some(Exit::Background),
                KeyCode::Esc | KeyCode::Char('n') => self.quit_prompt = false,
                _ => {}
            }
            return;
        }
        if self.help || self.details {
            if matches!(k.code, KeyCode::Esc | KeyCode::Enter | KeyCode::Char('?') | KeyCode::Char('q')) {
                self.help = false;
                self.details = false;
            }
            return;
        }
        match k.code {
            KeyCode::Up | KeyCode::Char('k') => {
                self.selected = self.selected.saturating_sub(1);
                self.refresh_selected();
            }
            KeyCode::Down | KeyCode::Char('j') if self.selected + 1 < self.runs.len() => {
                self.selected += 1;
                self.refresh_selected();
            }
            KeyCode::Enter => self.details = true,
            KeyCode::Tab => {
                self.focus = match self.focus {
                    Pane::Runs => Pane::Chart,
                    Pane::Chart => Pane::Events,
                    Pane::Events => Pane::Runs,
                }
            }
            KeyCode::Char('l') => self.log_scale = !self.log_scale,
            KeyCode::Char('?') => self.help = true,
            KeyCode::Char('q') | KeyCode::Esc => {
                if self.controlling {
                    self.quit_prompt = true;
                } else {
                    self.exit = Some(Exit::Quit);
                }
            }
            _ => {}
        }
    }
}
