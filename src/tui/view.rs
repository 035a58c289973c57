//! Drawing the dashboard from [`App`]; no state changes here.

use super::app::{App, Pane};
use crate::rundir::RunState;
use ratatui::layout::{Constraint, Flex, Layout, Rect};
use ratatui::style::{Color, Modifier, Style, Stylize};
use ratatui::symbols;
use ratatui::text::{Line, Span};
use ratatui::widgets::{
    Axis, Block, Borders, Cell, Chart, Clear, Dataset, GraphType, Paragraph, Row, Table, TableState, Wrap,
};
use ratatui::Frame;

fn state_style(s: Option<RunState>) -> (String, Style) {
    match s {
        Some(RunState::Done) => ("done".into(), Style::new().fg(Color::Green)),
        Some(RunState::Running) => ("running".into(), Style::new().fg(Color::Yellow)),
        Some(RunState::Failed) => ("failed".into(), Style::new().fg(Color::Red).add_modifier(Modifier::BOLD)),
        Some(RunState::Stopped) => ("stopped".into(), Style::new().fg(Color::Magenta)),
        Some(RunState::Interrupted) => ("interrupted".into(), Style::new().fg(Color::Magenta)),
        Some(RunState::Pending) | None => ("pending".into(), Style::new().fg(Color::DarkGray)),
    }
}

/// squeue's short state codes, for the narrow table.
fn short_state(s: &str) -> &str {
    match s {
        "PENDING" => "PD",
        "RUNNING" => "R",
        "COMPLETING" => "CG",
        "COMPLETED" => "CD",
        "FAILED" => "F",
        "TIMEOUT" => "TO",
        "CANCELLED" => "CA",
        "REQUEUED" => "RQ",
        "NODE_FAIL" => "NF",
        "OUT_OF_MEMORY" => "OOM",
        "PREEMPTED" => "PR",
        "SUSPENDED" => "S",
        other => other,
    }
}

fn bar(frac: f64, width: usize) -> String {
    let filled = ((frac.clamp(0.0, 1.0)) * width as f64).round() as usize;
    format!("{}{}", "█".repeat(filled), "░".repeat(width - filled))
}

fn eta(s: Option<f64>) -> String {
    match s {
        Some(v) if v.is_finite() && v > 0.5 => {
            let v = v.round() as u64;
            if v >= 3600 {
                format!("{}h{:02}m", v / 3600, v % 3600 / 60)
            } else if v >= 60 {
                format!("{}m{:02}s", v / 60, v % 60)
            } else {
                format!("{v}s")
            }
        }
        Some(_) => "0s".into(),
        None => "-".into(),
    }
}

fn pane_block(title: &str, focused: bool) -> Block<'static> {
    let b = Block::new().borders(Borders::ALL).title(format!(" {title} "));
    if focused {
        b.border_style(Style::new().fg(Color::Cyan))
    } else {
        b
    }
}

pub fn draw(f: &mut Frame, app: &App) {
    let [header, table_area, lower, footer] = Layout::vertical([
        Constraint::Length(1),
        Constraint::Percentage(45),
        Constraint::Min(6),
        Constraint::Length(1),
    ])
    .areas(f.area());
    draw_header(f, app, header);
    draw_table(f, app, table_area);
    let [chart, events] = Layout::horizontal([Constraint::Percentage(55), Constraint::Percentage(45)]).areas(lower);
    draw_chart(f, app, chart);
    draw_events(f, app, events);
    let keys = if app.controlling {
        "↑↓ select  Enter details  Tab pane  l log scale  ? help  q quit"
    } else {
        "↑↓ select  Enter details  Tab pane  l log scale  ? help  q quit (watching only)"
    };
    f.render_widget(Paragraph::new(keys).style(Style::new().fg(Color::Black).bg(Color::Gray)), footer);
    if app.details {
        draw_details(f, app);
    }
    if app.help {
        draw_help(f);
    }
    if app.quit_prompt {
        draw_quit(f, app.cluster);
    }
}

fn draw_header(f: &mut Frame, app: &App, area: Rect) {
    let count = |s: RunState| app.runs.iter().filter(|r| r.state() == s).count();
    let pending = count(RunState::Pending);
    let interrupted = count(RunState::Interrupted);
    let mut line = Line::from(vec![
        Span::styled(format!(" {} ", app.title), Style::new().bold()),
        Span::raw(format!("{} runs: ", app.runs.len())),
        Span::styled(format!("{} done", count(RunState::Done)), Style::new().fg(Color::Green)),
        Span::raw(", "),
        Span::styled(format!("{} running", count(RunState::Running)), Style::new().fg(Color::Yellow)),
        Span::raw(format!(", {pending} pending, ")),
        Span::styled(format!("{} failed", count(RunState::Failed)), Style::new().fg(Color::Red)),
        Span::raw(format!(", {} stopped", count(RunState::Stopped))),
    ]);
    if interrupted > 0 {
        line.push_span(Span::styled(format!(", {interrupted} interrupted"), Style::new().fg(Color::Magenta)));
    }
    let queued =
        app.runs.iter().filter_map(|r| app.job_of(r)).filter(|(_, q)| q.as_ref().is_some_and(|q| q.active())).count();
    let jobs = format!(" · {queued} Slurm jobs queued or running");
    if queued > 0 && line.width() + jobs.chars().count() <= area.width as usize {
        line.push_span(Span::raw(jobs));
    }
    f.render_widget(Paragraph::new(line), area);
}

