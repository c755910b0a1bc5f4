//! The front solver: evolves the level set from the initial front until it touches the goal
//! circle, re-initialising and rebuilding the narrow band as it goes, and records first
//! arrivals.

use super::arrival::ArrivalTimeMap;
use super::currents::Currents;
use super::grid::{cell_corners, Band, Grid, PAD};
use super::interface::{closest_front, level_set_segments, ClosestFront, Segment};
use super::land::Land;
use super::options::{MinTimeOptions, TimeIntegration};
use super::scheme::{stage_kernel, StageInput, FORBIDDEN_VALUE};
use super::start::{uniform_current_time, InitialFront};
use crate::error::{Error, Result};
use crate::fields::land::flood;
use crate::fields::CurrentField;

/// Counters of one solve.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct SolveStats {
    /// Grid nodes east-west and south-north.
    pub nx: usize,
    pub ny: usize,
    /// Node spacing (m).
    pub cell_x_m: f64,
    pub cell_y_m: f64,
    /// Time steps taken.
    pub steps: usize,
    /// Re-initialisations of the level-set function.
    pub reinitialisations: usize,
    /// Samples of the current taken (nodes × times).
    pub current_samples: usize,
    /// Smallest and largest time step (s).
    pub min_dt_s: f64,
    pub max_dt_s: f64,
    /// The mean `| |∇φ| − 1 |` over the open-water nodes from four cells inside to two cells
    /// outside the front, at its worst (measured just before each re-initialisation and at the
    /// end): how far the level-set function drifts from a signed distance in between.
    pub front_gradient_deviation: f64,
}

/// Where and when the front reached the goal.
pub(super) struct FrontArrival {
    /// The time the initial front stood for (s from the field's start).
    pub initial_front_time_s: f64,
    /// The extremals the initial front came from, when it did.
    pub initial: Option<InitialFront>,
    /// Absolute arrival time (s from the field's start).
    pub arrival_s: f64,
    /// The point where the front first touched the goal circle.
    pub contact: [f64; 2],
    pub map: ArrivalTimeMap,
    pub stats: SolveStats,
}

/// Distance from a point to the front, from the segments near it.
#[derive(Debug, Clone, Copy)]
struct Gap {
    /// Signed: negative when the point is inside the reachable set.
    distance_m: f64,
    closest: [f64; 2],
}

/// Half-width of the narrow band around the front, in cells: nodes within it hold their signed
/// distance after each re-initialisation, nodes beyond it ±this width.
const BAND_CELLS: f64 = 7.0;
/// The front is re-initialised (and the band rebuilt) once it may have moved this many cells.
const REINIT_AFTER_CELLS: f64 = 3.0;
/// Most time steps of one solve (a bound on the work any input can ask for).
const MAX_STEPS: usize = 20_000_000;
/// Radius of the initial disk around the start, in cells.
pub(super) const INITIAL_RADIUS_CELLS: f64 = 3.0;

/// The level-set solver state.
pub(super) struct FrontSolver<'a> {
    grid: Grid,
    currents: Currents<'a>,
    land: Land,
    speed: f64,
    cfl: f64,
    time_integration: TimeIntegration,
    band_m: f64,
    band: Band,
    /// Upper bound of how far the front moved since the last re-initialisation (m).
    moved_m: f64,
    /// Water nodes inside the reachable set at the last re-initialisation.
    inside_nodes: usize,
    /// Last time a node was reached for the first time (s).
    last_growth_s: f64,
    /// A reachable set that reaches no new node for this long has stopped growing (s): twice the
    /// time to cross the grid's diagonal through still water.
    stall_s: f64,
    phi: Vec<f64>,
    stage: Vec<f64>,
    next: Vec<f64>,
    arrival: Vec<f64>,
    segments: Vec<Segment>,
    closest: ClosestFront,
    stats: SolveStats,
}

