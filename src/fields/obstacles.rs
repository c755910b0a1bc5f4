//! Obstacles that count as land: circles, axis-aligned rectangles, and a cell mask.

use crate::error::{ensure_finite, ensure_positive, Error, Result};

/// One obstacle shape in the local frame (metres).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum Obstacle {
    Circle { center_x_m: f64, center_y_m: f64, radius_m: f64 },
    Rectangle { min_x_m: f64, min_y_m: f64, max_x_m: f64, max_y_m: f64 },
}

impl Obstacle {
    /// Checks that every number is finite and sizes are positive.
    pub fn validated(self) -> Result<Self> {
        match self {
            Obstacle::Circle { center_x_m, center_y_m, radius_m } => {
                ensure_finite("obstacle center_x_m", center_x_m)?;
                ensure_finite("obstacle center_y_m", center_y_m)?;
                ensure_positive("obstacle radius_m", radius_m)?;
            }
            Obstacle::Rectangle { min_x_m, min_y_m, max_x_m, max_y_m } => {
                for (name, v) in [("min_x_m", min_x_m), ("min_y_m", min_y_m), ("max_x_m", max_x_m), ("max_y_m", max_y_m)] {
                    ensure_finite(name, v)?;
                }
                if !(max_x_m > min_x_m && max_y_m > min_y_m) {
                    return Err(Error::invalid("obstacle rectangle needs max > min on both axes"));
                }
            }
        }
        Ok(self)
    }

    /// True when the point lies inside the shape (boundary included).
    pub fn contains(&self, x_m: f64, y_m: f64) -> bool {
        match *self {
            Obstacle::Circle { center_x_m, center_y_m, radius_m } => {
                let (dx, dy) = (x_m - center_x_m, y_m - center_y_m);
                dx * dx + dy * dy <= radius_m * radius_m
            }
            Obstacle::Rectangle { min_x_m, min_y_m, max_x_m, max_y_m } => {
                x_m >= min_x_m && x_m <= max_x_m && y_m >= min_y_m && y_m <= max_y_m
            }
        }
    }
}

/// A land mask on a regular grid: `land[row * cols + col]`, rows south→north, columns west→east,
/// cell `(row, col)` covering `[x0 + col·cell, x0 + (col+1)·cell) × [y0 + row·cell, ...)`.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct CellMask {
    pub x0_m: f64,
    pub y0_m: f64,
    pub cell_size_m: f64,
    pub rows: usize,
    pub cols: usize,
    pub land: Vec<bool>,
}

impl CellMask {
    /// Checks sizes and finiteness.
    pub fn validated(self) -> Result<Self> {
        ensure_finite("mask x0_m", self.x0_m)?;
        ensure_finite("mask y0_m", self.y0_m)?;
        ensure_positive("mask cell_size_m", self.cell_size_m)?;
        if self.rows == 0 || self.cols == 0 || self.land.len() != self.rows * self.cols {
            return Err(Error::invalid(format!(
                "mask of {} x {} cells needs {} values, got {}",
                self.rows,
                self.cols,
                self.rows * self.cols,
                self.land.len()
            )));
        }
        Ok(self)
    }

    /// True when the point falls in a land cell (points off the mask are not land).
    pub fn contains(&self, x_m: f64, y_m: f64) -> bool {
        let col = ((x_m - self.x0_m) / self.cell_size_m).floor();
        let row = ((y_m - self.y0_m) / self.cell_size_m).floor();
        if col < 0.0 || row < 0.0 || col >= self.cols as f64 || row >= self.rows as f64 {
            return false;
        }
        self.land[row as usize * self.cols + col as usize]
    }
}

/// All obstacles of a field.
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Obstacles {
    pub shapes: Vec<Obstacle>,
    pub mask: Option<CellMask>,
}

impl Obstacles {
    /// No obstacles.
    pub fn none() -> Self {
        Self::default()
    }

    /// Validated obstacles from shapes and an optional mask.
    pub fn new(shapes: Vec<Obstacle>, mask: Option<CellMask>) -> Result<Self> {
        let shapes = shapes.into_iter().map(Obstacle::validated).collect::<Result<Vec<_>>>()?;
        let mask = mask.map(CellMask::validated).transpose()?;
        Ok(Obstacles { shapes, mask })
    }

    /// True when no obstacle is defined.
    pub fn is_empty(&self) -> bool {
        self.shapes.is_empty() && self.mask.is_none()
    }

    /// True when the point lies in any obstacle.
    pub fn contains(&self, x_m: f64, y_m: f64) -> bool {
        self.shapes.iter().any(|s| s.contains(x_m, y_m)) || self.mask.as_ref().is_some_and(|m| m.contains(x_m, y_m))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shapes_contain_their_interior_only() {
        let c = Obstacle::Circle { center_x_m: 10.0, center_y_m: 0.0, radius_m: 2.0 };
        assert!(c.contains(11.0, 1.0));
        assert!(!c.contains(12.1, 0.0));
        let r = Obstacle::Rectangle { min_x_m: 0.0, min_y_m: 0.0, max_x_m: 1.0, max_y_m: 2.0 };
        assert!(r.contains(0.5, 1.9));
        assert!(!r.contains(1.5, 1.0));
    }

    #[test]
    fn mask_indexes_rows_south_to_north() {
        let mask =
            CellMask { x0_m: 0.0, y0_m: 0.0, cell_size_m: 10.0, rows: 2, cols: 3, land: vec![false, false, false, false, false, true] }
                .validated()
                .unwrap();
        assert!(mask.contains(25.0, 15.0));
        assert!(!mask.contains(25.0, 5.0));
        assert!(!mask.contains(-1.0, 15.0));
    }

    #[test]
    fn bad_shapes_are_rejected() {
        assert!(Obstacles::new(vec![Obstacle::Circle { center_x_m: 0.0, center_y_m: f64::NAN, radius_m: 1.0 }], None).is_err());
        assert!(Obstacles::new(vec![Obstacle::Circle { center_x_m: 0.0, center_y_m: 0.0, radius_m: -1.0 }], None).is_err());
        let bad_mask = CellMask { x0_m: 0.0, y0_m: 0.0, cell_size_m: 1.0, rows: 2, cols: 2, land: vec![true] };
        assert!(Obstacles::new(vec![], Some(bad_mask)).is_err());
    }
}
