//! Currents at a depth, and averaged over a depth band (a glider's dive), from 3-D files.
//!
//! Depths are metres below the sea surface. A point's vertical profile is the piecewise-linear
//! interpolant of its levels in depth, held constant from the shallowest level up to the
//! surface and from the deepest level down to the seabed; [`Vertical::Depth`] samples it and
//! [`Vertical::Band`] integrates it exactly over the band (clipped at the seabed) and divides
//! by the clipped length. Where the seabed is shallower than the depth (or than the band's
//! top, with [`BandCoverage::Strict`]) the point is land; with [`BandCoverage::WaterColumn`]
//! such a point takes the mean of its whole water column.
//!
//! Where the levels come from:
//! - **z-level products** (CF: Copernicus, HYCOM, projected): the vertical coordinate variable
//!   (depth positive down, or height with `positive = "up"`). A point's seabed is its deepest
//!   level holding data (the levels below it are fill); only the levels bracketing the depth
//!   or band are read.
//! - **ROMS/CROCO s-coordinates**: the depth of level `k` at a rho-point is `ζ − z(k)` with
//!   `Vtransform` 1: `z₀ = hc·s + (h − hc)·C`, `z = z₀ + ζ·(1 + z₀/h)`, or 2:
//!   `z₀ = (hc·s + h·C)/(hc + h)`, `z = ζ + (ζ + h)·z₀`, where `s = s_rho(k)`, `C = Cs_r(k)`,
//!   `h` the bathymetry, `ζ` the free surface (`zeta`, 0 when the file has none) and the seabed
//!   lies `h + ζ` below the surface. `Cs_r` comes from the file (variable or global attribute),
//!   else from `Vstretching` 1 to 5 with `theta_s`/`theta_b` (see [`stretching`]); `s_rho` (or
//!   CROCO's `sc_r`) from the file, else the standard `(k − N + ½)/N` (Vstretching 5: Souza et
//!   al.'s quadratic spacing, [`quadratic_s_rho`]). Velocities are averaged from the faces to the
//!   rho-points on each s-level, then interpolated at the rho-point's level depths.
//!
//! **The levels a point's value uses** (ROMS/CROCO): those whose depth lies inside the band
//! (or at the depth), and the nearest level at or beyond each end (the shallowest or deepest
//! level where there is none beyond): exactly the levels with a nonzero weight. Only these are
//! read into the value, and only these must have data: a rho-point whose water faces lack
//! data at one of its used levels (at a kept step) is land, data missing at levels it does not
//! use do not matter. The file is read over the union of the used levels of the selection
//! only (one hyperslab).
//!
//! Errors: a depth or band beyond the data (deeper than the file's deepest level or than every
//! water column of the selection) and a file without levels are `InvalidArgument`; missing
//! `h`, `Cs_r`, `hc` or `Vtransform` are `MissingVariable`; values that make no s-coordinate
//! (`h ≤ 0` at water, `s_rho`/`Cs_r` outside [-1, 0]) are `Format`.

use std::ops::Range;

use super::options::{BandCoverage, Vertical};
use super::reader::{NcFile, VarInfo};
use crate::error::{Error, Result};

/// What a depth choice asks of each vertical profile.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum DepthChoice {
    At(f64),
    Band { top_m: f64, bottom_m: f64, coverage: BandCoverage },
}

impl DepthChoice {
    /// The depth choice of a vertical option, `None` for the level choices.
    pub fn of(vertical: Vertical) -> Option<Self> {
        match vertical {
            Vertical::Depth { depth_m } => Some(DepthChoice::At(depth_m)),
            Vertical::Band { top_m, bottom_m, coverage } => Some(DepthChoice::Band { top_m, bottom_m, coverage }),
            _ => None,
        }
    }

    /// The depths the profile is needed over: `[from, to]`.
    fn span(&self) -> (f64, f64) {
        match *self {
            DepthChoice::At(d) => (d, d),
            DepthChoice::Band { bottom_m, coverage: BandCoverage::WaterColumn, .. } => (0.0, bottom_m),
            DepthChoice::Band { top_m, bottom_m, .. } => (top_m, bottom_m),
        }
    }

    /// For the field's description.
    pub fn describe(&self) -> String {
        match *self {
            DepthChoice::At(d) => format!("at {d} m depth"),
            DepthChoice::Band { top_m, bottom_m, coverage: BandCoverage::Strict } => format!("mean over {top_m}-{bottom_m} m"),
            DepthChoice::Band { top_m, bottom_m, coverage: BandCoverage::WaterColumn } => {
                format!("mean over {top_m}-{bottom_m} m, or the water column where shallower")
            }
        }
    }

