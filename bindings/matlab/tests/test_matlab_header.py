"""A stand-in for MATLAB's loadlibrary, which is not available here: include/ocean_nav.h is
parsed by a strict C parser (pycparser after `cc -E`) and must avoid everything loadlibrary
cannot take: unions, bit fields, callbacks (function pointers), structs returned by value,
structs nested in structs or pointers inside structs other than C strings, variadic functions,
inline bodies. The
MATLAB wrappers' calllib calls are then checked against the header."""

from __future__ import annotations

import re
from pathlib import Path

import c_header
import pytest

MATLAB_DIR = Path(__file__).resolve().parents[1]
M_FILES = sorted(MATLAB_DIR.rglob("*.m"))

# MATLAB's own pointer types (libpointer('<type>')): <primitive>Ptr, voidPtr(Ptr), cstring.
MATLAB_PRIMITIVES = {"double", "single", "int8", "uint8", "int16", "uint16", "int32", "uint32", "int64", "uint64", "void", "char"}


def matlab_problems(header: c_header.Header) -> list[str]:
    """Everything in ``header`` that MATLAB's loadlibrary cannot use."""
    problems = list(header.problems)  # unions, bit fields, callbacks, bodies, variadics, globals
    opaque = {n for n, s in header.structs.items() if s.opaque}

    def scalar_or_void(t: c_header.CType) -> bool:
        return t.kind in ("scalar", "void")

    for f in header.functions.values():
        r = f.returns
        if r.kind == "struct":
            problems.append(f"{f.name}: returns struct {r.name} by value")
        elif r.kind == "pointer" and not (r.target.kind == "scalar" and r.target.name == "char"):
            problems.append(f"{f.name}: returns a pointer other than a C string")
        elif r.kind not in ("scalar", "void", "pointer"):
            problems.append(f"{f.name}: returns {r}")
        for name, t in f.params:
            where = f"{f.name}({name})"
            if t.kind == "struct":
                problems.append(f"{where}: struct passed by value")
            elif t.kind == "pointer":
                inner = t.target
                if inner.kind == "pointer":
                    # Only the out-handle pattern X ** with X opaque (libpointer('voidPtrPtr')).
                    if not (inner.target.kind == "struct" and inner.target.name in opaque):
                        problems.append(f"{where}: pointer to pointer to {inner.target}")
                elif inner.kind == "function":
                    problems.append(f"{where}: callback")
                elif not (scalar_or_void(inner) or inner.kind == "struct"):
                    problems.append(f"{where}: pointer to {inner}")
            elif t.kind != "scalar":
                problems.append(f"{where}: parameter of type {t}")
    for s in header.structs.values():
        for name, t in s.fields:
            where = f"{s.name}.{name}"
            if t.kind == "pointer":
                # A C string (a cstring field in MATLAB) is fine; pointers to structs (nested
                # struct pointers) or to other data are not.
                if not (t.target.kind == "scalar" and t.target.name == "char"):
                    problems.append(f"{where}: pointer inside a struct")
            elif t.kind == "struct":
                problems.append(f"{where}: struct nested in a struct")
            elif t.kind == "array" and t.target.kind != "scalar":
                problems.append(f"{where}: array of {t.target}")
            elif t.kind not in ("scalar", "array"):
                problems.append(f"{where}: field of type {t}")
    for enum, values in header.enums.items():
        for name, value in values.items():
            if not -(2**31) <= value < 2**31:
                problems.append(f"{enum}.{name} = {value} does not fit int32")
    return problems


@pytest.fixture(scope="module")
def header() -> c_header.Header:
    return c_header.parse()


def test_header_stays_within_what_loadlibrary_accepts(header):
    assert len(header.functions) >= 11 and len(header.structs) >= 8
    assert matlab_problems(header) == []


@pytest.mark.parametrize(
    "snippet, expected",
    [
        ("typedef union { int32_t a; double b; } OceanNavU; int32_t ocean_nav_u(OceanNavU *u);", "union"),
        ("typedef struct { int32_t a : 3; } OceanNavBits; int32_t ocean_nav_b(OceanNavBits *b);", "bit field"),
        ("int32_t ocean_nav_cb(void (*callback)(int32_t));", "callback"),
        ("typedef struct { double x; } OceanNavV; OceanNavV ocean_nav_v(void);", "by value"),
        ("typedef struct { double x; } OceanNavV; typedef struct { OceanNavV *v; } OceanNavN; int32_t ocean_nav_n(OceanNavN *n);", "pointer inside a struct"),
        ("typedef struct { double *values; } OceanNavN; int32_t ocean_nav_n(OceanNavN *n);", "pointer inside a struct"),
        ("typedef struct { double x; } OceanNavV; typedef struct { OceanNavV v; } OceanNavN; int32_t ocean_nav_n(OceanNavN *n);", "nested"),
        ("int32_t ocean_nav_printf(const char *format, ...);", "variadic"),
        ("static inline int32_t ocean_nav_i(void) { return 0; }", "function body"),
    ],
)
def test_the_checker_rejects_what_matlab_cannot_parse(tmp_path, snippet, expected):
    bad = tmp_path / "bad.h"
    bad.write_text("#include <stdint.h>\n#include <stddef.h>\n" + snippet + "\n")
    problems = matlab_problems(c_header.parse(bad))
    assert any(expected in p for p in problems), problems


# --- the MATLAB wrappers against the header ---------------------------------------------------


