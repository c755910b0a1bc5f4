//! Where the vehicle may not go, on the solver's grid: land, obstacles, outside the domain and
//! water cut off from the start, and the coastal nodes the fast kernel must not treat as open
//! water.

use super::grid::{cell_corners, Grid, PAD};
use crate::error::{Error, Result};
use crate::fields::{CurrentField, Medium};

/// Node classes that the fast kernel must not treat as open water.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Special {
    /// Land, obstacle or outside the field's domain.
    Forbidden,
    /// Water with a forbidden node (or the grid's edge) within two nodes along a grid line.
    Coastal,
}

/// Where the vehicle may not go, on the grid.
pub(super) struct Land {
    /// Per padded index; every ghost node counts as forbidden.
    pub forbidden: Vec<bool>,
    /// Per row, the forbidden and coastal nodes `(i, kind)`.
    pub special: Vec<Vec<(usize, Special)>>,
    /// True when some grid node is forbidden.
    pub any: bool,
}

impl Land {
    /// Samples the medium at every node at time `t_s`. Water that is not connected to the
    /// start through water nodes counts as forbidden too. Fails with [`Error::Unreachable`] when
    /// no node of the start's cell is water (the grid does not resolve the water there).
    pub fn new(field: &dyn CurrentField, grid: &Grid, t_s: f64, start: [f64; 2]) -> Result<Self> {
        let g = grid;
        let s = g.stride();
        let mut forbidden = vec![true; g.padded_len()];
        for j in 0..g.ny {
            for i in 0..g.nx {
                let p = g.node(i, j);
                forbidden[g.index(i, j)] = field.medium(p[0], p[1], t_s) != Medium::Water;
            }
        }
        // Keep the water connected to the start.
        let seeds: Vec<usize> = cell_corners(g, start).into_iter().filter(|&k| !forbidden[k]).collect();
        if seeds.is_empty() {
            return Err(Error::Unreachable(format!(
                "no grid node around the start ({:.1} m, {:.1} m) is water: the grid ({:.1} m cells) does not resolve the water there",
                start[0],
                start[1],
                g.h_max()
            )));
        }
        let connected = flood(g, &seeds, |k| !forbidden[k]);
        let mut any = false;
        for j in 0..g.ny {
            for i in 0..g.nx {
                let k = g.index(i, j);
                if !connected[k] {
                    forbidden[k] = true;
                    any = true;
                }
            }
        }
        let mut special = vec![Vec::new(); g.ny];
        for (j, row) in special.iter_mut().enumerate() {
            for i in 0..g.nx {
                let k = g.index(i, j);
                if forbidden[k] {
                    row.push((i, Special::Forbidden));
                } else if [k - 2, k - 1, k + 1, k + 2, k - 2 * s, k - s, k + s, k + 2 * s].iter().any(|&n| forbidden[n]) {
                    row.push((i, Special::Coastal));
                }
            }
        }
        Ok(Land { forbidden, special, any })
    }
}

/// The nodes reachable from `seeds` through 4-neighbours that satisfy `passable` (per padded
/// index; ghost nodes are never passable).
pub(super) fn flood(grid: &Grid, seeds: &[usize], passable: impl Fn(usize) -> bool) -> Vec<bool> {
    let s = grid.stride();
    let mut seen = vec![false; grid.padded_len()];
    let mut stack: Vec<usize> = seeds.to_vec();
    for &k in seeds {
        seen[k] = true;
    }
    while let Some(k) = stack.pop() {
        let (i, j) = ((k % s) - PAD, (k / s) - PAD);
        let mut visit = |n: usize| {
            if !seen[n] && passable(n) {
                seen[n] = true;
                stack.push(n);
            }
        };
        if i > 0 {
            visit(k - 1);
        }
        if i + 1 < grid.nx {
            visit(k + 1);
        }
        if j > 0 {
            visit(k - s);
        }
        if j + 1 < grid.ny {
            visit(k + s);
        }
    }
    seen
}