fn draw_table(f: &mut Frame, app: &App, area: Rect) {
    let wide = area.width >= 110;
    let jobs = app.runs.iter().any(|r| r.job.is_some());
    let mut header: Vec<&str> = if wide {
        vec!["name", "model", "dataset", "seed", "stage", "status", "progress", "loss", "ETA"]
    } else {
        vec!["name", "stage", "status", "progress", "loss", "ETA"]
    };
    if jobs {
        header.push("slurm job");
    }
    let rows = app.runs.iter().map(|r| {
        let st = r.status.as_ref();
        let (state, style) = state_style(st.map(|_| r.state()));
        let frac =
            st.map(|s| if s.total_steps > 0 { s.step as f64 / s.total_steps as f64 } else { 0.0 }).unwrap_or(0.0);
        let frac = if r.state() == RunState::Done { 1.0 } else { frac };
        let stage = st.map(|s| s.stage.clone()).unwrap_or_else(|| "-".into());
        let loss = st.and_then(|s| s.last_loss).map(|l| format!("{l:.4}")).unwrap_or_else(|| "-".into());
        let mut cells = vec![Cell::from(r.name.clone())];
        if wide {
            cells.push(Cell::from(r.model.clone()));
            cells.push(Cell::from(r.dataset.clone()));
            cells.push(Cell::from(r.seed.to_string()));
        }
        cells.extend([
            Cell::from(stage),
            Cell::from(state).style(style),
            Cell::from(format!("{} {:>3.0}%", bar(frac, 8), 100.0 * frac)),
            Cell::from(loss),
            Cell::from(eta(st.and_then(|s| s.eta_s))),
        ]);
        if jobs {
            let text = match app.job_of(r) {
                None => "-".to_string(),
                Some((id, None)) => id,
                Some((id, Some(q))) if wide && q.state == "PENDING" => format!("{id} PENDING {}", q.reason),
                Some((id, Some(q))) if wide => format!("{id} {}", q.state),
                Some((id, Some(q))) => format!("{id} {}", short_state(&q.state)),
            };
            cells.push(Cell::from(text));
        }
        Row::new(cells)
    });
    let mut widths: Vec<Constraint> = if wide {
        vec![
            Constraint::Fill(1),
            Constraint::Length(19),
            Constraint::Length(7),
            Constraint::Length(4),
            Constraint::Length(8),
            Constraint::Length(7),
            Constraint::Length(13),
            Constraint::Length(7),
            Constraint::Length(6),
        ]
    } else {
        vec![
            Constraint::Fill(1),
            Constraint::Length(8),
            Constraint::Length(7),
            Constraint::Length(13),
            Constraint::Length(7),
            Constraint::Length(6),
        ]
    };
    if jobs {
        // The job column takes its room from the model's (the name matters more).
        if wide {
            widths[1] = Constraint::Length(12);
        }
        widths.push(Constraint::Length(if wide { 22 } else { 10 }));
    }
    let table = Table::new(rows, widths)
        .header(Row::new(header).style(Style::new().bold()))
        .block(pane_block("runs", app.focus == Pane::Runs))
        .row_highlight_style(Style::new().bg(Color::DarkGray))
        .highlight_symbol("▶ ");
    let mut state = TableState::default().with_selected(if app.runs.is_empty() { None } else { Some(app.selected) });
    f.render_stateful_widget(table, area, &mut state);
}

fn draw_chart(f: &mut Frame, app: &App, area: Rect) {
    let name = app.runs.get(app.selected).map(|r| r.name.as_str()).unwrap_or("");
    let title = format!("loss{}: {name}", if app.log_scale { " (log10)" } else { "" });
    let tf = |pts: &[(f64, f64)]| -> Vec<(f64, f64)> {
        pts.iter()
            .filter(|p| p.1.is_finite() && (!app.log_scale || p.1 > 0.0))
            .map(|&(x, y)| (x, if app.log_scale { y.log10() } else { y }))
            .collect()
    };
    let (train, test) = (tf(&app.curves.train), tf(&app.curves.test));
    if train.is_empty() && test.is_empty() {
        let p = Paragraph::new("no metrics yet").block(pane_block(&title, app.focus == Pane::Chart));
        f.render_widget(p, area);
        return;
    }
    let all = train.iter().chain(&test);
    let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
    for &(x, y) in all {
        x0 = x0.min(x);
        x1 = x1.max(x);
        y0 = y0.min(y);
        y1 = y1.max(y);
    }
    if x1 <= x0 {
        x1 = x0 + 1.0;
    }
    if y1 <= y0 {
        y1 = y0 + 1e-3;
    }
    let fmt = |v: f64| if app.log_scale { format!("{:.3}", 10f64.powf(v)) } else { format!("{v:.3}") };
    let datasets = vec![
        Dataset::default()
            .name("train")
            .marker(symbols::Marker::Braille)
            .graph_type(GraphType::Line)
            .style(Style::new().fg(Color::Cyan))
            .data(&train),
        Dataset::default()
            .name("test")
            .marker(symbols::Marker::Dot)
            .graph_type(GraphType::Scatter)
            .style(Style::new().fg(Color::Yellow))
            .data(&test),
    ];
    let chart = Chart::new(datasets)
        .block(pane_block(&title, app.focus == Pane::Chart))
        .x_axis(Axis::default().bounds([x0, x1]).labels([format!("{x0:.0}"), format!("{x1:.0}")]))
        .y_axis(Axis::default().bounds([y0, y1]).labels([fmt(y0), fmt(y1)]));
    f.render_widget(chart, area);
}

