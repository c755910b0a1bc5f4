//! Current fields: what the water does at `(x, y, t)`.
//!
//! A field answers, for a point of the local east-north plane (metres) and a time (seconds from the
//! field's own start), the current `(ω_x, ω_y)` in m/s, its exact spatial Jacobian, and whether the
//! point is water, land, or outside the field's domain. Analytic patterns live in [`analytic`];
//! obstacles that count as land in [`obstacles`].

pub mod analytic;
pub mod forecast;
pub mod gridded;
pub mod land;
pub mod netcdf;
pub mod obstacles;

pub use self::netcdf::{load_netcdf, load_netcdf_series, BandCoverage, Convention, NetcdfOptions, VariableNames, Vertical};
pub use analytic::{AnalyticField, AnalyticOptions, Pattern, PatternKind};
pub use forecast::{align_forecast, ForecastField, ForecastKind, ForecastOptions};
pub use gridded::{CellMask, GriddedField, GriddedSpec, NodeClass, RegularGrid, TimeOutside};
pub use obstacles::{Obstacle, Obstacles};

/// What lies at a point: the vehicle may only be in [`Medium::Water`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[repr(i32)]
pub enum Medium {
    /// Navigable water; the sampled current is valid.
    Water = 0,
    /// Land or an obstacle.
    Land = 1,
    /// Outside the field's spatial domain.
    OutsideDomain = 2,
    /// Inside the spatial domain but outside the time span the field has data for.
    OutsideTime = 3,
}

/// The current at one point and time.
///
/// `velocity_mps = [ω_x, ω_y]` (east, north). `jacobian_per_s[i][j] = ∂ω_i/∂x_j` with
/// `x_0 = x` (east) and `x_1 = y` (north): the exact derivative of `velocity_mps` as the field
/// computes it, so that linearisations and finite differences agree.
///
/// Where `medium` is not [`Medium::Water`] the velocity is what the field uses there (zero on
/// gridded land and outside any domain; analytic patterns keep flowing under obstacles).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CurrentSample {
    pub medium: Medium,
    pub velocity_mps: [f64; 2],
    pub jacobian_per_s: [[f64; 2]; 2],
}

impl CurrentSample {
    /// No current, no gradient, with the given medium.
    pub const fn still(medium: Medium) -> Self {
        CurrentSample { medium, velocity_mps: [0.0; 2], jacobian_per_s: [[0.0; 2]; 2] }
    }

    /// Speed of the current, m/s.
    pub fn speed_mps(&self) -> f64 {
        self.velocity_mps[0].hypot(self.velocity_mps[1])
    }
}

/// A point on the Earth (defined in [`crate::geo`], re-exported here where fields use it).
pub use crate::geo::LatLon;

/// Space and time a field covers, and the cell size at which it is naturally resolved.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct FieldExtent {
    pub x_min_m: f64,
    pub x_max_m: f64,
    pub y_min_m: f64,
    pub y_max_m: f64,
    /// First time with data, seconds from the field's start (0 for every field built here).
    pub t_min_s: f64,
    /// Last time with data; `f64::INFINITY` for analytic fields.
    pub t_max_s: f64,
    /// Grid cell size (m): native resolution of a gridded field, the nominal cell of an
    /// analytic one. Step cost (grid-cell transitions) and observation patches use it.
    pub cell_size_m: f64,
}

impl FieldExtent {
    /// True when `(x, y)` lies inside the closed rectangle.
    pub fn contains_xy(&self, x_m: f64, y_m: f64) -> bool {
        x_m >= self.x_min_m && x_m <= self.x_max_m && y_m >= self.y_min_m && y_m <= self.y_max_m
    }

    /// True when `t` lies inside the closed time span.
    pub fn contains_t(&self, t_s: f64) -> bool {
        t_s >= self.t_min_s && t_s <= self.t_max_s
    }

    /// Width (east-west) in metres.
    pub fn width_m(&self) -> f64 {
        self.x_max_m - self.x_min_m
    }

    /// Height (south-north) in metres.
    pub fn height_m(&self) -> f64 {
        self.y_max_m - self.y_min_m
    }

    /// Index of the grid cell holding `(x, y)`, counted from the south-west corner.
    pub fn cell_of(&self, x_m: f64, y_m: f64) -> (i64, i64) {
        (((x_m - self.x_min_m) / self.cell_size_m).floor() as i64, ((y_m - self.y_min_m) / self.cell_size_m).floor() as i64)
    }
}

/// A space-time current field. Implementations are immutable once built and may be shared
/// between threads.
pub trait CurrentField: Send + Sync {
    /// The current, its spatial Jacobian and the medium at `(x_m, y_m)` and time `t_s`.
    fn sample(&self, x_m: f64, y_m: f64, t_s: f64) -> CurrentSample;

