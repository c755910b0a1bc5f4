//! Pictures: the current field (speed colour and arrows, land grey) with the trajectories of
//! every method on one trial, and per-trial time and step costs by method (the paper's Figs. 8–9).
//! Each picture is written as PNG and SVG.

use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::prelude::*;

use super::{Evaluation, TrialResult};
use crate::error::{Error, Result};
use crate::fields::{CurrentField, Medium};

/// Method colours, in evaluation order.
const PALETTE: [RGBColor; 7] = [
    RGBColor(214, 39, 40),
    RGBColor(31, 119, 180),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(23, 190, 207),
    RGBColor(140, 86, 75),
];

fn plot_err<E: std::fmt::Debug>(what: &str) -> impl Fn(E) -> Error + '_ {
    move |e| Error::Internal(format!("drawing {what}: {e:?}"))
}

fn speed_colour(fraction: f64) -> RGBColor {
    let f = fraction.clamp(0.0, 1.0);
    RGBColor((250.0 - 210.0 * f) as u8, (250.0 - 140.0 * f) as u8, (255.0 - 75.0 * f) as u8)
}

fn draw_field_and_tracks<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    field: &dyn CurrentField,
    title: &str,
    time_s: f64,
    tracks: &[(String, &TrialResult)],
    method_order: &[String],
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let e = field.extent();
    root.fill(&WHITE).map_err(plot_err("background"))?;
    let km = |m: f64| m / 1000.0;
    let mut chart = ChartBuilder::on(root)
        .caption(title, ("sans-serif", 20))
        .margin(12)
        .x_label_area_size(36)
        .y_label_area_size(48)
        .build_cartesian_2d(km(e.x_min_m)..km(e.x_max_m), km(e.y_min_m)..km(e.y_max_m))
        .map_err(plot_err("axes"))?;
    chart.configure_mesh().x_desc("east (km)").y_desc("north (km)").disable_mesh().draw().map_err(plot_err("mesh"))?;

    // Speed colour and land on a grid of about 80 cells across.
    let n = 80usize;
    let (dx, dy) = (e.width_m() / n as f64, e.height_m() / n as f64);
    let mut cells = Vec::with_capacity(n * n);
    let mut peak: f64 = 1e-9;
    for j in 0..n {
        for i in 0..n {
            let (x, y) = (e.x_min_m + (i as f64 + 0.5) * dx, e.y_min_m + (j as f64 + 0.5) * dy);
            let s = field.sample(x, y, time_s);
            if s.medium == Medium::Water {
                peak = peak.max(s.speed_mps());
            }
            cells.push((i, j, s));
        }
    }
    chart
        .draw_series(cells.iter().map(|(i, j, s)| {
            let x0 = e.x_min_m + *i as f64 * dx;
            let y0 = e.y_min_m + *j as f64 * dy;
            let colour = match s.medium {
                Medium::Water => speed_colour(s.speed_mps() / peak),
                _ => RGBColor(190, 190, 190),
            };
            Rectangle::new([(km(x0), km(y0)), (km(x0 + dx), km(y0 + dy))], colour.filled())
        }))
        .map_err(plot_err("speed"))?;
    // Arrows on a coarser grid, length proportional to speed.
    let m = 16usize;
    let (ax, ay) = (e.width_m() / m as f64, e.height_m() / m as f64);
    let scale = 0.45 * ax.min(ay) / peak;
    let mut arrows = Vec::new();
    for j in 0..m {
        for i in 0..m {
            let (x, y) = (e.x_min_m + (i as f64 + 0.5) * ax, e.y_min_m + (j as f64 + 0.5) * ay);
            let s = field.sample(x, y, time_s);
            if s.medium != Medium::Water || s.speed_mps() < 1e-6 * peak {
                continue;
            }
            let (u, v) = (s.velocity_mps[0] * scale, s.velocity_mps[1] * scale);
            let tip = (x + u, y + v);
            let back = -0.3;
            let (hx, hy) = (u * back, v * back);
            let left = (tip.0 + hx - 0.5 * hy, tip.1 + hy + 0.5 * hx);
            let right = (tip.0 + hx + 0.5 * hy, tip.1 + hy - 0.5 * hx);
            arrows.push(vec![(km(x), km(y)), (km(tip.0), km(tip.1))]);
            arrows.push(vec![(km(left.0), km(left.1)), (km(tip.0), km(tip.1)), (km(right.0), km(right.1))]);
        }
    }
    chart.draw_series(arrows.into_iter().map(|p| PathElement::new(p, RGBColor(70, 70, 90).stroke_width(1)))).map_err(plot_err("arrows"))?;

    for (name, result) in tracks {
        let idx = method_order.iter().position(|m| m == name).unwrap_or(0);
        let colour = PALETTE[idx % PALETTE.len()];
        let points: Vec<(f64, f64)> = result.trajectory.iter().map(|p| (km(p.state.x_m), km(p.state.y_m))).collect();
        let label = format!("{name}: {}", result.outcome.map_or("error", |o| o.name()));
        chart
            .draw_series(LineSeries::new(points, colour.stroke_width(2)))
            .map_err(plot_err("track"))?
            .label(label)
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], colour.stroke_width(2)));
    }
    if let Some((_, first)) = tracks.first() {
        let m = &first.mission;
        let r = km(m.goal_radius_m);
        chart
            .draw_series(std::iter::once(Circle::new((km(m.start.x_m), km(m.start.y_m)), 5, BLACK.filled())))
            .map_err(plot_err("start"))?;
        let goal: Vec<(f64, f64)> = (0..=40)
            .map(|k| k as f64 * std::f64::consts::TAU / 40.0)
            .map(|a| (km(m.goal_in_world[0]) + r * a.cos(), km(m.goal_in_world[1]) + r * a.sin()))
            .collect();
        chart.draw_series(std::iter::once(PathElement::new(goal, BLACK.stroke_width(2)))).map_err(plot_err("goal"))?;
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperLeft)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .draw()
        .map_err(plot_err("legend"))?;
    root.present().map_err(plot_err("output"))?;
    Ok(())
}

