//! Where the vehicle may not go, on the solver's grid: land, obstacles, outside the domain and
//! water cut off from the start, and the coastal nodes the fast kernel must not treat as open
//! water.

use super::grid::Grid;
use crate::error::{Error, Result};
use crate::fields::land::land_raster;
use crate::fields::CurrentField;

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
    /// The field's land raster on the grid's nodes at time `t_s` ([`crate::fields::land`],
    /// cached by the field). Water that is not connected to the start through water nodes
    /// counts as forbidden too. Fails with [`Error::Unreachable`] when no node of the start's
    /// cell is water (the grid does not resolve the water there).
    pub fn new(field: &dyn CurrentField, grid: &Grid, t_s: f64, start: [f64; 2]) -> Result<Self> {
        let g = grid;
        let s = g.stride();
        let raster = land_raster(field, g.raster_spec(t_s))?;
        // Keep the water connected to the start.
        let connected = raster.connected_water(start).ok_or_else(|| {
            Error::Unreachable(format!(
                "no grid node around the start ({:.1} m, {:.1} m) is water: the grid ({:.1} m cells) does not resolve the water there",
                start[0],
                start[1],
                g.h_max()
            ))
        })?;
        let mut forbidden = vec![true; g.padded_len()];
        let mut any = false;
        for j in 0..g.ny {
            for i in 0..g.nx {
                let water = connected[j * g.nx + i];
                forbidden[g.index(i, j)] = !water;
                any |= !water;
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
