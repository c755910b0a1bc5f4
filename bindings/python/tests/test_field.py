"""Analytic fields through the binding: options, sampling (numpy in and out), Jacobians against
finite differences, obstacles, error paths, and handle ownership."""

from __future__ import annotations

import gc
import math

import numpy as np
import pytest
from native_calls import CALLS

import ocean_nav as on


def test_default_options_are_the_documented_ones():
    for kind in on.PatternKind:
        o = on.analytic_options(kind)
        assert o.kind == kind and o.reserved == 0
        assert (o.width_m, o.height_m, o.cell_size_m) == (5000.0, 5000.0, 100.0)
        assert (o.peak_speed_mps, o.length_scale_m, o.period_s) == (0.5, 1000.0, 7200.0)
    assert on.analytic_options("double-gyre").kind == on.PatternKind.DOUBLE_GYRE
    assert on.analytic_options("meander", peak_speed_mps=0.3).peak_speed_mps == 0.3


def test_bad_options_are_refused():
    with pytest.raises(ValueError, match="unknown PatternKind"):
        on.analytic_options("whirlpool")
    with pytest.raises(TypeError, match="no field 'speed'"):
        on.analytic_options("vortex", speed=1.0)
    with pytest.raises(TypeError):
        on.analytic_options(True)
    with pytest.raises(on.InvalidArgumentError):
        on.Field.analytic("vortex", peak_speed_mps=float("nan"))
    with pytest.raises(on.InvalidArgumentError):
        on.Field.analytic("vortex", width_m=-5.0)
    with pytest.raises(on.InvalidArgumentError):
        on.Field.analytic("spin", obstacles=[on.circle(100.0, 100.0, -1.0)])
    with pytest.raises(TypeError, match="ocean_nav.Obstacle"):
        on.Field.analytic("spin", obstacles=[(100.0, 100.0, 5.0)])
    bad_kind = on.analytic_options("vortex")
    bad_kind.kind = 17
    with pytest.raises(on.InvalidArgumentError, match="17"):
        on.Field.analytic(options=bad_kind)


def test_sample_broadcasts_numpy_arrays():
    with on.Field.analytic("meander") as field:
        x = np.linspace(100.0, 4900.0, 7)
        y = np.array([[1000.0], [2500.0]])
        s = field.sample(x, y, 600.0)
        assert s.medium.shape == (2, 7) and s.velocity_mps.shape == (2, 7, 2) and s.jacobian_per_s.shape == (2, 7, 2, 2)
        assert np.all(s.in_water)
        one = field.sample(x[3], y[1, 0], 600.0)
        assert one.velocity_mps.shape == (2,)
        np.testing.assert_array_equal(one.velocity_mps, s.velocity_mps[1, 3])
        assert np.max(np.hypot(*np.moveaxis(s.velocity_mps, -1, 0))) <= 0.5 + 1e-9


@pytest.mark.parametrize("kind", list(on.PatternKind))
def test_jacobian_is_the_derivative_of_the_velocity(kind):
    with on.Field.analytic(kind, perturbation=0.3) as field:
        rng = np.random.default_rng(int(kind))
        points = rng.uniform([300, 300, 0], [4700, 4700, 7200], size=(6, 3))
        h = 0.5
        for x, y, t in points:
            j = field.sample(x, y, t).jacobian_per_s
            dx = (field.sample(x + h, y, t).velocity_mps - field.sample(x - h, y, t).velocity_mps) / (2 * h)
            dy = (field.sample(x, y + h, t).velocity_mps - field.sample(x, y - h, t).velocity_mps) / (2 * h)
            np.testing.assert_allclose(j, np.column_stack([dx, dy]), atol=1e-7, rtol=1e-4)


def test_obstacles_land_and_outside_domain_are_reported_not_raised():
    with on.Field.analytic("vortex", obstacles=[on.circle(2500.0, 2500.0, 300.0), on.rectangle(100.0, 100.0, 400.0, 300.0)]) as field:
        s = field.sample([2500.0, 250.0, 1000.0, -10.0, 2500.0], [2500.0, 200.0, 4000.0, 2500.0, 5200.0], 0.0)
        assert list(s.medium) == [on.Medium.LAND, on.Medium.LAND, on.Medium.WATER, on.Medium.OUTSIDE_DOMAIN, on.Medium.OUTSIDE_DOMAIN]
        assert len(field.obstacles) == 2
    with pytest.raises(on.InvalidArgumentError, match="finite"):
        on.Field.analytic("vortex").sample(math.nan, 0.0, 0.0)


def test_handles_close_once_and_refuse_use_after_close():
    before = CALLS["ocean_nav_field_free"]
    field = on.Field.analytic("uniform")
    assert not field.closed and "at 0x" in repr(field)
    field.close()
    field.close()
    assert field.closed and "closed" in repr(field)
    assert CALLS["ocean_nav_field_free"] == before + 1
    with pytest.raises(ValueError, match="closed"):
        field.sample(0.0, 0.0, 0.0)
    with pytest.raises(ValueError, match="closed"):
        with field:
            pass
    del field
    gc.collect()
    assert CALLS["ocean_nav_field_free"] == before + 1, "no second free at collection"


def test_garbage_collection_frees_unclosed_handles():
    before = CALLS["ocean_nav_field_free"]
    fields = [on.Field.analytic("spin") for _ in range(3)]
    with fields[0]:
        pass
    del fields
    gc.collect()
    assert CALLS["ocean_nav_field_free"] == before + 3


def test_free_accepts_null():
    on._native.lib.ocean_nav_field_free(None)
