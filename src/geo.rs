//! Geographic coordinates ↔ the local east-north plane (metres).
//!
//! A [`LocalFrame`] is a transverse Mercator projection of the WGS84 ellipsoid whose central
//! meridian passes through a reference point, with scale 1 on that meridian and the reference
//! point at the origin. It is evaluated with Krüger's series to sixth order in the third
//! flattening, as in C. F. F. Karney, "Transverse Mercator with an accuracy of a few
//! nanometers", J. Geodesy 85 (2011): within 3900 km of the central meridian the forward and
//! inverse maps are accurate to about 5 nm, so a round trip lat/lon → x/y → lat/lon returns the
//! point to ~1e-13 degrees.
//!
//! Why transverse Mercator: it is conformal, so small shapes and angles are kept: a heading in
//! the plane differs from a true bearing only by the meridian convergence `γ`
//! ([`LocalFrame::convergence_rad`]), which is 0 on the reference meridian and about
//! `Δλ·sin φ` elsewhere (0.9° at 100 km east of it at 45°N). Distances in the plane equal true
//! distances times the point scale `k ≈ 1 + x²/(2R²)` ([`LocalFrame::scale`]): 1.2e-4 too long
//! at 100 km from the reference meridian, 1.1e-3 at 300 km, 5 % at 2000 km (the farthest the
//! loaders accept, [`MAX_HALF_WIDTH_M`]).
//!
//! Velocities: a current given as true east/north components becomes plane components by a
//! rotation through `γ` ([`LocalFrame::east_north_to_plane`]); its speed is kept in true m/s.

use crate::error::{Error, Result};

/// A point on the Earth, in degrees (WGS84 latitude, longitude east).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct LatLon {
    pub lat_deg: f64,
    pub lon_deg: f64,
}

/// WGS84 semi-major axis (m).
pub const WGS84_A_M: f64 = 6_378_137.0;
/// WGS84 flattening.
pub const WGS84_F: f64 = 1.0 / 298.257_223_563;
/// The farthest east or west of the reference meridian (m) that loaders place data: beyond it
/// plane distances are more than 5 % longer than true ones. Larger areas need a bounding box.
pub const MAX_HALF_WIDTH_M: f64 = 2_000_000.0;

/// A box in latitude/longitude (degrees). `west_deg > east_deg` is not allowed: a box that
/// crosses the antimeridian is written with `east_deg > 180`.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct LatLonBox {
    pub south_deg: f64,
    pub north_deg: f64,
    pub west_deg: f64,
    pub east_deg: f64,
}

impl LatLonBox {
    /// Checks that the box is finite, ordered and on the Earth.
    pub fn validate(&self) -> Result<()> {
        for (name, v) in
            [("south_deg", self.south_deg), ("north_deg", self.north_deg), ("west_deg", self.west_deg), ("east_deg", self.east_deg)]
        {
            crate::error::ensure_finite(name, v)?;
        }
        if !(self.south_deg < self.north_deg) || self.south_deg < -90.0 || self.north_deg > 90.0 {
            return Err(Error::invalid(format!(
                "latitude box [{}, {}] must satisfy -90 <= south < north <= 90",
                self.south_deg, self.north_deg
            )));
        }
        if !(self.west_deg < self.east_deg) || self.east_deg - self.west_deg > 360.0 {
            return Err(Error::invalid(format!(
                "longitude box [{}, {}] must satisfy west < east <= west + 360",
                self.west_deg, self.east_deg
            )));
        }
        Ok(())
    }

    /// True when the point lies inside (closed), longitudes compared modulo 360°.
    pub fn contains(&self, point: LatLon) -> bool {
        if point.lat_deg < self.south_deg || point.lat_deg > self.north_deg {
            return false;
        }
        let lon = self.west_deg + (point.lon_deg - self.west_deg).rem_euclid(360.0);
        lon <= self.east_deg
    }

    /// The box's centre.
    pub fn center(&self) -> LatLon {
        LatLon { lat_deg: 0.5 * (self.south_deg + self.north_deg), lon_deg: wrap_lon_deg(0.5 * (self.west_deg + self.east_deg)) }
    }