impl<'a> FrontSolver<'a> {
    /// Sets up the grid, the land mask (the medium at the start time; water cut off from the
    /// start counts as land) and the current slices.
    pub fn new(
        field: &'a dyn CurrentField,
        grid: Grid,
        speed: f64,
        start: [f64; 2],
        start_time_s: f64,
        options: &MinTimeOptions,
    ) -> Result<Self> {
        let n = grid.padded_len();
        Ok(FrontSolver {
            grid,
            currents: Currents::new(field, grid, start_time_s, options.field_sample_interval_s, Band::new(&grid).active.len()),
            land: Land::new(field, &grid, start_time_s, start)?,
            speed,
            cfl: options.cfl,
            time_integration: options.time_integration,
            band_m: BAND_CELLS * grid.h_max(),
            band: Band::new(&grid),
            moved_m: 0.0,
            inside_nodes: 0,
            last_growth_s: start_time_s,
            stall_s: 2.0 * (grid.bounds().size_m()[0].hypot(grid.bounds().size_m()[1])) / speed,
            phi: vec![0.0; n],
            stage: vec![0.0; n],
            next: vec![0.0; n],
            arrival: vec![f64::INFINITY; n],
            segments: Vec::new(),
            closest: ClosestFront::new(&grid),
            stats: SolveStats {
                nx: grid.nx,
                ny: grid.ny,
                cell_x_m: grid.cell_x_m,
                cell_y_m: grid.cell_y_m,
                min_dt_s: f64::INFINITY,
                ..SolveStats::default()
            },
        })
    }

    /// Fails with [`Error::Unreachable`] when no node of the goal's cell is water connected to
    /// the start.
    pub fn check_goal(&self, goal: [f64; 2]) -> Result<()> {
        if cell_corners(&self.grid, goal).iter().all(|&k| self.land.forbidden[k]) {
            return Err(Error::Unreachable(format!(
                "the goal ({:.1} m, {:.1} m) is not connected to the start by water (on a grid of {:.1} m cells)",
                goal[0],
                goal[1],
                self.grid.h_max()
            )));
        }
        Ok(())
    }

    /// Starts the front as the set a vehicle leaving `start` at `t0` can reach in a short time
    /// `τ₀`: from Pontryagin's extremals ([`InitialFront`]) for a front of radius about
    /// `radius_m` (at least `INITIAL_RADIUS_CELLS` cells), halving it while extremals run into
    /// land; failing that, a disk of `INITIAL_RADIUS_CELLS` cells carried and sheared by the
    /// current at the start. The front is made smaller, too, while it comes closer to `goal`
    /// than `goal_clearance_m` (a current faster than the vehicle carries it quickly toward
    /// goals downstream). Returns the time `t0 + τ₀` the front stands for, and the extremals when
    /// they were used.
    ///
    /// The initial set is the water inside the front connected to its centre (where the start
    /// has drifted): where the current outruns the vehicle the set has left the start itself.
    pub fn initialise(
        &mut self,
        field: &dyn CurrentField,
        start: [f64; 2],
        t0: f64,
        radius_m: f64,
        goal: [f64; 2],
        goal_clearance_m: f64,
    ) -> (f64, Option<InitialFront>) {
        let g = self.grid;
        let h = g.h_max();
        let v = self.speed;
        for buffer in [&mut self.phi, &mut self.stage, &mut self.next] {
            buffer.iter_mut().for_each(|x| *x = FORBIDDEN_VALUE);
        }
        let mut r0 = radius_m.max(INITIAL_RADIUS_CELLS * h);
        let mut front = None;
        while r0 >= INITIAL_RADIUS_CELLS * h * (1.0 - 1e-9) {
            let count = ((std::f64::consts::TAU * r0 / (0.5 * h)).ceil() as usize).clamp(64, 4096);
            if let Some(f) = InitialFront::shoot(field, start, t0, v, r0 / v, count, 0.25 * h / v) {
                let clear = f.signed_distance(goal) > goal_clearance_m;
                let last = r0 * 0.5 < INITIAL_RADIUS_CELLS * h * (1.0 - 1e-9);
                if clear || last {
                    front = Some(f);
                    break;
                }
            }
            r0 *= 0.5;
        }
        let (tau0, centre) = match &front {
            Some(f) => {
                let b = f.bounds();
                let w = self.band_m;
                for j in 0..g.ny {
                    for i in 0..g.nx {
                        let k = g.index(i, j);
                        if self.land.forbidden[k] {
                            continue;
                        }
                        let p = g.node(i, j);
                        let near = p[0] > b[0] - w && p[0] < b[1] + w && p[1] > b[2] - w && p[1] < b[3] + w;
                        self.phi[k] = if near { f.signed_distance(p) } else { w };
                    }
                }
                (f.tau_s, f.centroid())
            }
            None => {
                let r0 = INITIAL_RADIUS_CELLS * h;
                let tau0 = r0 / v;
                (tau0, self.initial_ellipse(field, start, t0, tau0))
            }
        };
        // The initial set holds only the water connected to its centre (and to the start, when
        // the start is still inside) within it.
        // Flood over node numbers `j·nx + i` (the land toolbox's raster order).
        let inside = |n: usize| {
            let k = g.index(n % g.nx, n / g.nx);
            !self.land.forbidden[k] && self.phi[k] < 0.0
        };
        let corners = |p: [f64; 2]| g.raster_spec(t0).cell_corners(p);
        let mut seeds: Vec<usize> = corners(centre).into_iter().chain(corners(start)).filter(|&n| inside(n)).collect();
        if seeds.is_empty() {
            // A front thinner than a cell around its centre: keep every node inside it.
            seeds = (0..g.nx * g.ny).filter(|&n| inside(n)).collect();
        }
        let connected = flood(g.nx, g.ny, &seeds, inside);
        let sample = field.sample(start[0], start[1], t0 + 0.5 * tau0).velocity_mps;
        let w0 = if sample.iter().all(|c| c.is_finite()) { sample } else { [0.0; 2] };
        for j in 0..g.ny {
            for i in 0..g.nx {
                let k = g.index(i, j);
                if self.phi[k] < 0.0 && !connected[j * g.nx + i] {
                    self.phi[k] = 0.5 * h;
                } else if self.phi[k] < 0.0 {
                    // Inside the initial set: first reached when the disk of radius V τ around
                    // the drifted start (the current at the start taken as uniform) got there.
                    let p = g.node(i, j);
                    let tau = uniform_current_time([p[0] - start[0], p[1] - start[1]], w0, v, 0.0).map_or(tau0, |t| t.min(tau0));
                    self.arrival[k] = t0 + tau;
                }
            }
        }
        self.reinitialise(true);
        (t0 + tau0, front)
    }