def _code(path: Path) -> str:
    """MATLAB source without comments and with `...` continuations joined."""
    lines = []
    for line in path.read_text().splitlines():
        out, quote = [], False
        for i, ch in enumerate(line):
            if ch == "'" and (quote or i == 0 or not (line[i - 1].isalnum() or line[i - 1] in ")]}_.'")):
                quote = not quote
            if not quote and ch == "%":
                break
            if not quote and line.startswith("...", i):
                break
            out.append(ch)
        lines.append("".join(out) + (" " if "..." in line else "\n"))
    return "".join(lines)


def _split_args(text: str, start: int) -> tuple[list[str], int]:
    """Top-level comma-separated arguments of the call whose '(' is at ``start``."""
    depth, quote, args, current = 0, False, [], []
    for i in range(start, len(text)):
        ch = text[i]
        if ch == "'" and (quote or not (text[i - 1].isalnum() or text[i - 1] in ")]}_.'")):
            quote = not quote
        if not quote:
            if ch in "([{":
                depth += 1
                if depth == 1:
                    continue
            elif ch in ")]}":
                depth -= 1
                if depth == 0:
                    args.append("".join(current).strip())
                    return args, i
            elif ch == "," and depth == 1:
                args.append("".join(current).strip())
                current = []
                continue
        current.append(ch)
    raise AssertionError("unbalanced call")


def calllib_calls() -> list[tuple[str, str, list[str]]]:
    calls = []
    for path in M_FILES:
        code = _code(path)
        for m in re.finditer(r"\bcalllib\s*\(", code):
            args, _ = _split_args(code, m.end() - 1)
            calls.append((path.name, args[1].strip("'\""), args))
    return calls


def test_calllib_calls_name_header_functions_with_the_right_number_of_arguments(header):
    calls = calllib_calls()
    assert calls
    for file, name, args in calls:
        assert args[0] == "'ocean_nav'", f"{file}: calllib on library {args[0]}"
        assert name in header.functions, f"{file}: {name} is not in the header"
        expected = len(header.functions[name].params)
        assert len(args) - 2 == expected, f"{file}: {name} takes {expected} arguments, given {len(args) - 2}: {args[2:]}"


def test_every_header_function_is_wrapped_for_matlab(header):
    called = {name for _, name, _ in calllib_calls()}
    assert sorted(set(header.functions) - called) == [], "header functions no MATLAB wrapper calls"


def test_libstruct_and_libpointer_types_exist(header):
    structs = {n for n, s in header.structs.items() if not s.opaque}
    for path in M_FILES:
        code = _code(path)
        for name in re.findall(r"libstruct\(\s*'(\w+)'", code):
            assert name in structs, f"{path.name}: libstruct('{name}') is no struct of the header"
        for name in re.findall(r"struct_buffer\(\s*'(\w+)'", code):
            assert name in structs, f"{path.name}: struct_buffer('{name}') is no struct of the header"
        for name in re.findall(r"libpointer\(\s*'(\w+)'", code):
            base = name.removesuffix("Ptr").removesuffix("Ptr")
            assert base in MATLAB_PRIMITIVES or base in structs, f"{path.name}: libpointer('{name}')"


def _struct_literal_fields(path: Path) -> list[str]:
    code = _code(path)
    m = re.search(r"\bstruct\s*\(", code)
    args, _ = _split_args(code, m.end() - 1)
    return [a.strip("'") for a in args[0::2]]


def test_structs_built_in_matlab_have_the_headers_fields(header):
    """calllib converts a MATLAB struct by field name: the ones the wrappers build must match."""
    fields = lambda name: [f for f, _ in header.structs[name].fields]  # noqa: E731
    assert _struct_literal_fields(MATLAB_DIR / "+ocean_nav" / "obstacle.m") == fields("OceanNavObstacle")
    assert _struct_literal_fields(MATLAB_DIR / "+ocean_nav" / "rollout.m") == fields("OceanNavTrajectoryPoint")
    assert _struct_literal_fields(MATLAB_DIR / "+ocean_nav" / "glider_step.m") == fields("OceanNavState")
    assert _struct_literal_fields(MATLAB_DIR / "+ocean_nav" / "waypoint_template.m") == fields("OceanNavWaypoint")


def test_status_names_follow_the_header_enum(header):
    code = _code(MATLAB_DIR / "+ocean_nav" / "status_names.m")
    names = re.findall(r"'(\w+)'", code)
    status = header.enums["OceanNavStatus"]
    assert names == [k.removeprefix("OCEAN_NAV_STATUS_") for k, v in sorted(status.items(), key=lambda kv: kv[1])]
    assert [v for _, v in sorted(status.items(), key=lambda kv: kv[1])] == list(range(len(names)))


def test_abi_version_matches_cargo_toml():
    cargo = (c_header.ROOT / "Cargo.toml").read_text()
    major, minor = re.search(r'^version\s*=\s*"(\d+)\.(\d+)\.', cargo, re.M).groups()
    code = _code(MATLAB_DIR / "+ocean_nav" / "abi_version.m")
    assert re.search(r"v\s*=\s*\[(\d+)\s+(\d+)\]", code).groups() == (major, minor)


def test_readme_and_example_exist():
    readme = (MATLAB_DIR / "README.md").read_text()
    assert "example_vortex" in readme and (MATLAB_DIR / "example_vortex.m").is_file()
