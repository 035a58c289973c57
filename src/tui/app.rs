//! The dashboard's state and its update from keys and refreshes; drawing lives in view.rs.

use super::results::{self, ResultRow, SortBy};
use crate::rundir::control::{self, Action};
use crate::rundir::{curves, log_tail, scan, Curves, Results, RunState, RunView};
use crate::sweep::slurm::{self, QueueEntry};
use crossterm::event::{KeyCode, KeyEvent, KeyModifiers};
use std::collections::{BTreeSet, HashMap, VecDeque};
use std::path::PathBuf;
use std::time::{Duration, Instant};

/// How often the dashboard asks `squeue` (a cluster's controller is shared by everyone).
const QUEUE_POLL: Duration = Duration::from_secs(3);

/// What fills the dashboard between its header and footer.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum View {
    /// The runs table, the selected run's curves, events and log.
    Runs,
    /// The finished runs' measured numbers beside the paper's.
    Results,
    /// The marked runs' curves on one chart and the config keys in which they differ.
    Compare,
    /// The selected run's whole log, with its folder.
    Log,
}

/// How the runs table groups its rows (each group under a one-line summary).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Group {
    None,
    Dataset,
    Kind,
    Seed,
    State,
}

impl Group {
    pub fn next(self) -> Group {
        match self {
            Group::None => Group::Dataset,
            Group::Dataset => Group::Kind,
            Group::Kind => Group::Seed,
            Group::Seed => Group::State,
            Group::State => Group::None,
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            Group::None => "none",
            Group::Dataset => "dataset",
            Group::Kind => "kind",
            Group::Seed => "seed",
            Group::State => "state",
        }
    }

    /// The group a run falls in.
    pub fn key(self, r: &RunView) -> String {
        match self {
            Group::None => String::new(),
            Group::Dataset => r.dataset.clone(),
            Group::Kind => r.kind.name().to_string(),
            Group::Seed => format!("seed {}", r.seed),
            Group::State => r.state().name().to_string(),
        }
    }
}

/// Which runs the table shows, by state.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Filter {
    All,
    Active,
    Failed,
    Done,
    Waiting,
}

impl Filter {
    pub fn next(self) -> Filter {
        match self {
            Filter::All => Filter::Active,
            Filter::Active => Filter::Failed,
            Filter::Failed => Filter::Done,
            Filter::Done => Filter::Waiting,
            Filter::Waiting => Filter::All,
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            Filter::All => "all",
            Filter::Active => "running",
            Filter::Failed => "failed",
            Filter::Done => "done",
            Filter::Waiting => "pending or stopped",
        }
    }