    /// The disk of radius `V τ₀` a vehicle reaches in `τ₀`, to second order in `τ₀`: the ellipse
    /// `c + A · B(V τ₀)`, with the drift `c = x₀ + w τ₀ + ½ J w τ₀²` and `A = I + J τ₀ / 2`
    /// (`w`, `J` the current and its Jacobian at the start).
    /// Returns the centre `c`.
    fn initial_ellipse(&mut self, field: &dyn CurrentField, start: [f64; 2], t0: f64, tau0: f64) -> [f64; 2] {
        let g = self.grid;
        let r0 = self.speed * tau0;
        let sample = field.sample(start[0], start[1], t0 + 0.5 * tau0);
        let finite = sample.velocity_mps.iter().chain(sample.jacobian_per_s.iter().flatten()).all(|v| v.is_finite());
        let (w, jac) = if finite { (sample.velocity_mps, sample.jacobian_per_s) } else { ([0.0; 2], [[0.0; 2]; 2]) };
        let c = [
            start[0] + w[0] * tau0 + 0.5 * (jac[0][0] * w[0] + jac[0][1] * w[1]) * tau0 * tau0,
            start[1] + w[1] * tau0 + 0.5 * (jac[1][0] * w[0] + jac[1][1] * w[1]) * tau0 * tau0,
        ];
        let a = [[1.0 + 0.5 * tau0 * jac[0][0], 0.5 * tau0 * jac[0][1]], [0.5 * tau0 * jac[1][0], 1.0 + 0.5 * tau0 * jac[1][1]]];
        let det = a[0][0] * a[1][1] - a[0][1] * a[1][0];
        let inv =
            if det.abs() > 0.5 { [[a[1][1] / det, -a[0][1] / det], [-a[1][0] / det, a[0][0] / det]] } else { [[1.0, 0.0], [0.0, 1.0]] };
        for j in 0..g.ny {
            for i in 0..g.nx {
                let k = g.index(i, j);
                if !self.land.forbidden[k] {
                    let p = g.node(i, j);
                    let d = [p[0] - c[0], p[1] - c[1]];
                    let e = [inv[0][0] * d[0] + inv[0][1] * d[1], inv[1][0] * d[0] + inv[1][1] * d[1]];
                    self.phi[k] = e[0].hypot(e[1]) - r0;
                }
            }
        }
        c
    }

