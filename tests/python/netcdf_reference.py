#!/usr/bin/env python3
"""Independent reference for ocean-nav's NetCDF loaders (xarray/netCDF4, numpy, scipy, pyproj).

It reads the raw file with xarray (CF decoding of fill values, packing and times), applies the
documented rules of the Rust loaders (src/fields/netcdf/) with its own code, and interpolates
with scipy:

- ROMS: u/v faces averaged to rho-points (faces masked as land are walls with zero flow; a
  fill value on a face the mask calls water makes the rho-point land), the outer ring of
  rho-points kept as geometry without data, rotation by `angle` to east/north;
- CF: NaN/fill is land, the level nearest the surface;
- depths (ROMS s-coordinates, request key "vertical"): z of the rho levels from Vtransform 1 or
  2 (numpy, broadcast over the grid), Cs_r from the file or Vstretching 1 to 5 (written from
  the ROMS wiki's "Vertical S-coordinate" formulas), s_rho from the file or the standard one
  (Vstretching 5: Souza et al.'s quadratic); each profile sampled with np.interp or averaged
  over the band with the trapezoid rule on its breakpoints; a rho-point is land where a face
  lacks data (or, without mask_rho, all four are walls) at one of the levels its value uses:
  the levels inside the band (or at the depth) and the nearest one at or beyond each end;
- a point is water only if it is water at every kept step;
- projection: PROJ's transverse Mercator on WGS84 about the reference point (pyproj), and the
  east/north current rotated at each node by the meridian convergence, which is measured here
  by differentiating PROJ's own forward map;
- curvilinear cells are inverted in closed form (a quadratic), not by Newton's method as in Rust;
- coasts (src/fields/netcdf/coast.rs): a node takes the class of its nearest source corner; a
  cell whose nodes disagree is split into `subdivision`^2 sub-cells classed by the corner
  nearest their centres; nodes of cells with water interpolate the water corners only
  (renormalised weights) or, without any, average their neighbouring nodes that have some;
- the final field is sampled with scipy's RegularGridInterpolator (linear in t, y, x), its
  medium looked up in the sub-cell mask.

The grid to lay (origin, cell, size) and the reference point are inputs: they are what the Rust
field reports. Usage:

    netcdf_reference.py request.json answer.json     # JSON in, JSON out (tests)
    netcdf_reference.py --write-projected out.nc MAPPING   # a synthetic projected product
    netcdf_reference.py --write-roms3d out.nc VTRANSFORM [no-cs-r] [no-s-rho] [vs3|vs5] [holes]
                                                      # a synthetic 3-D ROMS file
    netcdf_reference.py --bench request.json          # timing run (benchmark), see bench()
"""

import json
import sys
import time

import numpy as np
import pyproj
import xarray as xr
from scipy.interpolate import RegularGridInterpolator
from scipy.spatial import cKDTree

WATER, LAND, NODATA = 0, 1, 2
M_WATER, M_LAND, M_OUTSIDE_DOMAIN, M_OUTSIDE_TIME = 0, 1, 2, 3


def tmerc(lat0, lon0):
    return pyproj.Proj(proj="tmerc", lat_0=lat0, lon_0=lon0, k=1.0, x_0=0.0, y_0=0.0, ellps="WGS84")


def unix_seconds(values):
    """datetime64 or cftime values -> Unix seconds (float)."""
    values = np.asarray(values)
    if np.issubdtype(values.dtype, np.datetime64):
        return (values - np.datetime64("1970-01-01T00:00:00")) / np.timedelta64(1, "ns") / 1e9
    import cftime

    return np.array([cftime.date2num(v, "seconds since 1970-01-01", calendar=v.calendar) for v in values.ravel()])


def select_steps(times, window):
    if window is None:
        return 0, len(times) - 1
    a, b = window
    k0 = max(int(np.searchsorted(times, a, side="right")) - 1, 0)
    k1 = min(int(np.searchsorted(times, b, side="left")), len(times) - 1)
    return k0, max(k0, k1)


def in_box(lat, lon, area):
    if area is None:
        return np.ones(np.shape(lat), bool)
    west, east = area["west_deg"], area["east_deg"]
    lonw = west + np.mod(np.asarray(lon) - west, 360.0)
    return (lat >= area["south_deg"]) & (lat <= area["north_deg"]) & (lonw <= east)


# --------------------------------------------------------------------------- sources


