//! The current sampled on the grid: time slices filled strip by strip as the narrow band
//! needs them, interpolated linearly in time (or exact at every stage).

use std::collections::VecDeque;

use super::grid::{Band, Grid};
use crate::fields::CurrentField;

/// The current on the grid at one time, sampled strip by strip as the band needs it.
pub(super) struct Slice {
    pub t_s: f64,
    pub u: Vec<f64>,
    pub v: Vec<f64>,
    /// Per strip of the band: sampled yet?
    filled: Vec<bool>,
    max_abs_u: f64,
    max_abs_v: f64,
}

/// Current slices on the grid: regular in time (interval > 0) or at exactly the requested times.
pub(super) struct Currents<'a> {
    field: &'a dyn CurrentField,
    grid: Grid,
    origin_s: f64,
    pub interval_s: f64,
    t_max_s: f64,
    slices: VecDeque<Slice>,
    /// Slices no longer needed, kept for their buffers.
    spare: Vec<Slice>,
    /// Node samples taken.
    pub samples: usize,
    strips: usize,
}

impl<'a> Currents<'a> {
    pub fn new(field: &'a dyn CurrentField, grid: Grid, origin_s: f64, interval_s: f64, strips: usize) -> Self {
        Currents {
            field,
            grid,
            origin_s,
            interval_s,
            t_max_s: field.extent().t_max_s,
            slices: VecDeque::new(),
            spare: Vec::new(),
            samples: 0,
            strips,
        }
    }

    /// An empty slice for time `t_s` (nothing sampled yet).
    fn slice(&mut self, t_s: f64) -> Slice {
        match self.spare.pop() {
            Some(mut s) => {
                s.t_s = t_s;
                s.filled.iter_mut().for_each(|f| *f = false);
                s.max_abs_u = 0.0;
                s.max_abs_v = 0.0;
                s
            }
            None => {
                let n = self.grid.padded_len();
                Slice { t_s, u: vec![0.0; n], v: vec![0.0; n], filled: vec![false; self.strips], max_abs_u: 0.0, max_abs_v: 0.0 }
            }
        }
    }

    fn push(&mut self, slice: Slice) {
        self.slices.push_back(slice);
        while self.slices.len() > 4 {
            if let Some(old) = self.slices.pop_front() {
                self.spare.push(old);
            }
        }
    }

    /// Makes sure every time in `[t_lo, t_hi]` can be interpolated; drops slices before `t_lo`.
    pub fn cover(&mut self, t_lo: f64, t_hi: f64) {
        while self.slices.len() >= 2 && self.slices[1].t_s <= t_lo {
            if let Some(old) = self.slices.pop_front() {
                self.spare.push(old);
            }
        }
        if self.slices.is_empty() {
            let k = ((t_lo - self.origin_s) / self.interval_s).floor().max(0.0);
            let s = self.slice(self.origin_s + k * self.interval_s);
            self.slices.push_back(s);
        }
        while self.slices.back().is_some_and(|s| s.t_s < t_hi) || self.slices.len() < 2 {
            let t = self.slices.back().map_or(self.origin_s, |s| s.t_s) + self.interval_s;
            let s = self.slice(t);
            self.slices.push_back(s);
        }
    }

    /// Exact-mode slice at `t`, made when missing.
    pub fn ensure_exact(&mut self, t_s: f64) {
        if !self.slices.iter().any(|s| s.t_s == t_s) {
            let s = self.slice(t_s);
            self.push(s);
        }
    }

    /// Samples the current at every node of the active strips in every loaded slice.
    pub fn fill(&mut self, band: &Band) {
        let g = self.grid;
        let field = self.field;
        let t_max = self.t_max_s;
        for slice in self.slices.iter_mut() {
            let t_eval = slice.t_s.min(t_max);
            for &id in &band.list {
                if slice.filled[id] {
                    continue;
                }
                let (j, i0, i1) = band.span(&g, id);
                for i in i0..i1 {
                    let p = g.node(i, j);
                    let w = field.sample(p[0], p[1], t_eval).velocity_mps;
                    let (u, v) = if w[0].is_finite() && w[1].is_finite() { (w[0], w[1]) } else { (0.0, 0.0) };
                    let k = g.index(i, j);
                    slice.u[k] = u;
                    slice.v[k] = v;
                    slice.max_abs_u = slice.max_abs_u.max(u.abs());
                    slice.max_abs_v = slice.max_abs_v.max(v.abs());
                }
                self.samples += i1 - i0;
                slice.filled[id] = true;
            }
        }
    }

    /// The two slices around `t` and the weight of the later one (the nearest slices when `t`
    /// lies outside those loaded).
    pub fn bracket(&self, t_s: f64) -> Option<(&Slice, &Slice, f64)> {
        if self.interval_s > 0.0 {
            for w in 0..self.slices.len().saturating_sub(1) {
                let (a, b) = (&self.slices[w], &self.slices[w + 1]);
                if t_s <= b.t_s || w + 2 == self.slices.len() {
                    let s = ((t_s - a.t_s) / (b.t_s - a.t_s)).clamp(0.0, 1.0);
                    return Some((a, b, s));
                }
            }
        }
        let s = self.slices.iter().find(|s| s.t_s == t_s).or(self.slices.back())?;
        Some((s, s, 0.0))
    }

    /// Largest |u| and |v| over what the loaded slices sampled.
    pub fn max_abs(&self) -> (f64, f64) {
        self.slices.iter().fold((0.0f64, 0.0f64), |(a, b), s| (a.max(s.max_abs_u), b.max(s.max_abs_v)))
    }
}