    /// `n` points along each edge, corners included, counter-clockwise from the south-west.
    pub fn boundary(&self, n: usize) -> Vec<LatLon> {
        let n = n.max(2);
        let mut out = Vec::with_capacity(4 * n);
        let lerp = |a: f64, b: f64, k: usize| a + (b - a) * k as f64 / (n - 1) as f64;
        for k in 0..n {
            out.push(LatLon { lat_deg: self.south_deg, lon_deg: lerp(self.west_deg, self.east_deg, k) });
        }
        for k in 0..n {
            out.push(LatLon { lat_deg: lerp(self.south_deg, self.north_deg, k), lon_deg: self.east_deg });
        }
        for k in 0..n {
            out.push(LatLon { lat_deg: self.north_deg, lon_deg: lerp(self.east_deg, self.west_deg, k) });
        }
        for k in 0..n {
            out.push(LatLon { lat_deg: lerp(self.north_deg, self.south_deg, k), lon_deg: self.west_deg });
        }
        out
    }
}

/// `lon` wrapped into [-180, 180).
pub fn wrap_lon_deg(lon: f64) -> f64 {
    (lon + 180.0).rem_euclid(360.0) - 180.0
}

/// A local east-north plane about a reference point: transverse Mercator on WGS84 (see the
/// module documentation for accuracy).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LocalFrame {
    origin: LatLon,
    lon0_rad: f64,
    /// Northing of the reference latitude on the central meridian (m), subtracted so that the
    /// reference point is `(0, 0)`.
    y0_m: f64,
    /// Rectifying radius `A` (m).
    a_rect_m: f64,
    e: f64,
    e2m: f64,
    alpha: [f64; 6],
    beta: [f64; 6],
    /// Coefficients of the conformal → geodetic latitude series `φ = χ + Σ_j c_j sin(2jχ)`.
    chi_to_phi: [f64; 6],
}

impl LocalFrame {
    /// The frame whose origin is `origin` (latitude in [-90, 90], any longitude).
    pub fn new(origin: LatLon) -> Result<Self> {
        crate::error::ensure_finite("reference latitude", origin.lat_deg)?;
        crate::error::ensure_finite("reference longitude", origin.lon_deg)?;
        if origin.lat_deg.abs() > 90.0 {
            return Err(Error::invalid(format!("reference latitude {} is not in [-90, 90]", origin.lat_deg)));
        }
        let f = WGS84_F;
        let n = f / (2.0 - f);
        let e2 = f * (2.0 - f);
        let (n2, n3) = (n * n, n * n * n);
        let (n4, n5, n6) = (n3 * n, n3 * n2, n3 * n3);
        let a_rect_m = WGS84_A_M / (1.0 + n) * (1.0 + n2 / 4.0 + n4 / 64.0 + n6 / 256.0);
        let alpha = [
            n / 2.0 - 2.0 * n2 / 3.0 + 5.0 * n3 / 16.0 + 41.0 * n4 / 180.0 - 127.0 * n5 / 288.0 + 7891.0 * n6 / 37800.0,
            13.0 * n2 / 48.0 - 3.0 * n3 / 5.0 + 557.0 * n4 / 1440.0 + 281.0 * n5 / 630.0 - 1983433.0 * n6 / 1935360.0,
            61.0 * n3 / 240.0 - 103.0 * n4 / 140.0 + 15061.0 * n5 / 26880.0 + 167603.0 * n6 / 181440.0,
            49561.0 * n4 / 161280.0 - 179.0 * n5 / 168.0 + 6601661.0 * n6 / 7257600.0,
            34729.0 * n5 / 80640.0 - 3418889.0 * n6 / 1995840.0,
            212378941.0 * n6 / 319334400.0,
        ];
        let beta = [
            n / 2.0 - 2.0 * n2 / 3.0 + 37.0 * n3 / 96.0 - n4 / 360.0 - 81.0 * n5 / 512.0 + 96199.0 * n6 / 604800.0,
            n2 / 48.0 + n3 / 15.0 - 437.0 * n4 / 1440.0 + 46.0 * n5 / 105.0 - 1118711.0 * n6 / 3870720.0,
            17.0 * n3 / 480.0 - 37.0 * n4 / 840.0 - 209.0 * n5 / 4480.0 + 5569.0 * n6 / 90720.0,
            4397.0 * n4 / 161280.0 - 11.0 * n5 / 504.0 - 830251.0 * n6 / 7257600.0,
            4583.0 * n5 / 161280.0 - 108847.0 * n6 / 3991680.0,
            20648693.0 * n6 / 638668800.0,
        ];
        // Conformal to geodetic latitude to sixth order in n (Karney 2011, eq. 37 as series in
        // n; the Gaussian → geodetic coefficients of PROJ's tmerc): the next term is about
        // n^7 ≈ 4e-20 rad, far below rounding, so it replaces Newton's method on τ(τ') (the
        // test `the_latitude_series_equals_newtons_solution` compares both).
        let chi_to_phi = [
            n * (2.0 + n * (-2.0 / 3.0 + n * (-2.0 + n * (116.0 / 45.0 + n * (26.0 / 45.0 + n * (-2854.0 / 675.0)))))),
            n2 * (7.0 / 3.0 + n * (-8.0 / 5.0 + n * (-227.0 / 45.0 + n * (2704.0 / 315.0 + n * (2323.0 / 945.0))))),
            n3 * (56.0 / 15.0 + n * (-136.0 / 35.0 + n * (-1262.0 / 105.0 + n * (73814.0 / 2835.0)))),
            n4 * (4279.0 / 630.0 + n * (-332.0 / 35.0 + n * (-399572.0 / 14175.0))),
            n5 * (4174.0 / 315.0 + n * (-144838.0 / 6237.0)),
            n6 * (601676.0 / 22275.0),
        ];
        let origin = LatLon { lat_deg: origin.lat_deg, lon_deg: wrap_lon_deg(origin.lon_deg) };
        let mut frame = LocalFrame {
            origin,
            lon0_rad: origin.lon_deg.to_radians(),
            y0_m: 0.0,
            a_rect_m,
            e: e2.sqrt(),
            e2m: 1.0 - e2,
            alpha,
            beta,
            chi_to_phi,
        };
        let (_, y0) = frame.forward_xy(origin.lat_deg.to_radians(), 0.0);
        frame.y0_m = y0;
        Ok(frame)
    }

