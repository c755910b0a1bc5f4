"""Per-point ctypes loop against one batched call, for 1e5 points: sampling a field, lon/lat to
x/y, x/y to lon/lat, glider steps. Prints both times and their ratio per operation, and checks
that the two give the same numbers.

    OCEAN_NAV_LIB=$PWD/target/release/deps/libocean_nav.so .venv/bin/python bindings/python/bench/bench_batch.py [N]
"""

from __future__ import annotations

import ctypes
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import ocean_nav as on  # noqa: E402
from ocean_nav import _native as N  # noqa: E402
from ocean_nav._native import lib  # noqa: E402

ROOT = Path(__file__).resolve().parents[3]


def best_of(repeats, function):
    """The fastest of ``repeats`` runs (s) and the last result."""
    best, result = float("inf"), None
    for _ in range(repeats):
        t0 = time.perf_counter()
        result = function()
        best = min(best, time.perf_counter() - t0)
    return best, result


def loop_sample(field, x, y, t):
    """Today's per-point loop (the binding before batching): one ctypes call per point."""
    medium = np.empty(x.shape, dtype=np.int32)
    velocity = np.empty(x.shape + (2,))
    out = N.OceanNavCurrentSample()
    ref = ctypes.byref(out)
    p = field.pointer
    for k in range(x.size):
        status = lib.ocean_nav_field_sample(p, float(x[k]), float(y[k]), float(t[k]), ref)
        if status:
            on.check(status, "ocean_nav_field_sample")
        medium[k] = out.medium
        velocity[k] = (out.u_mps, out.v_mps)
    return medium, velocity


def loop_convert(function, field, a, b):
    out_a, out_b = np.empty(a.shape), np.empty(a.shape)
    ra, rb = ctypes.c_double(), ctypes.c_double()
    p = field.pointer
    for k in range(a.size):
        status = function(p, float(a[k]), float(b[k]), ctypes.byref(ra), ctypes.byref(rb))
        if status:
            on.check(status, "conversion")
        out_a[k], out_b[k] = ra.value, rb.value
    return out_a, out_b


def main() -> None:
    n = int(sys.argv[1]) if len(sys.argv) > 1 else 100_000
    rng = np.random.default_rng(1)
    data = next(p for p in (ROOT / "../shared/data/ocean", Path("/work/shared/data/ocean")) if p.exists())
    rows = []
    with on.Field.load_netcdf(data / "cmems_glo_cur_2024-01_1deg_5day.nc", south_deg=25, north_deg=45, west_deg=-80, east_deg=-55) as field:
        info = field.info()
        x = rng.uniform(info.x_min_m, info.x_max_m, n)
        y = rng.uniform(info.y_min_m, info.y_max_m, n)
        t = rng.uniform(0, info.t_max_s, n)
        t_loop, (m_loop, v_loop) = best_of(1, lambda: loop_sample(field, x, y, t))
        t_batch, s = best_of(5, lambda: field.sample(x, y, t))
        assert np.array_equal(m_loop, s.medium) and np.array_equal(v_loop, s.velocity_mps)
        rows.append(("sample", t_loop, t_batch))

        lon = rng.uniform(info.lon_min_deg, info.lon_max_deg, n)
        lat = rng.uniform(info.lat_min_deg, info.lat_max_deg, n)
        t_loop, (xl, yl) = best_of(1, lambda: loop_convert(lib.ocean_nav_field_lonlat_to_xy, field, lon, lat))
        t_batch, (xb, yb) = best_of(5, lambda: field.lonlat_to_xy(lon, lat))
        assert np.array_equal(xl, xb) and np.array_equal(yl, yb)
        rows.append(("lonlat_to_xy", t_loop, t_batch))

        t_loop, (lo, la) = best_of(1, lambda: loop_convert(lib.ocean_nav_field_xy_to_lonlat, field, x, y))
        t_batch, (lob, lab) = best_of(5, lambda: field.xy_to_lonlat(x, y))
        assert np.array_equal(lo, lob) and np.array_equal(la, lab)
        rows.append(("xy_to_lonlat", t_loop, t_batch))

    with on.Field.analytic("vortex") as field:
        states = np.column_stack((rng.uniform(0, 5000, n), rng.uniform(0, 5000, n), rng.uniform(-3, 3, n)))
        rates = rng.uniform(-0.03, 0.03, n)
        params = on.glider_params()
        m = min(n, 20_000)  # the per-point loop is slow; timed on a subset and scaled
        t_loop, one = best_of(1, lambda: [on.step(field, states[k], rates[k], 0.0, 20.0, params) for k in range(m)])
        t_loop *= n / m
        t_batch, steps = best_of(5, lambda: on.step_batch(field, states, rates, 0.0, 20.0, params))
        assert all(np.array_equal(one[k].state, steps.state[k]) and np.array_equal(one[k].jacobian_state, steps.jacobian_state[k]) for k in range(m))
        rows.append(("glider_step", t_loop, t_batch))

    print(f"{n} points (loop: one ctypes call per point; batch: one call; best of 5)")
    print(f"{'operation':<14} {'loop s':>9} {'batch s':>9} {'speed-up':>9}")
    for name, a, b in rows:
        print(f"{name:<14} {a:9.4f} {b:9.5f} {a / b:8.0f}x")


if __name__ == "__main__":
    main()
