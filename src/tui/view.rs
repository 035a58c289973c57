//! Drawing the dashboard from [`App`]; no state changes here.

use super::app::{App, Group, Pane, View};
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

/// The footer: the keys of the open view, the most used first (the help lists them all).
fn footer_keys(app: &App, width: u16) -> &'static str {
    match app.view {
        View::Runs if width >= 118 => {
            "space mark  x stop  u resume  t retry  X restart  r results  c compare  o log  g group  f filter  / find  ? help  q quit"
        }
        View::Runs => "space mark  x stop  u resume  t retry  X restart  r results  c compare  ? all keys  q quit",
        View::Results => "↑↓ select  s sort by next column  S reverse  Esc back  ? help  q quit",
        View::Compare => "v train/test curves  l log scale  Esc back  ? help  q quit",
        View::Log => "↑↓ PgUp PgDn scroll  Esc back  ? help  q quit",
    }
}

pub fn draw(f: &mut Frame, app: &App) {
    let [header, body, footer] =
        Layout::vertical([Constraint::Length(1), Constraint::Min(8), Constraint::Length(1)]).areas(f.area());
    draw_header(f, app, header);
    match app.view {
        View::Runs => {
            let [table_area, lower] = Layout::vertical([Constraint::Percentage(48), Constraint::Min(6)]).areas(body);
            draw_table(f, app, table_area);
            let [chart, events] =
                Layout::horizontal([Constraint::Percentage(55), Constraint::Percentage(45)]).areas(lower);
            draw_chart(f, app, chart);
            draw_events(f, app, events);
        }
        View::Results => draw_results(f, app, body),
        View::Compare => draw_compare(f, app, body),
        View::Log => draw_log(f, app, body),
    }
    f.render_widget(
        Paragraph::new(footer_keys(app, footer.width)).style(Style::new().fg(Color::Black).bg(Color::Gray)),
        footer,
    );
    if let Some((action, ids)) = &app.confirm {
        draw_confirm(f, app, action.name(), ids);
    }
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

/// The runs pane's title: what the table shows (filter, text, grouping, marks).
fn runs_title(app: &App) -> String {
    let mut shown = Vec::new();
    if app.filter != super::app::Filter::All {
        shown.push(format!("showing {}", app.filter.name()));
    }
    if app.typing || !app.text_filter.is_empty() {
        shown.push(format!("matching \"{}\"{}", app.text_filter, if app.typing { "▏" } else { "" }));
    }
    if app.group != Group::None {
        shown.push(format!("by {}", app.group.name()));
    }
    if !app.marked.is_empty() {
        shown.push(format!("{} marked", app.marked.len()));
    }
    if app.follow && app.selected_run().is_some_and(|r| r.state() == RunState::Running) {
        shown.push("following the running run".into());
    }
    if shown.is_empty() {
        "runs".into()
    } else {
        format!("runs · {}", shown.join(" · "))
    }
}

fn draw_header(f: &mut Frame, app: &App, area: Rect) {
    let count = |s: RunState| app.runs.iter().filter(|r| r.state() == s).count();
    // Only the states some run is in (a narrow terminal has no room for zeros).
    let mut line = Line::from(vec![
        Span::styled(format!(" {} ", app.title), Style::new().bold()),
        Span::raw(format!("{} runs", app.runs.len())),
    ]);
    for (s, color) in [
        (RunState::Done, Color::Green),
        (RunState::Running, Color::Yellow),
        (RunState::Pending, Color::Reset),
        (RunState::Failed, Color::Red),
        (RunState::Stopped, Color::Magenta),
        (RunState::Interrupted, Color::Magenta),
    ] {
        let n = count(s);
        if n > 0 {
            line.push_span(Span::raw(", "));
            line.push_span(Span::styled(format!("{n} {s}"), Style::new().fg(color)));
        }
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
    // Grouped: a one-line summary per group above the table (at most a third of its height).
    let area = if app.group == Group::None {
        area
    } else {
        let mut keys: Vec<String> = Vec::new();
        for &i in &app.visible {
            let k = app.group.key(&app.runs[i]);
            if !keys.contains(&k) {
                keys.push(k);
            }
        }
        let n = (keys.len() as u16).min(area.height / 3);
        let [summary, rest] = Layout::vertical([Constraint::Length(n), Constraint::Min(3)]).areas(area);
        let lines: Vec<Line> = keys
            .iter()
            .map(|k| Line::from(Span::styled(format!(" {}", app.group_summary(k)), Style::new().fg(Color::Cyan))))
            .collect();
        f.render_widget(Paragraph::new(lines), summary);
        rest
    };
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
    let mut rows: Vec<Row> = Vec::new();
    let mut selected_row = None;
    let mut last_group: Option<String> = None;
    for (pos, &i) in app.visible.iter().enumerate() {
        let r = &app.runs[i];
        if app.group != Group::None {
            let key = app.group.key(r);
            if last_group.as_ref() != Some(&key) {
                rows.push(Row::new(vec![Cell::from(format!("▸ {key}"))]).style(Style::new().fg(Color::Cyan).bold()));
                last_group = Some(key);
            }
        }
        if pos == app.selected {
            selected_row = Some(rows.len());
        }
        let st = r.status.as_ref();
        let (state, style) = state_style(st.map(|_| r.state()));
        let frac =
            st.map(|s| if s.total_steps > 0 { s.step as f64 / s.total_steps as f64 } else { 0.0 }).unwrap_or(0.0);
        let frac = if r.state() == RunState::Done { 1.0 } else { frac };
        let stage = st.map(|s| s.stage.clone()).unwrap_or_else(|| "-".into());
        let loss = st.and_then(|s| s.last_loss).map(|l| format!("{l:.4}")).unwrap_or_else(|| "-".into());
        let mark = if app.marked.contains(&r.id) { "● " } else { "" };
        let mut cells = vec![Cell::from(format!("{mark}{}", r.name))];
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
        rows.push(Row::new(cells));
    }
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
        .block(pane_block(&runs_title(app), app.focus == Pane::Runs))
        .row_highlight_style(Style::new().bg(Color::DarkGray))
        .highlight_symbol("▶ ");
    let mut state = TableState::default().with_selected(selected_row);
    f.render_stateful_widget(table, area, &mut state);
}

/// A loss curve as the charts draw it: finite points, log10 of the loss when `log`.
fn scaled(pts: &[(f64, f64)], log: bool) -> Vec<(f64, f64)> {
    pts.iter()
        .filter(|p| p.1.is_finite() && (!log || p.1 > 0.0))
        .map(|&(x, y)| (x, if log { y.log10() } else { y }))
        .collect()
}

/// The axes' bounds (x0, x1, y0, y1) of the points, never empty.
fn bounds<'a>(points: impl Iterator<Item = &'a (f64, f64)>) -> (f64, f64, f64, f64) {
    let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
    for &(x, y) in points {
        (x0, x1, y0, y1) = (x0.min(x), x1.max(x), y0.min(y), y1.max(y));
    }
    if x1 <= x0 {
        x1 = x0 + 1.0;
    }
    if y1 <= y0 {
        y1 = y0 + 1e-3;
    }
    (x0, x1, y0, y1)
}

fn draw_chart(f: &mut Frame, app: &App, area: Rect) {
    let name = app.selected_run().map(|r| r.name.as_str()).unwrap_or("");
    let title = format!("loss{}: {name}", if app.log_scale { " (log10)" } else { "" });
    let (train, test) = (scaled(&app.curves.train, app.log_scale), scaled(&app.curves.test, app.log_scale));
    if train.is_empty() && test.is_empty() {
        let p = Paragraph::new("no metrics yet").block(pane_block(&title, app.focus == Pane::Chart));
        f.render_widget(p, area);
        return;
    }
    let (x0, x1, y0, y1) = bounds(train.iter().chain(&test));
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
    let Some(r) = app.selected_run() else { return };
    let area = popup(f, f.area().width.saturating_sub(6).min(100), f.area().height.saturating_sub(4));
    let mut text = vec![
        Line::from(Span::styled(r.name.clone(), Style::new().bold())),
        Line::from(format!("run {} in {}", r.id, r.dir.display())),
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

/// Every key of the dashboard, as the help screen and the README list them.
pub const KEYS: &[(&str, &str)] = &[
    ("↑ / ↓ or k / j", "select a run (scroll, in the log view)"),
    ("Enter", "details: status, Slurm job, results, config"),
    ("a", "follow the running run (moving the selection stops it)"),
    ("Tab", "switch pane"),
    ("space", "mark a run; x u t X then act on the marked runs"),
    ("x", "stop: checkpoint, and wait until resumed"),
    ("u", "resume a stopped or held-back run"),
    ("t", "retry a failed run from its last checkpoint"),
    ("X", "restart from scratch with the runs built on it (asks)"),
    ("r", "results: measured numbers beside the paper's"),
    ("s / S", "results: sort by the next column / reverse"),
    ("c", "compare the marked runs: curves and config diff"),
    ("v", "compare: test or train curves"),
    ("o", "the selected run's whole log and folder"),
    ("g", "group by dataset, kind, seed, state"),
    ("f", "filter: all, running, failed, done, waiting"),
    ("/", "filter by text in name, model, kind, dataset; Esc clears"),
    ("l", "log scale of the loss charts"),
    ("Esc", "back to the runs view"),
    ("?", "this help"),
    ("q", "quit (a running sweep asks: stop it, or leave it running)"),
    ("Ctrl-C", "stop the sweep (runs checkpoint; Slurm jobs cancelled)"),
];

fn draw_help(f: &mut Frame) {
    let area = popup(f, 76.min(f.area().width), KEYS.len() as u16 + 2);
    let lines: Vec<Line> = KEYS.iter().map(|(k, what)| Line::from(format!("{k:<16} {what}"))).collect();
    let p = Paragraph::new(lines).block(Block::bordered().title(" keys (Esc closes) "));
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

fn draw_confirm(f: &mut Frame, app: &App, action: &str, ids: &[String]) {
    let area = popup(f, 64, 7);
    let names: Vec<&str> =
        ids.iter().filter_map(|id| app.runs.iter().find(|r| &r.id == id)).map(|r| r.name.as_str()).collect();
    let listed = match names.len() {
        0..=2 => names.join(", "),
        n => format!("{}, {} and {} more", names[0], names[1], n - 2),
    };
    let lines = vec![
        Line::from(format!("{action} {} run(s) from scratch?", ids.len())),
        Line::from(listed),
        Line::from("Their folders, and those of the runs built on them, move to"),
        Line::from(".replaced/ in the runs folder, and they run again."),
        Line::from(vec![
            Span::styled(" y ", Style::new().reversed()),
            Span::raw(" yes   "),
            Span::styled(" any other key ", Style::new().reversed()),
            Span::raw(" no"),
        ]),
    ];
    f.render_widget(Paragraph::new(lines).block(Block::bordered().title(" discard work? ")), area);
}

fn draw_results(f: &mut Frame, app: &App, area: Rect) {
    let wide = area.width >= 110;
    let arrow = |by: super::results::SortBy, name: &str| {
        if app.sort_by == by {
            format!("{name} {}", if app.sort_desc { "▼" } else { "▲" })
        } else {
            name.to_string()
        }
    };
    use super::results::SortBy as B;
    let mut header = vec![arrow(B::Name, "run")];
    if wide {
        header.push("dataset".into());
    }
    header.extend([
        arrow(B::Ssim, "SSIM"),
        arrow(B::Success, "success [95%]"),
        arrow(B::Dtw, "DTW"),
        arrow(B::Latency, "ms"),
        arrow(B::Ranking, "top-3"),
        "paper".into(),
    ]);
    let cell = |v: &Option<(f64, String)>| v.as_ref().map(|x| x.1.clone()).unwrap_or_else(|| "-".into());
    let rows = app.result_rows.iter().map(|r| {
        let mut c = vec![Cell::from(r.name.clone())];
        if wide {
            c.push(Cell::from(r.dataset.clone()));
        }
        c.extend([
            Cell::from(cell(&r.ssim)),
            Cell::from(cell(&r.success)),
            Cell::from(cell(&r.dtw)),
            Cell::from(cell(&r.latency)),
            Cell::from(cell(&r.ranking)),
            Cell::from(r.paper.clone()),
        ]);
        Row::new(c)
    });
    let mut widths = vec![Constraint::Fill(1)];
    if wide {
        widths.push(Constraint::Length(8));
    }
    widths.extend([
        Constraint::Length(7),
        Constraint::Length(21),
        Constraint::Length(7),
        Constraint::Length(7),
        Constraint::Length(7),
        Constraint::Length(6),
    ]);
    let title = if app.result_rows.is_empty() {
        "results: no finished run has measured anything yet".to_string()
    } else {
        format!(
            "results of {} finished runs (the report's numbers; paper: its mean success or SSIM)",
            app.result_rows.len()
        )
    };
    let table = Table::new(rows, widths)
        .header(Row::new(header).style(Style::new().bold()))
        .block(pane_block(&title, true))
        .row_highlight_style(Style::new().bg(Color::DarkGray))
        .highlight_symbol("▶ ");
    let mut state = TableState::default().with_selected((!app.result_rows.is_empty()).then_some(app.result_selected));
    f.render_stateful_widget(table, area, &mut state);
}

/// Colours for the compare view's curves, one per marked run.
const CURVE_COLORS: [Color; 6] = [Color::Cyan, Color::Yellow, Color::Magenta, Color::Green, Color::Red, Color::Blue];

fn draw_compare(f: &mut Frame, app: &App, area: Rect) {
    let [chart_area, diff_area] = Layout::vertical([Constraint::Percentage(55), Constraint::Min(5)]).areas(area);
    let series: Vec<(String, Vec<(f64, f64)>)> = app
        .compared
        .iter()
        .map(|(name, c)| (name.clone(), scaled(if app.compare_test { &c.test } else { &c.train }, app.log_scale)))
        .collect();
    let split = if app.compare_test { "test" } else { "train" };
    let title = format!("{split} loss{} of {} runs", if app.log_scale { " (log10)" } else { "" }, series.len());
    let all: Vec<&(f64, f64)> = series.iter().flat_map(|s| s.1.iter()).collect();
    if all.is_empty() {
        f.render_widget(Paragraph::new(format!("no {split} metrics yet")).block(pane_block(&title, true)), chart_area);
    } else {
        let (x0, x1, y0, y1) = bounds(all.iter().copied());
        let datasets: Vec<Dataset> = series
            .iter()
            .enumerate()
            .map(|(i, (name, pts))| {
                Dataset::default()
                    .name(name.clone())
                    .marker(symbols::Marker::Braille)
                    .graph_type(GraphType::Line)
                    .style(Style::new().fg(CURVE_COLORS[i % CURVE_COLORS.len()]))
                    .data(pts)
            })
            .collect();
        let fmt = |v: f64| if app.log_scale { format!("{:.3}", 10f64.powf(v)) } else { format!("{v:.3}") };
        let chart = Chart::new(datasets)
            .block(pane_block(&title, true))
            .legend_position(Some(ratatui::widgets::LegendPosition::TopRight))
            .hidden_legend_constraints((Constraint::Percentage(90), Constraint::Percentage(90)))
            .x_axis(Axis::default().bounds([x0, x1]).labels([format!("{x0:.0}"), format!("{x1:.0}")]))
            .y_axis(Axis::default().bounds([y0, y1]).labels([fmt(y0), fmt(y1)]));
        f.render_widget(chart, chart_area);
    }
    let names: Vec<&str> = app.compared.iter().map(|(n, _)| n.as_str()).collect();
    let mut header = vec!["config key".to_string()];
    header.extend(names.iter().map(|n| n.to_string()));
    let rows = app.config_diff.iter().map(|(k, vals)| {
        let mut c = vec![Cell::from(k.clone())];
        c.extend(vals.iter().map(|v| Cell::from(v.clone())));
        Row::new(c)
    });
    let key_width = app.config_diff.iter().map(|(k, _)| k.len()).max().unwrap_or(10).max(10) as u16 + 1;
    let mut widths = vec![Constraint::Length(key_width)];
    widths.extend(names.iter().map(|_| Constraint::Fill(1)));
    let title = if app.config_diff.is_empty() {
        "config: the marked runs' configs are the same (but for their names)".to_string()
    } else {
        format!("config: the {} keys that differ", app.config_diff.len())
    };
    let table =
        Table::new(rows, widths).header(Row::new(header).style(Style::new().bold())).block(pane_block(&title, false));
    f.render_widget(table, diff_area);
}

fn draw_log(f: &mut Frame, app: &App, area: Rect) {
    let Some(r) = app.selected_run() else { return };
    let h = area.height.saturating_sub(3) as usize;
    let end = app.full_log.len().saturating_sub(app.log_scroll);
    let start = end.saturating_sub(h);
    let mut lines = vec![Line::from(Span::styled(format!("folder {}", r.dir.display()), Style::new().fg(Color::Cyan)))];
    lines.extend(app.full_log[start..end].iter().map(|l| Line::from(l.as_str())));
    let title = format!("log of {} (lines {}-{} of {})", r.name, start + 1, end, app.full_log.len());
    f.render_widget(Paragraph::new(lines).block(pane_block(&title, true)), area);
}

/// The plan screen before a sweep starts: its runs (scrollable), the estimate, the keys.
pub fn draw_plan(f: &mut Frame, lines: &[String], scroll: usize, launcher: &str) {
    let [body, footer] = Layout::vertical([Constraint::Min(3), Constraint::Length(1)]).areas(f.area());
    let (title, rest) = lines.split_first().map(|(t, r)| (t.as_str(), r)).unwrap_or(("plan", &[]));
    let (estimate, runs) = rest.split_last().map(|(e, r)| (e.as_str(), r)).unwrap_or(("", &[]));
    let h = body.height.saturating_sub(3) as usize;
    let mut text: Vec<Line> = Vec::new();
    if let Some((header, rows)) = runs.split_first() {
        text.push(Line::from(Span::styled(header.clone(), Style::new().bold())));
        let start = scroll.min(rows.len().saturating_sub(1));
        text.extend(rows.iter().skip(start).take(h.saturating_sub(2)).map(|l| {
            let style = if l.contains(" done ") { Style::new().fg(Color::DarkGray) } else { Style::new() };
            Line::from(Span::styled(l.clone(), style))
        }));
    }
    text.push(Line::from(Span::styled(estimate.to_string(), Style::new().fg(Color::Cyan))));
    let block = Block::bordered().title(format!(" {title} · launcher: {launcher} "));
    f.render_widget(Paragraph::new(text).block(block), body);
    f.render_widget(
        Paragraph::new("Enter start the sweep  ↑↓ PgUp PgDn scroll  q leave without starting")
            .style(Style::new().fg(Color::Black).bg(Color::Gray)),
        footer,
    );
}
