//! The live dashboard (ratatui): a runs table, the selected run's loss curves, events and its
//! log. State ([`app`]) and drawing ([`view`]) are kept apart, and the runs folder is read
//! only through `rundir`; the terminal is restored on quit, on Ctrl-C and on panic (ratatui's init/restore
//! and its panic hook).

pub mod app;
pub mod results;
pub mod view;

pub use app::{App, Exit};

use crate::sweep::runner::Event;
use crate::sweep::Plan;
use anyhow::Result;
use crossterm::event::{self, Event as TermEvent, KeyEventKind};
use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{Receiver, TryRecvError};
use std::sync::Arc;
use std::time::{Duration, Instant};

/// Runs the dashboard loop until the user leaves; `feed` supplies scheduler events and says
/// whether the sweep is idle (nothing left to run).
fn event_loop(app: &mut App, mut feed: impl FnMut(&mut App) -> bool) -> Result<Exit> {
    let mut terminal = ratatui::init();
    let result = (|| -> Result<Exit> {
        let mut last_refresh = Instant::now();
        loop {
            terminal.draw(|f| view::draw(f, app))?;
            if event::poll(Duration::from_millis(100))? {
                match event::read()? {
                    TermEvent::Key(k) if k.kind == KeyEventKind::Press => app.on_key(k),
                    _ => {} // a resize is picked up by the next draw
                }
            }
            let idle = feed(app);
            if last_refresh.elapsed() >= Duration::from_millis(500) {
                app.refresh();
                app.poll_queue();
                last_refresh = Instant::now();
            }
            if let Some(exit) = app.exit {
                return Ok(exit);
            }
            if app.owner && idle != app.idle {
                // Idle: nothing to stop, q just leaves (actions still go to the sweep).
                app.idle = idle;
                app.controlling = !idle;
                if idle {
                    app.quit_prompt = false;
                    app.push_event(
                        "the sweep has nothing left to run: t retries, u resumes, X restarts; q leaves".into(),
                    );
                }
            }
        }
    })();
    ratatui::restore();
    result
}

/// The dashboard of a sweep this process runs. On `StopSweep` it sets `stop`; on
/// `Background` it sets `detach` when the sweep runs on a cluster (its jobs stay queued),
/// else `stop` (the runs checkpoint and a detached sweep resumes them).
pub fn run_sweep(
    plan: &Plan,
    root: &Path,
    rx: Receiver<Event>,
    stop: Arc<AtomicBool>,
    detach: Option<Arc<AtomicBool>>,
) -> Result<Exit> {
    let mut app = App::new(root.to_path_buf(), format!("fisx sweep {}", plan.name), true);
    app.cluster = detach.is_some();
    let (mut idle, mut done) = (false, false);
    let exit = event_loop(&mut app, |app| {
        loop {
            match rx.try_recv() {
                Ok(Event::Idle) => idle = true,
                Ok(ev) => {
                    if matches!(ev, Event::Started { .. }) {
                        idle = false;
                    }
                    app.push_event(ev.to_string());
                }
                Err(TryRecvError::Empty) => break,
                Err(TryRecvError::Disconnected) => {
                    done = true;
                    break;
                }
            }
        }
        idle || done
    })?;
    match (exit, detach) {
        (Exit::Background, Some(detach)) => detach.store(true, Ordering::SeqCst),
        (Exit::StopSweep | Exit::Background, _) => stop.store(true, Ordering::SeqCst),
        _ => {}
    }
    Ok(exit)
}

/// Shows the plan (`lines` as `plan_lines` writes them) before anything starts: Enter starts
/// the sweep, q or Esc leaves without starting it. The terminal is restored either way.
pub fn confirm_plan(lines: &[String], launcher: &str) -> Result<bool> {
    let mut terminal = ratatui::init();
    let mut scroll = 0usize;
    let result = (|| -> Result<bool> {
        loop {
            terminal.draw(|f| view::draw_plan(f, lines, scroll, launcher))?;
            if let TermEvent::Key(k) = event::read()? {
                if k.kind != KeyEventKind::Press {
                    continue;
                }
                match k.code {
                    crossterm::event::KeyCode::Enter => return Ok(true),
                    crossterm::event::KeyCode::Char('q') | crossterm::event::KeyCode::Esc => return Ok(false),
                    crossterm::event::KeyCode::Char('c')
                        if k.modifiers.contains(crossterm::event::KeyModifiers::CONTROL) =>
                    {
                        return Ok(false)
                    }
                    crossterm::event::KeyCode::Down | crossterm::event::KeyCode::Char('j') => {
                        scroll = (scroll + 1).min(lines.len().saturating_sub(1))
                    }
                    crossterm::event::KeyCode::Up | crossterm::event::KeyCode::Char('k') => {
                        scroll = scroll.saturating_sub(1)
                    }
                    crossterm::event::KeyCode::PageDown => scroll = (scroll + 20).min(lines.len().saturating_sub(1)),
                    crossterm::event::KeyCode::PageUp => scroll = scroll.saturating_sub(20),
                    _ => {}
                }
            }
        }
    })();
    ratatui::restore();
    result
}

/// The dashboard of any runs folder, read-only.
pub fn watch(root: &Path) -> Result<()> {
    let mut app = App::new(root.to_path_buf(), format!("fisx watch {}", root.display()), false);
    event_loop(&mut app, |_| false)?;
    Ok(())
}