def roms_source(path, area, window, vertical=None):
    ds = xr.open_dataset(path)
    u_name = "u" if vertical else ("u_sur" if "u_sur" in ds else "u")
    v_name = "v" if vertical else ("v_sur" if "v_sur" in ds else "v")
    u = ds[u_name]
    v = ds[v_name]
    tdim = u.dims[0]
    times = unix_seconds(ds[tdim].values)
    k0, k1 = select_steps(times, window)
    if u.ndim == 4 and not vertical:  # surface = last s_rho
        u = u.isel({u.dims[1]: -1})
        v = v.isel({v.dims[1]: -1})
    # With a depth choice u, v keep their levels: (time, s_rho, eta, xi).
    u = u.isel({tdim: slice(k0, k1 + 1)}).values
    v = v.isel({tdim: slice(k0, k1 + 1)}).values
    lon = ds["lon_rho"].values
    lat = ds["lat_rho"].values
    mp, lp = lon.shape
    mask_rho = ds["mask_rho"].values if "mask_rho" in ds else None
    mask_u = ds["mask_u"].values if "mask_u" in ds else None
    mask_v = ds["mask_v"].values if "mask_v" in ds else None
    angle = ds["angle"].values

    jj, ii = np.meshgrid(np.arange(1, mp - 1), np.arange(1, lp - 1), indexing="ij")
    j0, j1, i0, i1 = 1, mp - 2, 1, lp - 2
    if area is not None:
        inside = in_box(lat[jj, ii], lon[jj, ii], area)
        js, is_ = jj[inside], ii[inside]
        j0, j1 = max(js.min() - 1, 1), min(js.max() + 1, mp - 2)
        i0, i1 = max(is_.min() - 1, 1), min(is_.max() + 1, lp - 2)
    J, I = np.meshgrid(np.arange(j0, j1 + 1), np.arange(i0, i1 + 1), indexing="ij")
    GJ, GI = np.meshgrid(np.arange(j0 - 1, j1 + 2), np.arange(i0 - 1, i1 + 2), indexing="ij")

    def faces(values, mask, jsel, isel):
        val = values[..., jsel, isel]
        if mask is None:
            wall = np.isnan(val)
            missing = np.zeros_like(wall)
        else:
            m = mask[jsel, isel]
            wall = np.broadcast_to(m == 0, val.shape)
            missing = ~wall & np.isnan(val)
        return np.where(wall | missing, 0.0, val), wall, missing

    uw, ww, mw = faces(u, mask_u, J, I - 1)
    ue, we, me = faces(u, mask_u, J, I)
    vs, ws, ms = faces(v, mask_v, J - 1, I)
    vn, wn, mn = faces(v, mask_v, J, I)
    # Faces without data, and (without mask_rho) points walled in: per step (and level).
    bad = mw | me | ms | mn
    if mask_rho is None:
        bad = bad | (ww & we & ws & wn)
    water = mask_rho[J, I] != 0 if mask_rho is not None else np.ones(J.shape, bool)
    if not vertical:
        water = water & ~bad.any(axis=0)
    ubar = 0.5 * (uw + ue)
    vbar = 0.5 * (vs + vn)
    a = angle[J, I]
    east = ubar * np.cos(a) - vbar * np.sin(a)
    north = ubar * np.sin(a) + vbar * np.cos(a)
    if vertical:
        # Levels -> one value per rho-point and step, from the s-coordinate's depths.
        h = ds["h"].values[J, I]
        zeta = ds["zeta"].isel({ds["zeta"].dims[0]: slice(k0, k1 + 1)}).values[:, J, I] if "zeta" in ds else np.zeros((len(u),) + h.shape)
        east, north, ok = depth_reduce(s_coordinate(ds, u.shape[1]), h, zeta, east, north, vertical, bad)
        water &= ok
    east = np.where(water, east, 0.0)
    north = np.where(water, north, 0.0)
    # The ring around the selection: geometry, no data.
    pad = lambda x, v: np.pad(x, [(0, 0)] * (x.ndim - 2) + [(1, 1), (1, 1)], constant_values=v)
    cls = pad(np.where(water, WATER, LAND), NODATA)
    return dict(
        kind="curvilinear", lat=lat[GJ, GI], lon=lon[GJ, GI], cls=cls, east=pad(east, 0.0), north=pad(north, 0.0), times=times[k0 : k1 + 1]
    )


def souza_s_rho(n):
    """Vstretching 5's s at the rho levels k = 1..N (at k - 1/2): the ROMS wiki's quadratic
    (Souza et al. 2015), -1 at the bottom interface, 0 at the surface."""
    k = np.arange(1, n + 1) - 0.5
    return -(k**2 - 2 * k * n + k + n**2 - n) / (n**2 - n) - 0.01 * (k**2 - k * n) / (1 - n)


def stretching(vstretching, theta_s, theta_b, s):
    """ROMS's stretching curves C(s) (set_scoord.F, the ROMS wiki): Vstretching 1, 2 (Aweight =
    Bweight = 1), 3 (Geyer: theta_s, theta_b the exponents, Hscale 3), 4, 5 (4's curve on
    Souza's s)."""
    s = np.asarray(s, float)
    if vstretching == 3:
        hscale = 3.0
        c_sur = -np.log(np.cosh(hscale * np.abs(s) ** theta_s)) / np.log(np.cosh(hscale))
        c_bot = np.log(np.cosh(hscale * (s + 1) ** theta_b)) / np.log(np.cosh(hscale)) - 1
        weight = 0.5 * (1 - np.tanh(hscale * (s + 0.5)))
        return weight * c_bot + (1 - weight) * c_sur
    c_sur = (1 - np.cosh(theta_s * s)) / (np.cosh(theta_s) - 1) if theta_s > 0 else -(s**2)
    if vstretching == 1:
        if theta_s == 0:
            return s
        return (1 - theta_b) * np.sinh(theta_s * s) / np.sinh(theta_s) + theta_b * (
            0.5 * np.tanh(theta_s * (s + 0.5)) / np.tanh(0.5 * theta_s) - 0.5
        )
    if vstretching == 2:
        if theta_b <= 0:
            return c_sur
        c_bot = np.sinh(theta_b * (s + 1)) / np.sinh(theta_b) - 1
        weight = (s + 1) * (1 + (1 - (s + 1)))
        return weight * c_sur + (1 - weight) * c_bot
    if vstretching in (4, 5):
        return (np.exp(theta_b * c_sur) - 1) / (1 - np.exp(-theta_b)) if theta_b > 0 else c_sur
    raise ValueError(f"Vstretching {vstretching}")


def s_coordinate(ds, n):
    """(Vtransform, hc, s_rho, Cs_r) of a ROMS file: variables, else computed (s_rho standard,
    Cs_r from Vstretching/theta_s/theta_b)."""
    scalar = lambda name: float(ds[name].values) if name in ds else None
    if "s_rho" in ds:
        s_rho = ds["s_rho"].values.astype(float)
    elif scalar("Vstretching") == 5:
        s_rho = souza_s_rho(n)
    else:
        s_rho = (np.arange(n) - n + 0.5) / n
    if "Cs_r" in ds:
        cs_r = ds["Cs_r"].values.astype(float)
    else:
        cs_r = stretching(scalar("Vstretching"), scalar("theta_s"), scalar("theta_b"), s_rho)
    return int(scalar("Vtransform")), scalar("hc"), s_rho, cs_r


