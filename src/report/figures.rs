//! The report's figures, drawn with plotters into PNGs (text in the bundled font).

use super::collect::Record;
use crate::data::truth::Replay;
use crate::data::{Dataset, SequenceSampler, Split};
use crate::eval::{ClosedLoopResult, Trial};
use crate::models::Predictor;
use crate::nn::layers::Mode;
use crate::nn::params::ParamStore;
use crate::nn::tensor::*;
use crate::plot::{self, FONT};
use crate::rundir::results::PolicyResults;
use crate::rundir::{self, Kind, KindConfig, RunConfig, RunState};
use crate::sim::world::MaskId;
use crate::sim::Renderer;
use anyhow::{anyhow, Result};
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use rand::rngs::StdRng;
use rand::SeedableRng;
use std::path::Path;

/// One colour per row of the closed-loop tables, in their order, in every figure: the ablation's
/// thirteen rows (seven models, three controls, three references) each get their own.
const COLORS: [RGBColor; 14] = [
    RGBColor(228, 26, 28),
    RGBColor(55, 126, 184),
    RGBColor(77, 175, 74),
    RGBColor(152, 78, 163),
    RGBColor(255, 127, 0),
    RGBColor(166, 86, 40),
    RGBColor(247, 129, 191),
    RGBColor(110, 110, 110),
    RGBColor(140, 140, 20),
    RGBColor(23, 190, 207),
    RGBColor(0, 0, 128),
    RGBColor(128, 0, 0),
    RGBColor(0, 128, 100),
    RGBColor(220, 170, 0),
];

/// The names of `COLORS`, for captions that key a figure by colour.
const COLOR_NAMES: [&str; COLORS.len()] = [
    "red", "blue", "green", "purple", "orange", "brown", "pink", "grey", "olive", "cyan", "navy", "maroon", "teal",
    "gold",
];

fn e<E: std::fmt::Debug>(err: E) -> anyhow::Error {
    anyhow!("plotting: {err:?}")
}

/// Writes every figure the runs have data for; returns (file name, caption).
pub fn write_all(recs: &[Record], out: &Path) -> Result<Vec<(String, String)>> {
    plot::init_fonts();
    let mut figs = Vec::new();
    let mut datasets: Vec<String> =
        recs.iter().filter(|r| r.kind != Kind::Dataset).map(|r| r.dataset.clone()).collect();
    datasets.sort();
    datasets.dedup();
    for d in &datasets {
        let here: Vec<&Record> = recs.iter().filter(|r| &r.dataset == d).collect();
        let name = format!("curves_{d}.png");
        match curves(&here, &out.join(&name))? {
            Some(seeds) if seeds.len() == 1 => figs.push((
                name,
                format!(
                    "Training curves on `{d}`: training loss (blue line) and held-out test loss (red points) on \
                     one log axis per panel"
                ),
            )),
            Some(seeds) => {
                let key: Vec<String> = seeds
                    .iter()
                    .enumerate()
                    .map(|(i, seed)| format!("seed {seed} {}", COLOR_NAMES[i % COLORS.len()]))
                    .collect();
                figs.push((
                    name,
                    format!(
                        "Training curves on `{d}`, one panel per run over its seeds (train line, test points; log \
                         scale): {}",
                        key.join(", ")
                    ),
                ))
            }
            None => {}
        }
        let name = format!("critic_ranking_{d}.png");
        if ranking_curves(&here, &out.join(&name))? {
            figs.push((
                name,
                format!(
                    "Held-out ranking over training on `{d}`: how often each critic puts the expert's action in the top 3 \
                     of 16 (dashed: chance; dotted: ranking by the expert's noise-free command)"
                ),
            ));
        }
        let name = format!("counterfactual_curve_{d}.png");
        if counterfactual_curves(&here, &out.join(&name))? {
            figs.push((
                name,
                format!(
                    "Counterfactual quality over training on `{d}`: each predictor's action sensitivity, |I(+15 deg) - \
                     I(-15 deg)| as a share of the rendered truth's, at its test evaluations against training minutes \
                     (dashed: half the truth's)"
                ),
            ));
        }
        let name = format!("success_{d}.png");
        match success_bars(&here, &out.join(&name))? {
            Some(Bars::Standard) => figs.push((name, format!("Success rates on `{d}` with Wilson 95% intervals"))),
            Some(Bars::BothProtocols) => figs.push((
                name,
                format!(
                    "Success rates on `{d}` with Wilson 95% intervals: each model's standard trials (solid) and its hard \
                     trials (pale, an extension), the same scenarios for every model"
                ),
            )),
            None => {}
        }
        let name = format!("trajectories_{d}.png");
        if trajectories(&here, &out.join(&name), false)? {
            figs.push((
                name,
                format!(
                    "Top-down rollouts on `{d}` (paper Figure 5) on a map of each room: the expert from the same start in \
                     black, the target, furniture and obstacle filled, the target's success zone dashed (within {gap} m of its \
                     surface, with the target in view: where the expert stops), an asterisk at each model's end, a 1 m bar",
                    gap = crate::sim::task::SUCCESS_DISTANCE
                ),
            ));
        }
        let name = format!("distractor_{d}.png");
        if trajectories(&here, &out.join(&name), true)? {
            figs.push((name, format!("Rollouts with a look-alike distractor on `{d}` (the distractor DTW figure)")));
        }
        let name = format!("futures_{d}.png");
        if futures(&here, &out.join(&name))? {
            figs.push((name, format!(
                    "Predicted futures on `{d}` (paper Figure 3): heading changes -15..+15 degrees at R = 0.2 m, the current \
                     image in the middle; the top row is the simulator's rendering of the same turns (generated data), \
                     then one row per predictor"
                )));
        }
        let name = format!("predictions_{d}.png");
        if side_by_side(&here, &out.join(&name))? {
            figs.push((
                name,
                format!("Test predictions on `{d}` (paper Figure 6): current, true next, each predictor's output"),
            ));
        }
    }
    for study in super::efficiency::studies(recs) {
        let name = format!("data_efficiency_{}.png", study.preset);
        if data_efficiency(recs, &study, &out.join(&name))? {
            figs.push((
                name,
                format!(
                    "Closed-loop success on `{}` against the demonstrations per class trained on (standard protocol, \
                     trials pooled over seeds; bars: Wilson 95% intervals, offset sideways so that they do not overlap)",
                    study.preset
                ),
            ));
        }
    }
    Ok(figs)
}

