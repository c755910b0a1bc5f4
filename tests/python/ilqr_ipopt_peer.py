"""CasADi + IPOPT peer for ocean-nav's iLQR: the identical optimal-control problem.

Reads a problem (JSON, as written by tests/ilqr_peer/mod.rs) and solves it with IPOPT through
CasADi: the same analytic current formula (src/fields/analytic.rs, written again in CasADi),
the same RK4 step of the glider (src/vehicle.rs), the same horizon, cost (goal-relative or the
paper's absolute running cost, terminal cost, domain penalty) and turn-rate limits, from the same
initial controls. Multiple shooting, exact Hessian. Prints one JSON object:
``{"cost", "controls", "iterations", "status", "success", "solve_time_s", "build_time_s"}``, where
``solve_time_s`` is the median wall time of ``repeats`` IPOPT solves (graph construction excluded).

Usage: ilqr_ipopt_peer.py PROBLEM.json
"""

import json
import math
import statistics
import sys
import time

import casadi as ca


def current(field, x, y, t):
    """(u, v) of the analytic pattern at (x, y, t): Pattern::evaluate in src/fields/analytic.rs."""
    kind = field["kind"]
    w, h, length = field["width_m"], field["height_m"], field["length_scale_m"]
    peak, omega = field["peak_speed_mps"], 2.0 * math.pi / field["period_s"]
    if kind == "Vortex":
        a = 0.5 * (1.0 - ca.cos(omega * t))
        cx = 0.25 * w + a * (0.5 * w)
        cy = 0.25 * h + a * (0.5 * h)
        dx, dy = x - cx, y - cy
        g = peak / length * ca.exp(0.5 * (1.0 - (dx * dx + dy * dy) / (length * length)))
        return -g * dy, g * dx
    if kind == "Meander":
        k = 2.0 * math.pi / (4.0 * length)
        amp = field["perturbation"] * length
        u0 = peak / math.sqrt(1.0 + (amp * k) ** 2)
        phase = k * x - omega * t
        eta = (y - 0.5 * h - amp * ca.sin(phase)) / (0.5 * length)
        s = 1.0 - ca.tanh(eta) ** 2
        return u0 * s, u0 * amp * k * ca.cos(phase) * s
    if kind == "Spin":
        k = math.pi / length
        sr, cr = ca.sin(omega * t), ca.cos(omega * t)
        px, py = x - 0.5 * w, y - 0.5 * h
        xr = cr * px + sr * py
        yr = -sr * px + cr * py
        ur = -peak * ca.sin(k * xr) * ca.cos(k * yr)
        vr = peak * ca.cos(k * xr) * ca.sin(k * yr)
        return cr * ur - sr * vr, sr * ur + cr * vr
    if kind == "Centripetal":
        orbit = 0.25 * min(w, h)
        cx = 0.5 * w + orbit * ca.cos(omega * t)
        cy = 0.5 * h + orbit * ca.sin(omega * t)
        dx, dy = x - cx, y - cy
        g = peak / length * ca.exp(0.5 * (1.0 - (dx * dx + dy * dy) / (length * length)))
        return -g * dx, -g * dy
    raise ValueError(f"pattern {kind} is not written in CasADi here")


