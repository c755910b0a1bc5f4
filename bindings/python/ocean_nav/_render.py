"""A picture of an episode as a numpy RGB image (no plotting library): the current speed on a
grid sampled in one batched call, land, the track, the goal and the vehicle."""

from __future__ import annotations

import math

import numpy as np

from ._native import Medium

# Dark blue (slow) -> teal -> yellow (fast); land grey, no data black.
_STOPS = np.array([[20, 30, 90], [30, 140, 160], [250, 230, 60]], dtype=np.float64)
_LAND = np.array([120, 120, 120], dtype=np.uint8)
_OUTSIDE = np.array([0, 0, 0], dtype=np.uint8)


def _colour(speed_fraction: np.ndarray) -> np.ndarray:
    s = np.clip(speed_fraction, 0.0, 1.0) * (len(_STOPS) - 1)
    k = np.minimum(s.astype(int), len(_STOPS) - 2)
    w = (s - k)[..., None]
    return ((1 - w) * _STOPS[k] + w * _STOPS[k + 1]).astype(np.uint8)


def draw_frame(field, bounds_m, t_s, track, state, goal, goal_radius_m, size_px) -> np.ndarray:
    """An ``(H, W, 3)`` uint8 image of ``bounds_m`` (x0, x1, y0, y1), north up, at time ``t_s``."""
    x0, x1, y0, y1 = bounds_m
    w = max(int(size_px), 16)
    h = max(int(round(w * (y1 - y0) / (x1 - x0))), 16) if x1 > x0 else w
    cells = 4  # pixels per sampled cell
    nx, ny = max(w // cells, 2), max(h // cells, 2)
    gx = x0 + (np.arange(nx) + 0.5) * (x1 - x0) / nx
    gy = y1 - (np.arange(ny) + 0.5) * (y1 - y0) / ny  # row 0 is the north edge
    X, Y = np.meshgrid(gx, gy)
    sample = field.sample(X, Y, t_s)
    speed = np.hypot(sample.velocity_mps[..., 0], sample.velocity_mps[..., 1])
    water = sample.medium == Medium.WATER
    peak = float(speed[water].max()) if water.any() else 1.0
    img = _colour(speed / max(peak, 1e-9))
    img[sample.medium == Medium.LAND] = _LAND
    img[(sample.medium == Medium.OUTSIDE_DOMAIN) | (sample.medium == Medium.OUTSIDE_TIME)] = _OUTSIDE
    img = np.repeat(np.repeat(img, -(-h // ny), axis=0), -(-w // nx), axis=1)[:h, :w].copy()

    def pixel(x, y):
        return (x - x0) / (x1 - x0) * (w - 1), (y1 - y) / (y1 - y0) * (h - 1)

    def dot(px, py, radius, colour):
        r = max(int(radius), 0)
        cx, cy = int(round(px)), int(round(py))
        ys, xs = np.ogrid[-r : r + 1, -r : r + 1]
        disk = xs * xs + ys * ys <= r * r
        for dy, dx in zip(*np.nonzero(disk)):
            u, v = cx + dx - r, cy + dy - r
            if 0 <= u < w and 0 <= v < h:
                img[v, u] = colour

    def line(p, q, colour):
        n = int(max(abs(q[0] - p[0]), abs(q[1] - p[1]))) + 1
        us = np.rint(np.linspace(p[0], q[0], n + 1)).astype(int)
        vs = np.rint(np.linspace(p[1], q[1], n + 1)).astype(int)
        keep = (us >= 0) & (us < w) & (vs >= 0) & (vs < h)
        img[vs[keep], us[keep]] = colour

    # Goal circle (its true radius, at least 3 px).
    gpx, gpy = pixel(*goal)
    radius_px = max(goal_radius_m / (x1 - x0) * (w - 1), 3.0)
    angles = np.linspace(0, 2 * math.pi, 90)
    ring = [(gpx + radius_px * math.cos(a), gpy + radius_px * math.sin(a)) for a in angles]
    for p, q in zip(ring[:-1], ring[1:]):
        line(p, q, (40, 220, 60))
    dot(gpx, gpy, 1, (40, 220, 60))
    points = [pixel(x, y) for x, y in track]
    for p, q in zip(points[:-1], points[1:]):
        line(p, q, (255, 255, 255))
    vx, vy = pixel(state[0], state[1])
    dot(vx, vy, 3, (230, 40, 40))
    heading = float(state[2])
    line((vx, vy), (vx + 10 * math.cos(heading), vy - 10 * math.sin(heading)), (230, 40, 40))
    return img