/// Success against demonstrations, a line per model with its intervals; the legend in its own
/// column.
fn data_efficiency(recs: &[Record], study: &super::efficiency::Study, path: &Path) -> Result<bool> {
    let rows = super::efficiency::rows_with_data(recs, study);
    let lines: Vec<(String, Vec<super::efficiency::Point>)> = rows
        .iter()
        .map(|r| (r.label.clone(), super::efficiency::curve(recs, study, r)))
        .filter(|(_, c)| !c.is_empty())
        .collect();
    if lines.is_empty() {
        return Ok(false);
    }
    let xmax = study.points.iter().map(|p| p.0).max().unwrap_or(1) as f64;
    let root = BitMapBackend::new(path, (940, 440)).into_drawing_area();
    root.fill(&WHITE).map_err(e)?;
    let (plot, legend) = root.split_horizontally(700);
    let mut chart = ChartBuilder::on(&plot)
        .caption(format!("success against demonstrations, {}", study.preset), (FONT, 16))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(52)
        .build_cartesian_2d(0f64..xmax * 1.08, 0f64..1.0)
        .map_err(e)?;
    // The x axis is labelled at the study's counts only (drawn here: the mesh's own ticks fall elsewhere).
    chart
        .configure_mesh()
        .disable_x_mesh()
        .x_labels(0)
        .x_desc("train demonstrations per class")
        .y_desc("success (standard trials)")
        .y_label_formatter(&|y| format!("{:.0}%", 100.0 * y))
        .label_style((FONT, 12))
        .draw()
        .map_err(e)?;
    let under = TextStyle::from((FONT, 12).into_font()).color(&BLACK).pos(Pos::new(HPos::Center, VPos::Top));
    for t in study.points.iter().map(|p| p.0 as f64) {
        chart.draw_series(LineSeries::new([(t, 0.0), (t, 1.0)], RGBColor(225, 225, 225))).map_err(e)?;
        let (px, py) = chart.backend_coord(&(t, 0.0));
        plot.draw(&PathElement::new([(px, py), (px, py + 4)], BLACK)).map_err(e)?;
        plot.draw_text(&format!("{t:.0}"), &under, (px, py + 6)).map_err(e)?;
    }
    let text = (FONT, 12).into_font().color(&BLACK);
    let spread = xmax * 0.012;
    let mut y = 40;
    for (i, (label, c)) in lines.iter().enumerate() {
        let color = COLORS[i % COLORS.len()];
        let dx = (i as f64 - (lines.len() as f64 - 1.0) / 2.0) * spread;
        let pts: Vec<(f64, f64)> = c.iter().map(|p| (p.demos as f64 + dx, p.rate)).collect();
        chart.draw_series(LineSeries::new(pts.iter().cloned(), color.stroke_width(2))).map_err(e)?;
        chart.draw_series(pts.iter().map(|&p| Circle::new(p, 4, color.filled()))).map_err(e)?;
        chart
            .draw_series(
                c.iter()
                    .map(|p| ErrorBar::new_vertical(p.demos as f64 + dx, p.lo, p.rate, p.hi, color.stroke_width(1), 8)),
            )
            .map_err(e)?;
        legend.draw(&PathElement::new([(4, y), (28, y)], color.stroke_width(2))).map_err(e)?;
        legend.draw(&Circle::new((16, y), 4, color.filled())).map_err(e)?;
        let wrapped = wrap_words(label, 36);
        for (j, line) in wrapped.iter().enumerate() {
            legend.draw_text(line, &text, (34, y - 7 + 14 * j as i32)).map_err(e)?;
        }
        y += 8 + 14 * wrapped.len() as i32;
    }
    root.present().map_err(e)?;
    Ok(true)
}

/// One panel of the training curves: a run's name without its seed, its kind, and each seed's
/// curves, in the runs' order.
type CurvePanel<'a> = (String, &'a str, Vec<(u64, rundir::Curves)>);

