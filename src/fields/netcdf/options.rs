//! What to load from a NetCDF file: the options every convention reader takes.

use std::path::PathBuf;

use crate::error::{Error, Result};
use crate::fields::gridded::TimeOutside;
use crate::fields::LatLon;
use crate::geo::{LatLonBox, LocalFrame};

/// Which kind of file to expect.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Convention {
    /// ROMS/CROCO when the file has `lon_rho`/`lat_rho` (or `nav_lon_rho`), regular CF
    /// otherwise.
    #[default]
    Auto,
    /// ROMS or CROCO native curvilinear C-grid output.
    Roms,
    /// A regular latitude/longitude CF product.
    CfRegular,
}

/// Which vertical level to load.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum Vertical {
    /// The surface: ROMS `u_sur`/`v_sur` when present, else the last `s_rho` level of `u`/`v`;
    /// for CF products the level whose depth is nearest zero.
    #[default]
    Surface,
    /// This index of the vertical dimension, as in the file (ROMS: 0 = bottom).
    Level(usize),
    /// ROMS depth-averaged `ubar`/`vbar`.
    DepthAverage,
    /// The current at `depth_m` metres below the sea surface (ROMS/CROCO: below the free
    /// surface ζ), interpolated linearly in depth between the file's levels (z-level products)
    /// or between the s-levels' depths (ROMS/CROCO, from `Vtransform`, `h`, `zeta`, `hc`,
    /// `Cs_r`, `s_rho`); see [`super::depth`]. Land where the seabed is shallower.
    Depth { depth_m: f64 },
    /// The mean current over the depth band `[top_m, bottom_m]` (m below the sea surface), as a
    /// glider feels it over a dive: the integral of the same piecewise-linear profile as
    /// [`Vertical::Depth`] over the band's part above the seabed, divided by its length.
    Band { top_m: f64, bottom_m: f64, coverage: BandCoverage },
}

/// Where the seabed is shallower than a depth band's top ([`Vertical::Band`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum BandCoverage {
    /// Land there: a glider flying the band cannot be there. Where the seabed lies inside the
    /// band, the mean is over the band's part above it.
    #[default]
    Strict,
    /// The mean over the water column that exists there (surface to seabed).
    WaterColumn,
}

/// Variable names that replace auto-detection (`None`: detect).
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct VariableNames {
    /// Eastward (CF) or ξ-direction (ROMS) velocity.
    pub u: Option<String>,
    /// Northward (CF) or η-direction (ROMS) velocity.
    pub v: Option<String>,
    pub time: Option<String>,
    /// Longitude: the 1-D coordinate (CF) or the rho-point 2-D one (ROMS).
    pub lon: Option<String>,
    pub lat: Option<String>,
}

/// What to load from a NetCDF file, and how. `Default` loads the surface current of the whole
/// file at its native resolution.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct NetcdfOptions {
    pub convention: Convention,
    pub variables: VariableNames,
    pub vertical: Vertical,
    /// Time window `[start, end]` (Unix seconds); `None` keeps every step.
    pub time_window_unix_s: Option<(f64, f64)>,
    /// Bounding box; `None` keeps the whole file.
    pub area: Option<LatLonBox>,
    /// Grid cell (m); `None` for the native resolution (the median spacing of neighbouring
    /// points; refused as unsupported when the points would need more than
    /// `MAX_DEFAULT_CELLS_PER_POINT` = 16 regular cells each at it, e.g. a damaged coordinate).
    pub cell_size_m: Option<f64>,
    /// Origin of the local plane; `None` for the centre of the box (or of the data).
    pub reference: Option<LatLon>,
    /// What the field answers outside its time span.
    pub time_outside: TimeOutside,
    /// Unix time (s) of the model's initialisation, for files whose time has no reference
    /// date (CROCO: `units = "second"`). `None`: such times count from the artificial epoch
    /// 1970-01-01 (Unix 0), and the field says its times are relative. Refused for files
    /// whose time units name a date.
    pub time_reference_unix_s: Option<f64>,
    /// A separate ROMS/CROCO grid file (`croco_grd.nc`) that supplies the rho-point
    /// coordinates, `angle` and the masks; variables it lacks are looked up in the data file.
    pub grid_file: Option<PathBuf>,
}

/// Deepest depth (m) an option may name: below the deepest ocean trench.
pub(crate) const MAX_DEPTH_M: f64 = 12_000.0;

impl Vertical {
    pub(crate) fn validate(&self) -> Result<()> {
        let depth = |name: &str, d: f64| -> Result<()> {
            if !(0.0..=MAX_DEPTH_M).contains(&d) {
                return Err(Error::invalid(format!("{name} must be a depth in [0, {MAX_DEPTH_M}] m below the sea surface, got {d}")));
            }
            Ok(())
        };
        match *self {
            Vertical::Depth { depth_m } => depth("depth_m", depth_m),
            Vertical::Band { top_m, bottom_m, .. } => {
                depth("depth_top_m", top_m)?;
                depth("depth_bottom_m", bottom_m)?;
                if !(top_m < bottom_m) {
                    return Err(Error::invalid(format!(
                        "depth band [{top_m}, {bottom_m}] m: the top must be shallower than the bottom (for one depth, choose a depth)"
                    )));
                }
                Ok(())
            }
            _ => Ok(()),
        }
    }
}

impl NetcdfOptions {
    pub(crate) fn validate(&self) -> Result<()> {
        if let Some((a, b)) = self.time_window_unix_s {
            if a.is_nan() || b.is_nan() || a > b {
                return Err(Error::invalid(format!("time window [{a}, {b}] must satisfy start <= end")));
            }
        }
        if let Some(area) = &self.area {
            area.validate()?;
        }
        if let Some(h) = self.cell_size_m {
            crate::error::ensure_positive("cell_size_m", h)?;
        }
        if let Some(r) = self.reference {
            LocalFrame::new(r)?;
        }
        if let Some(t) = self.time_reference_unix_s {
            crate::error::ensure_finite("time_reference_unix_s", t)?;
        }
        self.vertical.validate()?;
        if let Some(g) = &self.grid_file {
            if g.as_os_str().is_empty() {
                return Err(Error::invalid("grid_file is empty; leave it unset for none"));
            }
        }
        Ok(())
    }
}
