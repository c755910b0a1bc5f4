//! Pictures: the current field (speed colour with a colour bar, arrows with a key, land grey;
//! longitude/latitude axes and the date on real data) with the trajectories of every method on
//! one trial, and box plots of time over T* and step cost by method (the paper's Figs. 8–9,
//! with every trial shown). Each picture is written as PNG and SVG.
//!
//! Text is rasterised in pure Rust (plotters' `ab_glyph`), so the library links no system font
//! stack; the font is DejaVu Sans, read once from `OCEAN_NAV_FONT` or Debian's fonts-dejavu-core.

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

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

/// Where DejaVu Sans is looked for, after `OCEAN_NAV_FONT`.
const FONT_PATHS: [&str; 2] = ["/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf", "/usr/share/fonts/TTF/DejaVuSans.ttf"];

/// Registers the font the pictures use as "sans-serif", once per process.
fn ensure_font() -> Result<()> {
    static REGISTERED: OnceLock<std::result::Result<(), String>> = OnceLock::new();
    REGISTERED
        .get_or_init(|| {
            let candidates: Vec<PathBuf> =
                std::env::var_os("OCEAN_NAV_FONT").map(PathBuf::from).into_iter().chain(FONT_PATHS.iter().map(PathBuf::from)).collect();
            let (path, bytes) = candidates.iter().find_map(|p| std::fs::read(p).ok().map(|b| (p.clone(), b))).ok_or_else(|| {
                format!("no font for the pictures: install Debian's fonts-dejavu-core or set OCEAN_NAV_FONT (looked at {candidates:?})")
            })?;
            // plotters keeps the font for the whole process.
            let bytes: &'static [u8] = Box::leak(bytes.into_boxed_slice());
            plotters::style::register_font("sans-serif", FontStyle::Normal, bytes)
                .map_err(|_| format!("{} is not a font plotters can read", path.display()))
        })
        .clone()
        .map_err(Error::Unsupported)
}

fn speed_colour(fraction: f64) -> RGBColor {
    let f = fraction.clamp(0.0, 1.0);
    RGBColor((250.0 - 210.0 * f) as u8, (250.0 - 140.0 * f) as u8, (255.0 - 75.0 * f) as u8)
}

/// How plane positions are drawn: kilometres east/north, or longitude/latitude on geographic
/// fields.
struct Projection<'a> {
    field: &'a dyn CurrentField,
    geographic: bool,
}

impl Projection<'_> {
    fn new(field: &dyn CurrentField) -> Projection<'_> {
        let e = field.extent();
        let corners_ok = [(e.x_min_m, e.y_min_m), (e.x_max_m, e.y_max_m)].iter().all(|&(x, y)| field.xy_to_latlon(x, y).is_some());
        Projection { field, geographic: field.geo_reference().is_some() && corners_ok }
    }

    fn point(&self, x_m: f64, y_m: f64) -> (f64, f64) {
        if self.geographic {
            if let Some(ll) = self.field.xy_to_latlon(x_m, y_m) {
                let lon0 = self.field.geo_reference().map_or(0.0, |r| r.lon_deg);
                // Longitudes continuous about the reference meridian (an area may pass 180°).
                return (lon0 + crate::geo::wrap_lon_deg(ll.lon_deg - lon0), ll.lat_deg);
            }
        }
        (x_m / 1000.0, y_m / 1000.0)
    }

    /// Axis ranges holding the field's rectangle.
    fn ranges(&self) -> (std::ops::Range<f64>, std::ops::Range<f64>) {
        let e = self.field.extent();
        let (mut x0, mut x1, mut y0, mut y1) = (f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY);
        let n = 32;
        for k in 0..=n {
            let f = k as f64 / n as f64;
            let (x, y) = (e.x_min_m + f * e.width_m(), e.y_min_m + f * e.height_m());
            for (px, py) in [(x, e.y_min_m), (x, e.y_max_m), (e.x_min_m, y), (e.x_max_m, y)] {
                let (u, v) = self.point(px, py);
                x0 = x0.min(u);
                x1 = x1.max(u);
                y0 = y0.min(v);
                y1 = y1.max(v);
            }
        }
        (x0..x1, y0..y1)
    }

    fn labels(&self) -> (&'static str, &'static str) {
        if self.geographic {
            ("longitude (°E)", "latitude (°N)")
        } else {
            ("east (km)", "north (km)")
        }
    }
}