    /// The error for a choice deeper than the data reach (`deepest_m`).
    fn outside(&self, nc: &NcFile, what: &str, deepest_m: f64) -> Error {
        let asked = match *self {
            DepthChoice::At(d) => format!("depth {d} m"),
            DepthChoice::Band { top_m, bottom_m, .. } => format!("depth band [{top_m}, {bottom_m}] m"),
        };
        Error::invalid(format!("{}: {asked} lies below the data: {what} reach {deepest_m:.2} m", nc.path.display()))
    }

    /// Whether the data reaching `deepest_m` hold the choice (checked before reading).
    fn check_reach(&self, nc: &NcFile, what: &str, deepest_m: f64) -> Result<()> {
        let ok = match *self {
            DepthChoice::At(d) => d <= deepest_m,
            DepthChoice::Band { top_m, .. } => top_m < deepest_m,
        };
        if ok {
            Ok(())
        } else {
            Err(self.outside(nc, what, deepest_m))
        }
    }

    /// The depths `[from, to]` the value at a point whose seabed lies `column_m` below the
    /// surface is computed over (`from == to` for a depth), or `None` where the point is land
    /// for the choice: the band clipped at the seabed, or the whole column where the seabed is
    /// shallower than the band's top and the coverage allows it.
    pub fn interval(&self, column_m: f64) -> Option<(f64, f64)> {
        if !(column_m > 0.0) {
            return None;
        }
        match *self {
            DepthChoice::At(d) => (d <= column_m).then_some((d, d)),
            DepthChoice::Band { top_m, bottom_m, coverage } => {
                if top_m < column_m {
                    Some((top_m, bottom_m.min(column_m)))
                } else if coverage == BandCoverage::WaterColumn {
                    Some((0.0, column_m))
                } else {
                    None
                }
            }
        }
    }

    /// The value of a profile (`depths_m` strictly increasing, `values` finite, the seabed at
    /// `column_m` ≥ the last depth), or `None` where the point is land for this choice.
    #[cfg(test)]
    pub fn reduce(&self, depths_m: &[f64], values: &[f64], column_m: f64) -> Option<f64> {
        let mut w = vec![0.0; depths_m.len()];
        self.weights(depths_m, column_m, &mut w).then(|| w.iter().zip(values).map(|(a, b)| a * b).sum())
    }

    /// The choice is linear in a profile's values: writes the weights `w` (one per level of
    /// `depths_m`, strictly increasing) with value = Σ w·values, and returns whether the point
    /// is water for the choice (the seabed at `column_m` ≥ the last depth). The profile is the
    /// piecewise-linear interpolant, held constant above the first level and below the last.
    pub fn weights(&self, depths_m: &[f64], column_m: f64, w: &mut [f64]) -> bool {
        let n = depths_m.len();
        w.iter_mut().for_each(|x| *x = 0.0);
        if n == 0 {
            return false;
        }
        let Some((a, b)) = self.interval(column_m) else { return false };
        match *self {
            DepthChoice::At(d) => {
                if d <= depths_m[0] {
                    w[0] = 1.0;
                } else if d >= depths_m[n - 1] {
                    w[n - 1] = 1.0;
                } else {
                    let k = depths_m.partition_point(|&z| z <= d).clamp(1, n - 1) - 1;
                    let f = (d - depths_m[k]) / (depths_m[k + 1] - depths_m[k]);
                    w[k] = 1.0 - f;
                    w[k + 1] = f;
                }
                true
            }
            DepthChoice::Band { .. } => {
                let length = b - a;
                // Held ends: above the first level and below the last.
                w[0] += (depths_m[0].min(b) - a).max(0.0);
                w[n - 1] += (b - depths_m[n - 1].max(a)).max(0.0);
                // Each segment's overlap [x0, x1] with the band: ∫(1 − f) to its top level,
                // ∫f to its bottom one, f linear from 0 to 1 along the segment.
                for k in 0..n - 1 {
                    let (d0, d1) = (depths_m[k], depths_m[k + 1]);
                    let (x0, x1) = (a.max(d0), b.min(d1));
                    if x1 <= x0 {
                        continue;
                    }
                    let mean_f = 0.5 * ((x0 - d0) + (x1 - d0)) / (d1 - d0);
                    w[k] += (x1 - x0) * (1.0 - mean_f);
                    w[k + 1] += (x1 - x0) * mean_f;
                }
                w.iter_mut().for_each(|x| *x /= length);
                true
            }
        }
    }

