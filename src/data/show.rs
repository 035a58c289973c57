//! `fisx dataset show`: a picture of a dataset for a person to look at: a contact sheet of
//! frames from several trajectories beside a top-down map of the trajectories.

use super::loader::{Dataset, Trajectory};
use crate::plot::{self, FONT};
use anyhow::{anyhow, Result};
use plotters::prelude::*;
use std::path::Path;

const ROWS: usize = 6;
const COLS: usize = 8;
const SCALE: usize = 2;

pub fn show(ds: &Dataset, out: &Path) -> Result<()> {
    plot::init_fonts();
    let size = ds.image_size();
    let tile = size * SCALE;
    let label_h = 22;
    let sheet_w = COLS * (tile + 4) + 8;
    let sheet_h = ROWS * (tile + label_h + 4) + 40;
    let map_w = sheet_h;
    let (w, h) = (sheet_w + map_w, sheet_h);
    let mut buf = vec![255u8; w * h * 3];
    let all: Vec<(&str, &Trajectory)> =
        ds.train.iter().map(|t| ("train", t)).chain(ds.test.iter().map(|t| ("test", t))).collect();
    let picks: Vec<usize> = (0..ROWS.min(all.len())).map(|r| r * all.len() / ROWS.min(all.len())).collect();
    {
        let root = BitMapBackend::with_buffer(&mut buf, (w as u32, h as u32)).into_drawing_area();
        let (left, right) = root.split_horizontally(sheet_w as u32);
        let title = format!(
            "{}  ({}, {} train / {} test trajectories, {} frames)",
            ds.root.display(),
            ds.manifest.source,
            ds.manifest.counts.train_trajectories,
            ds.manifest.counts.test_trajectories,
            ds.manifest.counts.train_frames + ds.manifest.counts.test_frames
        );
        left.draw_text(&title, &(FONT, 16).into_font().color(&BLACK), (8, 10)).map_err(|e| anyhow!("{e}"))?;
        for (r, &i) in picks.iter().enumerate() {
            let (split, t) = all[i];
            let y = 40 + r * (tile + label_h + 4);
            let label = format!("{split}/{}: {} frames, target {}, obstacle {}", t.name, t.len(), t.target, t.obstacle);
            left.draw_text(&label, &(FONT, 13).into_font().color(&BLACK), (8, y as i32)).map_err(|e| anyhow!("{e}"))?;
        }
        let (x0, x1, y0, y1) = bounds(&all);
        let mut chart = ChartBuilder::on(&right)
            .caption("trajectories, top-down (start o, end x; test in red)", (FONT, 15))
            .margin(12)
            .x_label_area_size(28)
            .y_label_area_size(36)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(|e| anyhow!("{e}"))?;
        chart
            .configure_mesh()
            .x_desc("x (m)")
            .y_desc("y (m)")
            .label_style((FONT, 11))
            .draw()
            .map_err(|e| anyhow!("{e}"))?;
        for (split, t) in &all {
            let color = if *split == "train" { RGBColor(40, 90, 200).mix(0.5) } else { RGBColor(220, 40, 40).mix(0.9) };
            let pts: Vec<(f32, f32)> = t.poses.iter().map(|p| (p.x, p.y)).collect();
            chart.draw_series(LineSeries::new(pts.clone(), color.stroke_width(1))).map_err(|e| anyhow!("{e}"))?;
            if let (Some(s), Some(e)) = (pts.first(), pts.last()) {
                chart.draw_series([Circle::new(*s, 3, color.stroke_width(1))]).map_err(|e| anyhow!("{e}"))?;
                chart.draw_series([Cross::new(*e, 4, color.stroke_width(2))]).map_err(|e| anyhow!("{e}"))?;
            }
        }
        root.present().map_err(|e| anyhow!("{e}"))?;
    }
    for (r, &i) in picks.iter().enumerate() {
        let t = all[i].1;
        let y = 40 + r * (tile + label_h + 4) + label_h - 4;
        for c in 0..COLS {
            let f = if t.len() > 1 { c * (t.len() - 1) / (COLS - 1) } else { 0 };
            plot::blit(&mut buf, w, 8 + c * (tile + 4), y, t.frame(f, size), size, SCALE);
        }
    }
    plot::save_png(out, &buf, w, h)
}

fn bounds(all: &[(&str, &Trajectory)]) -> (f32, f32, f32, f32) {
    let (mut x0, mut x1, mut y0, mut y1) = (f32::MAX, f32::MIN, f32::MAX, f32::MIN);
    for (_, t) in all {
        for p in &t.poses {
            x0 = x0.min(p.x);
            x1 = x1.max(p.x);
            y0 = y0.min(p.y);
            y1 = y1.max(p.y);
        }
    }
    // Square, with a margin, so that paths are not distorted.
    let (cx, cy) = ((x0 + x1) / 2.0, (y0 + y1) / 2.0);
    let half = ((x1 - x0).max(y1 - y0) / 2.0 + 0.3).max(0.5);
    (cx - half, cx + half, cy - half, cy + half)
}