def roms_z(vtransform, hc, s_rho, cs_r, h, zeta):
    """Heights z (m, up) of the rho levels: shape (N,) + broadcast(h, zeta).shape (ROMS
    Vtransform 1: Song and Haidvogel; 2: Shchepetkin)."""
    shape = (-1,) + (1,) * np.ndim(zeta)
    s, c = np.reshape(s_rho, shape), np.reshape(cs_r, shape)
    if vtransform == 1:
        z0 = hc * s + (h - hc) * c
        return z0 + zeta * (1 + z0 / h)
    z0 = (hc * s + h * c) / (hc + h)
    return zeta + (zeta + h) * z0


def depth_interval(column, vertical):
    """The depths (a, b) a point's value covers (a == b: at a depth), None where it is land:
    the band clipped at the seabed, or the whole column when the coverage allows it."""
    if not column > 0:
        return None
    if "depth_m" in vertical:
        d = vertical["depth_m"]
        return (d, d) if d <= column else None
    top, bottom = vertical["top_m"], vertical["bottom_m"]
    if top < column:
        return top, min(bottom, column)
    if vertical.get("coverage") == "water_column":
        return 0.0, column
    return None


def used_levels(depths, a, b):
    """Which levels (depths increasing) a value over [a, b] is computed from: those strictly
    inside, and the nearest level at or beyond each end (the first or last level if none)."""
    used = (depths > a) & (depths < b)
    at_or_above = np.nonzero(depths <= a)[0]
    at_or_below = np.nonzero(depths >= b)[0]
    used[at_or_above[-1] if len(at_or_above) else 0] = True
    used[at_or_below[0] if len(at_or_below) else len(depths) - 1] = True
    return used


def profile_value(depths, values, a, b):
    """One profile (depths increasing) at a depth (a == b) or averaged over [a, b]: np.interp
    (held constant beyond the first and last level) sampled or integrated by the trapezoid rule
    over the band's breakpoints (exact for the piecewise-linear profile)."""
    if a == b:
        return float(np.interp(a, depths, values))
    knots = np.concatenate([[a], depths[(depths > a) & (depths < b)], [b]])
    return float(np.trapezoid(np.interp(knots, depths, values), knots) / (b - a))


def depth_reduce(coord, h, zeta, east, north, vertical, bad):
    """east/north (t, N, J, I) on s-levels -> (t, J, I) at the depth choice, and where every
    step has a value: a point is land at a step where its column does not hold the choice or
    `bad` (t, N, J, I: faces without data) holds at one of the levels its value uses."""
    vt, hc, s_rho, cs_r = coord
    nt, n = east.shape[:2]
    out_e = np.zeros((nt,) + h.shape)
    out_n = np.zeros((nt,) + h.shape)
    ok = np.ones(h.shape, bool)
    for k in range(nt):
        z = roms_z(vt, hc, s_rho, cs_r, h, zeta[k])  # (N, J, I)
        for j, i in np.ndindex(h.shape):
            if not ok[j, i] or not np.isfinite(zeta[k, j, i]) or not h[j, i] > 0:
                ok[j, i] = False
                continue
            depths = (zeta[k, j, i] - z[:, j, i])[::-1]
            span = depth_interval(h[j, i] + zeta[k, j, i], vertical)
            if span is None or bad[k, ::-1, j, i][used_levels(depths, *span)].any():
                ok[j, i] = False
                continue
            out_e[k, j, i] = profile_value(depths, east[k, ::-1, j, i], *span)
            out_n[k, j, i] = profile_value(depths, north[k, ::-1, j, i], *span)
    return out_e, out_n, ok