    /// The levels of a profile sorted by depth (`sorted_m`, increasing) that the choice needs:
    /// `lo..=hi`, from the deepest level at or above the span's start (the shallowest if none)
    /// to the shallowest level at or below its end (the deepest if none).
    fn needed(&self, sorted_m: &[f64]) -> (usize, usize) {
        Self::needed_between(sorted_m, self.span())
    }

    /// [`Self::needed`] for the depths `[from, to]`.
    fn needed_between(sorted_m: &[f64], (from, to): (f64, f64)) -> (usize, usize) {
        let lo = sorted_m.iter().rposition(|&d| d <= from).unwrap_or(0);
        let hi = sorted_m.iter().position(|&d| d >= to).unwrap_or(sorted_m.len() - 1);
        (lo, hi.max(lo))
    }
}

// ------------------------------------------------------------------ z-level products

/// The levels of a z-level product to read for a depth choice, and how to combine them.
pub(crate) struct ZPlan {
    /// The vertical dimension's position among the velocity's dimensions.
    pub dim: usize,
    /// File indices to read along it.
    pub range: Range<usize>,
    /// The needed levels, shallowest first: (index within `range`, depth in m).
    levels: Vec<(usize, f64)>,
    choice: DepthChoice,
}

/// Plans the read of a CF velocity `u_info` with vertical dimension `z_dim` (its position) for
/// `choice`: the level depths from the dimension's coordinate variable (positive down, or up
/// when `positive = "up"` or the standard name is a height), checked to reach the choice.
pub(crate) fn plan_levels(nc: &NcFile, u_info: &VarInfo, z_dim: Option<usize>, choice: DepthChoice) -> Result<ZPlan> {
    let u_name = &u_info.name;
    let Some(zd) = z_dim else {
        let scalar = nc
            .attr_string(u_name, "coordinates")
            .into_iter()
            .flat_map(|c| c.split_whitespace().map(str::to_string).collect::<Vec<_>>())
            .chain(["depth".to_string()])
            .find(|c| nc.var_info(c).is_some_and(|v| v.dims.is_empty()))
            .and_then(|c| nc.read_all(&c).ok().and_then(|v| v.first().copied()).map(|d| format!(" (one level, at {d} m)")))
            .unwrap_or_default();
        return Err(Error::invalid(format!(
            "{}: `{u_name}` has no vertical dimension{scalar}: a depth or depth band needs a file with levels",
            nc.path.display()
        )));
    };
    let (dim_name, n) = (&u_info.dims[zd].0, u_info.dims[zd].1);
    let z_name = dim_name.clone();
    if !nc.var_info(&z_name).is_some_and(|v| v.dims.len() == 1 && v.dims[0].0 == *dim_name) {
        return Err(nc.missing(format!("vertical dimension `{dim_name}` has no coordinate variable giving the levels' depths")));
    }
    let raw = nc.read_all(&z_name)?;
    if raw.len() != n || raw.iter().any(|d| !d.is_finite()) {
        return Err(nc.format_error(format!("vertical coordinate `{z_name}` holds missing or non-finite values")));
    }
    let positive = nc.attr_string(&z_name, "positive").map(|s| s.trim().to_ascii_lowercase());
    let standard = nc.attr_string(&z_name, "standard_name").map(|s| s.trim().to_ascii_lowercase());
    let up = match positive.as_deref() {
        Some("up") => true,
        Some("down") => false,
        _ => standard.as_deref().is_some_and(|s| matches!(s, "height" | "altitude")) || raw.iter().all(|&d| d <= 0.0),
    };
    let depths: Vec<f64> = raw.iter().map(|&d| if up { -d } else { d }).collect();
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&a, &b| depths[a].total_cmp(&depths[b]));
    if order.windows(2).any(|w| depths[w[0]] == depths[w[1]]) {
        return Err(nc.format_error(format!("vertical coordinate `{z_name}` repeats a depth")));
    }
    let sorted: Vec<f64> = order.iter().map(|&k| depths[k]).collect();
    choice.check_reach(nc, &format!("the levels of `{z_name}` (from {} m)", sorted[0]), sorted[n - 1])?;
    let (lo, hi) = choice.needed(&sorted);
    let files: Vec<usize> = order[lo..=hi].to_vec();
    let (first, last) = (*files.iter().min().unwrap_or(&0), *files.iter().max().unwrap_or(&0));
    let levels = files.iter().map(|&k| (k - first, depths[k])).collect();
    Ok(ZPlan { dim: zd, range: first..last + 1, levels, choice })
}

