//! The time-optimal path: backtracking from the goal along the arrival-time gradient.
//!
//! On the reachable front the optimal vehicle heads along the front's outward normal `n`, which
//! is the direction of the gradient of the first-arrival time `T(x)`. The optimal path is
//! therefore the solution of `ẋ = V n(x) + ω(x, t)`, `n = ∇T / |∇T|`, integrated backward in
//! time from the point where the front first touched the goal circle, at the arrival time, to
//! the start time (classical RK4 on the bilinearly interpolated gradient and the exact current).

use super::arrival::ArrivalTimeMap;
use super::start::InitialFront;
use crate::fields::CurrentField;
use crate::vehicle::wrap_angle;

/// One point of the time-optimal path: where the vehicle is at `t_s` (s from the field's start)
/// and the heading (rad, counter-clockwise from east) it holds there.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PathPoint {
    pub t_s: f64,
    pub x_m: f64,
    pub y_m: f64,
    pub heading_rad: f64,
}

impl PathPoint {
    pub fn position(&self) -> [f64; 2] {
        [self.x_m, self.y_m]
    }
}

/// The current at `p`, `t`, zero where the field has none to give.
fn current(field: &dyn CurrentField, p: [f64; 2], t: f64) -> [f64; 2] {
    let w = field.sample(p[0], p[1], t).velocity_mps;
    if w[0].is_finite() && w[1].is_finite() {
        w
    } else {
        [0.0, 0.0]
    }
}

/// The optimal heading direction at `p`: the unit arrival-time gradient, or (where the
/// gradient vanishes) the direction away from the start.
fn normal(map: &ArrivalTimeMap, p: [f64; 2], start: [f64; 2]) -> [f64; 2] {
    let g = map.gradient_at(p);
    let n = g[0].hypot(g[1]);
    if n > 0.0 && n.is_finite() {
        return [g[0] / n, g[1] / n];
    }
    let d = [p[0] - start[0], p[1] - start[1]];
    let n = d[0].hypot(d[1]);
    if n > 0.0 {
        [d[0] / n, d[1] / n]
    } else {
        [1.0, 0.0]
    }
}

