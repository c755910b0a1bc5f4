"""Build hook: a wheel of ocean-nav carries the shared library, so it is a platform wheel.

The library is taken from ``OCEAN_NAV_LIB`` (a path), else from the project's
``target/release`` (``cargo build --release --all-features``), and copied into the package.
Without it the build stops with a message that says what is needed: a wheel without the
library would install but fail at ``import ocean_nav``. ``scripts/build-wheel.sh`` then bundles
whatever native libraries it links with auditwheel (none beyond glibc and libgcc for the default
build, which has libnetcdf and HDF5 inside it).
"""

from __future__ import annotations

import os
import shutil
import sys
from pathlib import Path

from setuptools import Distribution, setup
from setuptools.command.bdist_wheel import bdist_wheel
from setuptools.command.build_py import build_py

HERE = Path(__file__).resolve().parent
NAMES = {"linux": "libocean_nav.so", "darwin": "libocean_nav.dylib", "win32": "ocean_nav.dll"}
LIBRARY = NAMES.get(sys.platform, "libocean_nav.so")


def library_source() -> Path:
    """The built library to bundle, or SystemExit with what to do."""
    override = os.environ.get("OCEAN_NAV_LIB")
    candidates = [Path(override)] if override else []
    target = os.environ.get("CARGO_TARGET_DIR")
    if target:
        candidates.append(Path(target) / "release" / LIBRARY)
    candidates.append(HERE.parents[1] / "target" / "release" / LIBRARY)
    for path in candidates:
        if path.is_file():
            return path
    raise SystemExit(
        "ocean-nav: the Python package needs the ocean-nav shared library, built first from the Rust project:\n"
        "    cargo build --release --all-features      # in the project root: target/release/" + LIBRARY + "\n"
        "or set OCEAN_NAV_LIB to a built " + LIBRARY + ". The default build carries libnetcdf and HDF5 inside it\n"
        "(built from source: scripts/setup.sh and scripts/env.sh provide the CMake it needs); a build with\n"
        "--no-default-features needs the system's libnetcdf at run time, which scripts/build-wheel.sh bundles.\n"
        "Looked for: " + ", ".join(str(p) for p in candidates)
    )


class BuildWithLibrary(build_py):
    """Copies the shared library into the package being built."""

    def run(self):
        super().run()
        source = library_source()
        destination = Path(self.build_lib) / "ocean_nav" / LIBRARY
        destination.parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(source, destination)
        print(f"ocean-nav: bundled {source}", file=sys.stderr)


class BinaryDistribution(Distribution):
    """A distribution with native code (the bundled library): platform wheel, platlib root."""

    def has_ext_modules(self):
        return True


class PlatformWheel(bdist_wheel):
    """Tags the wheel for this platform but any Python 3 (ctypes: no Python ABI in the library)."""

    def get_tag(self):
        _, _, platform = super().get_tag()
        return "py3", "none", platform


setup(distclass=BinaryDistribution, cmdclass={"build_py": BuildWithLibrary, "bdist_wheel": PlatformWheel})