/// Reads `u` and `v` over `ranges` (one per dimension); with a plan, reads its levels and
/// reduces them to one value per point (NaN where the point is land for the choice), so that
/// the result is laid out as a read of a single level (`ranges[plan.dim]` becomes `0..1`).
pub(crate) fn read_pair(
    nc: &NcFile,
    u_name: &str,
    v_name: &str,
    ranges: &mut [Range<usize>],
    plan: Option<&ZPlan>,
) -> Result<(Vec<f64>, Vec<f64>)> {
    let Some(plan) = plan else { return Ok((nc.read(u_name, ranges)?, nc.read(v_name, ranges)?)) };
    ranges[plan.dim] = plan.range.clone();
    let u = nc.read(u_name, ranges)?;
    let v = nc.read(v_name, ranges)?;
    let outer: usize = ranges[..plan.dim].iter().map(|r| r.len()).product();
    let inner: usize = ranges[plan.dim + 1..].iter().map(|r| r.len()).product();
    let nz = plan.range.len();
    ranges[plan.dim] = 0..1;
    let (mut ou, mut ov) = (vec![f64::NAN; outer * inner], vec![f64::NAN; outer * inner]);
    let (mut depths, mut at, mut w) = (Vec::new(), Vec::new(), vec![0.0; plan.levels.len()]);
    for o in 0..outer {
        for i in 0..inner {
            depths.clear();
            at.clear();
            // The levels holding data from the shallowest down: the seabed is the last of them.
            for &(k, d) in &plan.levels {
                let q = (o * nz + k) * inner + i;
                if !(u[q].is_finite() && v[q].is_finite()) {
                    break;
                }
                depths.push(d);
                at.push(q);
            }
            let Some(&column) = depths.last() else { continue };
            // A seabed at the shallowest level itself still holds a thin column there.
            let column = if column > 0.0 { column } else { f64::MIN_POSITIVE };
            let w = &mut w[..depths.len()];
            if plan.choice.weights(&depths, column, w) {
                ou[o * inner + i] = at.iter().zip(w.iter()).map(|(&q, c)| c * u[q]).sum();
                ov[o * inner + i] = at.iter().zip(w.iter()).map(|(&q, c)| c * v[q]).sum();
            }
        }
    }
    Ok((ou, ov))
}

// ------------------------------------------------------------------ ROMS/CROCO s-coordinates

/// The vertical s-coordinate of a ROMS/CROCO file with `N` rho levels (index 0 = bottom).
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct SCoordinate {
    pub vtransform: u8,
    pub hc_m: f64,
    pub s_rho: Vec<f64>,
    pub cs_r: Vec<f64>,
}