    /// The CFL-limited time step at `t`, from the current over the band.
    fn time_step(&mut self, t: f64) -> f64 {
        if self.currents.interval_s > 0.0 {
            self.currents.cover(t, t + self.currents.interval_s);
        } else {
            self.currents.ensure_exact(t);
        }
        self.currents.fill(&self.band);
        let (mu, mv) = self.currents.max_abs();
        let g = &self.grid;
        let rate =
            self.speed * (1.0 / (g.cell_x_m * g.cell_x_m) + 1.0 / (g.cell_y_m * g.cell_y_m)).sqrt() + mu / g.cell_x_m + mv / g.cell_y_m;
        let mut dt = self.cfl / rate;
        if self.currents.interval_s > 0.0 {
            dt = dt.min(self.currents.interval_s);
        }
        dt
    }

    /// Loads the current slices every stage of a step from `t` over `dt` needs.
    fn prepare_currents(&mut self, t: f64, dt: f64) {
        if self.currents.interval_s > 0.0 {
            self.currents.cover(t, t + dt);
        } else {
            self.currents.ensure_exact(t);
            self.currents.ensure_exact(t + dt);
            if self.time_integration == TimeIntegration::TvdRk3 {
                self.currents.ensure_exact(t + 0.5 * dt);
            }
        }
        self.currents.fill(&self.band);
    }

    /// Advances `phi` from `t` by `dt` (TVD Runge–Kutta); the new values end in `next`.
    fn advance(&mut self, t: f64, dt: f64) {
        self.prepare_currents(t, dt);
        let g = self.grid;
        let (c, land, band, v) = (&self.currents, &self.land, &self.band, self.speed);
        run_stage(&g, c, land, band, &self.phi, &self.phi, &mut self.stage, [0.0, 1.0], dt, t, v);
        match self.time_integration {
            TimeIntegration::TvdRk2 => {
                run_stage(&g, c, land, band, &self.stage, &self.phi, &mut self.next, [0.5, 0.5], dt, t + dt, v);
            }
            TimeIntegration::TvdRk3 => {
                run_stage(&g, c, land, band, &self.stage, &self.phi, &mut self.next, [0.75, 0.25], dt, t + dt, v);
                run_stage(&g, c, land, band, &self.next, &self.phi, &mut self.stage, [1.0 / 3.0, 2.0 / 3.0], dt, t + 0.5 * dt, v);
                std::mem::swap(&mut self.stage, &mut self.next);
            }
        }
    }

    /// Records first arrivals between `phi` (at `t`) and `next` (at `t + dt`), then makes `next`
    /// the current state.
    fn commit(&mut self, t: f64, dt: f64) {
        let g = self.grid;
        for &id in &self.band.list {
            let (j, i0, i1) = self.band.span(&g, id);
            let r = g.index(0, j);
            for k in r + i0..r + i1 {
                let new = self.next[k];
                if new < 0.0 && self.arrival[k].is_infinite() {
                    let old = self.phi[k];
                    self.arrival[k] = if old > 0.0 { t + dt * old / (old - new) } else { t };
                    self.last_growth_s = t + dt;
                }
            }
        }
        std::mem::swap(&mut self.phi, &mut self.next);
    }

    /// The level-set value used to trace the front at node `(i, j)`: `phi` in water; at a
    /// forbidden node next to water, the largest linear extrapolation from its water neighbours
    /// (the front continued a little into land, so it meets the coast without a kink); NaN at
    /// forbidden nodes with no water neighbour (cells touching them are not traced).
    fn contour_value(&self, i: usize, j: usize) -> f64 {
        let g = &self.grid;
        let k = g.index(i, j);
        if !self.land.forbidden[k] {
            return self.phi[k];
        }
        let mut best = f64::NAN;
        let s = g.stride() as isize;
        for (step, ok1, ok2) in
            [(1isize, i + 1 < g.nx, i + 2 < g.nx), (-1, i >= 1, i >= 2), (s, j + 1 < g.ny, j + 2 < g.ny), (-s, j >= 1, j >= 2)]
        {
            if !ok1 {
                continue;
            }
            let w = (k as isize + step) as usize;
            if self.land.forbidden[w] {
                continue;
            }
            let ww = (k as isize + 2 * step) as usize;
            let e = if ok2 && !self.land.forbidden[ww] { 2.0 * self.phi[w] - self.phi[ww] } else { self.phi[w] };
            if best.is_nan() || e > best {
                best = e;
            }
        }
        best
    }