def step_function(problem):
    """The discrete glider step s' = F(s, u, t): RK4 (or Euler) of Glider::step_linearised."""
    field, speed, dt = problem["field"], problem["speed_mps"], problem["dt_s"]
    s = ca.SX.sym("s", 3)
    u = ca.SX.sym("u")
    t = ca.SX.sym("t")

    def f(state, time_s):
        cu, cv = current(field, state[0], state[1], time_s)
        return ca.vertcat(speed * ca.cos(state[2]) + cu, speed * ca.sin(state[2]) + cv, u)

    if problem["integrator"] == "Euler":
        nxt = s + dt * f(s, t)
    else:
        k1 = f(s, t)
        k2 = f(s + 0.5 * dt * k1, t + 0.5 * dt)
        k3 = f(s + 0.5 * dt * k2, t + 0.5 * dt)
        k4 = f(s + dt * k3, t + dt)
        nxt = s + (dt / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
    return ca.Function("F", [s, u, t], [nxt])


def domain_penalty(problem, x, y):
    lo_x, hi_x, lo_y, hi_y = problem["domain_box"]
    w = problem["domain_weight"]
    if w == 0.0:
        return 0.0
    return 0.5 * w * (ca.fmax(lo_x - x, 0) ** 2 + ca.fmax(x - hi_x, 0) ** 2 + ca.fmax(lo_y - y, 0) ** 2 + ca.fmax(y - hi_y, 0) ** 2)


def solve(problem):
    n = problem["horizon_steps"]
    dt, t0 = problem["dt_s"], problem["start_time_s"]
    goal = problem["goal"]
    wp, wf, rho = problem["running_weight"], problem["final_weight"], problem["control_weight"]
    if wp[2] != 0.0 or wf[2] != 0.0:
        raise ValueError("heading weights are not supported by this peer")
    absolute = problem["running_cost"] == "PaperAbsolute"
    umax = problem["max_turn_rate_radps"]
    F = step_function(problem)

    build_start = time.perf_counter()
    X = ca.MX.sym("X", 3, n + 1)
    U = ca.MX.sym("U", n)
    cost = 0
    constraints = [X[:, 0] - ca.DM(problem["start"])]
    for k in range(n):
        x, y = X[0, k], X[1, k]
        ex, ey = (x, y) if absolute else (x - goal[0], y - goal[1])
        cost += 0.5 * (wp[0] * ex * ex + wp[1] * ey * ey + rho * U[k] * U[k]) + domain_penalty(problem, x, y)
        constraints.append(X[:, k + 1] - F(X[:, k], U[k], t0 + k * dt))
    ex, ey = X[0, n] - goal[0], X[1, n] - goal[1]
    cost += 0.5 * (wf[0] * ex * ex + wf[1] * ey * ey) + domain_penalty(problem, X[0, n], X[1, n])
    z = ca.vertcat(ca.vec(X), U)
    g = ca.vertcat(*constraints)
    options = {"print_time": 0, "ipopt.print_level": 0, "ipopt.sb": "yes", "ipopt.max_iter": 3000, "ipopt.tol": 1e-10}
    solver = ca.nlpsol("ocp", "ipopt", {"x": z, "f": cost, "g": g}, options)
    build_time = time.perf_counter() - build_start

    # The same initial guess as the iLQR solve: its controls and the states they fly.
    u0 = problem["initial_controls"]
    xs = [problem["start"]]
    for k in range(n):
        xs.append([float(v) for v in F(ca.DM(xs[-1]), u0[k], t0 + k * dt).full().ravel()])
    z0 = [v for state in xs for v in state] + list(u0)
    lbz = [-ca.inf] * (3 * (n + 1)) + [-umax] * n
    ubz = [ca.inf] * (3 * (n + 1)) + [umax] * n
    times = []
    result = None
    for _ in range(max(1, problem.get("repeats", 1))):
        start = time.perf_counter()
        result = solver(x0=z0, lbx=lbz, ubx=ubz, lbg=0, ubg=0)
        times.append(time.perf_counter() - start)
    stats = solver.stats()
    controls = [float(v) for v in result["x"].full().ravel()[3 * (n + 1):]]
    return {
        "cost": float(result["f"]),
        "controls": controls,
        "iterations": int(stats["iter_count"]),
        "status": stats["return_status"],
        "success": bool(stats["success"]),
        "solve_time_s": statistics.median(times),
        "build_time_s": build_time,
    }


def main():
    with open(sys.argv[1], encoding="utf-8") as handle:
        problem = json.load(handle)
    json.dump(solve(problem), sys.stdout)
    sys.stdout.write("\n")


if __name__ == "__main__":
    main()
