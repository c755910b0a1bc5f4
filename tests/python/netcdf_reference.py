#!/usr/bin/env python3
"""Independent reference for ocean-nav's NetCDF loaders (xarray/netCDF4, numpy, scipy, pyproj).

It reads the raw file with xarray (CF decoding of fill values, packing and times), applies the
documented rules of the Rust loaders (src/fields/netcdf/) with its own code, and interpolates
with scipy:

- ROMS: u/v faces averaged to rho-points (faces masked as land are walls with zero flow; a
  fill value on a face the mask calls water makes the rho-point land), the outer ring of
  rho-points dropped, rotation by `angle` to east/north;
- CF: NaN/fill is land, the level nearest the surface;
- a point is water only if it is water at every kept step;
- projection: PROJ's transverse Mercator on WGS84 about the reference point (pyproj), and the
  east/north current rotated at each node by the meridian convergence, which is measured here
  by differentiating PROJ's own forward map;
- curvilinear cells are inverted in closed form (a quadratic), not by Newton's method as in Rust;
- the final field is sampled with scipy's RegularGridInterpolator (linear in t, y, x).

The grid to lay (origin, cell, size) and the reference point are inputs: they are what the Rust
field reports. Usage:

    netcdf_reference.py request.json answer.json     # JSON in, JSON out (tests)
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


def roms_source(path, area, window):
    ds = xr.open_dataset(path)
    u_name = "u_sur" if "u_sur" in ds else "u"
    v_name = "v_sur" if "v_sur" in ds else "v"
    u = ds[u_name]
    v = ds[v_name]
    tdim = u.dims[0]
    times = unix_seconds(ds[tdim].values)
    k0, k1 = select_steps(times, window)
    if u.ndim == 4:  # surface = last s_rho
        u = u.isel({u.dims[1]: -1})
        v = v.isel({v.dims[1]: -1})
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

    def faces(values, mask, jsel, isel):
        val = values[:, jsel, isel]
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
    missing = (mw | me | ms | mn).any(axis=0)
    if mask_rho is not None:
        water = (mask_rho[J, I] != 0) & ~missing
    else:
        water = ~(ww & we & ws & wn).any(axis=0) & ~missing
    ubar = 0.5 * (uw + ue)
    vbar = 0.5 * (vs + vn)
    a = angle[J, I]
    east = np.where(water, ubar * np.cos(a) - vbar * np.sin(a), 0.0)
    north = np.where(water, ubar * np.sin(a) + vbar * np.cos(a), 0.0)
    return dict(kind="curvilinear", lat=lat[J, I], lon=lon[J, I], water=water, east=east, north=north, times=times[k0 : k1 + 1])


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
        water=water,
        east=np.where(water, uu, 0.0),
        north=np.where(water, vv, 0.0),
        times=times[k0 : k1 + 1],
    )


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


def regrid(src, ref, grid):
    proj = tmerc(ref["lat_deg"], ref["lon_deg"])
    nx, ny, h = grid["nx"], grid["ny"], grid["cell_size_m"]
    xn = grid["x0_m"] + h * np.arange(nx)
    yn = grid["y0_m"] + h * np.arange(ny)
    X, Y = np.meshgrid(xn, yn)
    lon_n, lat_n = proj(X, Y, inverse=True)
    nt = len(src["times"])
    water = src["water"].ravel()
    east = src["east"].reshape(nt, -1)
    north = src["north"].reshape(nt, -1)
    if src["kind"] == "curvilinear":
        xs, ys = proj(src["lon"], src["lat"])
        idx, w = node_stencils_curvilinear(np.asarray(xs), np.asarray(ys), X, Y)
        inside = idx[:, 0] >= 0
        safe = np.where(inside[:, None], idx, 0)
        cls = np.where(inside, np.where(water[safe].all(axis=1), WATER, LAND), NODATA)
        E = np.einsum("nk,tnk->tn", w, east[:, safe])
        N = np.einsum("nk,tnk->tn", w, north[:, safe])
    else:
        lat1, lon1 = src["lat1"], src["lon1"]
        flip = lat1[0] > lat1[-1]
        if flip:
            lat1 = lat1[::-1]
        W = src["water"][::-1] if flip else src["water"]
        Es = src["east"][:, ::-1] if flip else src["east"]
        Ns = src["north"][:, ::-1] if flip else src["north"]
        lonq = lon1[0] + np.mod(lon_n.ravel() - lon1[0], 360.0)
        latq = lat_n.ravel()
        inside = (latq >= lat1[0]) & (latq <= lat1[-1]) & (lonq >= lon1[0]) & (lonq <= lon1[-1])
        j = np.clip(np.searchsorted(lat1, latq, side="right") - 1, 0, len(lat1) - 2)
        i = np.clip(np.searchsorted(lon1, lonq, side="right") - 1, 0, len(lon1) - 2)
        allw = W[j, i] & W[j + 1, i] & W[j, i + 1] & W[j + 1, i + 1]
        cls = np.where(inside, np.where(allw, WATER, LAND), NODATA)
        pts = np.stack([np.where(inside, latq, lat1[0]), np.where(inside, lonq, lon1[0])], axis=1)
        E = np.stack([RegularGridInterpolator((lat1, lon1), Es[k])(pts) for k in range(nt)])
        N = np.stack([RegularGridInterpolator((lat1, lon1), Ns[k])(pts) for k in range(nt)])
    gamma = convergence_rad(proj, lon_n.ravel(), lat_n.ravel())
    U = np.cos(gamma) * E - np.sin(gamma) * N
    V = np.sin(gamma) * E + np.cos(gamma) * N
    water_n = cls == WATER
    U = np.where(water_n, U, 0.0).reshape(nt, ny, nx)
    V = np.where(water_n, V, 0.0).reshape(nt, ny, nx)
    return dict(x=xn, y=yn, t=src["times"] - src["times"][0], cls=cls.reshape(ny, nx), U=U, V=V, start_unix=src["times"][0])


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
    c = np.maximum.reduce([cls[j, i], cls[j, i + 1], cls[j + 1, i], cls[j + 1, i + 1]])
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
    src = (roms_source if req["kind"] == "roms" else cf_source)(req["file"], req.get("area"), window)
    return regrid(src, req["reference"], req["grid"])


def main(argv):
    if argv[1] == "--bench":
        return bench(argv[2])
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
