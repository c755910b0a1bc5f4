//! The arrival-time map: the first time the front reached each grid node, and its gradient
//! (the optimal heading direction) for backtracking the path.

use super::grid::Grid;

/// First arrival time of the reachable front at every node (s from the field's start;
/// `f64::INFINITY` where the front never came during the solve, and on land).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ArrivalTimeMap {
    pub grid: Grid,
    /// `times_s[j * nx + i]` for node `(i, j)`, rows south to north.
    pub times_s: Vec<f64>,
}

impl ArrivalTimeMap {
    /// Arrival time at node `(i, j)`.
    pub fn at_node(&self, i: usize, j: usize) -> f64 {
        self.times_s[j * self.grid.nx + i]
    }

    /// Gradient of the arrival time at node `(i, j)` (s/m). Per axis: the central difference
    /// where the arrival time rises monotonically through the node; at a ridge (the node was
    /// reached later than both neighbours, where two fronts met) the one-sided difference toward
    /// the neighbour reached first; 0 at a trough (the front left the node both ways, as at
    /// the start); one-sided where only one neighbour was reached; 0 where none was.
    pub fn gradient_at_node(&self, i: usize, j: usize) -> [f64; 2] {
        let g = &self.grid;
        let c = self.at_node(i, j);
        let diff = |lo: Option<f64>, hi: Option<f64>, h: f64| -> f64 {
            if !c.is_finite() {
                return 0.0;
            }
            match (lo.filter(|v| v.is_finite()), hi.filter(|v| v.is_finite())) {
                (Some(lo), Some(hi)) => {
                    let (a, b) = ((c - lo) / h, (hi - c) / h);
                    if a * b > 0.0 {
                        0.5 * (a + b)
                    } else if a > 0.0 || b < 0.0 {
                        if lo <= hi {
                            a
                        } else {
                            b
                        }
                    } else {
                        0.0
                    }
                }
                (Some(lo), None) => (c - lo) / h,
                (None, Some(hi)) => (hi - c) / h,
                (None, None) => 0.0,
            }
        };
        let xm = (i > 0).then(|| self.at_node(i - 1, j));
        let xp = (i + 1 < g.nx).then(|| self.at_node(i + 1, j));
        let ym = (j > 0).then(|| self.at_node(i, j - 1));
        let yp = (j + 1 < g.ny).then(|| self.at_node(i, j + 1));
        [diff(xm, xp, g.cell_x_m), diff(ym, yp, g.cell_y_m)]
    }

    /// Bilinear interpolation of the nodal gradients at `p` (clamped into the grid), over the
    /// corners of its cell that the front reached (zero when it reached none).
    pub fn gradient_at(&self, p: [f64; 2]) -> [f64; 2] {
        let (i, j, sx, sy) = self.grid.locate(p);
        let (mut acc, mut weight) = ([0.0; 2], 0.0);
        for (di, dj, w) in [(0, 0, (1.0 - sx) * (1.0 - sy)), (1, 0, sx * (1.0 - sy)), (0, 1, (1.0 - sx) * sy), (1, 1, sx * sy)] {
            if !self.at_node(i + di, j + dj).is_finite() {
                continue;
            }
            let gr = self.gradient_at_node(i + di, j + dj);
            acc[0] += w * gr[0];
            acc[1] += w * gr[1];
            weight += w;
        }
        if weight > 0.0 {
            [acc[0] / weight, acc[1] / weight]
        } else {
            [0.0, 0.0]
        }
    }

    /// Bilinear interpolation of the arrival time at `p` over the reached nodes of its cell
    /// (`f64::INFINITY` when none of them was reached).
    pub fn time_at(&self, p: [f64; 2]) -> f64 {
        let (i, j, sx, sy) = self.grid.locate(p);
        let (mut acc, mut weight) = (0.0, 0.0);
        for (di, dj, w) in [(0, 0, (1.0 - sx) * (1.0 - sy)), (1, 0, sx * (1.0 - sy)), (0, 1, (1.0 - sx) * sy), (1, 1, sx * sy)] {
            let t = self.at_node(i + di, j + dj);
            if t.is_finite() {
                acc += w * t;
                weight += w;
            }
        }
        if weight > 0.0 {
            acc / weight
        } else {
            f64::INFINITY
        }
    }
}
