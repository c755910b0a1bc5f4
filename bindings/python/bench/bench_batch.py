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


CPU_TIMES = {}


def best_of(repeats, function):
    """The fastest of ``repeats`` runs (wall s) and the last result; the CPU time of that run
    is kept in ``CPU_TIMES[id(function)]`` (less disturbed by other load on the machine)."""
    best, cpu, result = float("inf"), float("inf"), None
    for _ in range(repeats):
        t0, c0 = time.perf_counter(), time.process_time()
        result = function()
        wall, used = time.perf_counter() - t0, time.process_time() - c0
        if wall < best:
            best, cpu = wall, used
    CPU_TIMES[id(function)] = cpu
    return best, result


def timed(repeats, function):
    """``best_of`` giving ``((wall, cpu), result)``."""
    wall, result = best_of(repeats, function)
    return (wall, CPU_TIMES[id(function)]), result


def loop_sample(field, x_m, y_m, t_s):
    """Today's per-point loop: the binding's ``Field.sample`` before batching, verbatim."""
    x, y, t = np.broadcast_arrays(*(np.asarray(v, dtype=np.float64) for v in (x_m, y_m, t_s)))
    shape = x.shape
    medium = np.empty(shape, dtype=np.int32)
    velocity = np.empty(shape + (2,), dtype=np.float64)
    jacobian = np.empty(shape + (2, 2), dtype=np.float64)
    out = N.OceanNavCurrentSample()
    ref = ctypes.byref(out)
    pointer = field.pointer
    sample = lib.ocean_nav_field_sample
    for index in np.ndindex(shape):
        status = sample(pointer, float(x[index]), float(y[index]), float(t[index]), ref)
        if status:
            on.check(status, "ocean_nav_field_sample")
        medium[index] = out.medium
        velocity[index] = (out.u_mps, out.v_mps)
        jacobian[index] = ((out.du_dx_per_s, out.du_dy_per_s), (out.dv_dx_per_s, out.dv_dy_per_s))
    return medium, velocity


def loop_convert(function, field, a, b):
    """Today's per-point loop: the binding's ``Field._convert`` before batching, verbatim."""
    a, b = np.broadcast_arrays(np.asarray(a, dtype=np.float64), np.asarray(b, dtype=np.float64))
    out_a, out_b = np.empty(a.shape), np.empty(a.shape)
    ra, rb = ctypes.c_double(), ctypes.c_double()
    pointer = field.pointer
    for index in np.ndindex(a.shape):
        status = function(pointer, float(a[index]), float(b[index]), ctypes.byref(ra), ctypes.byref(rb))
        if status:
            on.check(status, "conversion")
        out_a[index], out_b[index] = ra.value, rb.value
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
        t_loop, (m_loop, v_loop) = timed(1, lambda: loop_sample(field, x, y, t))
        t_batch, s = timed(5, lambda: field.sample(x, y, t))
        assert np.array_equal(m_loop, s.medium) and np.array_equal(v_loop, s.velocity_mps)
        rows.append(("sample", t_loop, t_batch))

        lon = rng.uniform(info.lon_min_deg, info.lon_max_deg, n)
        lat = rng.uniform(info.lat_min_deg, info.lat_max_deg, n)
        t_loop, (xl, yl) = timed(1, lambda: loop_convert(lib.ocean_nav_field_lonlat_to_xy, field, lon, lat))
        t_batch, (xb, yb) = timed(5, lambda: field.lonlat_to_xy(lon, lat))
        assert np.array_equal(xl, xb) and np.array_equal(yl, yb)
        rows.append(("lonlat_to_xy", t_loop, t_batch))

        t_loop, (lo, la) = timed(1, lambda: loop_convert(lib.ocean_nav_field_xy_to_lonlat, field, x, y))
        t_batch, (lob, lab) = timed(5, lambda: field.xy_to_lonlat(x, y))
        assert np.array_equal(lo, lob) and np.array_equal(la, lab)
        rows.append(("xy_to_lonlat", t_loop, t_batch))

    with on.Field.analytic("vortex") as field:
        states = np.column_stack((rng.uniform(0, 5000, n), rng.uniform(0, 5000, n), rng.uniform(-3, 3, n)))
        rates = rng.uniform(-0.03, 0.03, n)
        params = on.glider_params()
        m = min(n, 20_000)  # the per-point loop is slow; timed on a subset and scaled
        t_loop, one = timed(1, lambda: [on.step(field, states[k], rates[k], 0.0, 20.0, params) for k in range(m)])
        t_loop = (t_loop[0] * n / m, t_loop[1] * n / m)
        t_batch, steps = timed(5, lambda: on.step_batch(field, states, rates, 0.0, 20.0, params))
        assert all(np.array_equal(one[k].state, steps.state[k]) and np.array_equal(one[k].jacobian_state, steps.jacobian_state[k]) for k in range(m))
        rows.append(("glider_step", t_loop, t_batch))

    print(f"{n} points (loop: one ctypes call per point; batch: one call, best of 5); wall and CPU seconds")
    print(f"{'operation':<14} {'loop s':>9} {'batch s':>9} {'speed-up':>9} {'loop cpu':>9} {'batch cpu':>9} {'speed-up':>9}")
    for name, (a, ac), (b, bc) in rows:
        print(f"{name:<14} {a:9.4f} {b:9.5f} {a / b:8.0f}x {ac:9.4f} {bc:9.5f} {ac / max(bc, 1e-9):8.0f}x")


if __name__ == "__main__":
    main()