def write_roms3d(path, vtransform, with_cs_r=True, vstretching=4, with_s_rho=True, holes=False):
    """A synthetic 3-D ROMS history file: 14 x 16 rho-points 2 km apart, turned 25°, off
    Oregon; land in the three western columns and an island; h from 15 m at the coast to 300 m
    offshore; a free surface varying in space and time; 12 s-levels of Vstretching 4
    (theta_s 5, theta_b 0.4; or 3: exponents 0.65 and 1; or 5: theta_s 6, theta_b 2 on
    Souza's s), hc 10 m; u and v decaying with depth (functions of each face's own z), three
    hourly steps; land faces hold the fill value. `holes`: water faces without data, u at
    (eta 5, xi 12) on the three deepest levels at the second step and v at (eta 9, xi 13) on the
    top level at the third."""
    nj, ni, n, nt = 14, 16, 12, 3
    rot = np.radians(25.0)
    proj = tmerc(44.5, -124.5)
    jj, ii = np.meshgrid(np.arange(nj), np.arange(ni), indexing="ij")
    a, b = (ii - (ni - 1) / 2) * 2000.0, (jj - (nj - 1) / 2) * 2000.0
    lon, lat = proj(np.cos(rot) * a - np.sin(rot) * b, np.sin(rot) * a + np.cos(rot) * b, inverse=True)
    mask = np.ones((nj, ni))
    mask[:, :3] = 0
    mask[6:8, 9:11] = 0
    h = 15.0 + 285.0 * np.clip((ii - 3) / 12.0, 0, 1) ** 1.5 + 3.0 * jj
    h = np.where(mask == 1, h, 10.0)
    t = np.arange(nt)
    zeta = 0.3 * np.sin(0.4 * ii[None] + t[:, None, None]) + 0.1 * jj[None] / nj
    theta_s, theta_b = {3: (0.65, 1.0), 4: (5.0, 0.4), 5: (6.0, 2.0)}[vstretching]
    s_rho = souza_s_rho(n) if vstretching == 5 else (np.arange(n) - n + 0.5) / n
    cs_r = stretching(vstretching, theta_s, theta_b, s_rho)
    hc = 10.0

    def face(avg, m):
        hf, zf = avg(h), avg(zeta)
        z = np.moveaxis(roms_z(vtransform, hc, s_rho, cs_r, hf[None], zf), 0, 1)  # (t, N, ., .)
        return z, np.broadcast_to(m, z.shape)

    zu, mu = face(lambda x: 0.5 * (x[..., :, :-1] + x[..., :, 1:]), mask[:, :-1] * mask[:, 1:])
    zv, mv = face(lambda x: 0.5 * (x[..., :-1, :] + x[..., 1:, :]), mask[:-1, :] * mask[1:, :])
    tt = t[:, None, None, None]
    u = 0.05 + 0.4 * np.exp(zu / 60.0) * np.cos(0.3 * jj[None, None, :, :-1]) + 0.02 * tt
    v = -0.03 + 0.25 * np.exp(zv / 90.0) * np.sin(0.2 * ii[None, None, :-1, :]) - 0.01 * tt
    u = np.where(mu == 1, u, np.nan)
    v = np.where(mv == 1, v, np.nan)
    if holes:
        u[1, :3, 5, 12] = np.nan
        v[2, n - 1, 9, 13] = np.nan
    zeta = np.where(mask[None] == 1, zeta, np.nan)
    rho, uu, vv = ("eta_rho", "xi_rho"), ("eta_u", "xi_u"), ("eta_v", "xi_v")
    data = {
        "lon_rho": (rho, lon),
        "lat_rho": (rho, lat),
        "angle": (rho, np.full((nj, ni), rot)),
        "mask_rho": (rho, mask),
        "mask_u": (uu, mask[:, :-1] * mask[:, 1:]),
        "mask_v": (vv, mask[:-1, :] * mask[1:, :]),
        "h": (rho, h),
        "zeta": (("ocean_time",) + rho, zeta),
        "u": (("ocean_time", "s_rho") + uu, u),
        "v": (("ocean_time", "s_rho") + vv, v),
        "Vtransform": ((), np.int32(vtransform)),
        "Vstretching": ((), np.int32(vstretching)),
        "theta_s": ((), theta_s),
        "theta_b": ((), theta_b),
        "hc": ((), hc),
    }
    if with_cs_r:
        data["Cs_r"] = (("s_rho",), cs_r)
    coords = {"ocean_time": ("ocean_time", t * 3600.0, dict(units="seconds since 2020-01-01 00:00:00", calendar="gregorian"))}
    if with_s_rho:
        coords["s_rho"] = ("s_rho", s_rho)
    ds = xr.Dataset(data, coords=coords)
    fill = {"_FillValue": 1e37}
    ds.to_netcdf(path, encoding={"u": fill, "v": fill, "zeta": fill, "ocean_time": {"dtype": "f8"}})


def cf_source(path, area, window):
    ds = xr.open_dataset(path)
    names = [n for n in ds.data_vars if ds[n].attrs.get("standard_name") == "eastward_sea_water_velocity"]
    u_name = names[0] if names else ("uo" if "uo" in ds else "water_u")
    names = [n for n in ds.data_vars if ds[n].attrs.get("standard_name") == "northward_sea_water_velocity"]
    v_name = names[0] if names else ("vo" if "vo" in ds else "water_v")
    u = ds[u_name]
    v = ds[v_name]
    lat_dim = [d for d in u.dims if d in ("latitude", "lat")][0]
    lon_dim = [d for d in u.dims if d in ("longitude", "lon")][0]
    time_dim = [d for d in u.dims if d == "time"][0]
    for zdim in [d for d in u.dims if d in ("depth", "lev", "z")]:
        k = int(np.argmin(np.abs(ds[zdim].values)))
        u = u.isel({zdim: k})
        v = v.isel({zdim: k})
    times = unix_seconds(ds[time_dim].values)
    k0, k1 = select_steps(times, window)
    u = u.isel({time_dim: slice(k0, k1 + 1)}).transpose(time_dim, lat_dim, lon_dim)
    v = v.isel({time_dim: slice(k0, k1 + 1)}).transpose(time_dim, lat_dim, lon_dim)
    lat = ds[lat_dim].values.astype(float)
    lon = ds[lon_dim].values.astype(float)

    def widen(mask, n):
        idx = np.nonzero(mask)[0]
        return slice(max(idx[0] - 1, 0), min(idx[-1] + 2, n))

    if area is not None:
        ls = widen((lat >= area["south_deg"]) & (lat <= area["north_deg"]), len(lat))
        os_ = widen(in_box(np.full_like(lon, area["south_deg"]), lon, area), len(lon))
    else:
        ls, os_ = slice(None), slice(None)
    uu = u.values[:, ls, os_].astype(float)
    vv = v.values[:, ls, os_].astype(float)
    water = np.isfinite(uu).all(axis=0) & np.isfinite(vv).all(axis=0)
    return dict(
        kind="regular",
        lat1=lat[ls],
        lon1=lon[os_],
        cls=np.where(water, WATER, LAND),
        east=np.where(water, uu, 0.0),
        north=np.where(water, vv, 0.0),
        times=times[k0 : k1 + 1],
    )


def x_axis_angle(crs, lon, lat):
    """Angle (radians, counter-clockwise from east) of the projection's +x axis at each point,
    from the Jacobian of PROJ's forward map (east/north steps scaled by the WGS84 radii)."""
    fwd = pyproj.Transformer.from_crs(crs.geodetic_crs, crs, always_xy=True)
    lon, lat = np.asarray(lon, float), np.asarray(lat, float)
    d = 1e-5
    phi = np.radians(lat)
    a, f = 6378137.0, 1 / 298.257223563
    e2 = f * (2 - f)
    w = np.sqrt(1 - e2 * np.sin(phi) ** 2)
    m_rad, n_rad = a * (1 - e2) / w**3, a / w
    xe1, ye1 = fwd.transform(lon + d, lat)
    xe0, ye0 = fwd.transform(lon - d, lat)
    xn1, yn1 = fwd.transform(lon, lat + d)
    xn0, yn0 = fwd.transform(lon, lat - d)
    de = 2 * np.radians(d) * n_rad * np.cos(phi)
    dn = 2 * np.radians(d) * m_rad
    j00, j01 = (np.asarray(xe1) - xe0) / de, (np.asarray(xn1) - xn0) / dn
    j10, j11 = (np.asarray(ye1) - ye0) / de, (np.asarray(yn1) - yn0) / dn
    # The east/north step that the map sends along +x: J^-1 (1, 0) = (j11, -j10) / det.
    sign = np.sign(j00 * j11 - j01 * j10)
    return np.arctan2(-j10 * sign, j11 * sign)


