"""The minimum-travel-time problem solved twice on the same grid: by ocean-nav's level-set solver
(through its C ABI, loaded with cffi from the freshly built shared library) and by the peer
`hj-reachability` (JAX on the CPU).

The problem: the paper's vortex pattern (default parameters: a 5 km square, a Gaussian vortex of
0.5 m/s peak and 1 km core whose centre travels along the diagonal and back every 2 h), a vehicle
of 1 m/s with free heading, from (800, 800) m to (4200, 4200) m leaving at t = 0.

hj-reachability solves the same Hamilton-Jacobi equation forward in time,
``φ_t + max_{|u| ≤ V} ∇φ · (u + ω(x, t)) = 0`` (control mode "max", a disk of control), from the
signed distance to a disk of three cells around where the start has drifted after
``τ₀ = 3 h / V``, on a grid with the same nodes (``linspace`` over the domain, as ocean-nav). T*
is read off as the first time the value at the goal (bilinear interpolation) drops to zero,
interpolated linearly between output times 10 s apart.

Run as a script (``python tests/python/hj_peer.py [nodes]``) it prints both T* values, both
solve times (wall and CPU; hj-reachability's first call includes its JIT compilation, the
second is warm) and their ratio, as JSON on the last line.
"""

import json
import os
import subprocess
import sys
import time
from pathlib import Path

os.environ.setdefault("JAX_PLATFORMS", "cpu")

import cffi  # noqa: E402
import numpy as np  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]

WIDTH_M = 5000.0
PEAK_MPS = 0.5
CORE_M = 1000.0
PERIOD_S = 7200.0
SPEED_MPS = 1.0
START = (800.0, 800.0)
GOAL = (4200.0, 4200.0)


def library_path() -> Path:
    """The shared library cargo built for the release profile, building it when missing."""
    if os.environ.get("OCEAN_NAV_LIB"):
        return Path(os.environ["OCEAN_NAV_LIB"])
    target = Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target"))
    lib = target / "release" / "libocean_nav.so"
    if not lib.exists():
        subprocess.run(["cargo", "build", "--release", "--lib"], cwd=ROOT, check=True)
    return lib


def load():
    """cffi over the generated header (preprocessed without its system includes)."""
    header = (ROOT / "include" / "ocean_nav.h").read_text()
    header = "\n".join(line for line in header.splitlines() if not line.startswith("#include"))
    cdef = subprocess.run(["cc", "-E", "-P", "-x", "c", "-"], input=header, capture_output=True, text=True, check=True).stdout
    ffi = cffi.FFI()
    ffi.cdef(cdef)
    return ffi, ffi.dlopen(str(library_path()))


FFI, LIB = load()


def check(status, what):
    if status != LIB.OCEAN_NAV_STATUS_OK:
        buf = FFI.new("char[512]")
        needed = FFI.new("size_t *")
        LIB.ocean_nav_last_error(buf, 512, needed)
        raise RuntimeError(f"{what}: {FFI.string(LIB.ocean_nav_status_str(status)).decode()}: {FFI.string(buf).decode()}")


# A current that outruns the vehicle at the start: the vortex at 1.5 m/s peak, leaving from its
# core radius east of the centre (where the current is strongest, 1.5 m/s north) at t = 0.
STRONG_PEAK_MPS = 1.5
STRONG_START = (2250.0, 1250.0)


def vortex_field(peak_mps=PEAK_MPS):
    options = FFI.new("OceanNavAnalyticOptions *")
    check(LIB.ocean_nav_analytic_options_default(LIB.OCEAN_NAV_PATTERN_KIND_VORTEX, options), "options")
    assert (options.width_m, options.peak_speed_mps, options.length_scale_m, options.period_s) == (WIDTH_M, PEAK_MPS, CORE_M, PERIOD_S)
    options.peak_speed_mps = peak_mps
    out = FFI.new("OceanNavField **")
    check(LIB.ocean_nav_field_new_analytic(options, FFI.NULL, 0, out), "field")
    return FFI.gc(out[0], LIB.ocean_nav_field_free)