    pub fn admits(self, s: RunState) -> bool {
        match self {
            Filter::All => true,
            Filter::Active => s == RunState::Running,
            Filter::Failed => s == RunState::Failed,
            Filter::Done => s == RunState::Done,
            Filter::Waiting => matches!(s, RunState::Pending | RunState::Stopped | RunState::Interrupted),
        }
    }
}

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
    /// The selection follows the running run (the first in table order) until the user moves
    /// it; `a` follows again. A sweep's dashboard then shows what is training now.
    pub follow: bool,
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
    pub view: View,
    /// Indices into `runs` of the rows shown, in table order (filtered and grouped).
    pub visible: Vec<usize>,
    pub group: Group,
    pub filter: Filter,
    /// Shows only runs whose name, model, kind or dataset contains this text (`/`).
    pub text_filter: String,
    /// `/` was pressed: keys type into `text_filter` until Enter or Esc.
    pub typing: bool,
    /// Run ids marked (space) for an action or the compare view.
    pub marked: BTreeSet<String>,
    /// An action waiting for y/n because it discards work, with its runs' ids.
    pub confirm: Option<(Action, Vec<String>)>,
    pub sort_by: SortBy,
    pub sort_desc: bool,
    pub result_rows: Vec<ResultRow>,
    pub result_selected: usize,
    /// Compare view: each marked run's name and curves.
    pub compared: Vec<(String, Curves)>,
    /// Compare view: the config keys in which the marked runs differ, with each run's value.
    pub config_diff: Vec<(String, Vec<String>)>,
    /// Compare view: test curves (else train).
    pub compare_test: bool,
    /// Log view: the selected run's whole log and how far it is scrolled.
    pub full_log: Vec<String>,
    pub log_scroll: usize,
    /// This process runs the sweep shown (its requests need no other sweep to act on them).
    pub owner: bool,
    /// The owning sweep has nothing left to run.
    pub idle: bool,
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
            follow: true,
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
            view: View::Runs,
            visible: Vec::new(),
            group: Group::None,
            filter: Filter::All,
            text_filter: String::new(),
            typing: false,
            marked: BTreeSet::new(),
            confirm: None,
            sort_by: SortBy::Name,
            sort_desc: false,
            result_rows: Vec::new(),
            result_selected: 0,
            compared: Vec::new(),
            config_diff: Vec::new(),
            compare_test: true,
            full_log: Vec::new(),
            log_scroll: 0,
            owner: controlling,
            idle: false,
        };
        app.refresh();
        app
    }

    /// Re-reads the runs folder (and what the open view shows).
    pub fn refresh(&mut self) {
        let keep = self.selected_run().map(|r| r.id.clone());
        self.runs = scan(&self.root);
        self.marked.retain(|id| self.runs.iter().any(|r| &r.id == id));
        self.layout();
        // The selection follows its run when rows move (a state group changed).
        if let Some(i) = keep.and_then(|id| self.visible.iter().position(|&v| self.runs[v].id == id)) {
            self.selected = i;
        }
        if self.selected >= self.visible.len() {
            self.selected = self.visible.len().saturating_sub(1);
        }
        if self.follow {
            self.select_running();
        }
        match self.view {
            View::Results => self.load_results(),
            View::Compare => self.load_compare(),
            _ => {}
        }
        self.refresh_selected();
    }

    /// Which runs the table shows and in what order.
    fn layout(&mut self) {
        let text = self.text_filter.to_lowercase();
        let matches = |r: &RunView| {
            text.is_empty()
                || [r.name.as_str(), r.model.as_str(), r.kind.name(), r.dataset.as_str()]
                    .iter()
                    .any(|f| f.to_lowercase().contains(&text))
        };
        let mut v: Vec<usize> = (0..self.runs.len())
            .filter(|&i| self.filter.admits(self.runs[i].state()) && matches(&self.runs[i]))
            .collect();
        if self.group != Group::None {
            // Stable: plan order within a group, groups in order of first appearance.
            let mut order: Vec<String> = Vec::new();
            for &i in &v {
                let k = self.group.key(&self.runs[i]);
                if !order.contains(&k) {
                    order.push(k);
                }
            }
            v.sort_by_key(|&i| order.iter().position(|k| *k == self.group.key(&self.runs[i])));
        }
        self.visible = v;
    }

    /// Moves the selection to the first running run shown, unless it is on one already (two
    /// runs side by side: it stays on the one it follows until that one ends).
    fn select_running(&mut self) {
        let running = |app: &App, pos: usize| app.runs[app.visible[pos]].state() == RunState::Running;
        if self.selected < self.visible.len() && running(self, self.selected) {
            return;
        }
        if let Some(pos) = (0..self.visible.len()).find(|&pos| running(self, pos)) {
            self.selected = pos;
        }
    }

    /// The run under the cursor.
    pub fn selected_run(&self) -> Option<&RunView> {
        self.visible.get(self.selected).and_then(|&i| self.runs.get(i))
    }

    /// One line per group: `lab: 17 runs · 12 done · 1 running · 4 pending`.
    pub fn group_summary(&self, key: &str) -> String {
        let members: Vec<&RunView> =
            self.visible.iter().map(|&i| &self.runs[i]).filter(|r| self.group.key(r) == key).collect();
        let mut counts: Vec<(RunState, usize)> = Vec::new();
        for r in &members {
            match counts.iter_mut().find(|(s, _)| *s == r.state()) {
                Some(c) => c.1 += 1,
                None => counts.push((r.state(), 1)),
            }
        }
        let parts: Vec<String> = counts.iter().map(|(s, n)| format!("{n} {s}")).collect();
        format!("{key}: {} runs · {}", members.len(), parts.join(" · "))
    }

    fn load_results(&mut self) {
        self.result_rows = results::rows(&self.runs, self.sort_by, self.sort_desc);
        if self.result_selected >= self.result_rows.len() {
            self.result_selected = self.result_rows.len().saturating_sub(1);
        }
    }

    /// The runs the compare view shows: the marked ones, in table order.
    fn compare_runs(&self) -> Vec<&RunView> {
        self.runs.iter().filter(|r| self.marked.contains(&r.id)).collect()
    }

    fn load_compare(&mut self) {
        let runs: Vec<RunView> = self.compare_runs().into_iter().cloned().collect();
        self.compared = runs.iter().map(|r| (r.name.clone(), curves(&r.dir))).collect();
        let flat: Vec<Vec<(String, String)>> = runs.iter().map(|r| flatten_config(&r.config.to_toml())).collect();
        let mut keys: Vec<String> = flat.iter().flat_map(|f| f.iter().map(|(k, _)| k.clone())).collect();
        keys.sort();
        keys.dedup();
        self.config_diff = keys
            .into_iter()
            .filter(|k| k != "name")
            .filter_map(|k| {
                let vals: Vec<String> = flat
                    .iter()
                    .map(|f| f.iter().find(|(fk, _)| *fk == k).map(|(_, v)| v.clone()).unwrap_or_else(|| "-".into()))
                    .collect();
                (vals.iter().any(|v| *v != vals[0])).then_some((k, vals))
            })
            .collect();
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
        if let Some(r) = self.selected_run().cloned() {
            self.curves = curves(&r.dir);
            self.log = log_tail(&r.dir, 50);
            self.results = match Results::read(&r.dir) {
                Ok(res) => res.map(|x| x.summary()),
                Err(e) => Some(vec![format!("cannot read: {e}")]),
            };
            self.config_text = r.config.to_toml();
            if self.view == View::Log {
                self.full_log = log_tail(&r.dir, usize::MAX);
            }
        }
    }

    /// The runs an action applies to: the marked ones, else the selected one.
    fn targets(&self) -> Vec<&RunView> {
        if self.marked.is_empty() {
            self.selected_run().into_iter().collect()
        } else {
            self.runs.iter().filter(|r| self.marked.contains(&r.id)).collect()
        }
    }

    /// Asks the sweep to act on the target runs, or says why it cannot.
    fn request(&mut self, action: Action) {
        let targets: Vec<(String, String)> = self.targets().iter().map(|r| (r.id.clone(), r.name.clone())).collect();
        if targets.is_empty() {
            return;
        }
        if let Some(r) = self.targets().iter().find(|r| r.job.is_some()) {
            let job = r.job.as_ref().map(|j| j.job_id.clone()).unwrap_or_default();
            self.push_event(format!(
                "{} runs as Slurm job {job}: stop it with `scancel {job}` or the sweep's --cancel, and run the sweep \
                 again to resume, retry or restart",
                r.name
            ));
            return;
        }
        let sweep_lock = self.root.join(crate::rundir::SWEEP_LOCK);
        if !self.owner && crate::atomic::PidLock::holder(&sweep_lock).is_none() {
            self.push_event(format!(
                "no sweep runs in {}: {} needs one (start it with `fisx sweep FILE`, which resumes and retries)",
                self.root.display(),
                action.name()
            ));
            return;
        }
        if action == Action::Restart && self.confirm.is_none() {
            self.confirm = Some((action, targets.iter().map(|t| t.0.clone()).collect()));
            return;
        }
        for (id, name) in targets {
            match control::send(&self.root, &id, action) {
                Ok(()) => self.push_event(format!("asked the sweep to {} {name}", action.name())),
                Err(e) => self.push_event(format!("cannot ask the sweep to {} {name}: {e:#}", action.name())),
            }
        }
    }

    fn open_view(&mut self, v: View) {
        if v == View::Compare && self.marked.len() < 2 {
            self.push_event("compare: mark two or more runs with space first".into());
            return;
        }
        self.view = v;
        self.log_scroll = 0;
        self.refresh();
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
        if self.typing {
            match k.code {
                KeyCode::Char(c) => self.text_filter.push(c),
                KeyCode::Backspace => {
                    self.text_filter.pop();
                }
                KeyCode::Enter => self.typing = false,
                KeyCode::Esc => {
                    self.text_filter.clear();
                    self.typing = false;
                }
                _ => {}
            }
            self.selected = 0;
            self.refresh();
            return;
        }
        if let Some((action, ids)) = self.confirm.clone() {
            if k.code == KeyCode::Char('y') {
                for id in ids {
                    let name = self.runs.iter().find(|r| r.id == id).map(|r| r.name.clone()).unwrap_or(id.clone());
                    match control::send(&self.root, &id, action) {
                        Ok(()) => self.push_event(format!("asked the sweep to {} {name}", action.name())),
                        Err(e) => self.push_event(format!("cannot ask the sweep to {} {name}: {e:#}", action.name())),
                    }
                }
            }
            self.confirm = None;
            return;
        }
        if self.help || self.details {
            if matches!(k.code, KeyCode::Esc | KeyCode::Enter | KeyCode::Char('?') | KeyCode::Char('q')) {
                self.help = false;
                self.details = false;
            }
            return;
        }
        let rows = match self.view {
            View::Results => self.result_rows.len(),
            _ => self.visible.len(),
        };
        match k.code {
            KeyCode::Up | KeyCode::Char('k') if self.view == View::Log => self.log_scroll += 1,
            KeyCode::Down | KeyCode::Char('j') if self.view == View::Log => {
                self.log_scroll = self.log_scroll.saturating_sub(1)
            }
            KeyCode::PageUp if self.view == View::Log => self.log_scroll += 20,
            KeyCode::PageDown if self.view == View::Log => self.log_scroll = self.log_scroll.saturating_sub(20),
            KeyCode::Up | KeyCode::Char('k') if self.view == View::Results => {
                self.result_selected = self.result_selected.saturating_sub(1)
            }
            KeyCode::Down | KeyCode::Char('j') if self.view == View::Results && self.result_selected + 1 < rows => {
                self.result_selected += 1
            }
            KeyCode::Up | KeyCode::Char('k') => {
                self.follow = false;
                self.selected = self.selected.saturating_sub(1);
                self.refresh_selected();
            }
            KeyCode::Down | KeyCode::Char('j') => {
                self.follow = false;
                if self.selected + 1 < rows {
                    self.selected += 1;
                    self.refresh_selected();
                }
            }
            KeyCode::Char('a') => {
                self.follow = true;
                self.refresh();
            }
            KeyCode::Enter if self.view == View::Runs => self.details = true,
            KeyCode::Tab => {
                self.focus = match self.focus {
                    Pane::Runs => Pane::Chart,
                    Pane::Chart => Pane::Events,
                    Pane::Events => Pane::Runs,
                }
            }
            KeyCode::Char(' ') => {
                self.follow = false;
                if let Some(id) = self.selected_run().map(|r| r.id.clone()) {
                    if !self.marked.remove(&id) {
                        self.marked.insert(id);
                    }
                    if self.selected + 1 < self.visible.len() {
                        self.selected += 1;
                        self.refresh_selected();
                    }
                }
            }
            KeyCode::Char('l') => self.log_scale = !self.log_scale,
            KeyCode::Char('r') => self.open_view(if self.view == View::Results { View::Runs } else { View::Results }),
            KeyCode::Char('c') => self.open_view(if self.view == View::Compare { View::Runs } else { View::Compare }),
            KeyCode::Char('o') => self.open_view(if self.view == View::Log { View::Runs } else { View::Log }),
            KeyCode::Char('s') if self.view == View::Results => {
                self.sort_by = self.sort_by.next();
                self.sort_desc = self.sort_by != SortBy::Name;
                self.load_results();
            }
            KeyCode::Char('S') if self.view == View::Results => {
                self.sort_desc = !self.sort_desc;
                self.load_results();
            }
            KeyCode::Char('v') if self.view == View::Compare => self.compare_test = !self.compare_test,
            KeyCode::Char('g') => {
                self.group = self.group.next();
                self.refresh();
            }
            KeyCode::Char('f') => {
                self.filter = self.filter.next();
                self.selected = 0;
                self.refresh();
            }
            KeyCode::Char('/') => self.typing = true,
            KeyCode::Char('x') => self.request(Action::Stop),
            KeyCode::Char('u') => self.request(Action::Resume),
            KeyCode::Char('t') => self.request(Action::Retry),
            KeyCode::Char('X') => self.request(Action::Restart),
            KeyCode::Char('?') => self.help = true,
            KeyCode::Esc if self.view != View::Runs => self.open_view(View::Runs),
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

/// A config.toml as `section.key = value` pairs, for the compare view's diff.
pub fn flatten_config(text: &str) -> Vec<(String, String)> {
    fn walk(prefix: &str, t: &toml::Table, out: &mut Vec<(String, String)>) {
        for (k, v) in t {
            let key = if prefix.is_empty() { k.clone() } else { format!("{prefix}.{k}") };
            match v {
                toml::Value::Table(sub) => walk(&key, sub, out),
                other => out.push((key, other.to_string())),
            }
        }
    }
    let mut out = Vec::new();
    if let Ok(t) = toml::from_str::<toml::Table>(text) {
        walk("", &t, &mut out);
    }
    out
}
