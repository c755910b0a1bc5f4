"""Packaging: the manylinux wheel that scripts/build-wheel.sh makes installs with
``pip install --no-index`` into a fresh virtual environment and runs an example there, with the
library and its native dependencies from the wheel alone; a source install bundles the built
library, and without one says what it needs."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest
from data_paths import ROOT, ocean_data

import ocean_nav as on

EXAMPLE = """
import sys
from pathlib import Path
import numpy as np
import ocean_nav as on

print("library", on.library_path)
with on.Field.analytic("vortex", peak_speed_mps=0.6, obstacles=[on.circle(3800, 1200, 250)]) as field:
    mission = on.mission_options(start=(500, 500), goal=(4500, 4200))
    r = on.rollout(field, mission, "compensating")
    print("rollout", r.outcome.name, len(r.trajectory))
    print("sample", field.sample(np.linspace(0, 5000, 11), 2500.0, 0.0).velocity_mps.shape)
with on.Field.load_netcdf(sys.argv[1], cell_size_m=2000.0) as roms:
    x, y = roms.lonlat_to_xy(-124.5, 44.5)
    print("netcdf", roms.info().time_steps, roms.sample(x, y, 3600.0).medium)
"""


def clean_env(**extra) -> dict:
    """The environment without anything that would find the library outside the wheel."""
    env = {k: v for k, v in os.environ.items() if k not in ("OCEAN_NAV_LIB", "PYTHONPATH", "LD_LIBRARY_PATH", "CARGO_TARGET_DIR", "PYTHONHOME")}
    env.update(extra)
    return env


def fresh_venv(path: Path) -> Path:
    """A new virtual environment (with pip, offline). numpy, the one dependency, comes from this
    test environment through a .pth file that exposes the numpy package and nothing else, since
    ``--no-index`` fetches nothing."""
    subprocess.run([sys.executable, "-m", "venv", str(path)], check=True, timeout=120)
    python = path / "bin" / "python"
    site = Path(subprocess.run([str(python), "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"], check=True, capture_output=True, text=True).stdout.strip())
    import numpy

    numpy_dir = Path(numpy.__file__).resolve().parent
    only_numpy = path / "numpy-only"
    only_numpy.mkdir()
    for entry in numpy_dir.parent.iterdir():
        if entry.name == "numpy" or entry.name.startswith("numpy.libs") or (entry.name.startswith("numpy-") and entry.name.endswith(".dist-info")):
            (only_numpy / entry.name).symlink_to(entry)
    (site / "numpy-only.pth").write_text(str(only_numpy) + "\n")
    return python


def pip_install(python: Path, target: str, *args: str) -> None:
    out = subprocess.run([str(python), "-m", "pip", "install", "--no-index", "--disable-pip-version-check", "-q", *args, target], capture_output=True, text=True, timeout=300, env=clean_env())
    assert out.returncode == 0, out.stdout + out.stderr


def run_example(python: Path, cwd: Path) -> str:
    out = subprocess.run([str(python), "-c", EXAMPLE, str(ocean_data("WCOFS_subset.nc"))], capture_output=True, text=True, timeout=120, cwd=cwd, env=clean_env())
    assert out.returncode == 0, out.stderr
    return out.stdout


@pytest.fixture(scope="module")
def library() -> str:
    return os.environ.get("OCEAN_NAV_LIB") or on.library_path


def test_the_wheel_installs_offline_into_a_fresh_venv_and_runs(tmp_path, library):
    built = subprocess.run(["bash", str(ROOT / "scripts" / "build-wheel.sh"), "--lib", library, "--out", str(tmp_path / "dist")], capture_output=True, text=True, timeout=600)
    assert built.returncode == 0, built.stderr
    wheel = Path(built.stdout.strip().splitlines()[-1])
    assert wheel.is_file() and wheel.name.startswith("ocean_nav-0.3.0-py3-none-manylinux_"), wheel.name
    names = zipfile.ZipFile(wheel).namelist()
    assert "ocean_nav/libocean_nav.so" in names and "ocean_nav/py.typed" in names
    bundled = [n for n in names if n.startswith("ocean_nav.libs/")]
    # The default build has libnetcdf and HDF5 inside the library (feature static-netcdf); a
    # build linking the system's libnetcdf needs it bundled.
    needed = subprocess.run(["readelf", "-d", library], capture_output=True, text=True, check=True).stdout
    if "[libnetcdf" in needed:
        assert any("libnetcdf" in n for n in bundled), f"libnetcdf is not bundled: {bundled}"
    else:
        assert not any("netcdf" in n or "hdf5" in n for n in bundled), f"system NetCDF/HDF5 bundled: {bundled}"

    python = fresh_venv(tmp_path / "venv")
    pip_install(python, str(wheel))
    out = run_example(python, tmp_path)
    site = str(tmp_path / "venv")
    assert f"library {site}" in out, out  # the wheel's library, not the build tree's
    assert "rollout REACHED" in out and "netcdf 4" in out and "sample (11, 2)" in out, out
    # Every library the bundled libocean_nav needs resolves inside the venv or to the system's
    # base libraries (glibc, libgcc, ...), never to the system's NetCDF/HDF5.
    installed = next((tmp_path / "venv").rglob("ocean_nav/libocean_nav.so"))
    ldd = subprocess.run(["ldd", str(installed)], capture_output=True, text=True, check=True, env=clean_env()).stdout
    for line in ldd.splitlines():
        if any(lib in line for lib in ("libnetcdf", "libhdf5", "libcurl")):
            assert site in line, line
    assert "not found" not in ldd, ldd


def test_a_source_install_bundles_the_built_library(tmp_path, library):
    python = fresh_venv(tmp_path / "venv")
    # pip builds from the source tree with the build tools of this environment (offline).
    setuptools_dir = Path(__import__("setuptools").__file__).resolve().parents[1]
    out = subprocess.run(
        [str(python), "-m", "pip", "install", "--no-index", "--no-build-isolation", "--disable-pip-version-check", "-q", str(ROOT / "bindings" / "python")],
        capture_output=True,
        text=True,
        timeout=300,
        env=clean_env(OCEAN_NAV_LIB=library, PYTHONPATH=str(setuptools_dir)),
    )
    assert out.returncode == 0, out.stdout + out.stderr
    shutil.rmtree(ROOT / "bindings" / "python" / "build", ignore_errors=True)
    out = run_example(python, tmp_path)
    assert f"library {tmp_path / 'venv'}" in out and "rollout REACHED" in out, out


def test_a_source_install_without_the_library_says_what_it_needs(tmp_path):
    copy = tmp_path / "project" / "bindings" / "python"
    shutil.copytree(ROOT / "bindings" / "python", copy, ignore=shutil.ignore_patterns("__pycache__", "tests", "build", "*.egg-info"))
    setuptools_dir = Path(__import__("setuptools").__file__).resolve().parents[1]
    out = subprocess.run(
        [sys.executable, "-m", "pip", "wheel", "--no-deps", "--no-index", "--no-build-isolation", "-w", str(tmp_path / "w"), str(copy)],
        capture_output=True,
        text=True,
        timeout=300,
        env=clean_env(PYTHONPATH=str(setuptools_dir)),
    )
    assert out.returncode != 0
    assert "cargo build --release --all-features" in out.stdout + out.stderr and "libnetcdf" in out.stdout + out.stderr