/// A speed at most `peak` that reads well on a key (1, 2 or 5 × a power of ten).
fn round_speed(peak: f64) -> f64 {
    let target = peak.max(1e-9);
    let p = 10f64.powf(target.log10().floor());
    [5.0, 2.0, 1.0].into_iter().map(|m| m * p).find(|v| *v <= target).unwrap_or(p)
}

/// Size of a map picture: about 720 px tall, as wide as the area's shape asks (plus the colour
/// bar).
fn map_size(projection: &Projection<'_>) -> (u32, u32) {
    let (xr, yr) = projection.ranges();
    let mut aspect = (xr.end - xr.start) / (yr.end - yr.start).max(1e-12);
    if projection.geographic {
        aspect *= (0.5 * (yr.start + yr.end)).to_radians().cos().max(0.05);
    }
    let w = (620.0 * aspect.clamp(0.5, 2.5)) as u32;
    (w + 120 + 60, 720)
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
    let projection = Projection::new(field);
    root.fill(&WHITE).map_err(plot_err("background"))?;
    let (width, _) = root.dim_in_pixel();
    let (map_area, bar_area) = root.split_horizontally(width.saturating_sub(120));
    let (xr, yr) = projection.ranges();
    let (x_desc, y_desc) = projection.labels();
    let mut chart = ChartBuilder::on(&map_area)
        .caption(title, ("sans-serif", 18))
        .margin(12)
        .x_label_area_size(36)
        .y_label_area_size(52)
        .build_cartesian_2d(xr, yr)
        .map_err(plot_err("axes"))?;
    chart.configure_mesh().x_desc(x_desc).y_desc(y_desc).disable_mesh().draw().map_err(plot_err("mesh"))?;
    let at = |x: f64, y: f64| projection.point(x, y);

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
            Polygon::new(vec![at(x0, y0), at(x0 + dx, y0), at(x0 + dx, y0 + dy), at(x0, y0 + dy)], colour.filled())
        }))
        .map_err(plot_err("speed"))?;
    // Arrows on a coarser grid of square cells (about 300 of them), length proportional to
    // speed: the peak speed spans 0.9 of a cell.
    let spacing = (e.width_m() * e.height_m() / 300.0).sqrt();
    let (mx, my) = ((e.width_m() / spacing).round().max(1.0) as usize, (e.height_m() / spacing).round().max(1.0) as usize);
    let (ax, ay) = (e.width_m() / mx as f64, e.height_m() / my as f64);
    let scale = 0.9 * ax.min(ay) / peak;
    let arrow = |x: f64, y: f64, u: f64, v: f64| -> [Vec<(f64, f64)>; 2] {
        let tip = (x + u, y + v);
        let (head_dx, head_dy) = (-0.3 * u, -0.3 * v);
        let left = (tip.0 + head_dx - 0.5 * head_dy, tip.1 + head_dy + 0.5 * head_dx);
        let right = (tip.0 + head_dx + 0.5 * head_dy, tip.1 + head_dy - 0.5 * head_dx);
        [vec![at(x, y), at(tip.0, tip.1)], vec![at(left.0, left.1), at(tip.0, tip.1), at(right.0, right.1)]]
    };
    let mut arrows = Vec::new();
    for j in 0..my {
        for i in 0..mx {
            let (x, y) = (e.x_min_m + (i as f64 + 0.5) * ax, e.y_min_m + (j as f64 + 0.5) * ay);
            let s = field.sample(x, y, time_s);
            if s.medium != Medium::Water || s.speed_mps() < 1e-6 * peak {
                continue;
            }
            arrows.extend(arrow(x, y, s.velocity_mps[0] * scale, s.velocity_mps[1] * scale));
        }
    }
    chart.draw_series(arrows.into_iter().map(|p| PathElement::new(p, RGBColor(70, 70, 90).stroke_width(1)))).map_err(plot_err("arrows"))?;

    for (name, result) in tracks {
        let idx = method_order.iter().position(|m| m == name).unwrap_or(0);
        let colour = PALETTE[idx % PALETTE.len()];
        let points: Vec<(f64, f64)> = result.trajectory.iter().map(|p| at(p.state.x_m, p.state.y_m)).collect();
        let label = format!("{name}: {}", result.outcome.map_or("error", |o| o.name()));
        chart
            .draw_series(LineSeries::new(points, colour.stroke_width(2)))
            .map_err(plot_err("track"))?
            .label(label)
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], colour.stroke_width(2)));
    }
    if let Some((_, first)) = tracks.first() {
        let m = &first.mission;
        chart.draw_series(std::iter::once(Circle::new(at(m.start.x_m, m.start.y_m), 5, BLACK.filled()))).map_err(plot_err("start"))?;
        let r = m.goal_radius_m;
        let goal: Vec<(f64, f64)> = (0..=40)
            .map(|k| k as f64 * std::f64::consts::TAU / 40.0)
            .map(|a| at(m.goal_in_world_m[0] + r * a.cos(), m.goal_in_world_m[1] + r * a.sin()))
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

    // The arrow key: an arrow of a round speed, at the map's scale, in the lower right corner.
    let key_speed = round_speed(peak);
    let (kx, ky) = (e.x_max_m - 0.06 * e.width_m() - key_speed * scale, e.y_min_m + 0.05 * e.height_m());
    let box_corners =
        [at(kx - 0.03 * e.width_m(), ky - 0.035 * e.height_m()), at(e.x_max_m - 0.01 * e.width_m(), ky + 0.06 * e.height_m())];
    chart.draw_series(std::iter::once(Rectangle::new(box_corners, WHITE.mix(0.9).filled()))).map_err(plot_err("arrow key"))?;
    chart
        .draw_series(arrow(kx, ky, key_speed * scale, 0.0).into_iter().map(|p| PathElement::new(p, BLACK.stroke_width(2))))
        .map_err(plot_err("arrow key"))?;
    chart
        .draw_series(std::iter::once(Text::new(
            format!("{:.*} m/s", (-key_speed.log10().floor()).max(0.0) as usize, key_speed),
            at(kx, ky + 0.045 * e.height_m()),
            ("sans-serif", 14),
        )))
        .map_err(plot_err("arrow key"))?;

    // The colour bar: speed from 0 to the peak shown.
    let mut bar = ChartBuilder::on(&bar_area)
        .margin_top(60)
        .margin_bottom(48)
        .margin_right(12)
        .y_label_area_size(56)
        .build_cartesian_2d(0.0..1.0, 0.0..peak)
        .map_err(plot_err("colour bar"))?;
    bar.configure_mesh()
        .disable_x_mesh()
        .disable_x_axis()
        .disable_y_mesh()
        .y_desc("current speed (m/s)")
        .y_labels(6)
        .y_label_style(("sans-serif", 13))
        .axis_desc_style(("sans-serif", 14))
        .draw()
        .map_err(plot_err("colour bar"))?;
    let steps = 64;
    bar.draw_series((0..steps).map(|k| {
        let (a, b) = (k as f64 / steps as f64, (k + 1) as f64 / steps as f64);
        Rectangle::new([(0.0, a * peak), (1.0, b * peak)], speed_colour(0.5 * (a + b)).filled())
    }))
    .map_err(plot_err("colour bar"))?;
    root.present().map_err(plot_err("output"))?;
    Ok(())
}