def projected_source(path, area, window):
    """A projected CF product: x/y (or east/north) velocities on 2-D latitude/longitude; x/y
    turned to east/north by PROJ's own map (pyproj.CRS.from_cf of the grid mapping)."""
    ds = xr.open_dataset(path)
    u, v = ds["u"], ds["v"]
    tdim = u.dims[0]
    times = unix_seconds(ds[tdim].values)
    k0, k1 = select_steps(times, window)
    uu = u.isel({tdim: slice(k0, k1 + 1)}).values.astype(float)
    vv = v.isel({tdim: slice(k0, k1 + 1)}).values.astype(float)
    lat = ds["latitude"].values.astype(float)
    lon = ds["longitude"].values.astype(float)
    if u.attrs.get("standard_name") == "x_sea_water_velocity":
        alpha = x_axis_angle(pyproj.CRS.from_cf(ds[u.attrs["grid_mapping"]].attrs), lon, lat)
    else:
        alpha = np.zeros_like(lat)
    water = np.isfinite(uu).all(axis=0) & np.isfinite(vv).all(axis=0)
    c, s = np.cos(alpha), np.sin(alpha)
    east = np.where(water, c * uu - s * vv, 0.0)
    north = np.where(water, s * uu + c * vv, 0.0)
    return dict(kind="curvilinear", lat=lat, lon=lon, cls=np.where(water, WATER, LAND), east=east, north=north, times=times[k0 : k1 + 1])


PROJECTED = {
    # name: (grid mapping attributes, centre lon/lat, spacing in projected units, x descending, y descending)
    "polar_stereographic": (
        dict(grid_mapping_name="polar_stereographic", straight_vertical_longitude_from_pole=70.0, latitude_of_projection_origin=90.0,
             standard_parallel=60.0, false_easting=0.0, false_northing=0.0, semi_major_axis=6378137.0, inverse_flattening=298.257223563),
        (15.0, 72.0), 4000.0, False, True),
    "lambert_conformal_conic": (
        dict(grid_mapping_name="lambert_conformal_conic", standard_parallel=[30.0, 60.0], longitude_of_central_meridian=-30.0,
             latitude_of_projection_origin=45.0, false_easting=0.0, false_northing=0.0, semi_major_axis=6378137.0,
             inverse_flattening=298.257223563),
        (-12.0, 52.0), 3000.0, False, False),
    "transverse_mercator": (
        dict(grid_mapping_name="transverse_mercator", scale_factor_at_central_meridian=0.9996, longitude_of_central_meridian=9.0,
             latitude_of_projection_origin=0.0, false_easting=500000.0, false_northing=0.0, semi_major_axis=6378137.0,
             inverse_flattening=298.257223563),
        (13.5, 60.0), 2500.0, True, False),
    "rotated_latitude_longitude": (
        dict(grid_mapping_name="rotated_latitude_longitude", grid_north_pole_latitude=40.0, grid_north_pole_longitude=-170.0),
        (8.0, 55.0), 0.03, False, False),
    "lambert_azimuthal_equal_area": (
        dict(grid_mapping_name="lambert_azimuthal_equal_area", longitude_of_projection_origin=10.0, latitude_of_projection_origin=52.0,
             false_easting=0.0, false_northing=0.0, semi_major_axis=6378137.0, inverse_flattening=298.257223563),
        (5.0, 55.0), 3000.0, False, False),
}


def write_projected(path, mapping):
    """A synthetic projected product: 28 x 22 points of grid `mapping` (PROJECTED), x/y
    velocities along the grid axes of a known smooth east/north current, two hourly steps, a
    block of NaN land."""
    attrs, (lon_c, lat_c), h, x_desc, y_desc = PROJECTED[mapping]
    crs = pyproj.CRS.from_cf(attrs)
    fwd = pyproj.Transformer.from_crs(crs.geodetic_crs, crs, always_xy=True)
    x0, y0 = fwd.transform(lon_c, lat_c)
    nx, ny = 28, 22
    x = x0 + h * (np.arange(nx) - nx / 2)
    y = y0 + h * (np.arange(ny) - ny / 2)
    x, y = (x[::-1] if x_desc else x), (y[::-1] if y_desc else y)
    X, Y = np.meshgrid(x, y)
    lon, lat = fwd.transform(X, Y, direction="INVERSE")
    alpha = x_axis_angle(crs, lon, lat)
    east = 0.3 * np.cos(np.radians(lat - lat_c) * 20) + 0.05
    north = 0.15 + 0.1 * np.sin(np.radians(lon - lon_c) * 15)
    c, s = np.cos(alpha), np.sin(alpha)
    vx, vy = c * east + s * north, -s * east + c * north
    u = np.stack([vx, 1.1 * vx]).astype("f4")
    v = np.stack([vy, 1.1 * vy]).astype("f4")
    u[:, 8:11, 12:15] = np.nan
    v[:, 8:11, 12:15] = np.nan
    rotated = mapping == "rotated_latitude_longitude"
    xd, yd = ("rlon", "rlat") if rotated else ("x", "y")
    xunits = "degrees" if rotated else "m"
    ds = xr.Dataset(
        {
            "u": (("time", yd, xd), u, dict(standard_name="x_sea_water_velocity", units="m s-1", grid_mapping="crs", coordinates="latitude longitude")),
            "v": (("time", yd, xd), v, dict(standard_name="y_sea_water_velocity", units="m s-1", grid_mapping="crs", coordinates="latitude longitude")),
            "latitude": ((yd, xd), lat, dict(standard_name="latitude", units="degrees_north")),
            "longitude": ((yd, xd), lon, dict(standard_name="longitude", units="degrees_east")),
            "crs": ((), np.int32(0), attrs),
        },
        coords={
            "time": ("time", [0.0, 1.0], dict(units="hours since 2024-01-01 00:00:00", calendar="standard", standard_name="time")),
            xd: (xd, x, dict(units=xunits, standard_name="grid_longitude" if rotated else "projection_x_coordinate")),
            yd: (yd, y, dict(units=xunits, standard_name="grid_latitude" if rotated else "projection_y_coordinate")),
        },
    )
    ds.to_netcdf(path, encoding={"time": {"dtype": "f8"}, "u": {"_FillValue": np.float32(np.nan)}, "v": {"_FillValue": np.float32(np.nan)}})


