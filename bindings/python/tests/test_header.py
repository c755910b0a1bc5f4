"""The binding's declarations against include/ocean_nav.h, parsed by a real C parser: every
function, parameter, return type, struct field (with its offset, as the C compiler lays it out)
and enum value must agree, and every function must carry its doc comment."""

from __future__ import annotations

import ctypes
import re
import subprocess
import tempfile
from pathlib import Path

import c_header
import pytest

import ocean_nav
from ocean_nav import _native as N


@pytest.fixture(scope="module")
def header() -> c_header.Header:
    return c_header.parse()


def ctypes_canonical(t) -> str:
    """The layout-level spelling of a ctypes type, comparable with CType.canonical()."""
    if t is None:
        return "void"
    if t is ctypes.c_char_p:
        return "ptr(char8)"
    if isinstance(t, type) and issubclass(t, ctypes._Pointer):
        return f"ptr({ctypes_canonical(t._type_)})"
    if isinstance(t, type) and issubclass(t, ctypes.Array):
        return f"{ctypes_canonical(t._type_)}[{t._length_}]"
    if isinstance(t, type) and issubclass(t, ctypes.Structure):
        return f"struct:{t.__name__}"
    if t is ctypes.c_char:
        return "char8"
    if t in (ctypes.c_float, ctypes.c_double):
        return f"float{ctypes.sizeof(t) * 8}"
    signed = t(-1).value < 0
    return f"int{ctypes.sizeof(t) * 8}{'s' if signed else 'u'}"


def test_every_header_function_is_declared_and_nothing_else(header):
    assert len(header.functions) >= 11
    missing = sorted(set(header.functions) - set(N.FUNCTIONS))
    stale = sorted(set(N.FUNCTIONS) - set(header.functions))
    assert not missing, f"declared in include/ocean_nav.h but not in ocean_nav/_native.py FUNCTIONS: {missing}"
    assert not stale, f"in ocean_nav/_native.py but no longer in the header: {stale}"


def test_parameters_and_return_types_match_the_header(header):
    for name, function in header.functions.items():
        restype, params = N.FUNCTIONS[name]
        assert ctypes_canonical(restype) == function.returns.canonical(), f"{name}: return {function.returns}"
        assert [p for p, _ in params] == [p for p, _ in function.params], f"{name}: parameter names/order"
        for (pname, ptype), (_, ctype) in zip(params, function.params):
            assert ctypes_canonical(ptype) == ctype.canonical(), f"{name}({pname}): binding {ptype}, header {ctype}"
        # ...and ctypes really uses them.
        loaded = getattr(N.lib._cdll, name)
        assert loaded.restype is restype and list(loaded.argtypes) == [t for _, t in params]


def test_structs_match_the_header_field_by_field(header):
    defined = {n: s for n, s in header.structs.items() if not s.opaque}
    assert sorted(defined) == sorted(N.STRUCTS), "struct set differs"
    opaque = {n for n, s in header.structs.items() if s.opaque}
    assert opaque == set(N.OPAQUE), "opaque handle set differs"
    for name, struct in defined.items():
        fields = N.STRUCTS[name]._fields_
        assert [f for f, _ in fields] == [f for f, _ in struct.fields], f"{name}: field names/order"
        for (fname, ftype), (_, ctype) in zip(fields, struct.fields):
            assert ctypes_canonical(ftype) == ctype.canonical(), f"{name}.{fname}: binding {ftype}, header {ctype}"


def test_struct_sizes_and_offsets_match_the_c_compiler(header):
    """Compiles a program that prints sizeof/offsetof of every struct field as the C compiler
    lays it out, and compares with ctypes."""
    lines = ['#include <stddef.h>', '#include <stdio.h>', '#include "ocean_nav.h"', "int main(void) {"]
    for name in N.STRUCTS:
        lines.append(f'  printf("{name} %zu\\n", sizeof({name}));')
        for fname, _ in N.STRUCTS[name]._fields_:
            lines.append(f'  printf("{name}.{fname} %zu\\n", offsetof({name}, {fname}));')
    lines += ["  return 0;", "}"]
    with tempfile.TemporaryDirectory() as tmp:
        src, exe = Path(tmp, "layout.c"), Path(tmp, "layout")
        src.write_text("\n".join(lines) + "\n")
        subprocess.run(["cc", "-std=c99", "-Wall", "-Werror", "-I", str(c_header.ROOT / "include"), str(src), "-o", str(exe)], check=True)
        out = subprocess.run([str(exe)], check=True, capture_output=True, text=True).stdout
    c_layout = dict(line.rsplit(" ", 1) for line in out.splitlines())
    for name, cls in N.STRUCTS.items():
        assert int(c_layout[name]) == ctypes.sizeof(cls), f"sizeof({name})"
        for fname, _ in cls._fields_:
            assert int(c_layout[f"{name}.{fname}"]) == getattr(cls, fname).offset, f"offsetof({name}, {fname})"


def test_enums_match_the_header(header):
    for c_name, (py_enum, prefix) in N.ENUMS.items():
        assert c_name in header.enums, f"enum {c_name} not in the header"
        expected = {k[len(prefix) :]: v for k, v in header.enums[c_name].items()}
        assert {m.name: m.value for m in py_enum} == expected, c_name
    exported_enums = {n for n in header.enums if n.startswith("OceanNav")}
    assert exported_enums == set(N.ENUMS), "enum set differs"


def test_every_function_has_a_doc_comment(header):
    for name in header.functions:
        doc = c_header.doc_comment_before(header.source, name)
        assert doc is not None, f"{name} has no /** ... */ comment right before its declaration"
        assert len(doc.split()) >= 5, f"{name}: doc comment too short: {doc!r}"


def test_cffi_parses_the_header_and_finds_every_function(header):
    """cffi's cdef (ABI mode) is a second, independent parser of the same header."""
    cffi = pytest.importorskip("cffi")
    ffi = cffi.FFI()
    ffi.cdef(c_header.preprocess(empty_std_headers=True))
    lib = ffi.dlopen(N.lib.path)
    for name in header.functions:
        assert callable(getattr(lib, name)), name
    assert ffi.string(lib.ocean_nav_version()).decode() == ocean_nav.version()
    options = ffi.new("OceanNavAnalyticOptions *")
    assert lib.ocean_nav_analytic_options_default(2, options) == 0 and options.kind == 2


def test_versions_agree():
    cargo = (c_header.ROOT / "Cargo.toml").read_text()
    version = re.search(r'^version\s*=\s*"([^"]+)"', cargo, re.M).group(1)
    pyproject = (c_header.ROOT / "bindings/python/pyproject.toml").read_text()
    assert re.search(r'^version\s*=\s*"([^"]+)"', pyproject, re.M).group(1) == version
    assert ocean_nav.__version__ == version == ocean_nav.version()
    assert ".".join(map(str, N.ABI_VERSION)) == ".".join(version.split(".")[:2])
    macros = dict(re.findall(r"#define OCEAN_NAV_VERSION_(MAJOR|MINOR|PATCH) (\d+)", c_header.HEADER.read_text()))
    assert f"{macros['MAJOR']}.{macros['MINOR']}.{macros['PATCH']}" == version