    /// Bilinear interpolation of [`Self::contour_value`] at `p` over the corners that have one.
    fn contour_at(&self, p: [f64; 2]) -> f64 {
        let (i, j, sx, sy) = self.grid.locate(p);
        let (mut acc, mut weight) = (0.0, 0.0);
        for (di, dj, w) in [(0, 0, (1.0 - sx) * (1.0 - sy)), (1, 0, sx * (1.0 - sy)), (0, 1, (1.0 - sx) * sy), (1, 1, sx * sy)] {
            let v = self.contour_value(i + di, j + dj);
            if !v.is_nan() {
                acc += w * v;
                weight += w;
            }
        }
        if weight > 0.0 {
            acc / weight
        } else {
            FORBIDDEN_VALUE
        }
    }

    /// Front segments over the cells `[i0, i1) × [j0, j1)`.
    fn trace(&mut self, cells: [usize; 4]) {
        self.segments.clear();
        let mut segments = std::mem::take(&mut self.segments);
        if self.land.any {
            level_set_segments(&self.grid, |i, j| self.contour_value(i, j), cells, &mut segments);
        } else {
            let (g, phi) = (&self.grid, &self.phi);
            level_set_segments(g, |i, j| phi[g.index(i, j)], cells, &mut segments);
        }
        self.segments = segments;
    }

    /// Resets `phi` to the signed distance from its zero level set within the band around it and
    /// to ± the band's half-width beyond, and makes the strips the band touches the active ones.
    /// `everywhere` traces the front over the whole grid (at the start) rather than over the
    /// active strips.
    fn reinitialise(&mut self, everywhere: bool) {
        let g = self.grid;
        if everywhere {
            self.trace([0, g.nx, 0, g.ny]);
        } else {
            self.segments.clear();
            let mut segments = std::mem::take(&mut self.segments);
            for &id in &self.band.list {
                let (j, i0, i1) = self.band.span(&g, id);
                if self.land.any {
                    level_set_segments(&g, |i, j| self.contour_value(i, j), [i0, i1, j, j + 1], &mut segments);
                } else {
                    let phi = &self.phi;
                    level_set_segments(&g, |i, j| phi[g.index(i, j)], [i0, i1, j, j + 1], &mut segments);
                }
            }
            self.segments = segments;
        }
        let (phi, forbidden) = (&self.phi, &self.land.forbidden);
        closest_front(&g, &self.segments, self.band_m, [0, g.nx, 0, g.ny], |k| !forbidden[k], |k| phi[k] >= 0.0, &mut self.closest);
        // Beyond the band: ± its half-width.
        let w = self.band_m;
        let mut inside = 0usize;
        for j in 0..g.ny {
            let r = g.index(0, j);
            for k in r..r + g.nx {
                if !self.land.forbidden[k] {
                    inside += (self.phi[k] < 0.0) as usize;
                    self.phi[k] = if self.phi[k] < 0.0 { -w } else { w };
                }
            }
        }
        self.inside_nodes = inside;
        self.band.active.iter_mut().for_each(|a| *a = false);
        let stride = g.stride();
        for &k in &self.closest.touched {
            let d = self.closest.distance[k];
            self.phi[k] = if self.phi[k] < 0.0 { -d } else { d };
            let (i, j) = ((k % stride) - PAD, (k / stride) - PAD);
            let id = self.band.strip_of(i, j);
            self.band.active[id] = true;
        }
        self.band.list.clear();
        self.band.list.extend(self.band.active.iter().enumerate().filter(|(_, &a)| a).map(|(id, _)| id));
        // Nodes outside the band are never written by a stage: keep every buffer equal there.
        self.stage.copy_from_slice(&self.phi);
        self.next.copy_from_slice(&self.phi);
        self.moved_m = 0.0;
        self.stats.reinitialisations += 1;
    }

