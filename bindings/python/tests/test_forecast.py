"""Forecasts through the binding: each derived kind, a controller deciding on a forecast while
the glider flies the truth, and bad options."""

from __future__ import annotations

import numpy as np
import pytest

import ocean_nav as on
from ocean_nav import _native as N
from ocean_nav.field import forecast_options


@pytest.fixture(scope="module")
def cross_current():
    with on.Field.analytic("uniform", peak_speed_mps=0.5, direction_rad=np.pi / 2, perturbation=0.0) as field:
        yield field


@pytest.fixture(scope="module")
def still():
    with on.Field.analytic("uniform", peak_speed_mps=0.0) as field:
        yield field


def test_defaults_and_kinds():
    o = forecast_options()
    assert (o.kind, o.lag_s, o.eddy_modes, o.seed) == (N.ForecastKind.PERSISTENCE, 21600.0, 16, 0)
    assert np.isinf(o.horizon_s)
    assert forecast_options("eddies", eddy_amplitude_mps=0.3).eddy_amplitude_mps == 0.3
    with pytest.raises(ValueError):
        forecast_options("oracle")


def test_a_still_forecast_misleads_the_compensating_controller(cross_current, still):
    m = on.mission_options(start=(500.0, 1000.0), goal=(4500.0, 1000.0), time_limit_s=400.0)
    informed = on.rollout(cross_current, m, "compensating")
    fooled = on.rollout(cross_current, m, "compensating", forecast=still)
    straight = on.rollout(cross_current, m, "straight")
    assert np.max(np.abs(informed.trajectory["y_m"] - 1000.0)) < 20.0
    # It flies as the straight controller does, drifting 0.5 m/s × 20 s per step northward.
    assert fooled.trajectory["y_m"][1] == pytest.approx(1010.0, abs=1e-6)
    np.testing.assert_allclose(fooled.trajectory["y_m"], straight.trajectory["y_m"], atol=1e-6)
    # The currents on the track are the truth's.
    assert np.all(fooled.trajectory["current_v_mps"] == 0.5)


def test_derived_forecasts(cross_current, still):
    with cross_current.forecast("persistence", issue_time_s=100.0) as p:
        assert p.sample(1000.0, 1000.0, 5000.0).velocity_mps[1] == pytest.approx(0.5)
    with still.forecast("eddies", eddy_amplitude_mps=0.4, eddy_length_scale_m=500.0, seed=3) as e:
        a = e.sample(1234.0, 2345.0, 100.0)
        assert np.hypot(*a.velocity_mps) > 1e-3
        # The same seed gives the same eddies.
        with still.forecast("eddies", eddy_amplitude_mps=0.4, eddy_length_scale_m=500.0, seed=3) as again:
            np.testing.assert_array_equal(again.sample(1234.0, 2345.0, 100.0).velocity_mps, a.velocity_mps)
        m = on.mission_options(start=(500.0, 1000.0), goal=(4500.0, 1000.0), time_limit_s=400.0)
        r = on.rollout(still, m, "compensating", forecast=e)
        assert np.all(r.trajectory["current_u_mps"] == 0.0)
        assert np.max(np.abs(r.trajectory["y_m"] - 1000.0)) > 1.0


def test_bad_options_raise(still):
    with pytest.raises(on.InvalidArgumentError):
        still.forecast("smoothed")  # an analytic truth never ends: a horizon is needed
    with pytest.raises(on.InvalidArgumentError):
        still.forecast("eddies", eddy_modes=0)
    with pytest.raises(on.InvalidArgumentError):
        still.forecast(9)


def _split(src, time_dim, counts, tmp_path, stem):
    """Splits ``src`` along ``time_dim`` into files of ``counts`` steps."""
    netCDF4 = pytest.importorskip("netCDF4")
    paths, start = [], 0
    with netCDF4.Dataset(src) as s:
        for i, n in enumerate(counts):
            dst = tmp_path / f"{stem}_{i}.nc"
            with netCDF4.Dataset(dst, "w", format=s.data_model) as d:
                d.setncatts({k: s.getncattr(k) for k in s.ncattrs()})
                for name, dim in s.dimensions.items():
                    d.createDimension(name, None if dim.isunlimited() else (n if name == time_dim else len(dim)))
                for name, v in s.variables.items():
                    v.set_auto_maskandscale(False)
                    fill = v.getncattr("_FillValue") if "_FillValue" in v.ncattrs() else None
                    o = d.createVariable(name, v.datatype, v.dimensions, fill_value=fill)
                    o.set_auto_maskandscale(False)
                    o.setncatts({k: v.getncattr(k) for k in v.ncattrs() if k != "_FillValue"})
                    if not v.dimensions:
                        o.assignValue(v.getValue())
                    elif v.dimensions[0] == time_dim:
                        o[0:n] = v[start : start + n]
                    else:
                        o[:] = v[:]
            paths.append(dst)
            start += n
    return paths


def test_a_series_of_files_loads_as_the_whole(tmp_path):
    from data_paths import ocean_data

    whole = ocean_data("WCOFS_subset.nc")
    parts = _split(whole, "ocean_time", [2, 2], tmp_path, "wcofs")
    with on.Field.load_netcdf(whole, cell_size_m=3000.0) as one, on.Field.load_netcdf_series(parts, cell_size_m=3000.0) as series:
        a, b = one.info(), series.info()
        assert (a.nx, a.ny, a.time_steps, a.start_unix_s, a.t_max_s) == (b.nx, b.ny, b.time_steps, b.start_unix_s, b.t_max_s)
        x = np.linspace(a.x_min_m, a.x_max_m, 13)
        t = np.linspace(0.0, a.t_max_s, 13)
        np.testing.assert_array_equal(one.sample(x, 0.0, t).velocity_mps, series.sample(x, 0.0, t).velocity_mps)
    # A glob stands for the files sorted by name; out of order, the error names the file.
    with on.Field.load_netcdf_series(str(tmp_path / "wcofs_*.nc"), cell_size_m=3000.0) as globbed:
        assert globbed.info().time_steps == 4
    with pytest.raises(on.GridMismatchError, match="wcofs_0.nc"):
        on.Field.load_netcdf_series(parts[::-1])
    with pytest.raises(on.OceanNavFileNotFoundError):
        on.Field.load_netcdf_series(str(tmp_path / "nothing_*.nc"))