/// The field of `suite` at the trial's start time with every method's trajectory on `trial`.
/// Writes `<dir>/<suite>_trial<k>.png` and `.svg`. On geographic fields the axes are
/// longitude/latitude and the title gives the start's date (UTC).
pub fn trajectories(eval: &Evaluation, field: &dyn CurrentField, suite: &str, trial: usize, dir: &Path) -> Result<Vec<PathBuf>> {
    ensure_font()?;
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
    let title = if field.geo_reference().is_some() {
        format!("{suite}, trial {trial}: current at {}", utc_string(field.start_unix_s() + t0))
    } else {
        format!("{suite}, trial {trial} (current at t = {t0:.0} s)")
    };
    std::fs::create_dir_all(dir).map_err(|e| Error::FileNotFound { path: dir.to_path_buf(), message: e.to_string() })?;
    let stem = dir.join(format!("{suite}_trial{trial}"));
    let png = stem.with_extension("png");
    let svg = stem.with_extension("svg");
    let size = map_size(&Projection::new(field));
    draw_field_and_tracks(&BitMapBackend::new(&png, size).into_drawing_area(), field, &title, t0, &tracks, &eval.methods)?;
    draw_field_and_tracks(&SVGBackend::new(&svg, size).into_drawing_area(), field, &title, t0, &tracks, &eval.methods)?;
    Ok(vec![png, svg])
}