    /// Distance from `p` to the front when the front is within `radius_m` of it (measured
    /// through water: the nearest front segments are propagated to the corners of `p`'s cell);
    /// `None` when it is farther.
    fn gap(&mut self, p: [f64; 2], radius_m: f64) -> Option<Gap> {
        let g = self.grid;
        let reach = radius_m + 2.0 * g.h_max();
        let (ia, ib) = g.index_range_x(p[0] - reach, p[0] + reach);
        let (ja, jb) = g.index_range_y(p[1] - reach, p[1] + reach);
        let region = [ia.saturating_sub(1), ib + 1, ja.saturating_sub(1), jb + 1];
        self.trace(region);
        let (phi, forbidden) = (&self.phi, &self.land.forbidden);
        closest_front(&g, &self.segments, reach, region, |k| !forbidden[k], |k| phi[k] >= 0.0, &mut self.closest);
        let outside = self.contour_at(p) >= 0.0;
        let best = cell_corners(&g, p)
            .into_iter()
            .filter(|&k| self.closest.owner[k] != u32::MAX)
            .map(|k| self.segments[self.closest.owner[k] as usize].signed_distance(p, outside))
            .min_by(|a, b| a.0.abs().total_cmp(&b.0.abs()))?;
        if best.0.abs() > radius_m {
            return None;
        }
        Some(Gap { distance_m: best.0, closest: best.1 })
    }

    /// True when every water node of the 4 × 4 block around `p` has an arrival time, so that
    /// the arrival-time gradient is defined there.
    fn arrival_defined_around(&self, p: [f64; 2]) -> bool {
        let g = self.grid;
        let (i, j, _, _) = g.locate(p);
        for jj in j.saturating_sub(1)..(j + 3).min(g.ny) {
            for ii in i.saturating_sub(1)..(i + 3).min(g.nx) {
                let k = g.index(ii, jj);
                if !self.land.forbidden[k] && self.arrival[k].is_infinite() {
                    return false;
                }
            }
        }
        true
    }

    /// Mean of `| |∇φ| − 1 |` (central differences) over the open-water interior nodes from
    /// four cells inside the front to two cells outside: where the front's motion is computed,
    /// and the inside margin in which the flat interior (the reachable set is eroded at its
    /// deepest value) smears toward the front. (A mean, since `φ` rightly has kinks where
    /// fronts meet.)
    pub fn front_gradient_deviation(&self) -> f64 {
        let g = self.grid;
        let s = g.stride();
        let (deep, near) = (-4.0 * g.h_max(), 2.0 * g.h_max());
        let (mut sum, mut count) = (0.0, 0usize);
        for &id in &self.band.list {
            let (j, i0, i1) = self.band.span(&g, id);
            let special = &self.land.special[j];
            for i in i0..i1 {
                let k = g.index(i, j);
                let c = self.phi[k];
                if c < deep || c > near || special.binary_search_by(|e| e.0.cmp(&i)).is_ok() {
                    continue;
                }
                let gx = (self.phi[k + 1] - self.phi[k - 1]) / (2.0 * g.cell_x_m);
                let gy = (self.phi[k + s] - self.phi[k - s]) / (2.0 * g.cell_y_m);
                sum += (gx.hypot(gy) - 1.0).abs();
                count += 1;
            }
        }
        if count > 0 {
            sum / count as f64
        } else {
            0.0
        }
    }