    /// The current alone, without its Jacobian: the simulator's fast path. Override when that
    /// is cheaper than a full sample; it must equal `sample(..).velocity_mps`.
    fn velocity(&self, x_m: f64, y_m: f64, t_s: f64) -> [f64; 2] {
        self.sample(x_m, y_m, t_s).velocity_mps
    }

    /// The space and time the field covers.
    fn extent(&self) -> FieldExtent;

    /// The medium alone; override when it is cheaper than a full sample.
    fn medium(&self, x_m: f64, y_m: f64, t_s: f64) -> Medium {
        self.sample(x_m, y_m, t_s).medium
    }

    /// The geographic point that the local frame's origin stands for, when the field came from
    /// geographic data.
    fn geo_reference(&self) -> Option<LatLon> {
        None
    }

    /// Local `(x, y)` (m) as latitude/longitude, when the field is geographic (`None` otherwise).
    fn xy_to_latlon(&self, _x_m: f64, _y_m: f64) -> Option<LatLon> {
        None
    }

    /// Latitude/longitude as local `(x, y)` (m), when the field is geographic (`None` otherwise).
    fn latlon_to_xy(&self, _point: LatLon) -> Option<(f64, f64)> {
        None
    }

    /// The field's `t = 0` as Unix time (seconds since 1970-01-01 UTC); 0 for analytic fields.
    fn start_unix_s(&self) -> f64 {
        0.0
    }

    /// Short human-readable description ("vortex", "ROMS WCOFS_subset.nc", ...).
    fn describe(&self) -> String;

    /// Where this field keeps the land rasters derived from it ([`land::land_raster`]);
    /// `None` (the default) builds them afresh on every request.
    fn land_cache(&self) -> Option<&land::LandCache> {
        None
    }
}

impl<F: CurrentField + ?Sized> CurrentField for std::sync::Arc<F> {
    fn sample(&self, x_m: f64, y_m: f64, t_s: f64) -> CurrentSample {
        (**self).sample(x_m, y_m, t_s)
    }
    fn velocity(&self, x_m: f64, y_m: f64, t_s: f64) -> [f64; 2] {
        (**self).velocity(x_m, y_m, t_s)
    }
    fn extent(&self) -> FieldExtent {
        (**self).extent()
    }
    fn land_cache(&self) -> Option<&land::LandCache> {
        (**self).land_cache()
    }
    fn medium(&self, x_m: f64, y_m: f64, t_s: f64) -> Medium {
        (**self).medium(x_m, y_m, t_s)
    }
    fn geo_reference(&self) -> Option<LatLon> {
        (**self).geo_reference()
    }
    fn xy_to_latlon(&self, x_m: f64, y_m: f64) -> Option<LatLon> {
        (**self).xy_to_latlon(x_m, y_m)
    }
    fn latlon_to_xy(&self, point: LatLon) -> Option<(f64, f64)> {
        (**self).latlon_to_xy(point)
    }
    fn start_unix_s(&self) -> f64 {
        (**self).start_unix_s()
    }
    fn describe(&self) -> String {
        (**self).describe()
    }
}

#[cfg(test)]
pub(crate) mod testing {
    //! Shared checks for every field implementation, and the fields tests build on.
    use super::*;

    /// Still water (a uniform pattern of zero speed) around `obstacles`.
    pub fn still_water_with(obstacles: Obstacles) -> AnalyticField {
        let mut o = AnalyticOptions::new(PatternKind::Uniform);
        o.peak_speed_mps = 0.0;
        AnalyticField::new(o, obstacles).expect("still water is a valid field")
    }

    /// Still water without obstacles.
    pub fn still_water() -> AnalyticField {
        still_water_with(Obstacles::none())
    }

    /// Largest absolute deviation (1/s) between a field's Jacobian and central finite
    /// differences with step `h_m`, over the water points among `points`.
    pub fn max_jacobian_error(field: &dyn CurrentField, points: &[(f64, f64, f64)], h_m: f64) -> f64 {
        let mut worst: f64 = 0.0;
        for &(x, y, t) in points {
            let s = field.sample(x, y, t);
            if s.medium != Medium::Water {
                continue;
            }
            let px = field.sample(x + h_m, y, t).velocity_mps;
            let mx = field.sample(x - h_m, y, t).velocity_mps;
            let py = field.sample(x, y + h_m, t).velocity_mps;
            let my = field.sample(x, y - h_m, t).velocity_mps;
            for i in 0..2 {
                let fd = [(px[i] - mx[i]) / (2.0 * h_m), (py[i] - my[i]) / (2.0 * h_m)];
                for (j, fd_j) in fd.iter().enumerate() {
                    worst = worst.max((s.jacobian_per_s[i][j] - fd_j).abs());
                }
            }
        }
        worst
    }
}