# --------------------------------------------------------------------------- regridding


def cross(a, b):
    return a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]


def inverse_bilinear(p, a, b, c, d):
    """Closed-form inverse of P = a + s e + t f + s t g (per row); NaN where no solution in [0,1]^2."""
    e, f, g, h = b - a, d - a, a - b + c - d, p - a
    k2 = cross(g, f)
    k1 = cross(e, f) + cross(h, g)
    k0 = cross(h, e)
    scale = np.maximum(np.hypot(*e.T), np.hypot(*f.T)) ** 2
    lin = np.abs(k2) < 1e-12 * scale
    with np.errstate(divide="ignore", invalid="ignore"):
        disc = np.sqrt(np.maximum(k1 * k1 - 4 * k0 * k2, 0.0))
        roots = [np.where(lin, -k0 / k1, (-k1 - disc) / (2 * k2)), np.where(lin, -k0 / k1, (-k1 + disc) / (2 * k2))]
        best_s = np.full(len(p), np.nan)
        best_t = np.full(len(p), np.nan)
        for t in roots:
            q = e + g * t[:, None]
            s = np.einsum("ij,ij->i", h - f * t[:, None], q) / np.einsum("ij,ij->i", q, q)
            tol = 1e-9
            ok = (s >= -tol) & (s <= 1 + tol) & (t >= -tol) & (t <= 1 + tol) & np.isnan(best_s)
            best_s = np.where(ok, np.clip(s, 0, 1), best_s)
            best_t = np.where(ok, np.clip(t, 0, 1), best_t)
    return best_s, best_t


def node_stencils_curvilinear(xs, ys, X, Y):
    """For each node (X, Y): indices (4 corner flat indices) and weights, or -1 where outside."""
    nj, ni = xs.shape
    qj, qi = np.meshgrid(np.arange(nj - 1), np.arange(ni - 1), indexing="ij")
    qj, qi = qj.ravel(), qi.ravel()
    corners = np.stack([qj * ni + qi, qj * ni + qi + 1, (qj + 1) * ni + qi, (qj + 1) * ni + qi + 1], axis=1)  # A B D C
    P = np.stack([xs.ravel(), ys.ravel()], axis=1)
    centres = P[corners].mean(axis=1)
    nodes = np.stack([X.ravel(), Y.ravel()], axis=1)
    idx = np.full((len(nodes), 4), -1)
    w = np.zeros((len(nodes), 4))
    todo = np.ones(len(nodes), bool)
    _, cand = cKDTree(centres).query(nodes, k=min(12, len(centres)))
    for c in range(cand.shape[1]):
        q = cand[:, c]
        A, B, D, C = (P[corners[q, k]] for k in range(4))
        s, t = inverse_bilinear(nodes, A, B, C, D)
        ok = todo & np.isfinite(s)
        idx[ok] = corners[q[ok]]
        w[ok] = np.stack([(1 - s) * (1 - t), s * (1 - t), (1 - s) * t, s * t], axis=1)[ok]
        todo &= ~ok
    return idx, w


def convergence_rad(proj, lon, lat):
    """Angle (CCW) from the plane's +y axis to true north, by central differences of PROJ's map."""
    h = 1e-6
    xn, yn = proj(lon, lat + h)
    xs, ys = proj(lon, lat - h)
    return np.arctan2(-(np.asarray(xn) - xs), np.asarray(yn) - ys)


def bracket(v, x):
    """Index k and fraction f with x = (1-f) v[k] + f v[k+1] for monotonic v; `ok` where inside."""
    v = np.asarray(v, float)
    if v[-1] < v[0]:
        v, x = -v, -np.asarray(x)
    k = np.clip(np.searchsorted(v, x, side="right") - 1, 0, len(v) - 2)
    ok = (x >= v[0]) & (x <= v[-1])
    with np.errstate(invalid="ignore"):
        f = np.clip((x - v[k]) / (v[k + 1] - v[k]), 0.0, 1.0)
    return k, np.where(ok, f, 0.0), ok


def stencils(src, proj, px, py):
    """Source corners (flat indices, order 00 10 01 11), bilinear weights, inside flag, for plane points."""
    px, py = np.ravel(px), np.ravel(py)
    if src["kind"] == "curvilinear":
        xs, ys = proj(src["lon"], src["lat"])
        idx, w = node_stencils_curvilinear(np.asarray(xs), np.asarray(ys), px, py)
        return idx, w, idx[:, 0] >= 0
    lat1, lon1 = src["lat1"], src["lon1"]
    lon_p, lat_p = proj(px, py, inverse=True)
    lonq = lon1[0] + np.mod(np.asarray(lon_p) - lon1[0], 360.0)
    i, fx, oki = bracket(lon1, lonq)
    j, fy, okj = bracket(lat1, np.asarray(lat_p))
    ni = len(lon1)
    idx = np.stack([j * ni + i, j * ni + i + 1, (j + 1) * ni + i, (j + 1) * ni + i + 1], axis=1)
    w = np.stack([(1 - fx) * (1 - fy), fx * (1 - fy), (1 - fx) * fy, fx * fy], axis=1)
    return idx, w, oki & okj


