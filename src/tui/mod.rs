//! The live dashboard (ratatui): a runs table, the selected run's loss curves, events and its
//! log. State ([`app`]) and drawing ([`view`]) are kept apart, and the runs folder is read
//! only through `rundir`; the terminal is restored on quit, on Ctrl-C and on panic (ratatui's init/restore
//! and its panic hook).

pub mod app;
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

/// Runs the dashboard loop until the user leaves; `feed` supplies scheduler events.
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
            let finished = feed(app);
            if last_refresh.elapsed() >= Duration::from_millis(500) {
                app.refresh();
                app.poll_queue();
                last_refresh = Instant::now();
            }
            if let Some(exit) = app.exit {
                return Ok(exit);
            }
            if finished && app.controlling {
                // Nothing left to stop: q now just leaves.
                app.controlling = false;
                app.quit_prompt = false;
                app.push_event("sweep finished; press q to leave".into());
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
    let mut done = false;
    let exit = event_loop(&mut app, |app| {
        loop {
            match rx.try_recv() {
                Ok(ev) => app.push_event(ev.to_string()),
                Err(TryRecvError::Empty) => break,
                Err(TryRecvError::Disconnected) => {
                    done = true;
                    break;
                }
            }
        }
        done
    })?;
    match (exit, detach) {
        (Exit::Background, Some(detach)) => detach.store(true, Ordering::SeqCst),
        (Exit::StopSweep | Exit::Background, _) => stop.store(true, Ordering::SeqCst),
        _ => {}
    }
    Ok(exit)
}

/// The dashboard of any runs folder, read-only.
pub fn watch(root: &Path) -> Result<()> {
    let mut app = App::new(root.to_path_buf(), format!("fisx watch {}", root.display()), false);
    event_loop(&mut app, |_| false)?;
    Ok(())
}
