"""Peer check of the minimum travel time: ocean-nav (through its C ABI) and hj-reachability (JAX on
the CPU) solve the same problem on the same grid and must agree within 1 %. The speed comparison
is a benchmark (`python tests/python/hj_peer.py`, also run by `cargo bench --bench time_optimal`),
not a test."""

import numpy as np
import pytest

import hj_peer


def test_the_peer_formula_is_the_librarys_vortex():
    field = hj_peer.vortex_field()
    rng = np.random.default_rng(7)
    for x, y, t in zip(rng.uniform(0, 5000, 20), rng.uniform(0, 5000, 20), rng.uniform(0, 9000, 20)):
        assert np.allclose(hj_peer.vortex_current(x, y, t), hj_peer.library_current(field, x, y, t), rtol=1e-12, atol=1e-15)


NODES = 101


@pytest.fixture(scope="module")
def hj_t_star():
    t_star, _ = hj_peer.hj_solve(NODES, repeats=1)
    return t_star


@pytest.mark.parametrize("field_sample_interval_s", [60.0, 0.0])
def test_minimum_travel_time_agrees_with_hj_reachability(hj_t_star, field_sample_interval_s):
    ours, _, _ = hj_peer.ocean_nav_solve(NODES, field_sample_interval_s)
    theirs = hj_t_star
    print(f"T* ocean-nav {ours:.2f} s, hj-reachability {theirs:.2f} s ({100 * abs(ours - theirs) / theirs:.3f} %)")
    assert abs(ours - theirs) <= 0.01 * theirs
    # Both are close to the straight-line time the vortex perturbs: a sanity bound.
    straight = np.hypot(hj_peer.GOAL[0] - hj_peer.START[0], hj_peer.GOAL[1] - hj_peer.START[1]) / hj_peer.SPEED_MPS
    assert 0.6 * straight < ours < 1.5 * straight


def test_a_current_faster_than_the_vehicle_at_the_start_agrees_with_hj_reachability():
    # The travelling vortex at 1.5 m/s peak, leaving from its core radius where the current
    # (1.5 m/s) outruns the 1 m/s vehicle: the reachable set starts as a disk drifting away from
    # the start, and the time-varying current carries it.
    field = hj_peer.vortex_field(hj_peer.STRONG_PEAK_MPS)
    u, v = hj_peer.library_current(field, *hj_peer.STRONG_START, 0.0)
    assert np.hypot(u, v) > 1.4 * hj_peer.SPEED_MPS
    theirs, _ = hj_peer.hj_solve(NODES, repeats=1, peak_mps=hj_peer.STRONG_PEAK_MPS, start=hj_peer.STRONG_START)
    ours, _, _ = hj_peer.ocean_nav_solve(NODES, 60.0, hj_peer.STRONG_PEAK_MPS, hj_peer.STRONG_START)
    print(f"strong vortex: T* ocean-nav {ours:.2f} s, hj-reachability {theirs:.2f} s ({100 * abs(ours - theirs) / theirs:.3f} %)")
    assert abs(ours - theirs) <= 0.01 * theirs