    /// Evolves the front from `initial_front_time_s` until it comes within `goal_radius_m` of `goal`, or until
    /// `t_end`. Fails with [`Error::Unreachable`] when the goal is not reached.
    pub fn run(
        mut self,
        goal: [f64; 2],
        goal_radius_m: f64,
        (initial_front_time_s, initial): (f64, Option<InitialFront>),
        t_end: f64,
    ) -> Result<FrontArrival> {
        let g = self.grid;
        let h = g.h_max();
        let watch = goal_radius_m + 3.0 * h;
        let mut t = initial_front_time_s;
        let mut previous = self.gap(goal, watch);
        let mut found: Option<(f64, [f64; 2])> = None;
        let mut extra_steps = 0usize;
        loop {
            if found.is_none() && t >= t_end {
                let distance = self.gap(goal, f64::INFINITY).map_or(f64::NAN, |g| g.distance_m);
                return Err(Error::Unreachable(format!(
                    "the goal ({:.1} m, {:.1} m) is not reached by t = {:.1} s (the horizon); the front is {:.1} m from it then",
                    goal[0], goal[1], t_end, distance
                )));
            }
            if let Some((_, contact)) = found {
                if self.arrival_defined_around(contact) || extra_steps >= 200 || t >= t_end {
                    break;
                }
                extra_steps += 1;
            }
            let mut dt = self.time_step(t);
            if t + dt > t_end && t < t_end {
                dt = t_end - t;
            }
            self.advance(t, dt);
            self.commit(t, dt);
            t += dt;
            self.stats.steps += 1;
            self.stats.min_dt_s = self.stats.min_dt_s.min(dt);
            self.stats.max_dt_s = self.stats.max_dt_s.max(dt);
            let (mu, mv) = self.currents.max_abs();
            self.moved_m += dt * (self.speed + mu.hypot(mv));
            if self.moved_m >= REINIT_AFTER_CELLS * h {
                let drift = self.front_gradient_deviation();
                self.stats.front_gradient_deviation = self.stats.front_gradient_deviation.max(drift);
                self.reinitialise(false);
                if found.is_none() && self.inside_nodes == 0 {
                    return Err(Error::Unreachable(format!(
                        "the goal ({:.1} m, {:.1} m) is never reached: by t = {t:.1} s the reachable set has left the domain \
                         (carried out by a current faster than the vehicle) or been squeezed below the grid's resolution",
                        goal[0], goal[1]
                    )));
                }
            }
            if found.is_none() && t - self.last_growth_s > self.stall_s {
                let distance = self.gap(goal, f64::INFINITY).map_or(f64::NAN, |g| g.distance_m);
                return Err(Error::Unreachable(format!(
                    "the goal ({:.1} m, {:.1} m) is never reached: the reachable set stopped growing at t = {:.1} s, {distance:.1} m from it",
                    goal[0], goal[1], self.last_growth_s
                )));
            }
            if self.stats.steps >= MAX_STEPS {
                return Err(Error::NotConverged(format!("the front took {MAX_STEPS} time steps without reaching the goal")));
            }
            if found.is_none() {
                let now = self.gap(goal, watch);
                if let Some(now_gap) = now.filter(|n| n.distance_m <= goal_radius_m) {
                    // Interpolate the crossing of the goal radius within the step.
                    let (alpha, contact) = match previous {
                        Some(prev) if prev.distance_m > now_gap.distance_m => {
                            let a = ((prev.distance_m - goal_radius_m) / (prev.distance_m - now_gap.distance_m)).clamp(0.0, 1.0);
                            let c = [
                                prev.closest[0] + a * (now_gap.closest[0] - prev.closest[0]),
                                prev.closest[1] + a * (now_gap.closest[1] - prev.closest[1]),
                            ];
                            (a, c)
                        }
                        _ => (1.0, now_gap.closest),
                    };
                    let contact = if goal_radius_m == 0.0 { goal } else { contact };
                    found = Some((t - dt + alpha * dt, contact));
                }
                previous = now;
            }
        }
        let (arrival_s, contact) = found.ok_or_else(|| Error::Internal("front loop ended without arrival".into()))?;
        self.stats.current_samples = self.currents.samples;
        self.stats.front_gradient_deviation = self.stats.front_gradient_deviation.max(self.front_gradient_deviation());
        let mut times = Vec::with_capacity(g.nx * g.ny);
        for j in 0..g.ny {
            for i in 0..g.nx {
                times.push(self.arrival[g.index(i, j)]);
            }
        }
        Ok(FrontArrival {
            initial_front_time_s,
            initial,
            arrival_s,
            contact,
            map: ArrivalTimeMap { grid: g, times_s: times },
            stats: self.stats,
        })
    }
}

/// One Runge–Kutta stage at time `t` (`coefficients = [alpha, beta]`, see [`StageInput`]).
#[allow(clippy::too_many_arguments)]
fn run_stage(
    grid: &Grid,
    currents: &Currents<'_>,
    land: &Land,
    band: &Band,
    src: &[f64],
    base: &[f64],
    out: &mut [f64],
    coefficients: [f64; 2],
    dt: f64,
    t: f64,
    speed: f64,
) {
    let Some((sa, sb, weight)) = currents.bracket(t) else {
        // Unreachable: every stage loads its slices first. Leave the state unchanged.
        out.copy_from_slice(src);
        return;
    };
    let input = StageInput {
        src,
        base,
        alpha: coefficients[0],
        beta: coefficients[1],
        dt,
        speed,
        u: (&sa.u, &sb.u),
        v: (&sa.v, &sb.v),
        weight,
        land,
    };
    stage_kernel(grid, &input, band, out);
}