    /// The reference point (the plane's origin).
    pub fn origin(&self) -> LatLon {
        self.origin
    }

    /// Plane coordinates `(x, y)` (m, east and north of the origin) of a point, or `None` when
    /// the point is not finite, not on the Earth, or 90° or more of longitude away from the
    /// reference meridian (where transverse Mercator is not defined).
    pub fn to_xy(&self, point: LatLon) -> Option<(f64, f64)> {
        let lam = self.delta_lon_rad(point)?;
        let (x, y) = self.forward_xy(point.lat_deg.to_radians(), lam);
        Some((x, y - self.y0_m))
    }

    /// Latitude/longitude of plane point `(x, y)` (m); `None` for non-finite input (or a
    /// point so far out that the series overflows).
    ///
    /// Four transcendental calls per point: sin/cos of ξ and exp(η) serve both Clenshaw's sums
    /// (by the double-angle formulas) and ξ', η' (by angle addition over the small Krüger
    /// corrections); the conformal-latitude equation is solved with [`sigma`]'s polynomial;
    /// then atan and atan2.
    pub fn to_latlon(&self, x_m: f64, y_m: f64) -> Option<LatLon> {
        if !x_m.is_finite() || !y_m.is_finite() {
            return None;
        }
        let xi = (y_m + self.y0_m) / self.a_rect_m;
        let eta = x_m / self.a_rect_m;
        let (s1, c1) = xi.sin_cos();
        let ex = eta.exp();
        let ex2 = ex * ex;
        let (s2, c2) = (2.0 * s1 * c1, (c1 - s1) * (c1 + s1));
        let (sh2, ch2) = (0.5 * (ex2 - 1.0 / ex2), 0.5 * (ex2 + 1.0 / ex2));
        let (sum_xi, sum_eta) = clenshaw_sin(&self.beta, s2, c2, sh2, ch2);
        // ξ' = ξ − Σ_ξ and η' = η − Σ_η, through sin/cos and exp of the (small) sums.
        let (sd, cd) = small_sin_cos(sum_xi);
        let (sin_xip, cos_xip) = (s1 * cd - c1 * sd, c1 * cd + s1 * sd);
        let exp_etap = ex * small_exp(-sum_eta);
        let s = 0.5 * (exp_etap - 1.0 / exp_etap);
        let c = cos_xip.max(0.0);
        let r = norm(s, c);
        // The conformal latitude χ (tan χ = sin ξ' / r), then the geodetic one by its series.
        let chi = sin_xip.atan2(r);
        let h2 = r * r + sin_xip * sin_xip;
        let (s2chi, c2chi) = (2.0 * sin_xip * r / h2, (r - sin_xip) * (r + sin_xip) / h2);
        let lat = chi + clenshaw_sin_real(&self.chi_to_phi, s2chi, c2chi);
        let lam = if r != 0.0 { s.atan2(c) } else { 0.0 };
        let out = LatLon { lat_deg: lat.to_degrees(), lon_deg: wrap_lon_deg((self.lon0_rad + lam).to_degrees()) };
        (out.lat_deg.is_finite() && out.lon_deg.is_finite()).then_some(out)
    }