impl SCoordinate {
    /// Reads the s-coordinate for `n` levels from the data file `nc`, then the grid file.
    pub fn read(nc: &NcFile, grid: Option<&NcFile>, n: usize) -> Result<Self> {
        if n == 0 {
            return Err(nc.format_error("the s_rho dimension has no levels"));
        }
        let files: Vec<&NcFile> = std::iter::once(nc).chain(grid).collect();
        // A variable, else a global attribute, in the data file then the grid file.
        let lookup = |names: &[&str]| -> Result<Option<Vec<f64>>> {
            for f in &files {
                for name in names {
                    if f.has_var(name) {
                        return f.read_all(name).map(Some);
                    }
                    if let Some(v) = f.global_numbers(name) {
                        return Ok(Some(v));
                    }
                }
            }
            Ok(None)
        };
        let missing = |what: &str| {
            nc.missing(format!("{what}, needed for depths on ROMS/CROCO s-coordinates (choose the surface or a level instead)"))
        };
        let vtransform = match lookup(&["Vtransform"])?.and_then(|v| v.first().copied()) {
            Some(v) if v == 1.0 || v == 2.0 => v as u8,
            Some(v) => return Err(nc.unsupported(format!("Vtransform {v} is not supported (1 or 2)"))),
            None => match files.iter().find_map(|f| f.global_string("VertCoordType")).map(|s| s.trim().to_ascii_uppercase()) {
                Some(t) if t == "NEW" => 2,
                Some(t) if t == "OLD" || t == "SH94" => 1,
                _ => return Err(missing("no `Vtransform` variable or attribute (nor CROCO's VertCoordType)")),
            },
        };
        let hc_m =
            lookup(&["hc"])?.and_then(|v| v.first().copied()).ok_or_else(|| missing("no `hc` (critical depth) variable or attribute"))?;
        if !(hc_m.is_finite() && hc_m >= 0.0) {
            return Err(nc.format_error(format!("`hc` is {hc_m}; the critical depth must be finite and >= 0")));
        }
        let number = |name: &str| -> Result<Option<f64>> { Ok(lookup(&[name])?.and_then(|v| v.first().copied())) };
        let vstretching = number("Vstretching")?;
        let s_rho = match lookup(&["s_rho", "sc_r"])? {
            Some(s) => s,
            // Souza et al.'s stretching places its s-levels itself.
            None if vstretching == Some(5.0) => quadratic_s_rho(n)
                .ok_or_else(|| nc.format_error(format!("Vstretching 5 without `s_rho` needs at least 2 levels; the file has {n}")))?,
            None => (0..n).map(|k| (k as f64 - n as f64 + 0.5) / n as f64).collect(),
        };
        let cs_r = match lookup(&["Cs_r"])? {
            Some(c) => c,
            None => match (vstretching, number("theta_s")?, number("theta_b")?) {
                (Some(vs), Some(ts), Some(tb)) => {
                    if !(ts.is_finite() && tb.is_finite() && ts >= 0.0 && tb >= 0.0) || (vs == 3.0 && !(ts > 0.0 && tb > 0.0)) {
                        return Err(nc.format_error(format!(
                            "theta_s {ts} and theta_b {tb} make no Vstretching {vs} curve (finite and >= 0; Vstretching 3's exponents > 0)"
                        )));
                    }
                    s_rho.iter().map(|&s| stretching(vs, ts, tb, s)).collect::<Option<Vec<f64>>>().ok_or_else(|| {
                        nc.unsupported(format!(
                            "`Cs_r` is missing and Vstretching {vs} (theta_s {ts}, theta_b {tb}) cannot be computed here (1 to 5)"
                        ))
                    })?
                }
                _ => return Err(missing("no `Cs_r` (stretching curve) variable or attribute, nor Vstretching with theta_s and theta_b")),
            },
        };
        for (name, values) in [("s_rho", &s_rho), ("Cs_r", &cs_r)] {
            if values.len() != n {
                return Err(nc.mismatch(format!("`{name}` has {} values for {n} s_rho levels", values.len())));
            }
            if let Some(x) = values.iter().find(|x| !(x.is_finite() && (-1.0..=0.0).contains(*x))) {
                return Err(nc.format_error(format!("`{name}` holds {x}, outside [-1, 0]")));
            }
        }
        if s_rho.windows(2).any(|w| !(w[1] > w[0])) {
            return Err(nc.format_error("`s_rho` does not increase from the bottom level to the top one"));
        }
        Ok(SCoordinate { vtransform, hc_m, s_rho, cs_r })
    }

    /// Whether the rho levels rise strictly from the bottom one to the top one in a column of
    /// bathymetry `h_m` (under any free surface above the seabed). The rise from level `k` to
    /// `k + 1` has the sign of `hc·Δs + (h − hc)·ΔC` (Vtransform 1) or `hc·Δs + h·ΔC` (2), linear
    /// in `h`: levels in order at the shallowest and deepest water columns are in order at every
    /// one between.
    pub fn in_order(&self, h_m: f64) -> bool {
        let hc = self.hc_m;
        (1..self.s_rho.len()).all(|k| {
            let (ds, dc) = (self.s_rho[k] - self.s_rho[k - 1], self.cs_r[k] - self.cs_r[k - 1]);
            let rise = if self.vtransform == 1 { hc * ds + (h_m - hc) * dc } else { hc * ds + h_m * dc };
            rise > 0.0
        })
    }

    /// The height `z` (m, positive up from mean sea level) of rho level `k` where the
    /// bathymetry is `h_m` and the free surface `zeta_m`.
    pub fn z_rho(&self, k: usize, h_m: f64, zeta_m: f64) -> f64 {
        let (s, c, hc) = (self.s_rho[k], self.cs_r[k], self.hc_m);
        if self.vtransform == 1 {
            let z0 = hc * s + (h_m - hc) * c;
            z0 + zeta_m * (1.0 + z0 / h_m)
        } else {
            let z0 = (hc * s + h_m * c) / (hc + h_m);
            zeta_m + (zeta_m + h_m) * z0
        }
    }
}

/// Souza et al.'s (2015) quadratic s-levels of ROMS's `Vstretching` 5 for `n` rho levels
/// (index 0 = bottom), `None` for fewer than 2: with `r = k + ½` and `N = n`,
/// `s = −(r² − 2rN + r + N² − N)/(N² − N) − 0.01·(r² − rN)/(1 − N)`, from −1 (r = 0) to 0 (r = N).
pub(crate) fn quadratic_s_rho(n: usize) -> Option<Vec<f64>> {
    if n < 2 {
        return None;
    }
    let nn = n as f64;
    Some(
        (0..n)
            .map(|k| {
                let r = k as f64 + 0.5;
                -(r * r - 2.0 * r * nn + r + nn * nn - nn) / (nn * nn - nn) - 0.01 * (r * r - r * nn) / (1.0 - nn)
            })
            .collect(),
    )
}