/// Train and test loss of every training run, one panel per run name over its seeds (a
/// 3-seed sweep would otherwise need 45 panels), one colour per seed when there are several
/// (`COLORS` in seed order, the same in every panel). Returns the seeds drawn, None when nothing
/// was.
fn curves(recs: &[&Record], path: &Path) -> Result<Option<Vec<u64>>> {
    let mut panels: Vec<CurvePanel> = Vec::new();
    for r in recs.iter().filter(|r| r.kind != Kind::Dataset) {
        let c = rundir::curves(&r.dir);
        if c.train.is_empty() {
            continue;
        }
        let name = &r.config.name;
        let base = name.strip_suffix(&format!("/seed{}", r.config.seed)).unwrap_or(name).to_string();
        match panels.iter_mut().find(|(b, k, _)| *b == base && *k == r.kind.name()) {
            Some((_, _, seeds)) => seeds.push((r.config.seed, c)),
            None => panels.push((base, r.kind.name(), vec![(r.config.seed, c)])),
        }
    }
    if panels.is_empty() {
        return Ok(None);
    }
    let mut all_seeds: Vec<u64> = panels.iter().flat_map(|p| p.2.iter().map(|s| s.0)).collect();
    all_seeds.sort();
    all_seeds.dedup();
    let several = all_seeds.len() > 1;
    let cols = 3usize;
    let rows = panels.len().div_ceil(cols);
    let (w, h) = (1200u32, 300 * rows as u32);
    let root = BitMapBackend::new(path, (w, h)).into_drawing_area();
    root.fill(&WHITE).map_err(e)?;
    let areas = root.split_evenly((rows, cols));
    for ((base, kind, seeds), area) in panels.iter_mut().zip(areas.iter()) {
        seeds.sort_by_key(|(seed, _)| *seed);
        let points = || seeds.iter().flat_map(|(_, c)| c.train.iter().chain(&c.test));
        let all: Vec<f64> = points().map(|p| p.1).filter(|v| *v > 0.0 && v.is_finite()).collect();
        if all.is_empty() {
            continue;
        }
        let (lo, hi) = (all.iter().cloned().fold(f64::MAX, f64::min), all.iter().cloned().fold(f64::MIN, f64::max));
        let xmax = points().map(|p| p.0).fold(1.0, f64::max);
        let caption = match seeds.as_slice() {
            [(seed, _)] => format!("{base}/seed{seed} ({kind})"),
            _ => format!("{base} ({kind}), {} seeds", seeds.len()),
        };
        let mut chart = ChartBuilder::on(area)
            .caption(caption, (FONT, 14))
            .margin(8)
            .x_label_area_size(28)
            .y_label_area_size(56)
            .build_cartesian_2d(
                0f64..xmax,
                (lo * 0.9..hi * 1.1).log_scale().with_key_points(log_ticks(lo * 0.9, hi * 1.1)),
            )
            .map_err(e)?;
        chart
            .configure_mesh()
            .x_desc("step")
            .y_desc("loss (log scale)")
            .x_label_formatter(&|x| format!("{x:.0}"))
            .y_label_formatter(&|y| two_digits(*y))
            .label_style((FONT, 10))
            .draw()
            .map_err(e)?;
        for (seed, c) in seeds.iter() {
            // One seed: blue train line, red test points; several: a colour per seed for both.
            let i = all_seeds.iter().position(|s| s == seed).unwrap_or(0);
            let (train, test) =
                if several { (COLORS[i % COLORS.len()], COLORS[i % COLORS.len()]) } else { (BLUE, RED) };
            // No legend over the data: the caption names the colours.
            chart.draw_series(LineSeries::new(c.train.iter().cloned(), train)).map_err(e)?;
            chart.draw_series(c.test.iter().map(|&p| Circle::new(p, 3, test.filled()))).map_err(e)?;
        }
    }
    root.present().map_err(e)?;
    Ok(Some(all_seeds))
}

/// Tick values for a log axis over [lo, hi]: 1-2-5 per decade, or every digit when that gives
/// fewer than three, or a few evenly spaced ones inside one digit step (a loss that moves
/// within one decade otherwise gets no labelled tick).
fn log_ticks(lo: f64, hi: f64) -> Vec<f64> {
    if !(lo > 0.0 && hi > lo && hi.is_finite()) {
        return vec![];
    }
    let ticks = |mantissas: &[f64]| -> Vec<f64> {
        let (first, last) = (lo.log10().floor() as i32, hi.log10().ceil() as i32);
        (first..=last)
            .flat_map(|k| mantissas.iter().map(move |m| m * 10f64.powi(k)))
            .filter(|v| (lo..=hi).contains(v))
            .collect()
    };
    let coarse = ticks(&[1.0, 2.0, 5.0]);
    if coarse.len() >= 3 {
        return coarse;
    }
    let fine = ticks(&[1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0]);
    if fine.len() >= 2 {
        fine
    } else {
        // Narrower than one digit step: evenly spaced at a 1-2-5 step giving three to five.
        let raw = (hi - lo) / 4.0;
        let magnitude = 10f64.powf(raw.log10().floor());
        let step = [1.0, 2.0, 5.0, 10.0].iter().map(|m| m * magnitude).find(|s| *s >= raw).unwrap_or(raw);
        let decimals = (-step.log10().floor()).max(0.0) as usize;
        let round = |v: f64| format!("{v:.decimals$}").parse().unwrap_or(v);
        ((lo / step).ceil() as i64..=(hi / step).floor() as i64).map(|i| round(i as f64 * step)).collect()
    }
}