    /// Meridian convergence `γ` (rad) at a point: the angle, counter-clockwise, from the
    /// plane's +y axis to true north (equivalently from +x to true east). `None` where
    /// [`LocalFrame::to_xy`] is.
    pub fn convergence_rad(&self, point: LatLon) -> Option<f64> {
        let lam = self.delta_lon_rad(point)?;
        Some(self.forward_raw(point.lat_deg.to_radians(), lam).1 .0)
    }

    /// Point scale `k` at a point: plane length over true length.
    pub fn scale(&self, point: LatLon) -> Option<f64> {
        let lam = self.delta_lon_rad(point)?;
        Some(self.forward_raw(point.lat_deg.to_radians(), lam).1 .1)
    }

    /// A vector given by its true east/north components at `point`, expressed along the
    /// plane's axes (a rotation by the convergence; its length is kept).
    pub fn east_north_to_plane(&self, point: LatLon, east_north: [f64; 2]) -> Option<[f64; 2]> {
        let (s, c) = self.convergence_rad(point)?.sin_cos();
        Some(rotate(east_north, s, c))
    }

    /// The inverse of [`LocalFrame::east_north_to_plane`].
    pub fn plane_to_east_north(&self, point: LatLon, plane: [f64; 2]) -> Option<[f64; 2]> {
        let (s, c) = self.convergence_rad(point)?.sin_cos();
        Some(rotate(plane, -s, c))
    }

    fn delta_lon_rad(&self, point: LatLon) -> Option<f64> {
        if !point.lat_deg.is_finite() || !point.lon_deg.is_finite() || point.lat_deg.abs() > 90.0 {
            return None;
        }
        let d = point.lon_deg - self.origin.lon_deg;
        // `rem_euclid` only when needed: it costs as much as a sine.
        let dlon = if (-180.0..180.0).contains(&d) { d } else { wrap_lon_deg(d) };
        (dlon.abs() < 90.0).then(|| dlon.to_radians())
    }

    /// Forward projection without the northing offset, plane coordinates only (what
    /// [`LocalFrame::to_xy`] needs; [`LocalFrame::forward_raw`], the reference it is tested
    /// against, also gives γ and k).
    ///
    /// Four transcendental calls per point (sin/cos of φ and λ, atan2, log1p): with
    /// `T = τ'·cos φ = sin φ·√(1+σ²) − σ` ([`sigma`], a polynomial) no tangent is needed and
    /// the poles need no special case; sin/cos of 2ξ' and sinh/cosh of 2η' for Clenshaw's sums
    /// come from the same quantities algebraically.
    fn forward_xy(&self, phi: f64, lam: f64) -> (f64, f64) {
        let (sin_phi, cos_phi) = phi.sin_cos();
        let cos_phi = cos_phi.max(0.0);
        let (sin_lam, cos_lam) = lam.sin_cos();
        let sig = sigma(sin_phi, self.e);
        let t = sin_phi * (1.0 + sig * sig).sqrt() - sig;
        let c = cos_phi * cos_lam;
        let r2 = t * t + c * c;
        let inv_r2 = 1.0 / r2;
        let xip = t.atan2(c);
        // sinh η' and cosh η'.
        let sh = cos_phi * sin_lam * (r2.sqrt() * inv_r2);
        let ch = (1.0 + sh * sh).sqrt();
        let etap = (sh.abs() + sh * sh / (1.0 + ch)).ln_1p().copysign(sh);
        let (s2, c2) = (2.0 * t * c * inv_r2, (c - t) * (c + t) * inv_r2);
        let (sh2, ch2) = (2.0 * sh * ch, 1.0 + 2.0 * sh * sh);
        let (sum_xi, sum_eta) = clenshaw_sin(&self.alpha, s2, c2, sh2, ch2);
        (self.a_rect_m * (etap + sum_eta), self.a_rect_m * (xip + sum_xi))
    }