/// Quartiles (linear interpolation between order statistics) of sorted values.
fn quartiles(sorted: &[f64]) -> [f64; 5] {
    let q = |p: f64| {
        let pos = p * (sorted.len() - 1) as f64;
        let (lo, hi) = (pos.floor() as usize, pos.ceil() as usize);
        sorted[lo] + (sorted[hi] - sorted[lo]) * (pos - lo as f64)
    };
    [sorted[0], q(0.25), q(0.5), q(0.75), sorted[sorted.len() - 1]]
}

fn draw_costs<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, eval: &Evaluation, suite: &str) -> Result<()>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE).map_err(plot_err("background"))?;
    let panels = root.split_evenly((1, 2));
    let rows: Vec<&TrialResult> = eval.results.iter().filter(|r| r.suite == suite).collect();
    let ratio = |r: &TrialResult| r.t_star_s.filter(|t| *t > 0.0).map(|t| r.metrics.time_cost_s / t);
    let use_ratio = rows.iter().any(|r| r.succeeded() && ratio(r).is_some());
    type Value = Box<dyn Fn(&TrialResult) -> Option<f64>>;
    let first: (&str, Value) = if use_ratio {
        ("time / T*", Box::new(move |r: &TrialResult| if r.succeeded() { ratio(r) } else { None }))
    } else {
        ("time cost (s)", Box::new(|r: &TrialResult| r.succeeded().then_some(r.metrics.time_cost_s)))
    };
    let second: (&str, Value) = ("step cost (cells)", Box::new(|r: &TrialResult| r.succeeded().then_some(r.metrics.step_cost as f64)));
    let methods = &eval.methods;
    for (panel, (label, value)) in panels.iter().zip([first, second]) {
        let per_method: Vec<Vec<f64>> = methods
            .iter()
            .map(|m| {
                let mut v: Vec<f64> = rows.iter().filter(|r| &r.method == m).filter_map(|r| value(r)).filter(|v| v.is_finite()).collect();
                v.sort_by(f64::total_cmp);
                v
            })
            .collect();
        let all = per_method.iter().flatten().copied();
        let (lo, hi) = all.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(v), b.max(v)));
        let (lo, hi) = if lo.is_finite() { (lo, hi) } else { (0.0, 1.0) };
        let pad = 0.08 * (hi - lo).max(1e-3 * hi.abs().max(1.0));
        // A band under the data holds each method's name and its successes / trials.
        let (y0, y1) = (lo - 3.0 * pad, hi + pad);
        let mut chart = ChartBuilder::on(panel)
            .caption(format!("{suite}: {label}, successful trials by method"), ("sans-serif", 16))
            .margin(10)
            .x_label_area_size(12)
            .y_label_area_size(60)
            .build_cartesian_2d(-0.5..methods.len() as f64 - 0.5, y0..y1)
            .map_err(plot_err("axes"))?;
        chart.configure_mesh().disable_x_mesh().x_labels(0).y_desc(label).draw().map_err(plot_err("mesh"))?;
        chart
            .draw_series(methods.iter().zip(&per_method).enumerate().map(|(idx, (m, v))| {
                let n = rows.iter().filter(|r| &r.method == m).count();
                let style = ("sans-serif", 13).into_font().color(&PALETTE[idx % PALETTE.len()]).pos(Pos::new(HPos::Center, VPos::Center));
                Text::new(format!("{m} ({}/{n})", v.len()), (idx as f64, lo - 1.8 * pad), style)
            }))
            .map_err(plot_err("labels"))?;
        if label == "time / T*" && (y0..y1).contains(&1.0) {
            let n = methods.len() as f64;
            chart
                .draw_series(std::iter::once(PathElement::new(vec![(-0.5, 1.0), (n - 0.5, 1.0)], BLACK.mix(0.5).stroke_width(1))))
                .map_err(plot_err("T* line"))?;
        }
        for (idx, values) in per_method.iter().enumerate() {
            if values.is_empty() {
                continue;
            }
            let colour = PALETTE[idx % PALETTE.len()];
            let x = idx as f64;
            let [min, q1, med, q3, max] = quartiles(values);
            let w = 0.3;
            chart
                .draw_series([
                    PathElement::new(vec![(x, min), (x, q1)], colour.stroke_width(1)),
                    PathElement::new(vec![(x, q3), (x, max)], colour.stroke_width(1)),
                    PathElement::new(vec![(x - w / 2.0, min), (x + w / 2.0, min)], colour.stroke_width(1)),
                    PathElement::new(vec![(x - w / 2.0, max), (x + w / 2.0, max)], colour.stroke_width(1)),
                    PathElement::new(vec![(x - w, q1), (x + w, q1), (x + w, q3), (x - w, q3), (x - w, q1)], colour.stroke_width(2)),
                    PathElement::new(vec![(x - w, med), (x + w, med)], colour.stroke_width(3)),
                ])
                .map_err(plot_err("box"))?;
            // Every value as a dot, spread sideways (deterministically) so none hides another.
            let n = values.len();
            chart
                .draw_series(values.iter().enumerate().map(|(k, v)| {
                    let offset = if n > 1 { -0.8 * w + 1.6 * w * ((k * 7919) % n) as f64 / (n - 1) as f64 } else { 0.0 };
                    Circle::new((x + offset, *v), 2, colour.mix(0.6).filled())
                }))
                .map_err(plot_err("points"))?;
        }
    }
    root.present().map_err(plot_err("output"))?;
    Ok(())
}