/// The stretching curve `C(s)` of ROMS's `Vstretching` (set_scoord.F): 1 (Song and Haidvogel
/// 1994), 2 (Shchepetkin 2005, with Aweight = Bweight = 1), 3 (Geyer: `theta_s`, `theta_b` are
/// the surface and bottom exponents α, β; with γ = 3, `C_sur = −log cosh(γ|s|^α) / log cosh γ`,
/// `C_bot = log cosh(γ(s + 1)^β) / log cosh γ − 1`, blended by `μ = ½(1 − tanh(γ(s + ½)))` as
/// `μ·C_bot + (1 − μ)·C_sur`), 4 (Shchepetkin 2010) or 5 (Souza et al. 2015: Vstretching 4's
/// curve, on the quadratic s of [`quadratic_s_rho`]); `None` for others.
pub(crate) fn stretching(vstretching: f64, theta_s: f64, theta_b: f64, s: f64) -> Option<f64> {
    let surface = || if theta_s > 0.0 { (1.0 - (theta_s * s).cosh()) / (theta_s.cosh() - 1.0) } else { -s * s };
    Some(match vstretching {
        v if v == 1.0 => {
            if theta_s > 0.0 {
                (1.0 - theta_b) * (theta_s * s).sinh() / theta_s.sinh()
                    + theta_b * ((theta_s * (s + 0.5)).tanh() / (2.0 * (0.5 * theta_s).tanh()) - 0.5)
            } else {
                s
            }
        }
        v if v == 2.0 => {
            let c_sur = surface();
            if theta_b > 0.0 {
                let c_bot = (theta_b * (s + 1.0)).sinh() / theta_b.sinh() - 1.0;
                let mu = (s + 1.0) * (1.0 + (1.0 - (s + 1.0)));
                mu * c_sur + (1.0 - mu) * c_bot
            } else {
                c_sur
            }
        }
        v if v == 3.0 => {
            let gamma: f64 = 3.0;
            let log_cosh_gamma = gamma.cosh().ln();
            let c_sur = -(gamma * s.abs().powf(theta_s)).cosh().ln() / log_cosh_gamma;
            let c_bot = (gamma * (s + 1.0).powf(theta_b)).cosh().ln() / log_cosh_gamma - 1.0;
            let mu = 0.5 * (1.0 - (gamma * (s + 0.5)).tanh());
            mu * c_bot + (1.0 - mu) * c_sur
        }
        v if v == 4.0 || v == 5.0 => {
            let c = surface();
            if theta_b > 0.0 {
                ((theta_b * c).exp() - 1.0) / (1.0 - (-theta_b).exp())
            } else {
                c
            }
        }
        _ => return None,
    })
}

/// The s-levels (file indices, 0 = bottom) `lo..=hi` a value over the depths `[from, to]`
/// uses at a rho-point whose `n` levels lie `depth_m(k)` below the surface (decreasing in
/// `k`): from the shallowest level at or below `to` (the bottom one if none) up to the deepest
/// level at or above `from` (the top one if none). By bisection: O(log n) depths evaluated.
pub(crate) fn s_levels_used(n: usize, (from, to): (f64, f64), depth_m: impl Fn(usize) -> f64) -> (usize, usize) {
    // How many levels, from the bottom, satisfy `deeper` (true up to some level, then false).
    let count = |deeper: &dyn Fn(usize) -> bool| {
        let (mut lo, mut hi) = (0, n);
        while lo < hi {
            let mid = (lo + hi) / 2;
            if deeper(mid) {
                lo = mid + 1;
            } else {
                hi = mid;
            }
        }
        lo
    };
    let top = count(&|k| depth_m(k) > from).min(n.saturating_sub(1));
    let bottom = count(&|k| depth_m(k) >= to).saturating_sub(1);
    (bottom.min(top), top)
}

/// Checks that some water column of the selection (deepest `deepest_m`) holds the choice.
pub(crate) fn check_columns(nc: &NcFile, choice: &DepthChoice, deepest_m: f64) -> Result<()> {
    choice.check_reach(nc, "the water columns of the selection (h + zeta)", deepest_m)
}

#[cfg(test)]
mod tests {
    use super::*;

    const BAND: DepthChoice = DepthChoice::Band { top_m: 0.0, bottom_m: 200.0, coverage: BandCoverage::Strict };