    /// Forward projection without the northing offset: `((x, y), (γ, k))` for latitude `phi`
    /// and longitude `lam` from the central meridian (radians, |lam| < π/2).
    fn forward_raw(&self, phi: f64, lam: f64) -> ((f64, f64), (f64, f64)) {
        let (sin_lam, cos_lam) = lam.sin_cos();
        let (xip, etap, gamma1, k1) = if (phi.abs() - std::f64::consts::FRAC_PI_2).abs() < 1e-15 {
            // At a pole: ξ' = ±π/2, η' = 0; the convergence is λ and the scale ratio is finite.
            let pole_k = (self.e2m).sqrt() * ((1.0 + self.e) / (1.0 - self.e)).powf(self.e / 2.0);
            (std::f64::consts::FRAC_PI_2.copysign(phi), 0.0, if phi > 0.0 { lam } else { -lam }, pole_k)
        } else {
            let tau = phi.tan();
            let taup = taup_from_tau(tau, self.e);
            let xip = taup.atan2(cos_lam);
            let etap = (sin_lam / taup.hypot(cos_lam)).asinh();
            let gamma1 = (sin_lam * taup).atan2(cos_lam * taup.hypot(1.0));
            let k1 = (self.e2m + self.e * self.e * phi.cos().powi(2)).sqrt() * tau.hypot(1.0) / taup.hypot(cos_lam);
            (xip, etap, gamma1, k1)
        };
        let (mut xi, mut eta) = (xip, etap);
        let (mut p, mut q) = (1.0, 0.0);
        for (j, a) in self.alpha.iter().enumerate() {
            let m = 2.0 * (j + 1) as f64;
            let (s, c) = (m * xip).sin_cos();
            let (sh, ch) = ((m * etap).sinh(), (m * etap).cosh());
            xi += a * s * ch;
            eta += a * c * sh;
            p += m * a * c * ch;
            q += m * a * s * sh;
        }
        let gamma = gamma1 + q.atan2(p);
        let k = k1 * self.a_rect_m / WGS84_A_M * p.hypot(q);
        ((self.a_rect_m * eta, self.a_rect_m * xi), (gamma, k))
    }

    /// Solves `taup = τ'(τ)` for `τ` by Newton's method (Karney 2011, eq. 19-21): the
    /// reference the latitude series of [`LocalFrame::to_latlon`] is tested against.
    #[cfg(test)]
    fn tau_from_taup(&self, taup: f64) -> f64 {
        let tol = f64::EPSILON.sqrt() / 10.0;
        let stol = tol * taup.abs().max(1.0);
        let mut tau = taup / self.e2m;
        for _ in 0..8 {
            let taupa = taup_from_tau(tau, self.e);
            let dtau = (taup - taupa) * (1.0 + self.e2m * tau * tau) / (self.e2m * norm(tau, 1.0) * norm(taupa, 1.0));
            tau += dtau;
            if dtau.abs() < stol {
                break;
            }
        }
        tau
    }
}

/// `sqrt(a² + b²)`: `hypot` (several times slower, for its overflow guards) only when `a` is
/// large; `b` is at most 1 here (a cosine or 1) and `a` a tangent of a latitude.
#[inline]
fn norm(a: f64, b: f64) -> f64 {
    if a.abs() < 1e150 {
        (a * a + b * b).sqrt()
    } else {
        a.hypot(b)
    }
}

/// `Σ_j c_j sin(2 j ζ)` for complex `ζ = ξ + iη` (the Krüger series), as `(re, im)`, by
/// Clenshaw's recurrence `b_j = c_j + 2 cos(2ζ) b_{j+1} − b_{j+2}`, sum `= b_1 sin(2ζ)`, from
/// `sin 2ξ, cos 2ξ, sinh 2η, cosh 2η` (the callers get them without further transcendental
/// calls).
#[inline]
fn clenshaw_sin(c: &[f64; 6], s2: f64, c2: f64, sh2: f64, ch2: f64) -> (f64, f64) {
    // 2 cos(2ζ) and sin(2ζ).
    let (ar, ai) = (2.0 * c2 * ch2, -2.0 * s2 * sh2);
    let (sr, si) = (s2 * ch2, c2 * sh2);
    let (mut b1r, mut b1i, mut b2r, mut b2i) = (0.0, 0.0, 0.0, 0.0);
    for &cj in c.iter().rev() {
        let (br, bi) = (cj + ar * b1r - ai * b1i - b2r, ar * b1i + ai * b1r - b2i);
        (b2r, b2i, b1r, b1i) = (b1r, b1i, br, bi);
    }
    (sr * b1r - si * b1i, sr * b1i + si * b1r)
}