/// `v` to two significant digits without trailing zeros (0.0015, 0.02, 0.3): log-scale ticks
/// otherwise print every digit of their float.
fn two_digits(v: f64) -> String {
    if !(v.is_finite() && v > 0.0) {
        return format!("{v}");
    }
    let decimals = (1 - v.log10().floor() as i32).max(0) as usize;
    let s = format!("{v:.decimals$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

/// Each critic's held-out `expert_top3` over steps, with the diagnostic's chance and noise-free command.
fn ranking_curves(recs: &[&Record], path: &Path) -> Result<bool> {
    let runs: Vec<(&Record, Vec<(f64, f64)>)> = recs
        .iter()
        .filter(|r| r.kind == Kind::Critic)
        .map(|r| (*r, rundir::test_term(&r.dir, "expert_top3")))
        .filter(|(_, c)| !c.is_empty())
        .collect();
    if runs.is_empty() {
        return Ok(false);
    }
    let ranking = |r: &Record| r.results.as_ref().and_then(|x| x.policy()).and_then(|p| p.ranking.clone());
    let mut levels = Vec::new();
    if let Some(k) = runs.iter().find_map(|(r, _)| ranking(r)) {
        levels.push(Level { y: k.chance, dash: (6, 4) });
        if let Some(c) = &k.command {
            levels.push(Level { y: c.rate, dash: (2, 3) });
        }
    }
    let names = series_names(&runs.iter().map(|(r, _)| *r).collect::<Vec<_>>());
    let series: Vec<(String, Vec<(f64, f64)>)> = names.into_iter().zip(runs).map(|(n, (_, c))| (n, c)).collect();
    line_panel(path, ("step", "expert in top 3"), 1.0, &levels, &series)?;
    Ok(true)
}

/// Each predictor's action sensitivity (share of the rendered truth's) at its test
/// evaluations against its training minutes, with the predictor issue's target of half.
fn counterfactual_curves(recs: &[&Record], path: &Path) -> Result<bool> {
    let runs: Vec<(&Record, Vec<(f64, f64)>)> = recs
        .iter()
        .filter(|r| r.kind == Kind::Predictor)
        .map(|r| (*r, super::quality::curve_of(r).iter().map(|p| (p.minutes, p.sensitivity)).collect::<Vec<_>>()))
        .filter(|(_, c)| !c.is_empty())
        .collect();
    let names = series_names(&runs.iter().map(|(r, _)| *r).collect::<Vec<_>>());
    let series: Vec<(String, Vec<(f64, f64)>)> = names.into_iter().zip(runs).map(|(n, (_, c))| (n, c)).collect();
    if series.is_empty() {
        return Ok(false);
    }
    let ymax = series.iter().flat_map(|(_, c)| c.iter().map(|p| p.1)).fold(1.0, f64::max);
    line_panel(
        path,
        ("training minutes", "action sensitivity / true"),
        ymax,
        &[Level { y: 0.5, dash: (6, 4) }],
        &series,
    )?;
    Ok(true)
}

/// A legend label per run: its variant, and its seed where several runs share the variant.
fn series_names(runs: &[&Record]) -> Vec<String> {
    legend_labels(&runs.iter().map(|r| r.config.name.as_str()).collect::<Vec<_>>())
}

/// [`series_names`] of run names `<dataset>/<variant>/seed<n>`.
fn legend_labels(names: &[&str]) -> Vec<String> {
    let variant = |n: &str| n.split('/').nth(1).unwrap_or(n).to_string();
    names
        .iter()
        .map(|n| match n.split('/').nth(2) {
            Some(seed) if names.iter().filter(|m| variant(m) == variant(n)).count() > 1 => {
                format!("{} {seed}", variant(n))
            }
            _ => variant(n),
        })
        .collect()
}

/// A horizontal reference line, dashed (dash, gap) in pixels.
struct Level {
    y: f64,
    dash: (u32, u32),
}

/// Curves on one panel from x = 0 and y in [0, ymax], a mark at each point, reference lines,
/// and the legend in its own column beside the plot, so that no label covers a curve.
fn line_panel(
    path: &Path,
    (x_desc, y_desc): (&str, &str),
    ymax: f64,
    levels: &[Level],
    series: &[(String, Vec<(f64, f64)>)],
) -> Result<()> {
    let xmax = series.iter().flat_map(|(_, c)| c.iter().map(|p| p.0)).fold(f64::MIN_POSITIVE, f64::max);
    let root = BitMapBackend::new(path, (1100, 440)).into_drawing_area();
    root.fill(&WHITE).map_err(e)?;
    let (plot, legend) = root.split_horizontally(860);
    let mut chart = ChartBuilder::on(&plot)
        .margin(10)
        .x_label_area_size(30)
        .y_label_area_size(44)
        .build_cartesian_2d(0f64..xmax, 0f64..ymax)
        .map_err(e)?;
    let whole = xmax >= 10.0;
    chart
        .configure_mesh()
        .x_desc(x_desc)
        .y_desc(y_desc)
        .x_label_formatter(&|x| if whole { format!("{x:.0}") } else { format!("{x:.1}") })
        .label_style((FONT, 11))
        .draw()
        .map_err(e)?;
    for l in levels {
        chart
            .draw_series(DashedLineSeries::new([(0.0, l.y), (xmax, l.y)], l.dash.0, l.dash.1, BLACK.into()))
            .map_err(e)?;
    }
    let text = (FONT, 11).into_font().color(&BLACK);
    for (i, (name, c)) in series.iter().enumerate() {
        // Past the palette's ten colours, curves are dashed with square marks.
        let (color, second) = (COLORS[i % COLORS.len()], i / COLORS.len() % 2 == 1);
        let style = color.stroke_width(2);
        let y = 16 + 18 * i as i32;
        if second {
            chart.draw_series(DashedLineSeries::new(c.iter().cloned(), 8, 4, style)).map_err(e)?;
            chart
                .draw_series(
                    c.iter().map(|&p| EmptyElement::at(p) + Rectangle::new([(-3, -3), (3, 3)], color.filled())),
                )
                .map_err(e)?;
            for x in [4, 16] {
                legend.draw(&PathElement::new([(x, y), (x + 8, y)], style)).map_err(e)?;
            }
            legend.draw(&Rectangle::new([(11, y - 3), (17, y + 3)], color.filled())).map_err(e)?;
        } else {
            chart.draw_series(LineSeries::new(c.iter().cloned(), style)).map_err(e)?;
            // A mark at each evaluation: a short run has only a few.
            chart.draw_series(c.iter().map(|&p| Circle::new(p, 3, color.filled()))).map_err(e)?;
            legend.draw(&PathElement::new([(4, y), (28, y)], style)).map_err(e)?;
            legend.draw(&Circle::new((16, y), 3, color.filled())).map_err(e)?;
        }
        legend.draw_text(name, &text, (34, y - 6)).map_err(e)?;
    }
    root.present().map_err(e)?;
    Ok(())
}

/// What a success figure shows: the standard trials alone, or beside them the hard ones.
enum Bars {
    Standard,
    BothProtocols,
}

/// Pooled successes and trials of the rows' driving runs under one protocol, as (rate, Wilson
/// interval), or None where no run drove it.
fn pooled_rate(runs: &[&&Record], protocol: impl Fn(&PolicyResults) -> Option<&ClosedLoopResult>) -> Option<[f64; 3]> {
    let (mut k, mut n) = (0usize, 0usize);
    for s in runs.iter().filter_map(|r| r.results.as_ref()?.policy()).filter_map(&protocol).map(|c| &c.success) {
        k += s.successes;
        n += s.trials;
    }
    (n > 0).then(|| {
        let (lo, hi) = crate::eval::metrics::wilson(k, n);
        [k as f64 / n as f64, lo, hi]
    })
}

/// `c` mixed halfway with white: the hard protocol's bar beside the standard one's.
fn pale(c: RGBColor) -> RGBColor {
    let mix = |v: u8| ((v as u16 + 255) / 2) as u8;
    RGBColor(mix(c.0), mix(c.1), mix(c.2))
}

/// One bar per success-table row (two, solid and pale, where some row drove the hard
/// protocol), every bar named under it.
fn success_bars(recs: &[&Record], path: &Path) -> Result<Option<Bars>> {
    // (label, standard [rate, lo, hi], hard)
    let mut bars: Vec<(String, [f64; 3], Option<[f64; 3]>)> = Vec::new();
    for row in super::collect::rows(recs) {
        let rs: Vec<&&Record> =
            recs.iter().filter(|r| row.holds(r) && r.state == RunState::Done && r.kind != Kind::Predictor).collect();
        if let Some(standard) = pooled_rate(&rs, |p| Some(&p.closed_loop)) {
            bars.push((row.label.clone(), standard, pooled_rate(&rs, |p| p.hard.as_ref())));
        }
    }
    if bars.is_empty() {
        return Ok(None);
    }
    let both = bars.iter().any(|b| b.2.is_some());
    let n = bars.len();
    let width = 900.max(if both { 130 } else { 110 } * n as u32);
    // Every bar's name under it, wrapped to the bar's width (the axis's own labels skip some),
    // with room below the axis for the longest.
    let per_bar = (width as i32 - 2 * 12 - 48) / n as i32;
    let chars = ((per_bar - 8) / 6).max(6) as usize;
    let labels: Vec<Vec<String>> = bars.iter().map(|b| wrap_words(&b.0, chars)).collect();
    let lines = labels.iter().map(Vec::len).max().unwrap_or(1) as u32;
    let root = BitMapBackend::new(path, (width, 356 + 13 * lines)).into_drawing_area();
    root.fill(&WHITE).map_err(e)?;
    let caption = if both {
        "closed-loop success rate: standard protocol (solid), hard protocol (pale)"
    } else {
        "closed-loop success rate"
    };
    let mut chart = ChartBuilder::on(&root)
        .caption(caption, (FONT, 18))
        .margin(12)
        .x_label_area_size(12 + 13 * lines)
        .y_label_area_size(48)
        .build_cartesian_2d(0f64..n as f64, 0f64..1.0)
        .map_err(e)?;
    chart
        .configure_mesh()
        .disable_x_mesh()
        .x_labels(0)
        .y_desc("success (bars: Wilson 95% interval)")
        .label_style((FONT, 11))
        .draw()
        .map_err(e)?;
    let centred = TextStyle::from((FONT, 11).into_font()).color(&BLACK).pos(Pos::new(HPos::Center, VPos::Top));
    for (i, (_, standard, hard)) in bars.iter().enumerate() {
        let x = i as f64;
        let c = COLORS[i % COLORS.len()];
        // (left edge, right edge, rate and interval, fill): the hard bar beside where any row has one.
        let drawn = if both {
            std::iter::once((0.1, 0.48, *standard, c)).chain(hard.map(|h| (0.52, 0.9, h, pale(c)))).collect()
        } else {
            vec![(0.15, 0.85, *standard, c)]
        };
        for (left, right, [rate, lo, hi], fill) in drawn {
            chart.draw_series([Rectangle::new([(x + left, 0.0), (x + right, rate)], fill.filled())]).map_err(e)?;
            if fill != c {
                chart
                    .draw_series([Rectangle::new([(x + left, 0.0), (x + right, rate)], c.stroke_width(1))])
                    .map_err(e)?;
            }
            let mid = x + (left + right) / 2.0;
            chart.draw_series([ErrorBar::new_vertical(mid, lo, rate, hi, BLACK.stroke_width(2), 8)]).map_err(e)?;
        }
        let (px, py) = chart.backend_coord(&(x + 0.5, 0.0));
        for (j, line) in labels[i].iter().enumerate() {
            root.draw_text(line, &centred, (px, py + 6 + 13 * j as i32)).map_err(e)?;
        }
    }
    root.present().map_err(e)?;
    Ok(Some(if both { Bars::BothProtocols } else { Bars::Standard }))
}

/// `text` broken at spaces into lines of at most `width` characters; a longer word (a variant
/// name such as `det-conv-turns-centred-off-path`) is broken after its hyphens, and a piece
/// still longer stands alone. Bar labels would otherwise run into their neighbours'.
fn wrap_words(text: &str, width: usize) -> Vec<String> {
    let mut lines: Vec<String> = Vec::new();
    for word in text.split_whitespace() {
        match lines.last_mut() {
            Some(l) if l.len() + 1 + word.len() <= width => {
                l.push(' ');
                l.push_str(word);
            }
            _ if word.len() <= width => lines.push(word.to_string()),
            _ => {
                let mut line = String::new();
                for piece in word.split_inclusive('-') {
                    if !line.is_empty() && line.len() + piece.len() > width {
                        lines.push(std::mem::take(&mut line));
                    }
                    line.push_str(piece);
                }
                lines.push(line);
            }
        }
    }
    lines
}

fn read_trials(dir: &Path) -> Vec<Trial> {
    std::fs::read_to_string(dir.join(rundir::TRIALS))
        .unwrap_or_default()
        .lines()
        .filter_map(|l| serde_json::from_str(l).ok())
        .collect()
}

/// Fill colours of the map's solids: furniture, the target, the obstacle, clutter, a look-alike.
fn solid_colour(id: MaskId) -> RGBColor {
    match id {
        MaskId::Target => RGBColor(235, 190, 0),
        MaskId::Obstacle => RGBColor(40, 70, 210),
        MaskId::Distractor => RGBColor(250, 200, 150),
        MaskId::Clutter => RGBColor(170, 170, 170),
        _ => RGBColor(215, 215, 215),
    }
}

/// Top-down rollouts of every model from the first DTW placements, on a map of the room (walls,
/// furniture, the target and on `sim` the obstacle, rebuilt from each trial's seed) with a
/// metre bar; the expert's path from the same start in black.
fn trajectories(recs: &[&Record], path: &Path, distractor: bool) -> Result<bool> {
    // Placements with an expert path, keyed by scenario seed, with each model's trial there.
    let mut placements: Vec<Trial> = Vec::new();
    // One series per row of the success tables (so a model's variants are apart), labelled and
    // coloured as the success bars are.
    let mut per_model: Vec<(String, RGBColor, Vec<Trial>)> = Vec::new();
    for row in super::collect::rows(recs) {
        // One seed per row is enough for a picture.
        let Some(r) = recs.iter().find(|r| row.holds(r) && r.kind.drives() && r.state == RunState::Done) else {
            continue;
        };
        let trials: Vec<Trial> =
            read_trials(&r.dir).into_iter().filter(|t| t.expert_path.is_some() && t.distractor == distractor).collect();
        for t in &trials {
            if !placements.iter().any(|p| p.scenario_seed == t.scenario_seed) {
                placements.push(t.clone());
            }
        }
        let colour = COLORS[per_model.len() % COLORS.len()];
        per_model.push((row.label.clone(), colour, trials));
    }
    if placements.is_empty() {
        return Ok(false);
    }
    placements.truncate(10);
    let cols = 5usize.min(placements.len());
    let rows = placements.len().div_ceil(cols);
    let width = 300 * cols as i32;
    // The legend wraps onto as many rows as it needs.
    let mut entries: Vec<(String, RGBColor)> = per_model.iter().map(|(l, c, _)| (l.clone(), *c)).collect();
    entries.push(("expert (same start)".into(), BLACK));
    // Each placement's world rebuilt from its seed; the legend names the solids they hold.
    let scenes: Vec<Option<crate::sim::Scenario>> =
        placements.iter().map(|p| crate::eval::trial_scenario(p).ok()).collect();
    let holds = |id: MaskId| scenes.iter().flatten().any(|s| s.world.solids.iter().any(|(i, _)| *i == id));
    entries.push(("target".into(), solid_colour(MaskId::Target)));
    for (id, name) in
        [(MaskId::Obstacle, "obstacle"), (MaskId::Distractor, "look-alike distractor"), (MaskId::Clutter, "clutter")]
    {
        if holds(id) {
            entries.push((name.into(), solid_colour(id)));
        }
    }
    entries.push(("furniture".into(), solid_colour(MaskId::Furniture)));
    let entry_width = |l: &str| 26 + 7 * l.len() as i32;
    let mut legend_rows = 1;
    let mut x = 10;
    for (l, _) in &entries {
        if x + entry_width(l) > width - 10 {
            legend_rows += 1;
            x = 10;
        }
        x += entry_width(l);
    }
    let legend_h = 22 * legend_rows + 8;
    let root = BitMapBackend::new(path, (width as u32, 300 * rows as u32 + legend_h as u32)).into_drawing_area();
    root.fill(&WHITE).map_err(e)?;
    let (legend, body) = root.split_vertically(legend_h);
    let (mut x, mut y) = (10, 6);
    for (l, c) in &entries {
        if x + entry_width(l) > width - 10 {
            (x, y) = (10, y + 22);
        }
        legend.draw(&Rectangle::new([(x, y + 2), (x + 14, y + 14)], c.filled())).map_err(e)?;
        legend.draw_text(l, &(FONT, 12).into_font().color(&BLACK), (x + 18, y)).map_err(e)?;
        x += entry_width(l);
    }
    let panels = body.split_evenly((rows, cols));
    for ((placement, scn), area) in placements.iter().zip(&scenes).zip(panels.iter()) {
        let seed = placement.scenario_seed;
        let expert = placement.expert_path.clone().unwrap_or_default();
        let target = placement.target;
        let mut pts: Vec<(f32, f32)> = expert.iter().map(|p| (p[0], p[1])).collect();
        pts.push((target[0], target[1]));
        if let Some((_, fp)) = scn.as_ref().and_then(|s| s.obstacle) {
            pts.push(fp.center());
        }
        for (_, _, trials) in &per_model {
            if let Some(t) = trials.iter().find(|t| t.scenario_seed == seed) {
                pts.extend(t.path.iter().map(|p| (p[0], p[1])));
            }
        }
        let (x0, x1) =
            (pts.iter().map(|p| p.0).fold(f32::MAX, f32::min), pts.iter().map(|p| p.0).fold(f32::MIN, f32::max));
        let (y0, y1) =
            (pts.iter().map(|p| p.1).fold(f32::MAX, f32::min), pts.iter().map(|p| p.1).fold(f32::MIN, f32::max));
        let half = ((x1 - x0).max(y1 - y0) / 2.0 + 0.4).max(0.8);
        let (cx, cy) = ((x0 + x1) / 2.0, (y0 + y1) / 2.0);
        let caption = format!("placement {:x} ({})", seed % 0xffff, placement.class);
        let mut chart = ChartBuilder::on(area)
            .margin(6)
            .caption(caption, (FONT, 11))
            .build_cartesian_2d(cx - half..cx + half, cy - half..cy + half)
            .map_err(e)?;
        chart.configure_mesh().disable_mesh().x_labels(0).y_labels(0).draw().map_err(e)?;
        if let Some(scn) = &scn {
            let (w, d) = (scn.world.width, scn.world.depth);
            chart
                .draw_series([PathElement::new(
                    vec![(0.0, 0.0), (w, 0.0), (w, d), (0.0, d), (0.0, 0.0)],
                    BLACK.stroke_width(2),
                )])
                .map_err(e)?;
            for (id, fp) in &scn.world.solids {
                chart.draw_series([Polygon::new(fp.outline(24), solid_colour(*id).filled())]).map_err(e)?;
            }
            // Where a trial succeeds (with the target in view): why paths end short of it.
            let mut zone = scn.target_footprint.contour(crate::sim::task::SUCCESS_DISTANCE, 48);
            zone.push(zone[0]);
            chart.draw_series(DashedLineSeries::new(zone, 4, 3, solid_colour(MaskId::Target).into())).map_err(e)?;
        }
        chart.draw_series(LineSeries::new(expert.iter().map(|p| (p[0], p[1])), BLACK.stroke_width(2))).map_err(e)?;
        for (_, c, trials) in &per_model {
            let c = *c;
            if let Some(t) = trials.iter().find(|t| t.scenario_seed == seed) {
                chart
                    .draw_series(LineSeries::new(t.path.iter().map(|p| (p[0], p[1])), c.stroke_width(1)))
                    .map_err(e)?;
                let end = t.path.last().unwrap();
                chart.draw_series([Text::new("*", (end[0], end[1]), (FONT, 18).into_font().color(&c))]).map_err(e)?;
            }
        }
        if scn.is_none() {
            chart.draw_series([Cross::new((target[0], target[1]), 6, RED.stroke_width(3))]).map_err(e)?;
        }
        // A metre bar in the lower left corner.
        let (bx, by) = (cx - half + 0.15, cy - half + 0.15);
        chart.draw_series([PathElement::new(vec![(bx, by), (bx + 1.0, by)], BLACK.stroke_width(3))]).map_err(e)?;
        chart
            .draw_series([Text::new("1 m", (bx + 0.35, by + 0.25), (FONT, 11).into_font().color(&BLACK))])
            .map_err(e)?;
    }
    root.present().map_err(e)?;
    Ok(true)
}

/// The finished predictor runs of a dataset, one per variant, with weights loaded.
/// One trained predictor per row of the predictor tables (the first finished run of each).
fn predictors(recs: &[&Record]) -> Vec<(String, Predictor, ParamStore)> {
    let mut out = Vec::new();
    for row in super::collect::predictor_rows(recs) {
        let Some(r) = recs.iter().find(|r| r.kind == Kind::Predictor && row.holds(r) && r.state == RunState::Done)
        else {
            continue;
        };
        let KindConfig::Predictor(c) = &r.config.spec else { continue };
        let pc = c.predictor.clone();
        let mut ps = ParamStore::new(0);
        let p = Predictor::new(&mut ps.scope("pred"), &pc);
        if crate::nn::checkpoint::load(&rundir::final_checkpoint(&r.dir), &mut ps, None).is_ok() {
            out.push((row.label.clone(), p, ps));
        }
    }
    out
}

fn dataset_of(recs: &[&Record]) -> Option<Dataset> {
    let r = recs.iter().find(|r| r.kind == Kind::Predictor && r.state == RunState::Done)?;
    let p = RunConfig::resolve(&r.dir, r.config.dataset()?);
    Dataset::load(&p).ok()
}

/// CHW f32 in [0, 1] (plane layout of one sample of a CNHW buffer) to HWC bytes.
fn to_rgb(buf: &[f32], n: usize, i: usize, size: usize) -> Vec<u8> {
    let px = size * size;
    let mut out = vec![0u8; px * 3];
    for c in 0..3 {
        for k in 0..px {
            out[k * 3 + c] = (buf[(c * n + i) * px + k].clamp(0.0, 1.0) * 255.0 + 0.5) as u8;
        }
    }
    out
}

fn grid(path: &Path, tiles: &[Vec<Option<Vec<u8>>>], row_labels: &[String], col_labels: &[String]) -> Result<()> {
    let (scale, size, pad, left) = (2usize, 64usize, 6usize, 170usize);
    // Labels wrapped to their column (about 7 px a character at 13 px), so that long variant
    // names do not run into the next column's.
    let cols_wrapped: Vec<Vec<String>> = col_labels.iter().map(|l| wrap_words(l, (size * scale) / 7)).collect();
    let rows_wrapped: Vec<Vec<String>> = row_labels.iter().map(|l| wrap_words(l, (left - 12) / 7)).collect();
    let header_lines = cols_wrapped.iter().map(Vec::len).max().unwrap_or(1);
    let top = 12 + 15 * header_lines;
    let cols = col_labels.len();
    let (w, h) = (left + cols * (size * scale + pad), top + tiles.len() * (size * scale + pad));
    let mut buf = vec![255u8; w * h * 3];
    {
        let root = BitMapBackend::with_buffer(&mut buf, (w as u32, h as u32)).into_drawing_area();
        let font = (FONT, 13).into_font().color(&BLACK);
        for (i, lines) in cols_wrapped.iter().enumerate() {
            for (j, l) in lines.iter().enumerate() {
                root.draw_text(l, &font, ((left + i * (size * scale + pad)) as i32, (6 + 15 * j) as i32)).map_err(e)?;
            }
        }
        for (i, lines) in rows_wrapped.iter().enumerate() {
            let mid = top + i * (size * scale + pad) + size;
            for (j, l) in lines.iter().enumerate() {
                let y = mid as i32 + 15 * j as i32 - 15 * (lines.len() as i32 - 1) / 2 - 6;
                root.draw_text(l, &font, (6, y)).map_err(e)?;
            }
        }
        root.present().map_err(e)?;
    }
    for (r, row) in tiles.iter().enumerate() {
        for (c, t) in row.iter().enumerate() {
            if let Some(t) = t {
                plot::blit(
                    &mut buf,
                    w,
                    left + c * (size * scale + pad),
                    top + r * (size * scale + pad),
                    t,
                    size,
                    scale,
                );
            }
        }
    }
    plot::save_png(path, &buf, w, h)
}

fn futures(recs: &[&Record], path: &Path) -> Result<bool> {
    let mut preds = predictors(recs);
    let Some(ds) = (!preds.is_empty()).then(|| dataset_of(recs)).flatten() else { return Ok(false) };
    let split = if ds.test.is_empty() { Split::Train } else { Split::Test };
    let traj = &ds.split(split)[0];
    let frame_i = traj.len() / 3;
    let size = ds.image_size();
    let current = traj.frame(frame_i, size).to_vec();
    let degs = [-15.0f32, -10.0, -5.0, 5.0, 10.0, 15.0];
    let step = 0.2f32;
    let acts: Vec<f32> = degs
        .iter()
        .flat_map(|d| {
            let p = d.to_radians();
            [step * p.cos(), step * p.sin(), p]
        })
        .collect();
    let mut tiles = Vec::new();
    let mut labels = Vec::new();
    // The simulator's rendering of the same turns above the predictors (generated data only).
    if let Ok(replay) = Replay::of(&ds, split, 0) {
        let mut renderer = Renderer::new();
        let skip =
            recs.iter().find(|r| r.kind == Kind::Predictor).and_then(|r| r.config.train().map(|t| t.skip)).unwrap_or(8);
        let mut true_view = |i: usize| -> Option<Vec<u8>> {
            let a = &acts[3 * i..3 * i + 3];
            Some(replay.render(&mut renderer, traj.poses[frame_i], [a[0], a[1], a[2]], frame_i + skip).rgb)
        };
        let mut row: Vec<Option<Vec<u8>>> = Vec::new();
        for i in 0..degs.len() {
            if i == 3 {
                row.push(Some(current.clone()));
            }
            row.push(true_view(i));
        }
        tiles.push(row);
        labels.push("Simulator (true)".to_string());
    }
    for (lab, p, ps) in preds.iter_mut() {
        let x = crate::models::policy::frame_tensor(ps.device(), &current, size);
        let mut rng = StdRng::seed_from_u64(3);
        let out = p.predict_candidates(ps, x, &acts, degs.len(), &mut rng, Mode::Eval);
        let o = data(&out);
        let mut row: Vec<Option<Vec<u8>>> = (0..3).map(|i| Some(to_rgb(o, degs.len(), i, size))).collect();
        row.push(Some(current.clone()));
        row.extend((3..6).map(|i| Some(to_rgb(o, degs.len(), i, size))));
        tiles.push(row);
        labels.push(lab.to_string());
    }
    let cols =
        ["-15°", "-10°", "-5°", "current", "+5°", "+10°", "+15°"].iter().map(|s| s.to_string()).collect::<Vec<_>>();
    grid(path, &tiles, &labels, &cols)?;
    Ok(true)
}

fn side_by_side(recs: &[&Record], path: &Path) -> Result<bool> {
    let mut preds = predictors(recs);
    let Some(ds) = (!preds.is_empty()).then(|| dataset_of(recs)).flatten() else { return Ok(false) };
    let r = recs.iter().find(|r| r.kind == Kind::Predictor && r.state == RunState::Done).unwrap();
    let skip = r.config.train().map(|t| t.skip).unwrap_or(8);
    let split = if ds.test.is_empty() { Split::Train } else { Split::Test };
    let Ok(sampler) = SequenceSampler::new(&ds, split, 2, skip, 0) else { return Ok(false) };
    let n = 4;
    let b = sampler.sample(&ds, n, &mut StdRng::seed_from_u64(11));
    let size = b.size;
    let mut tiles: Vec<Vec<Option<Vec<u8>>>> = (0..n)
        .map(|i| vec![Some(to_rgb(b.frames_at(0), n, i, size)), Some(to_rgb(b.frames_at(1), n, i, size))])
        .collect();
    let mut cols = vec!["current".to_string(), "true next".to_string()];
    for (lab, p, ps) in preds.iter_mut() {
        let x = crate::models::predictor::sequence_frames(ps.device(), &b, 0, 1);
        let out = p.predict_candidates(ps, x, b.actions_at(0), 1, &mut StdRng::seed_from_u64(5), Mode::Eval);
        for (i, row) in tiles.iter_mut().enumerate() {
            row.push(Some(to_rgb(data(&out), n, i, size)));
        }
        cols.push(lab.to_string());
    }
    let labels: Vec<String> = (0..n).map(|i| format!("test pair {}", i + 1)).collect();
    grid(path, &tiles, &labels, &cols)?;
    Ok(true)
}

#[cfg(test)]
mod tests {
    use super::{legend_labels, log_ticks, two_digits, wrap_words};

    #[test]
    fn legend_labels_name_the_seed_only_where_a_variant_repeats() {
        let names = ["lab/det-conv/seed1", "lab/det-conv/seed2", "lab/bc/seed1", "odd"];
        assert_eq!(legend_labels(&names), ["det-conv seed1", "det-conv seed2", "bc", "odd"]);
    }

    #[test]
    fn a_log_axis_gets_labelled_ticks_in_any_range() {
        assert_eq!(log_ticks(0.009, 0.11), [0.01, 0.02, 0.05, 0.1]);
        assert_eq!(log_ticks(0.035, 0.09), [0.04, 0.05, 0.06, 0.07, 0.08, 0.09]);
        assert_eq!(log_ticks(0.0412, 0.0488), [0.042, 0.044, 0.046, 0.048]);
        assert_eq!(log_ticks(0.107, 0.176), [0.12, 0.14, 0.16]);
        assert!(log_ticks(0.0, 1.0).is_empty());
    }

    #[test]
    fn labels_wrap_at_spaces_and_long_names_after_hyphens() {
        assert_eq!(
            wrap_words("Critic on true futures (control): true-futures", 16),
            ["Critic on true", "futures", "(control):", "true-futures"]
        );
        assert_eq!(wrap_words("Behavioral Cloning", 20), ["Behavioral Cloning"]);
        assert_eq!(wrap_words("a-very-long-word x", 4), ["a-", "very-", "long-", "word", "x"]);
        assert_eq!(
            wrap_words("Det. Conv State: det-conv-turns-centred-off-path", 16),
            ["Det. Conv State:", "det-conv-turns-", "centred-off-path"]
        );
    }

    #[test]
    fn log_ticks_print_two_significant_digits() {
        assert_eq!(two_digits(0.001), "0.001");
        assert_eq!(two_digits(0.0015), "0.0015");
        assert_eq!(two_digits(0.02), "0.02");
        assert_eq!(two_digits(0.30000000000000004), "0.3");
        assert_eq!(two_digits(12.0), "12");
    }
}