def nearest_class(cls, idx, w, inside):
    q = np.argmax(w, axis=1)  # the first of equal weights, as in Rust
    safe = np.where(inside[:, None], idx, 0)
    return np.where(inside, cls[safe[np.arange(len(q)), q]], NODATA)


def grown_grid(src, proj, grid, margin=2):
    """`grid` grown by `margin` nodes on every side as far as the lattice over the source points
    reaches, and the grid's offset in it: the loader regrids there and cuts back, so that a
    box's edge nodes come out as without the box (the coast fill looks at neighbours)."""
    h = grid["cell_size_m"]
    if src["kind"] == "curvilinear":
        xs, ys = proj(src["lon"], src["lat"])
    else:
        LON, LAT = np.meshgrid(src["lon1"], src["lat1"])
        xs, ys = proj(LON, LAT)
    xs, ys = np.asarray(xs, float).ravel(), np.asarray(ys, float).ravel()
    ok = np.isfinite(xs) & np.isfinite(ys)
    if not ok.any():
        return grid, 0, 0
    xs, ys = xs[ok], ys[ok]
    wi0, wi1 = np.ceil(xs.min() / h - 1e-9), np.floor(xs.max() / h + 1e-9)
    wj0, wj1 = np.ceil(ys.min() / h - 1e-9), np.floor(ys.max() / h + 1e-9)
    if not (wi1 > wi0 and wj1 > wj0):
        return grid, 0, 0
    i0, j0 = round(grid["x0_m"] / h), round(grid["y0_m"] / h)
    nx, ny = grid["nx"], grid["ny"]
    lo_i, lo_j = min(max(i0 - margin, wi0), i0), min(max(j0 - margin, wj0), j0)
    hi_i = max(min(i0 + nx - 1 + margin, wi1), i0 + nx - 1)
    hi_j = max(min(j0 + ny - 1 + margin, wj1), j0 + ny - 1)
    work = dict(x0_m=lo_i * h, y0_m=lo_j * h, cell_size_m=h, nx=int(hi_i - lo_i) + 1, ny=int(hi_j - lo_j) + 1)
    return work, int(i0 - lo_i), int(j0 - lo_j)


def regrid(src, ref, grid, sub):
    proj = tmerc(ref["lat_deg"], ref["lon_deg"])
    work, off_x, off_y = grown_grid(src, proj, grid)
    f = regrid_on(src, proj, work, sub)
    nx, ny = grid["nx"], grid["ny"]
    ys, xs = slice(off_y, off_y + ny), slice(off_x, off_x + nx)
    cells = f["cells"][off_y * sub : (off_y + ny - 1) * sub, off_x * sub : (off_x + nx - 1) * sub]
    return dict(f, x=f["x"][xs], y=f["y"][ys], cls=f["cls"][ys, xs], cells=cells, U=f["U"][:, ys, xs], V=f["V"][:, ys, xs])


def regrid_on(src, proj, grid, sub):
    nx, ny, h = grid["nx"], grid["ny"], grid["cell_size_m"]
    x0, y0 = grid["x0_m"], grid["y0_m"]
    xn = x0 + h * np.arange(nx)
    yn = y0 + h * np.arange(ny)
    X, Y = np.meshgrid(xn, yn)
    lon_n, lat_n = proj(X, Y, inverse=True)
    nt = len(src["times"])
    cls_src = src["cls"].ravel()
    east = src["east"].reshape(nt, -1)
    north = src["north"].reshape(nt, -1)
    idx, w, inside = stencils(src, proj, X, Y)
    near = nearest_class(cls_src, idx, w, inside).reshape(ny, nx)
    # Cells: uniform ones take their nodes' class, mixed ones are sampled per sub-cell.
    c00, c10, c01, c11 = near[:-1, :-1], near[:-1, 1:], near[1:, :-1], near[1:, 1:]
    uniform = (c00 == c10) & (c00 == c01) & (c00 == c11) & (c00 != NODATA)
    up = lambda a: np.repeat(np.repeat(a, sub, axis=0), sub, axis=1)
    cells = up(c00).copy()
    r, c = np.nonzero(~up(uniform))
    if len(r):
        i2, w2, in2 = stencils(src, proj, x0 + (c + 0.5) * h / sub, y0 + (r + 0.5) * h / sub)
        cells[r, c] = nearest_class(cls_src, i2, w2, in2)
    cy, cx = ny - 1, nx - 1
    cell_water = (cells == WATER).reshape(cy, sub, cx, sub).any(axis=(1, 3))
    needed = np.zeros((ny, nx), bool)
    for dj in (0, 1):
        for di in (0, 1):
            needed[dj : dj + cy, di : di + cx] |= cell_water
    # Currents from water corners only.
    safe = np.where(inside[:, None], idx, 0)
    wet = np.where(inside[:, None] & (cls_src[safe] == WATER), w, 0.0)
    total = wet.sum(axis=1)
    primary = needed.ravel() & (total > 0)
    with np.errstate(invalid="ignore", divide="ignore"):
        E = np.where(primary, np.einsum("nk,tnk->tn", wet, east[:, safe]) / total, 0.0).reshape(nt, ny, nx)
        N = np.where(primary, np.einsum("nk,tnk->tn", wet, north[:, safe]) / total, 0.0).reshape(nt, ny, nx)
    primary = primary.reshape(ny, nx)
    # Nodes without a water corner: the mean of their neighbouring nodes that have one.
    P = np.pad(primary, 1)
    Ep, Np = np.pad(E, [(0, 0), (1, 1), (1, 1)]), np.pad(N, [(0, 0), (1, 1), (1, 1)])
    count = np.zeros((ny, nx))
    se, sn = np.zeros((nt, ny, nx)), np.zeros((nt, ny, nx))
    for dj in (-1, 0, 1):
        for di in (-1, 0, 1):
            if (di, dj) == (0, 0):
                continue
            m = P[1 + dj : 1 + dj + ny, 1 + di : 1 + di + nx]
            count += m
            se += np.where(m, Ep[:, 1 + dj : 1 + dj + ny, 1 + di : 1 + di + nx], 0.0)
            sn += np.where(m, Np[:, 1 + dj : 1 + dj + ny, 1 + di : 1 + di + nx], 0.0)
    ghost = needed & ~primary & (count > 0)
    with np.errstate(invalid="ignore", divide="ignore"):
        E = np.where(ghost, se / count, E)
        N = np.where(ghost, sn / count, N)
    failed = needed & ~primary & (count == 0)
    cell_failed = failed[:-1, :-1] | failed[:-1, 1:] | failed[1:, :-1] | failed[1:, 1:]
    cells = np.where(up(cell_failed) & (cells == WATER), LAND, cells)
    valued = primary | ghost
    cls = np.where(valued, WATER, np.where(near == NODATA, NODATA, LAND))
    gamma = convergence_rad(proj, lon_n, lat_n)
    U = np.where(valued, np.cos(gamma) * E - np.sin(gamma) * N, 0.0)
    V = np.where(valued, np.sin(gamma) * E + np.cos(gamma) * N, 0.0)
    return dict(x=xn, y=yn, t=src["times"] - src["times"][0], cls=cls, cells=cells, sub=sub, U=U, V=V, start_unix=src["times"][0])