/// `Σ_j c_j sin(2 j χ)` for real `χ`, by Clenshaw's recurrence, from `sin 2χ`, `cos 2χ`.
#[inline]
fn clenshaw_sin_real(c: &[f64; 6], s2: f64, c2: f64) -> f64 {
    let a = 2.0 * c2;
    let (mut b1, mut b2) = (0.0, 0.0);
    for &cj in c.iter().rev() {
        (b2, b1) = (b1, cj + a * b1 - b2);
    }
    b1 * s2
}

/// `σ = sinh(e·atanh(e·sin φ))` from `sin φ`, by the Taylor series of atanh and sinh: for
/// WGS84 (`e < 0.0819`, so `(e sin φ)² < 0.0067` and `σ² < 4.5e-5`) the terms kept leave a
/// relative error below 1e-18, so this equals the closed form to rounding (tested) at a
/// fraction of its cost.
#[inline]
fn sigma(sin_phi: f64, e: f64) -> f64 {
    debug_assert!(e < 0.1);
    let x = e * sin_phi;
    let x2 = x * x;
    let atanh = x
        * (1.0
            + x2 * (1.0 / 3.0
                + x2 * (1.0 / 5.0
                    + x2 * (1.0 / 7.0 + x2 * (1.0 / 9.0 + x2 * (1.0 / 11.0 + x2 * (1.0 / 13.0 + x2 * (1.0 / 15.0 + x2 / 17.0))))))));
    let y = e * atanh;
    let y2 = y * y;
    y * (1.0 + y2 * (1.0 / 6.0 + y2 * (1.0 / 120.0 + y2 / 5040.0)))
}

/// `(sin d, cos d)`; by Taylor polynomials for the small angles of the Krüger corrections
/// (|d| < 0.01: error below 1e-22), else by the library.
#[inline]
fn small_sin_cos(d: f64) -> (f64, f64) {
    if d.abs() < 0.01 {
        let d2 = d * d;
        let s = d * (1.0 - d2 / 6.0 * (1.0 - d2 / 20.0 * (1.0 - d2 / 42.0)));
        let c = 1.0 - d2 / 2.0 * (1.0 - d2 / 12.0 * (1.0 - d2 / 30.0 * (1.0 - d2 / 56.0)));
        (s, c)
    } else {
        d.sin_cos()
    }
}

/// `exp(d)`; by its Taylor polynomial for |d| < 0.01 (error below 1e-19), else by the library.
#[inline]
fn small_exp(d: f64) -> f64 {
    if d.abs() < 0.01 {
        1.0 + d
            * (1.0 + d / 2.0 * (1.0 + d / 3.0 * (1.0 + d / 4.0 * (1.0 + d / 5.0 * (1.0 + d / 6.0 * (1.0 + d / 7.0 * (1.0 + d / 8.0)))))))
    } else {
        d.exp()
    }
}

/// Tangent of the conformal latitude from the tangent of the geographic latitude.
fn taup_from_tau(tau: f64, e: f64) -> f64 {
    let tau1 = norm(tau, 1.0);
    let sig = sigma(tau / tau1, e);
    norm(sig, 1.0) * tau - sig * tau1
}