/// Backtracks the optimal path from `contact` at `arrival_s` to `initial_front_time_s`, the time the level
/// set's initial front stands for, then joins it to `start` at `start_time_s` along the
/// extremal that ends there (when the initial front came from extremals) or by the straight,
/// constant-heading run that the initial disk models.
///
/// Returns the path from the start to the contact point, sampled every `interval_s` (shorter
/// intervals at the joint and the end), and the closure error: the distance between where the
/// backtracking ended and where the run from the start gets in the same time. The backtracked
/// part is corrected by a shift that decays linearly from that error at `initial_front_time_s` to zero at the
/// contact point, so the path is continuous.
fn backtrack_only(
    field: &dyn CurrentField,
    map: &ArrivalTimeMap,
    speed: f64,
    (start, start_time_s): ([f64; 2], f64),
    (initial_front_time_s, initial): (f64, Option<&InitialFront>),
    (contact, arrival_s): ([f64; 2], f64),
    interval_s: f64,
) -> (Vec<PathPoint>, f64) {
    let heading_at = |p: [f64; 2]| {
        let n = normal(map, p, start);
        n[1].atan2(n[0])
    };
    let t_join = initial_front_time_s.clamp(start_time_s, arrival_s);
    // Backtracked part, from the contact point back to t_join.
    let g = &map.grid;
    let max_substep = 0.25 * g.cell_x_m.min(g.cell_y_m) / speed;
    let velocity = |p: [f64; 2], t: f64| {
        let n = normal(map, p, start);
        let w = current(field, p, t);
        [speed * n[0] + w[0], speed * n[1] + w[1]]
    };
    let span_total = arrival_s - t_join;
    let intervals = if span_total > 0.0 { (span_total / interval_s).ceil().max(1.0) as usize } else { 0 };
    let mut back = Vec::with_capacity(intervals + 1);
    let (mut p, mut t) = (contact, arrival_s);
    back.push(PathPoint { t_s: t, x_m: p[0], y_m: p[1], heading_rad: heading_at(p) });
    for k in 1..=intervals {
        let t_next = if k == intervals { t_join } else { arrival_s - k as f64 * interval_s };
        let span = t - t_next;
        let substeps = (span / max_substep).ceil().max(1.0) as usize;
        let d = span / substeps as f64;
        for _ in 0..substeps {
            let k1 = velocity(p, t);
            let k2 = velocity([p[0] - 0.5 * d * k1[0], p[1] - 0.5 * d * k1[1]], t - 0.5 * d);
            let k3 = velocity([p[0] - 0.5 * d * k2[0], p[1] - 0.5 * d * k2[1]], t - 0.5 * d);
            let k4 = velocity([p[0] - d * k3[0], p[1] - d * k3[1]], t - d);
            p = [
                p[0] - d / 6.0 * (k1[0] + 2.0 * k2[0] + 2.0 * k3[0] + k4[0]),
                p[1] - d / 6.0 * (k1[1] + 2.0 * k2[1] + 2.0 * k3[1] + k4[1]),
            ];
            t -= d;
        }
        t = t_next;
        back.push(PathPoint { t_s: t, x_m: p[0], y_m: p[1], heading_rad: heading_at(p) });
    }
    back.reverse();
    // The run from the start to where backtracking ended.
    let joint = back[0].position();
    let tau = t_join - start_time_s;
    let runs = if tau > 0.0 { (tau / interval_s).ceil().max(1.0) as usize } else { 0 };
    let sample_times: Vec<f64> = (0..runs).map(|k| start_time_s + tau * k as f64 / runs as f64).collect();
    let mut points: Vec<PathPoint> = Vec::with_capacity(runs + back.len());
    let mut end = start;
    let mut from_extremal = false;
    if let Some(front) = initial.filter(|f| tau > 0.0 && (f.t0_s + f.tau_s - t_join).abs() < 1e-9) {
        let alpha = front.angle_toward(joint);
        let mut track: Vec<(f64, [f64; 2], f64)> = Vec::new();
        if let Some(e) = front.follow(field, alpha, |t, x, heading| track.push((t, x, heading))) {
            end = e;
            from_extremal = true;
            for &t in &sample_times {
                let k = track.partition_point(|q| q.0 <= t).clamp(1, track.len() - 1);
                let (a, b) = (track[k - 1], track[k]);
                let s = if b.0 > a.0 { (t - a.0) / (b.0 - a.0) } else { 0.0 };
                let heading = wrap_angle(a.2 + s * wrap_angle(b.2 - a.2));
                points.push(PathPoint {
                    t_s: t,
                    x_m: a.1[0] + s * (b.1[0] - a.1[0]),
                    y_m: a.1[1] + s * (b.1[1] - a.1[1]),
                    heading_rad: heading,
                });
            }
        }
    }
    if !from_extremal && tau > 0.0 {
        let w = current(field, start, start_time_s + 0.5 * tau);
        let through = [(joint[0] - start[0]) / tau - w[0], (joint[1] - start[1]) / tau - w[1]];
        let heading = if through[0].hypot(through[1]) > 0.0 { through[1].atan2(through[0]) } else { back[0].heading_rad };
        let v = [speed * heading.cos() + w[0], speed * heading.sin() + w[1]];
        end = [start[0] + v[0] * tau, start[1] + v[1] * tau];
        for &t in &sample_times {
            let s = (t - start_time_s) / tau;
            points.push(PathPoint {
                t_s: t,
                x_m: start[0] + s * (end[0] - start[0]),
                y_m: start[1] + s * (end[1] - start[1]),
                heading_rad: heading,
            });
        }
    }
    let error = [end[0] - joint[0], end[1] - joint[1]];
    let closure = error[0].hypot(error[1]);
    let duration = arrival_s - t_join;
    for q in &mut back {
        let s = if duration > 0.0 { (arrival_s - q.t_s) / duration } else { 1.0 };
        q.x_m += s * error[0];
        q.y_m += s * error[1];
    }
    if points.is_empty() {
        back[0].x_m = start[0];
        back[0].y_m = start[1];
    }
    points.extend(back);
    (points, closure)
}