def vortex_current(x, y, t, xp=np, peak_mps=PEAK_MPS):
    """The vortex pattern's formula (ocean-nav's `Pattern::Vortex`), for NumPy or JAX (`xp`)."""
    omega = 2.0 * np.pi / PERIOD_S
    a = 0.5 * (1.0 - xp.cos(omega * t))
    cx = 0.25 * WIDTH_M + a * 0.5 * WIDTH_M
    cy = 0.25 * WIDTH_M + a * 0.5 * WIDTH_M
    dx, dy = x - cx, y - cy
    g = peak_mps / CORE_M * xp.exp(0.5 * (1.0 - (dx * dx + dy * dy) / CORE_M**2))
    return -g * dy, g * dx


def library_current(field, x, y, t):
    """The current ocean-nav samples at a point."""
    out = FFI.new("OceanNavCurrentSample *")
    check(LIB.ocean_nav_field_sample(field, x, y, t, out), "sample")
    return out.u_mps, out.v_mps


def ocean_nav_solve(nodes, field_sample_interval_s=60.0, peak_mps=PEAK_MPS, start=START):
    """T* (s) and the wall and CPU time (s) of ocean-nav's solve on `nodes` x `nodes` nodes."""
    field = vortex_field(peak_mps)
    options = FFI.new("OceanNavMinTravelTimeOptions *")
    check(LIB.ocean_nav_min_travel_time_options_default(options), "options")
    options.cell_size_m = WIDTH_M / (nodes - 1)
    options.field_sample_interval_s = field_sample_interval_s
    t_star = FFI.new("double *")
    needed = FFI.new("size_t *")
    info = FFI.new("OceanNavMinTravelTimeInfo *")
    info.struct_size = FFI.sizeof("OceanNavMinTravelTimeInfo")
    wall, cpu = time.perf_counter(), time.process_time()
    check(LIB.ocean_nav_min_travel_time(field, start[0], start[1], 0.0, GOAL[0], GOAL[1], SPEED_MPS, options, t_star, FFI.NULL, 0, needed, info), "solve")
    wall, cpu = time.perf_counter() - wall, time.process_time() - cpu
    assert info.grid_nx == nodes and info.grid_ny == nodes
    return t_star[0], wall, cpu


def hj_solve(nodes, output_interval_s=10.0, horizon_s=6000.0, repeats=2, peak_mps=PEAK_MPS, start=START):
    """T* (s) and the wall and CPU times (s) of hj-reachability's solve, `repeats` times (the
    first includes JIT compilation)."""
    import jax

    jax.config.update("jax_enable_x64", True)
    import jax.numpy as jnp
    import hj_reachability as hj

    class Zermelo(hj.ControlAndDisturbanceAffineDynamics):
        """ẋ = u + ω(x, t), |u| ≤ V; the control maximises, so the set {φ ≤ 0} grows."""

        def __init__(self):
            super().__init__("max", "min", hj.sets.Ball(jnp.zeros(2), SPEED_MPS), hj.sets.Box(jnp.zeros(2), jnp.zeros(2)))

        def open_loop_dynamics(self, state, time):
            return jnp.array(vortex_current(state[0], state[1], time, xp=jnp, peak_mps=peak_mps))

        def control_jacobian(self, state, time):
            return jnp.eye(2)

        def disturbance_jacobian(self, state, time):
            return jnp.zeros((2, 2))

    grid = hj.Grid.from_lattice_parameters_and_boundary_conditions(
        hj.sets.Box(jnp.array([0.0, 0.0]), jnp.array([WIDTH_M, WIDTH_M])), (nodes, nodes)
    )
    h = WIDTH_M / (nodes - 1)
    r0 = 3.0 * h
    tau0 = r0 / SPEED_MPS
    w = vortex_current(start[0], start[1], 0.5 * tau0, peak_mps=peak_mps)
    centre = jnp.array([start[0] + w[0] * tau0, start[1] + w[1] * tau0])
    initial = jnp.linalg.norm(grid.states - centre, axis=-1) - r0
    times = jnp.arange(tau0, horizon_s, output_interval_s)
    settings = hj.SolverSettings.with_accuracy("very_high")
    dynamics = Zermelo()
    runs = []
    for _ in range(repeats):
        wall, cpu = time.perf_counter(), time.process_time()
        values = hj.solve(settings, dynamics, grid, times, initial, progress_bar=False)
        values.block_until_ready()
        runs.append((time.perf_counter() - wall, time.process_time() - cpu))
    at_goal = np.asarray(jax.vmap(lambda v: grid.interpolate(v, jnp.array(GOAL)))(values))
    k = int(np.argmax(at_goal <= 0.0))
    if at_goal[k] > 0.0 or k == 0:
        raise RuntimeError("hj-reachability's front did not reach the goal")
    ts = np.asarray(times)
    t_star = ts[k - 1] + (ts[k] - ts[k - 1]) * at_goal[k - 1] / (at_goal[k - 1] - at_goal[k])
    return t_star, runs