/// Rotates `v` counter-clockwise by the angle whose sine and cosine are `s`, `c`.
fn rotate(v: [f64; 2], s: f64, c: f64) -> [f64; 2] {
    [c * v[0] - s * v[1], s * v[0] + c * v[1]]
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ll(lat_deg: f64, lon_deg: f64) -> LatLon {
        LatLon { lat_deg, lon_deg }
    }

    #[test]
    fn clenshaw_summation_equals_the_term_by_term_series() {
        let f = LocalFrame::new(ll(44.8, -124.5)).unwrap();
        for i in 0..30 {
            for j in 0..30 {
                let p = ll(-80.0 + 5.5 * i as f64, -124.5 - 85.0 + 5.8 * j as f64);
                let lam = f.delta_lon_rad(p).unwrap();
                let direct = f.forward_raw(p.lat_deg.to_radians(), lam).0;
                let fast = f.forward_xy(p.lat_deg.to_radians(), lam);
                assert!((direct.0 - fast.0).abs() < 1e-8 && (direct.1 - fast.1).abs() < 1e-8, "{p:?}: {direct:?} {fast:?}");
            }
        }
    }

    #[test]
    fn the_fast_pieces_equal_their_closed_forms() {
        let e = LocalFrame::new(ll(0.0, 0.0)).unwrap().e;
        for k in 0..=2000 {
            let s = -1.0 + k as f64 / 1000.0;
            let closed = (e * (e * s).atanh()).sinh();
            assert!((sigma(s, e) - closed).abs() <= 1e-15 * closed.abs().max(1e-300), "σ({s}): {} vs {closed}", sigma(s, e));
            let d = 0.0101 * s;
            let (sd, cd) = small_sin_cos(d);
            assert!((sd - d.sin()).abs() < 2e-18 && (cd - d.cos()).abs() < 2e-16, "sin/cos {d}");
            assert!((small_exp(d) - d.exp()).abs() < 3e-16, "exp {d}");
        }
        // The forward map needs no pole case: every longitude goes to the meridian's end.
        let f = LocalFrame::new(ll(44.8, -124.5)).unwrap();
        let north = f.to_xy(ll(90.0, -124.5)).unwrap();
        for lon in [-200.0, -150.0, -124.5, -100.0, -40.0] {
            let (x, y) = f.to_xy(ll(90.0, lon)).unwrap();
            assert!(x.abs() < 1e-6 && (y - north.1).abs() < 1e-6, "{lon}: {x} {y}");
        }
        let pole = f.to_latlon(north.0, north.1).unwrap();
        assert!((pole.lat_deg - 90.0).abs() < 1e-12);
    }

    #[test]
    fn the_latitude_series_equals_newtons_solution() {
        let f = LocalFrame::new(ll(44.8, -124.5)).unwrap();
        let mut worst: f64 = 0.0;
        for k in 0..=4000 {
            let chi = (-90.0 + 180.0 * k as f64 / 4000.0).to_radians();
            let (s2, c2) = (2.0 * chi).sin_cos();
            let series = chi + clenshaw_sin_real(&f.chi_to_phi, s2, c2);
            let newton = f.tau_from_taup(chi.tan()).atan();
            worst = worst.max((series - newton).abs());
        }
        assert!(worst < 5e-16, "worst latitude difference {worst} rad");
    }

    #[test]
    fn origin_maps_to_zero_and_back() {
        for origin in [ll(44.8, -124.5), ll(0.0, 0.0), ll(-33.9, 151.2), ll(89.9, 10.0), ll(-70.0, 179.9)] {
            let f = LocalFrame::new(origin).unwrap();
            let (x, y) = f.to_xy(origin).unwrap();
            assert!(x.abs() < 1e-8 && y.abs() < 1e-8, "{origin:?} -> {x} {y}");
            let back = f.to_latlon(0.0, 0.0).unwrap();
            assert!((back.lat_deg - origin.lat_deg).abs() < 1e-12 && (back.lon_deg - wrap_lon_deg(origin.lon_deg)).abs() < 1e-12);
        }
    }

    #[test]
    fn round_trips_are_exact_to_1e_9_degrees() {
        let f = LocalFrame::new(ll(44.8, -124.5)).unwrap();
        let mut worst: f64 = 0.0;
        for i in 0..41 {
            for j in 0..41 {
                let p = ll(25.0 + i as f64, -144.5 + j as f64);
                let (x, y) = f.to_xy(p).unwrap();
                let q = f.to_latlon(x, y).unwrap();
                worst = worst.max((q.lat_deg - p.lat_deg).abs()).max((q.lon_deg - p.lon_deg).abs());
            }
        }
        assert!(worst < 1e-9, "worst round-trip error {worst} deg");
        // And the other way, plane -> geo -> plane, over a 2000 km square.
        let mut worst_m: f64 = 0.0;
        for i in -10..=10 {
            for j in -10..=10 {
                let (x, y) = (i as f64 * 1.0e5, j as f64 * 1.0e5);
                let p = f.to_latlon(x, y).unwrap();
                let (x2, y2) = f.to_xy(p).unwrap();
                worst_m = worst_m.max((x2 - x).abs()).max((y2 - y).abs());
            }
        }
        assert!(worst_m < 1e-6, "worst plane round trip {worst_m} m");
    }

    #[test]
    fn small_distances_match_the_ellipsoid() {
        // Near the origin the plane is true to scale: 1 arc-minute of latitude at 45°N is
        // M(45°)·dφ with the meridional radius M = a(1-e²)/(1-e² sin²φ)^{3/2}.
        let f = LocalFrame::new(ll(45.0, 10.0)).unwrap();
        let e2 = WGS84_F * (2.0 - WGS84_F);
        let phi = 45.0005f64.to_radians();
        let m = WGS84_A_M * (1.0 - e2) / (1.0 - e2 * phi.sin().powi(2)).powf(1.5);
        let (_, y) = f.to_xy(ll(45.0 + 1e-3, 10.0)).unwrap();
        assert!((y - m * 1e-3f64.to_radians()).abs() < 1e-6, "{y} vs {}", m * 1e-3f64.to_radians());
        let phi = 45f64.to_radians();
        let n_rad = WGS84_A_M / (1.0 - e2 * phi.sin().powi(2)).sqrt();
        let (x, _) = f.to_xy(ll(45.0, 10.0 + 1e-3)).unwrap();
        assert!((x - n_rad * phi.cos() * 1e-3f64.to_radians()).abs() < 1e-6, "{x}");
    }

    #[test]
    fn convergence_and_scale_are_the_derivatives_of_the_map() {
        let f = LocalFrame::new(ll(44.8, -124.5)).unwrap();
        let e2 = WGS84_F * (2.0 - WGS84_F);
        for p in [ll(46.0, -123.0), ll(43.5, -125.7), ll(44.8, -124.5), ll(60.0, -110.0), ll(-30.0, -130.0)] {
            let h = 1e-5;
            let (xn, yn) = f.to_xy(ll(p.lat_deg + h, p.lon_deg)).unwrap();
            let (xs, ys) = f.to_xy(ll(p.lat_deg - h, p.lon_deg)).unwrap();
            // True north in the plane points at angle γ counter-clockwise from +y.
            let gamma_fd = (-(xn - xs)).atan2(yn - ys);
            let gamma = f.convergence_rad(p).unwrap();
            assert!((gamma - gamma_fd).abs() < 1e-9, "{p:?}: γ {gamma} vs {gamma_fd}");
            let phi = p.lat_deg.to_radians();
            let m = WGS84_A_M * (1.0 - e2) / (1.0 - e2 * phi.sin().powi(2)).powf(1.5);
            let k_fd = (xn - xs).hypot(yn - ys) / (m * (2.0 * h).to_radians());
            let k = f.scale(p).unwrap();
            assert!((k - k_fd).abs() < 1e-8, "{p:?}: k {k} vs {k_fd}");
            // A true-east vector rotates by γ; the inverse undoes it.
            let v = f.east_north_to_plane(p, [0.3, -0.2]).unwrap();
            let w = f.plane_to_east_north(p, v).unwrap();
            assert!((w[0] - 0.3).abs() < 1e-15 && (w[1] + 0.2).abs() < 1e-15);
        }
        // No convergence on the reference meridian.
        assert!(f.convergence_rad(ll(40.0, -124.5)).unwrap().abs() < 1e-15);
    }

    #[test]
    fn far_or_invalid_points_are_refused() {
        let f = LocalFrame::new(ll(0.0, 0.0)).unwrap();
        assert!(f.to_xy(ll(0.0, 90.0)).is_none());
        assert!(f.to_xy(ll(0.0, -135.0)).is_none());
        assert!(f.to_xy(ll(91.0, 0.0)).is_none());
        assert!(f.to_xy(ll(f64::NAN, 0.0)).is_none());
        assert!(f.to_latlon(f64::INFINITY, 0.0).is_none());
        assert!(LocalFrame::new(ll(95.0, 0.0)).is_err());
        // Longitudes are taken modulo 360.
        let a = f.to_xy(ll(10.0, 20.0)).unwrap();
        let b = f.to_xy(ll(10.0, 380.0)).unwrap();
        assert!((a.0 - b.0).abs() < 1e-9 && (a.1 - b.1).abs() < 1e-9);
    }

    #[test]
    fn boxes_validate_and_contain() {
        let b = LatLonBox { south_deg: 40.0, north_deg: 45.0, west_deg: 170.0, east_deg: 190.0 };
        b.validate().unwrap();
        assert!(b.contains(ll(42.0, -175.0)));
        assert!(b.contains(ll(42.0, 175.0)));
        assert!(!b.contains(ll(42.0, 160.0)));
        assert!(!b.contains(ll(46.0, 175.0)));
        assert!(LatLonBox { south_deg: 45.0, north_deg: 40.0, west_deg: 0.0, east_deg: 1.0 }.validate().is_err());
        assert!(LatLonBox { south_deg: 40.0, north_deg: 45.0, west_deg: f64::NAN, east_deg: 1.0 }.validate().is_err());
        assert_eq!(b.boundary(3).len(), 12);
    }
}