    #[test]
    fn a_linear_profile_is_sampled_and_averaged_exactly() {
        // u = 0.5 - 0.002 d at levels 5, 40, 120, 300 m: the band average over [20, 250] is
        // the value at its middle depth, 135 m.
        let depths = [5.0, 40.0, 120.0, 300.0];
        let u: Vec<f64> = depths.iter().map(|d| 0.5 - 0.002 * d).collect();
        let band = DepthChoice::Band { top_m: 20.0, bottom_m: 250.0, coverage: BandCoverage::Strict };
        assert!((band.reduce(&depths, &u, 400.0).unwrap() - (0.5 - 0.002 * 135.0)).abs() < 1e-14);
        assert!((DepthChoice::At(77.0).reduce(&depths, &u, 400.0).unwrap() - (0.5 - 0.002 * 77.0)).abs() < 1e-14);
        // Above the first level and below the last the profile is held: [0, 5] at 0.49.
        assert_eq!(DepthChoice::At(1.0).reduce(&depths, &u, 400.0), Some(u[0]));
        assert_eq!(DepthChoice::At(350.0).reduce(&depths, &u, 400.0), Some(u[3]));
        let all = DepthChoice::Band { top_m: 0.0, bottom_m: 400.0, coverage: BandCoverage::Strict };
        let exact = (5.0 * u[0] + (300.0 - 5.0) * (0.5 - 0.002 * 152.5) + 100.0 * u[3]) / 400.0;
        assert!((all.reduce(&depths, &u, 400.0).unwrap() - exact).abs() < 1e-14);
    }

    #[test]
    fn the_seabed_clips_the_band_and_makes_land_below_it() {
        let depths = [10.0, 30.0];
        let u = [1.0, 3.0];
        // Seabed at 50 m: the band 0-200 averages [0, 50]: (10·1 + 20·2 + 20·3) / 50.
        assert!((BAND.reduce(&depths, &u, 50.0).unwrap() - 110.0 / 50.0).abs() < 1e-14);
        assert_eq!(DepthChoice::At(60.0).reduce(&depths, &u, 50.0), None);
        let deep = DepthChoice::Band { top_m: 60.0, bottom_m: 100.0, coverage: BandCoverage::Strict };
        assert_eq!(deep.reduce(&depths, &u, 50.0), None, "seabed above the band's top: land");
        let column = DepthChoice::Band { top_m: 60.0, bottom_m: 100.0, coverage: BandCoverage::WaterColumn };
        assert!((column.reduce(&depths, &u, 50.0).unwrap() - 110.0 / 50.0).abs() < 1e-14, "the water column's mean");
        assert_eq!(BAND.reduce(&depths, &u, 0.0), None, "a dry column is land");
    }

    #[test]
    fn needed_levels_bracket_the_span() {
        let sorted = [0.5, 10.0, 50.0, 100.0, 500.0];
        assert_eq!(BAND.needed(&sorted), (0, 4));
        assert_eq!(DepthChoice::At(60.0).needed(&sorted), (2, 3));
        assert_eq!(DepthChoice::At(50.0).needed(&sorted), (2, 2));
        assert_eq!(DepthChoice::At(0.1).needed(&sorted), (0, 0));
        assert_eq!(DepthChoice::At(900.0).needed(&sorted), (4, 4));
        let mid = DepthChoice::Band { top_m: 20.0, bottom_m: 80.0, coverage: BandCoverage::Strict };
        assert_eq!(mid.needed(&sorted), (1, 3));
        let column = DepthChoice::Band { top_m: 20.0, bottom_m: 80.0, coverage: BandCoverage::WaterColumn };
        assert_eq!(column.needed(&sorted), (0, 3));
        // s-levels in file order: bottom first.
        let file = [500.0, 100.0, 50.0, 10.0, 0.5];
        assert_eq!(s_levels_used(5, (60.0, 60.0), |k| file[k]), (1, 2));
    }

    /// The bisection over s-levels (file order) picks the levels `needed` picks on the sorted
    /// profile, and exactly the levels with a nonzero weight, for depths and bands at, between
    /// and beyond the levels.
    #[test]
    fn used_s_levels_are_the_weighted_ones() {
        let sorted = [0.5, 10.0, 50.0, 100.0, 500.0];
        let file: Vec<f64> = sorted.iter().rev().copied().collect();
        let n = sorted.len();
        let mut choices = Vec::new();
        for &a in &[0.0, 0.5, 3.0, 10.0, 30.0, 100.0, 499.0, 500.0] {
            choices.push(DepthChoice::At(a));
            for &b in &[0.7, 10.0, 60.0, 100.0, 600.0] {
                if b > a {
                    choices.push(DepthChoice::Band { top_m: a, bottom_m: b, coverage: BandCoverage::Strict });
                }
            }
        }
        let mut w = vec![0.0; n];
        for choice in choices {
            let column = 700.0;
            let span = choice.interval(column).unwrap();
            let (lo, hi) = s_levels_used(n, span, |k| file[k]);
            let (a, b) = DepthChoice::needed_between(&sorted, span);
            assert_eq!((lo, hi), (n - 1 - b, n - 1 - a), "{choice:?}");
            assert!(choice.weights(&sorted, column, &mut w));
            let weighted: Vec<usize> = (0..n).filter(|&m| w[m] != 0.0).map(|m| n - 1 - m).collect();
            assert_eq!(weighted, (lo..=hi).rev().collect::<Vec<_>>(), "{choice:?}: weights {w:?}");
        }
    }