/// The field of `suite` at the trial's start time with every method's trajectory on `trial`.
/// Writes `<dir>/<suite>_trial<k>.png` and `.svg`.
pub fn trajectories(eval: &Evaluation, field: &dyn CurrentField, suite: &str, trial: usize, dir: &Path) -> Result<Vec<PathBuf>> {
    let tracks: Vec<(String, &TrialResult)> = eval
        .results
        .iter()
        .filter(|r| r.suite == suite && r.trial == trial && !r.trajectory.is_empty())
        .map(|r| (r.method.clone(), r))
        .collect();
    if tracks.is_empty() {
        return Err(Error::invalid(format!("no kept trajectories for {suite} trial {trial}: run with keep_trajectories > {trial}")));
    }
    let t0 = tracks[0].1.mission.start_time_s;
    let title = format!("{suite}, trial {trial} (current at t = {t0:.0} s)");
    std::fs::create_dir_all(dir).map_err(|e| Error::FileNotFound { path: dir.to_path_buf(), message: e.to_string() })?;
    let stem = dir.join(format!("{suite}_trial{trial}"));
    let png = stem.with_extension("png");
    let svg = stem.with_extension("svg");
    let size = (760, 720);
    draw_field_and_tracks(&BitMapBackend::new(&png, size).into_drawing_area(), field, &title, t0, &tracks, &eval.methods)?;
    draw_field_and_tracks(&SVGBackend::new(&svg, size).into_drawing_area(), field, &title, t0, &tracks, &eval.methods)?;
    Ok(vec![png, svg])
}

fn draw_costs<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, eval: &Evaluation, suite: &str) -> Result<()>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE).map_err(plot_err("background"))?;
    let panels = root.split_evenly((1, 2));
    let ok: Vec<&TrialResult> = eval.results.iter().filter(|r| r.suite == suite && r.succeeded()).collect();
    let trials = eval.results.iter().filter(|r| r.suite == suite).map(|r| r.trial + 1).max().unwrap_or(1);
    for (panel, (label, value)) in panels.iter().zip([
        ("time cost (s)", Box::new(|r: &TrialResult| r.metrics.time_cost_s) as Box<dyn Fn(&TrialResult) -> f64>),
        ("step cost (cells)", Box::new(|r: &TrialResult| r.metrics.step_cost as f64)),
    ]) {
        let top = ok.iter().map(|r| value(r)).fold(1.0, f64::max) * 1.1;
        let mut chart = ChartBuilder::on(panel)
            .caption(format!("{suite}: {label} per successful trial"), ("sans-serif", 16))
            .margin(10)
            .x_label_area_size(32)
            .y_label_area_size(52)
            .build_cartesian_2d(-0.5..trials as f64 - 0.5, 0.0..top)
            .map_err(plot_err("axes"))?;
        chart.configure_mesh().x_desc("trial").y_desc(label).draw().map_err(plot_err("mesh"))?;
        for (idx, method) in eval.methods.iter().enumerate() {
            let colour = PALETTE[idx % PALETTE.len()];
            let points: Vec<(f64, f64)> = ok.iter().filter(|r| &r.method == method).map(|r| (r.trial as f64, value(r))).collect();
            chart
                .draw_series(points.into_iter().map(|p| Circle::new(p, 4, colour.filled())))
                .map_err(plot_err("points"))?
                .label(method.clone())
                .legend(move |(x, y)| Circle::new((x + 8, y), 4, colour.filled()));
        }
        chart.configure_series_labels().background_style(WHITE.mix(0.85)).border_style(BLACK).draw().map_err(plot_err("legend"))?;
    }
    root.present().map_err(plot_err("output"))?;
    Ok(())
}

/// Per-trial time and step costs by method for one suite: `<dir>/<suite>_costs.png` and `.svg`.
pub fn costs(eval: &Evaluation, suite: &str, dir: &Path) -> Result<Vec<PathBuf>> {
    std::fs::create_dir_all(dir).map_err(|e| Error::FileNotFound { path: dir.to_path_buf(), message: e.to_string() })?;
    let stem = dir.join(format!("{suite}_costs"));
    let png = stem.with_extension("png");
    let svg = stem.with_extension("svg");
    let size = (1200, 460);
    draw_costs(&BitMapBackend::new(&png, size).into_drawing_area(), eval, suite)?;
    draw_costs(&SVGBackend::new(&svg, size).into_drawing_area(), eval, suite)?;
    Ok(vec![png, svg])
}