/// Box plots by method of one suite's successful trials — time over T* (time cost without a
/// reference) and step cost — with every trial's value as a dot beside its box, so that no
/// method hides under another: `<dir>/<suite>_costs.png` and `.svg`.
pub fn costs(eval: &Evaluation, suite: &str, dir: &Path) -> Result<Vec<PathBuf>> {
    ensure_font()?;
    std::fs::create_dir_all(dir).map_err(|e| Error::FileNotFound { path: dir.to_path_buf(), message: e.to_string() })?;
    let stem = dir.join(format!("{suite}_costs"));
    let png = stem.with_extension("png");
    let svg = stem.with_extension("svg");
    let size = (1400, 520);
    draw_costs(&BitMapBackend::new(&png, size).into_drawing_area(), eval, suite)?;
    draw_costs(&SVGBackend::new(&svg, size).into_drawing_area(), eval, suite)?;
    Ok(vec![png, svg])
}

/// Unix time as `YYYY-MM-DD HH:MM UTC` (proleptic Gregorian calendar), for titles and tables.
pub fn utc_string(unix_s: f64) -> String {
    if !unix_s.is_finite() {
        return "(no date)".into();
    }
    let secs = unix_s.round() as i64;
    let (days, rem) = (secs.div_euclid(86_400), secs.rem_euclid(86_400));
    // Civil date from days since 1970-01-01 (H. Hinnant's algorithm).
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z.rem_euclid(146_097);
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let day = doy - (153 * mp + 2) / 5 + 1;
    let month = if mp < 10 { mp + 3 } else { mp - 9 };
    let year = yoe + era * 400 + i64::from(month <= 2);
    format!("{year:04}-{month:02}-{day:02} {:02}:{:02} UTC", rem / 3600, (rem % 3600) / 60)
}

#[cfg(test)]
mod date_tests {
    use super::utc_string;

    #[test]
    fn dates_are_civil_utc() {
        assert_eq!(utc_string(0.0), "1970-01-01 00:00 UTC");
        // 2024-01-03 00:00 UTC (the CMEMS file's first step) and a leap day.
        assert_eq!(utc_string(1_704_240_000.0), "2024-01-03 00:00 UTC");
        assert_eq!(utc_string(1_709_210_096.0), "2024-02-29 12:34 UTC");
        assert_eq!(utc_string(-86_400.0), "1969-12-31 00:00 UTC");
    }
}
