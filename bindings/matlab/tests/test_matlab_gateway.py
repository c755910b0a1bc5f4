"""Static checks of the MATLAB binding against the header (the run-time tests are
tests/matlab_octave.rs, which runs the package under GNU Octave): the MEX gateway calls every
C function, its status names follow the header's enum, and the package calls only commands the
gateway has."""

from __future__ import annotations

import re
from pathlib import Path

import c_header
import pytest

MATLAB_DIR = Path(__file__).resolve().parents[1]
GATEWAY = sorted((MATLAB_DIR / "mex").glob("ocean_nav_mex*.[ch]"))
M_FILES = sorted(MATLAB_DIR.rglob("*.m"))


@pytest.fixture(scope="module")
def header() -> c_header.Header:
    return c_header.parse()


def gateway_source() -> str:
    return "\n".join(p.read_text() for p in GATEWAY)


def commands() -> set[str]:
    table = gateway_source().split("static const CommandEntry COMMANDS[] = {", 1)[1].split("};", 1)[0]
    return {name for name, _ in re.findall(r'\{"(\w+)", cmd_(\w+),', table)}


def test_the_gateway_calls_every_header_function(header):
    code = re.sub(r'"(\\.|[^"\\])*"', '""', gateway_source())  # string literals out
    called = set(re.findall(r"\b(ocean_nav_\w+)\b", code))
    assert len(header.functions) >= 30
    assert sorted(set(header.functions) - called) == [], "header functions the MEX gateway does not call"


def test_command_names_match_their_functions():
    table = gateway_source().split("static const CommandEntry COMMANDS[] = {", 1)[1].split("};", 1)[0]
    entries = re.findall(r'\{"(\w+)", cmd_(\w+), (\d+), (\d+), (\d+)\}', table)
    assert len(entries) >= 40
    for name, fn, min_args, max_args, _ in entries:
        assert name == fn and int(min_args) <= int(max_args), name


def test_the_package_calls_only_gateway_commands():
    known = commands()
    used = set()
    for path in M_FILES:
        if path.parent.name == "tests":
            continue  # the tests call unknown commands on purpose
        for name in re.findall(r"ocean_nav_mex\(\s*'(\w+)'", path.read_text()):
            assert name in known, f"{path.name}: ocean_nav_mex('{name}') is no command of the gateway"
            used.add(name)
    assert {"plan", "field_sample_batch", "glider_step_batch", "field_new_forecast", "rollout_forecast"} <= used


def test_status_names_follow_the_header_enum(header):
    body = gateway_source().split("STATUS_NAMES[] = {", 1)[1].split("};", 1)[0]
    names = re.findall(r'"(\w+)"', body)
    status = header.enums["OceanNavStatus"]
    ordered = sorted(status.items(), key=lambda kv: kv[1])
    assert names == [k.removeprefix("OCEAN_NAV_STATUS_") for k, _ in ordered]
    assert [v for _, v in ordered] == list(range(len(names)))


def test_no_loadlibrary_left():
    for path in M_FILES:
        assert not re.search(r"\b(calllib|loadlibrary|libpointer|libstruct)\b", path.read_text()), path.name


def test_abi_version_matches_cargo_toml():
    cargo = (c_header.ROOT / "Cargo.toml").read_text()
    major, minor = re.search(r'^version\s*=\s*"(\d+)\.(\d+)\.', cargo, re.M).groups()
    code = (MATLAB_DIR / "+ocean_nav" / "abi_version.m").read_text()
    assert re.search(r"v\s*=\s*\[(\d+)\s+(\d+)\]", code).groups() == (major, minor)


def test_readme_and_example_exist():
    readme = (MATLAB_DIR / "README.md").read_text()
    assert "example_vortex" in readme and (MATLAB_DIR / "example_vortex.m").is_file()
    assert "mkoctfile" in readme and "mex " in readme


def test_every_command_is_called_by_the_package_or_its_tests():
    used = set()
    for path in M_FILES:
        used |= set(re.findall(r"ocean_nav_mex\(\s*'(\w+)'", path.read_text()))
    rust = (c_header.ROOT / "tests" / "matlab_octave.rs").read_text()
    used |= set(re.findall(r"ocean_nav_mex\('(\w+)'", rust))
    assert sorted(commands() - used) == [], "gateway commands nothing calls (untested)"