fn draw_events(f: &mut Frame, app: &App, area: Rect) {
    let h = area.height.saturating_sub(2) as usize;
    let mut lines: Vec<Line> = app.events.iter().rev().take(h / 2).rev().map(|e| Line::from(e.as_str())).collect();
    let room = h.saturating_sub(lines.len());
    if room > 0 && !app.log.is_empty() {
        lines.push(Line::from(Span::styled("— log of the selected run —", Style::new().fg(Color::DarkGray))));
        lines.extend(app.log.iter().rev().take(room.saturating_sub(1)).rev().map(|l| Line::from(l.as_str())));
    }
    f.render_widget(
        Paragraph::new(lines).block(pane_block("events", app.focus == Pane::Events)).wrap(Wrap { trim: true }),
        area,
    );
}

fn popup(f: &mut Frame, w: u16, h: u16) -> Rect {
    let [v] = Layout::vertical([Constraint::Length(h)]).flex(Flex::Center).areas(f.area());
    let [r] = Layout::horizontal([Constraint::Length(w)]).flex(Flex::Center).areas(v);
    f.render_widget(Clear, r);
    r
}

fn draw_details(f: &mut Frame, app: &App) {
    let Some(r) = app.runs.get(app.selected) else { return };
    let area = popup(f, f.area().width.saturating_sub(6).min(100), f.area().height.saturating_sub(4));
    let mut text = vec![
        Line::from(Span::styled(r.name.clone(), Style::new().bold())),
        Line::from(format!("run {} in this runs folder", r.id)),
    ];
    if let Some(s) = &r.status {
        text.push(Line::from(format!(
            "{:?} · {} · step {}/{} · {}",
            r.state(),
            s.stage,
            s.step,
            s.total_steps,
            s.message
        )));
    }
    if let Some((id, q)) = app.job_of(r) {
        let state = q.map(|q| q.describe()).unwrap_or_else(|| "not in the queue".into());
        text.push(Line::from(format!("Slurm job {id}: {state}")));
    }
    if let Some(res) = &app.results {
        text.push(Line::from(""));
        text.push(Line::from(Span::styled("results", Style::new().bold())));
        text.extend(res.iter().map(|l| Line::from(l.clone())));
    }
    text.push(Line::from(""));
    text.push(Line::from(Span::styled("config.toml", Style::new().bold())));
    text.extend(app.config_text.lines().map(|l| Line::from(l.to_string())));
    let p = Paragraph::new(text).block(Block::bordered().title(" details (Esc closes) ")).wrap(Wrap { trim: false });
    f.render_widget(p, area);
}

fn draw_help(f: &mut Frame) {
    let area = popup(f, 52, 13);
    let lines = [
        "↑ / ↓ or k / j   select a run",
        "Enter            details: status, results, config",
        "Tab              switch pane",
        "l                toggle log scale of the loss chart",
        "?                this help",
        "q                quit (a sweep asks: stop or background)",
        "Ctrl-C           stop the sweep (runs checkpoint;",
        "                 Slurm jobs are cancelled)",
    ];
    let p = Paragraph::new(lines.iter().map(|l| Line::from(*l)).collect::<Vec<_>>())
        .block(Block::bordered().title(" keys (Esc closes) "));
    f.render_widget(p, area);
}

fn draw_quit(f: &mut Frame, cluster: bool) {
    let area = popup(f, 64, 6);
    let (stop, leave) = if cluster {
        (" cancel the Slurm jobs (runs checkpoint, resume later)", " leave: the jobs stay queued on the cluster")
    } else {
        (" stop the sweep (runs checkpoint, resume later)", " leave it running in the background")
    };
    let lines = vec![
        Line::from("Quit the dashboard:"),
        Line::from(vec![Span::styled(" s ", Style::new().reversed()), Span::raw(stop)]),
        Line::from(vec![Span::styled(" b ", Style::new().reversed()), Span::raw(leave)]),
        Line::from(vec![Span::styled(" Esc ", Style::new().reversed()), Span::raw(" stay")]),
    ];
    f.render_widget(Paragraph::new(lines).block(Block::bordered().title(" quit? ")), area);
}