def compare(nodes):
    ours, ours_wall, ours_cpu = ocean_nav_solve(nodes)
    # Warm ocean-nav too (page cache, CPU frequency): the best of three.
    for _ in range(2):
        _, wall, cpu = ocean_nav_solve(nodes)
        ours_wall, ours_cpu = min(ours_wall, wall), min(ours_cpu, cpu)
    theirs, runs = hj_solve(nodes)
    (cold_wall, cold_cpu), (warm_wall, warm_cpu) = runs
    return {
        "grid": f"{nodes}x{nodes}",
        "ocean_nav_t_star_s": ours,
        "hj_reachability_t_star_s": theirs,
        "relative_difference": abs(ours - theirs) / theirs,
        "ocean_nav_wall_s": ours_wall,
        "ocean_nav_cpu_s": ours_cpu,
        "hj_reachability_wall_s_cold": cold_wall,
        "hj_reachability_cpu_s_cold": cold_cpu,
        "hj_reachability_wall_s_warm": warm_wall,
        "hj_reachability_cpu_s_warm": warm_cpu,
        "speed_ratio_wall_warm": warm_wall / ours_wall,
        "speed_ratio_cpu_warm": warm_cpu / ours_cpu,
    }


if __name__ == "__main__":
    nodes = int(sys.argv[1]) if len(sys.argv) > 1 else 101
    r = compare(nodes)
    print(f"grid {r['grid']} nodes, vortex pattern, {START} -> {GOAL}, {SPEED_MPS} m/s")
    print(f"T*  ocean-nav        {r['ocean_nav_t_star_s']:9.2f} s")
    print(f"T*  hj-reachability  {r['hj_reachability_t_star_s']:9.2f} s   (difference {100 * r['relative_difference']:.3f} %)")
    print(f"ocean-nav        solve {r['ocean_nav_wall_s']:8.3f} s wall {r['ocean_nav_cpu_s']:8.3f} s CPU (best of 3)")
    print(f"hj-reachability  solve {r['hj_reachability_wall_s_cold']:8.3f} s wall {r['hj_reachability_cpu_s_cold']:8.3f} s CPU (first call, with JIT)")
    print(f"hj-reachability  solve {r['hj_reachability_wall_s_warm']:8.3f} s wall {r['hj_reachability_cpu_s_warm']:8.3f} s CPU (second call)")
    print(f"speed ratio (warm hj-reachability / ocean-nav): {r['speed_ratio_wall_warm']:.1f}x wall, {r['speed_ratio_cpu_warm']:.1f}x CPU")
    print(json.dumps(r))