/// The time-optimal path: the backtracked one (see [`backtrack_only`]), or, when it closes
/// better, the path flown *forward* from the start along the same arrival-time gradient.
///
/// Backtracking integrates the extremals backward in time, which is unstable where the
/// current converges (a sink, a front carried into a jet): there a tiny gradient error
/// grows into hundreds of metres between where backtracking ends and the start (seen: 780 m
/// after 4700 s in a 1.5 m/s centripetal pattern), and the linear closure shift then asks the
/// vehicle for up to 1.3 times its speed. Forward integration is stable exactly there. The
/// forward path is shot: the start's angle (the initial front's extremal, or the straight
/// run's heading) is searched (a scan of the circle, then golden-section refinement) for the
/// run that ends nearest the contact point at the arrival time, and its remaining miss is
/// closed by the same linear shift, now growing from zero at the start to the miss at the
/// contact point. The path whose shift is smaller is returned, with that shift as the
/// closure error.
pub(crate) fn backtrack(
    field: &dyn CurrentField,
    map: &ArrivalTimeMap,
    speed: f64,
    (start, start_time_s): ([f64; 2], f64),
    (initial_front_time_s, initial): (f64, Option<&InitialFront>),
    (contact, arrival_s): ([f64; 2], f64),
    interval_s: f64,
) -> (Vec<PathPoint>, f64) {
    let (back, closure) =
        backtrack_only(field, map, speed, (start, start_time_s), (initial_front_time_s, initial), (contact, arrival_s), interval_s);
    let t_join = initial_front_time_s.clamp(start_time_s, arrival_s);
    // Shot only when backtracking missed the start by more than a quarter cell.
    let quarter_cell = 0.25 * map.grid.cell_x_m.min(map.grid.cell_y_m);
    if !(closure > quarter_cell) || !(t_join > start_time_s) || !(arrival_s > t_join) {
        return (back, closure);
    }
    let initial = initial.filter(|f| (f.t0_s + f.tau_s - t_join).abs() < 1e-9);
    // The backtracked path's own start angle, then the circle, then refinement.
    let alpha0 = match initial {
        Some(front) => front.angle_toward(back.iter().find(|p| p.t_s >= t_join).map_or(contact, |p| p.position())),
        None => back[0].heading_rad,
    };
    let shot = |alpha: f64, record: bool| {
        forward(field, map, speed, (start, start_time_s), (t_join, initial), alpha, arrival_s, interval_s, record)
    };
    let miss = |alpha: f64| shot(alpha, false).map_or(f64::INFINITY, |(_, end)| (end[0] - contact[0]).hypot(end[1] - contact[1]));
    const SCAN: usize = 48;
    let mut best = (miss(alpha0), alpha0);
    for k in 1..SCAN {
        let a = alpha0 + std::f64::consts::TAU * k as f64 / SCAN as f64;
        let m = miss(a);
        if m < best.0 {
            best = (m, a);
        }
    }
    if !best.0.is_finite() {
        return (back, closure);
    }
    let golden = 0.5 * (5f64.sqrt() - 1.0);
    let half = std::f64::consts::TAU / SCAN as f64;
    let (mut lo, mut hi) = (best.1 - half, best.1 + half);
    let (mut a, mut b) = (hi - golden * (hi - lo), lo + golden * (hi - lo));
    let (mut fa, mut fb) = (miss(a), miss(b));
    for _ in 0..30 {
        if fa < fb {
            hi = b;
            (b, fb) = (a, fa);
            a = hi - golden * (hi - lo);
            fa = miss(a);
        } else {
            lo = a;
            (a, fa) = (b, fb);
            b = lo + golden * (hi - lo);
            fb = miss(b);
        }
    }
    for (m, alpha) in [(fa, a), (fb, b)] {
        if m < best.0 {
            best = (m, alpha);
        }
    }
    if !(best.0 < closure) {
        return (back, closure);
    }
    let Some((mut points, end)) = shot(best.1, true) else { return (back, closure) };
    let error = [contact[0] - end[0], contact[1] - end[1]];
    let duration = arrival_s - start_time_s;
    for q in &mut points {
        let s = (q.t_s - start_time_s) / duration;
        q.x_m += s * error[0];
        q.y_m += s * error[1];
    }
    (points, error[0].hypot(error[1]))
}

