"""One glider step through the binding: closed form in a steady uniform current, Jacobians
against finite differences, saturation, media and error paths."""

from __future__ import annotations

import math

import numpy as np
import pytest

import ocean_nav as on


@pytest.fixture(scope="module")
def steady():
    # Uniform flow without time variation: 0.3 m/s towards the north-east.
    with on.Field.analytic("uniform", peak_speed_mps=0.3, direction_rad=math.pi / 4, perturbation=0.0) as field:
        yield field


def test_default_vehicle():
    p = on.glider_params()
    assert (p.speed_mps, p.max_turn_rate_radps, p.integrator) == (1.0, 0.02, on.Integrator.RK4)
    assert on.glider_params(integrator=on.Integrator.EULER).integrator == 1


@pytest.mark.parametrize("integrator", list(on.Integrator))
def test_straight_step_in_a_steady_current_is_exact(steady, integrator):
    params = on.glider_params(integrator=integrator)
    s = on.step(steady, [1000.0, 2000.0, 0.3], 0.0, 100.0, 20.0, params)
    c = 0.3 / math.sqrt(2)
    expected = [1000.0 + (math.cos(0.3) + c) * 20.0, 2000.0 + (math.sin(0.3) + c) * 20.0, 0.3]
    np.testing.assert_allclose(s.state, expected, rtol=0, atol=1e-9)
    assert s.medium is on.Medium.WATER


@pytest.mark.parametrize("integrator", list(on.Integrator))
def test_step_jacobians_match_finite_differences(integrator):
    params = on.glider_params(integrator=integrator)
    with on.Field.analytic("vortex") as field:
        state = np.array([1800.0, 2600.0, 0.7])
        u, t, dt = 0.005, 900.0, 20.0
        s = on.step(field, state, u, t, dt, params)
        fd = np.empty((3, 3))
        for j in range(3):
            h = np.zeros(3)
            h[j] = 1e-3 if j < 2 else 1e-6
            fd[:, j] = (on.step(field, state + h, u, t, dt, params).state - on.step(field, state - h, u, t, dt, params).state) / (2 * h[j])
        np.testing.assert_allclose(s.jacobian_state, fd, rtol=1e-5, atol=1e-6)
        du = 1e-6
        fdu = (on.step(field, state, u + du, t, dt, params).state - on.step(field, state, u - du, t, dt, params).state) / (2 * du)
        np.testing.assert_allclose(s.jacobian_control, fdu, rtol=1e-5, atol=1e-4)


def test_saturated_turn_has_no_control_sensitivity(steady):
    s = on.step(steady, on._native.OceanNavState(1000.0, 1000.0, 0.0), 5.0, 0.0, 10.0)
    assert s.state[2] == pytest.approx(0.02 * 10.0)
    np.testing.assert_array_equal(s.jacobian_control, np.zeros(3))


def test_media_after_a_step():
    with on.Field.analytic("uniform", obstacles=[on.rectangle(1010.0, 0.0, 1100.0, 5000.0)], peak_speed_mps=0.0) as field:
        assert on.step(field, [1000.0, 2500.0, 0.0], 0.0, 0.0, 20.0).medium is on.Medium.LAND
        assert on.step(field, [4990.0, 2500.0, 0.0], 0.0, 0.0, 20.0).medium is on.Medium.OUTSIDE_DOMAIN


def test_bad_step_inputs(steady):
    with pytest.raises(on.InvalidArgumentError):
        on.step(steady, [0.0, 0.0, 0.0], 0.0, 0.0, 0.0)
    with pytest.raises(on.InvalidArgumentError):
        on.step(steady, [math.nan, 0.0, 0.0], 0.0, 0.0, 20.0)
    with pytest.raises(on.InvalidArgumentError):
        on.step(steady, [0.0, 0.0, 0.0], math.inf, 0.0, 20.0)
    with pytest.raises(on.InvalidArgumentError):
        on.step(steady, [0.0, 0.0, 0.0], 0.0, 0.0, 20.0, on.glider_params(speed_mps=-1.0))
    with pytest.raises(on.InvalidArgumentError):
        on.step(steady, [0.0, 0.0, 0.0], 0.0, 0.0, 20.0, on.glider_params(integrator=9))
    with pytest.raises(ValueError):
        on.step(steady, [0.0, 0.0], 0.0, 0.0, 20.0)