    #[test]
    fn s_coordinate_formulas_reach_seabed_and_surface() {
        // Uniform (sigma-like) stretching C = s: Vtransform 2 gives z = ζ + (ζ + h) s exactly,
        // Vtransform 1 too when hc = 0.
        let n = 10;
        let s: Vec<f64> = (0..n).map(|k| (k as f64 - n as f64 + 0.5) / n as f64).collect();
        for vt in [1u8, 2] {
            let sc = SCoordinate { vtransform: vt, hc_m: if vt == 1 { 0.0 } else { 20.0 }, s_rho: s.clone(), cs_r: s.clone() };
            for k in 0..n {
                let z = sc.z_rho(k, 80.0, 0.7);
                assert!((z - (0.7 + 80.7 * s[k])).abs() < 1e-12, "Vtransform {vt}, level {k}: {z}");
            }
        }
        // Vtransform 1 with hc > 0, ζ = 0: z = hc·s + (h − hc)·C.
        let sc = SCoordinate { vtransform: 1, hc_m: 10.0, s_rho: vec![-0.75, -0.25], cs_r: vec![-0.9, -0.1] };
        assert!((sc.z_rho(0, 100.0, 0.0) - (-7.5 - 81.0)).abs() < 1e-12);
        // Stretching curves run from -1 at the bottom to 0 at the surface, increasing.
        for (vs, ts, tb) in [(1.0, 5.0, 0.4), (2.0, 5.0, 0.4), (3.0, 0.65, 1.0), (3.0, 1.0, 3.0), (4.0, 5.0, 0.4), (5.0, 6.0, 2.0)] {
            let c: Vec<f64> = (0..=40).map(|k| stretching(vs, ts, tb, -1.0 + k as f64 / 40.0).unwrap()).collect();
            assert!((c[0] + 1.0).abs() < 1e-12 && c[40].abs() < 1e-12, "Vstretching {vs}: {} {}", c[0], c[40]);
            assert!(c.windows(2).all(|w| w[1] > w[0]), "Vstretching {vs} increases");
        }
        assert_eq!(stretching(6.0, 5.0, 0.4, -0.5), None);
        // Vstretching 3 at s = -1/2: μ = 1/2, C = (C_bot + C_sur)/2 with both at (1/2)^exponent.
        let g = 3f64.cosh().ln();
        let want = 0.5 * (((3.0 * 0.5f64.powf(1.0)).cosh().ln() / g - 1.0) - (3.0 * 0.5f64.powf(0.65)).cosh().ln() / g);
        assert!((stretching(3.0, 0.65, 1.0, -0.5).unwrap() - want).abs() < 1e-15);
        // Vstretching 5: quadratic s from -1 to 0 (rho levels strictly inside), increasing,
        // finer near the surface than the bottom; N = 1 has none.
        let s = quadratic_s_rho(20).unwrap();
        assert!(s[0] > -1.0 && s[19] < 0.0 && s.windows(2).all(|w| w[1] > w[0]), "{s:?}");
        assert!(s[19] - s[18] < s[1] - s[0]);
        let q = |r: f64| -(r * r - 40.0 * r + r + 400.0 - 20.0) / 380.0 - 0.01 * (r * r - 20.0 * r) / -19.0;
        assert!((q(0.0) + 1.0).abs() < 1e-15 && q(20.0).abs() < 1e-15 && (s[3] - q(3.5)).abs() < 1e-15);
        assert_eq!(quadratic_s_rho(1), None);
        // Levels in order at the shallowest and deepest columns are in order between (linear in h).
        let sc = SCoordinate { vtransform: 1, hc_m: 50.0, s_rho: vec![-0.75, -0.25], cs_r: vec![-0.9, -0.1] };
        assert!(sc.in_order(50.0) && sc.in_order(1000.0) && !sc.in_order(5.0), "rise 25 + (h - 50)·0.8");
    }
}