/// Flies from the start at `start_time_s` to `arrival_s`: until `t_join` the initial front's
/// extremal of angle `alpha` (or, without one, the straight run at heading `alpha` that the
/// initial disk models), then `ẋ = V n(x) + ω(x, t)` along the arrival-time gradient (RK4).
/// Returns the points every `interval_s` when `record` (else none) and where it ends; `None`
/// when the initial extremal stops (land, a caustic).
#[allow(clippy::too_many_arguments)]
fn forward(
    field: &dyn CurrentField,
    map: &ArrivalTimeMap,
    speed: f64,
    (start, start_time_s): ([f64; 2], f64),
    (t_join, initial): (f64, Option<&InitialFront>),
    alpha: f64,
    arrival_s: f64,
    interval_s: f64,
    record: bool,
) -> Option<(Vec<PathPoint>, [f64; 2])> {
    let heading_at = |p: [f64; 2]| {
        let n = normal(map, p, start);
        n[1].atan2(n[0])
    };
    let mut points = Vec::new();
    let tau = t_join - start_time_s;
    let runs = (tau / interval_s).ceil().max(1.0) as usize;
    let joint = match initial {
        Some(front) => {
            let mut track: Vec<(f64, [f64; 2], f64)> = Vec::new();
            let end = front.follow(field, alpha, |t, x, h| {
                if record {
                    track.push((t, x, h))
                }
            })?;
            if record && track.len() >= 2 {
                for k in 0..runs {
                    let t = start_time_s + tau * k as f64 / runs as f64;
                    let i = track.partition_point(|q| q.0 <= t).clamp(1, track.len() - 1);
                    let (a, b) = (track[i - 1], track[i]);
                    let s = if b.0 > a.0 { (t - a.0) / (b.0 - a.0) } else { 0.0 };
                    points.push(PathPoint {
                        t_s: t,
                        x_m: a.1[0] + s * (b.1[0] - a.1[0]),
                        y_m: a.1[1] + s * (b.1[1] - a.1[1]),
                        heading_rad: wrap_angle(a.2 + s * wrap_angle(b.2 - a.2)),
                    });
                }
            }
            end
        }
        None => {
            let w = current(field, start, start_time_s + 0.5 * tau);
            let v = [speed * alpha.cos() + w[0], speed * alpha.sin() + w[1]];
            if record {
                for k in 0..runs {
                    let s = k as f64 / runs as f64;
                    points.push(PathPoint {
                        t_s: start_time_s + tau * s,
                        x_m: start[0] + s * v[0] * tau,
                        y_m: start[1] + s * v[1] * tau,
                        heading_rad: wrap_angle(alpha),
                    });
                }
            }
            [start[0] + v[0] * tau, start[1] + v[1] * tau]
        }
    };
    let g = &map.grid;
    let max_substep = 0.25 * g.cell_x_m.min(g.cell_y_m) / speed;
    let velocity = |p: [f64; 2], t: f64| {
        let n = normal(map, p, start);
        let w = current(field, p, t);
        [speed * n[0] + w[0], speed * n[1] + w[1]]
    };
    let span_total = arrival_s - t_join;
    let intervals = (span_total / interval_s).ceil().max(1.0) as usize;
    let (mut p, mut t) = (joint, t_join);
    if record {
        points.push(PathPoint { t_s: t, x_m: p[0], y_m: p[1], heading_rad: heading_at(p) });
    }
    for k in 1..=intervals {
        let t_next = if k == intervals { arrival_s } else { t_join + k as f64 * interval_s };
        let span = t_next - t;
        let substeps = (span / max_substep).ceil().max(1.0) as usize;
        let d = span / substeps as f64;
        for _ in 0..substeps {
            let k1 = velocity(p, t);
            let k2 = velocity([p[0] + 0.5 * d * k1[0], p[1] + 0.5 * d * k1[1]], t + 0.5 * d);
            let k3 = velocity([p[0] + 0.5 * d * k2[0], p[1] + 0.5 * d * k2[1]], t + 0.5 * d);
            let k4 = velocity([p[0] + d * k3[0], p[1] + d * k3[1]], t + d);
            p = [
                p[0] + d / 6.0 * (k1[0] + 2.0 * k2[0] + 2.0 * k3[0] + k4[0]),
                p[1] + d / 6.0 * (k1[1] + 2.0 * k2[1] + 2.0 * k3[1] + k4[1]),
            ];
            t += d;
        }
        t = t_next;
        if record {
            points.push(PathPoint { t_s: t, x_m: p[0], y_m: p[1], heading_rad: heading_at(p) });
        }
    }
    if !(p[0].is_finite() && p[1].is_finite()) {
        return None;
    }
    Some((points, p))
}

/// A path as a function of time: linear interpolation of position and heading.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Reference<'a> {
    pub points: &'a [PathPoint],
}

impl Reference<'_> {
    /// Position and heading at `t` (held at the ends).
    pub fn at(&self, t_s: f64) -> ([f64; 2], f64) {
        let pts = self.points;
        let first = pts[0];
        let last = pts[pts.len() - 1];
        if t_s <= first.t_s {
            return (first.position(), first.heading_rad);
        }
        if t_s >= last.t_s {
            return (last.position(), last.heading_rad);
        }
        let k = pts.partition_point(|p| p.t_s <= t_s).clamp(1, pts.len() - 1);
        let (a, b) = (pts[k - 1], pts[k]);
        let s = if b.t_s > a.t_s { (t_s - a.t_s) / (b.t_s - a.t_s) } else { 0.0 };
        let pos = [a.x_m + s * (b.x_m - a.x_m), a.y_m + s * (b.y_m - a.y_m)];
        (pos, wrap_angle(a.heading_rad + s * wrap_angle(b.heading_rad - a.heading_rad)))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reference_interpolates_position_and_heading_across_the_wrap() {
        let pts =
            [PathPoint { t_s: 0.0, x_m: 0.0, y_m: 0.0, heading_rad: 3.0 }, PathPoint { t_s: 10.0, x_m: 10.0, y_m: 0.0, heading_rad: -3.0 }];
        let r = Reference { points: &pts };
        let (p, h) = r.at(5.0);
        assert_eq!(p, [5.0, 0.0]);
        assert!((h.abs() - std::f64::consts::PI).abs() < 1e-9, "{h}");
        assert_eq!(r.at(-1.0).0, [0.0, 0.0]);
        assert_eq!(r.at(11.0).0, [10.0, 0.0]);
    }
}