# --------------------------------------------------------------------------- sampling


def sample(field, pts):
    x, y, t = pts[:, 0], pts[:, 1], pts[:, 2]
    xn, yn, tn, cls = field["x"], field["y"], field["t"], field["cls"]
    h = xn[1] - xn[0]
    nx, ny = len(xn), len(yn)
    gx, gy = (x - xn[0]) / h, (y - yn[0]) / h
    in_dom = (gx >= 0) & (gx <= nx - 1) & (gy >= 0) & (gy <= ny - 1)
    in_time = (t >= 0) & (t <= tn[-1])
    i = np.clip(np.floor(np.where(in_dom, gx, 0)).astype(int), 0, nx - 2)
    j = np.clip(np.floor(np.where(in_dom, gy, 0)).astype(int), 0, ny - 2)
    sub = field["sub"]
    si = np.minimum((np.where(in_dom, gx, 0) - i) * sub, sub - 1).astype(int)
    sj = np.minimum((np.where(in_dom, gy, 0) - j) * sub, sub - 1).astype(int)
    c = field["cells"][j * sub + sj, i * sub + si]
    medium = np.where(~in_dom, M_OUTSIDE_DOMAIN, np.where(~in_time, M_OUTSIDE_TIME, np.where(c == NODATA, M_OUTSIDE_DOMAIN, c)))
    water = medium == M_WATER
    q = np.stack([np.where(water, t, 0), np.where(water, y, yn[0]), np.where(water, x, xn[0])], axis=1)
    if len(tn) == 1:
        u = RegularGridInterpolator((yn, xn), field["U"][0])(q[:, 1:])
        v = RegularGridInterpolator((yn, xn), field["V"][0])(q[:, 1:])
    else:
        u = RegularGridInterpolator((tn, yn, xn), field["U"])(q)
        v = RegularGridInterpolator((tn, yn, xn), field["V"])(q)
    return medium, np.where(water, u, 0.0), np.where(water, v, 0.0)


def build(req):
    window = req.get("time_window_unix_s")
    source = {"roms": roms_source, "cf": cf_source, "projected": projected_source}[req["kind"]]
    if req.get("vertical"):
        src = roms_source(req["file"], req.get("area"), window, req["vertical"])
    else:
        src = source(req["file"], req.get("area"), window)
    return regrid(src, req["reference"], req["grid"], int(req.get("subdivision", 1)))


def main(argv):
    if argv[1] == "--bench":
        return bench(argv[2])
    if argv[1] == "--write-roms3d":
        flags = set(argv[4:])
        vstretching = 3 if "vs3" in flags else 5 if "vs5" in flags else 4
        write_roms3d(
            argv[2], int(argv[3]), "no-cs-r" not in flags, vstretching=vstretching, with_s_rho="no-s-rho" not in flags, holes="holes" in flags
        )
        return 0
    if argv[1] == "--write-projected":
        write_projected(argv[2], argv[3])
        return 0
    req = json.load(open(argv[1]))
    field = build(req)
    pts = np.asarray(req["points"], float).reshape(-1, 3)
    medium, u, v = sample(field, pts)
    out = dict(
        times_unix_s=(field["t"] + field["start_unix"]).tolist(),
        node_classes=field["cls"].ravel().tolist(),
        medium=medium.tolist(),
        u=u.tolist(),
        v=v.tolist(),
    )
    json.dump(out, open(argv[2], "w"))
    return 0


def bench(request_path):
    """Times load+regrid and the sampling of the points in req['points_file'] (N x 3 float64);
    writes u, v, medium (float64, N each) to req['answer_file'] and prints the timings as JSON."""
    req = json.load(open(request_path))
    pts = np.fromfile(req["points_file"], dtype="<f8").reshape(-1, 3)
    reps = int(req.get("repeats", 3))
    load_s, sample_s = [], []
    for _ in range(reps):
        t0 = time.perf_counter()
        field = build(req)
        t1 = time.perf_counter()
        medium, u, v = sample(field, pts)
        t2 = time.perf_counter()
        load_s.append(t1 - t0)
        sample_s.append(t2 - t1)
    np.concatenate([u, v, medium.astype(float)]).astype("<f8").tofile(req["answer_file"])
    print(json.dumps(dict(load_regrid_s=min(load_s), sample_s=min(sample_s), points=len(pts))))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
