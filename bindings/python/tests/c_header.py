"""Parses include/ocean_nav.h with a strict C parser (pycparser, after `cc -E` with minimal
stand-ins for <stddef.h>/<stdint.h>) into a small model of its functions, structs and enums.

Shared by the Python binding's tests (declarations checked against the header) and the MATLAB
tests (the header must stay within what MATLAB's loadlibrary accepts).
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import tempfile
from dataclasses import dataclass, field
from pathlib import Path

from pycparser import c_ast, c_parser

ROOT = Path(__file__).resolve().parents[3]
HEADER = ROOT / "include" / "ocean_nav.h"

# The scalar types the ABI may use: name -> (kind, size in bytes, signed).
SCALARS = {
    "int8_t": ("int", 1, True),
    "int16_t": ("int", 2, True),
    "int32_t": ("int", 4, True),
    "int64_t": ("int", 8, True),
    "uint8_t": ("int", 1, False),
    "uint16_t": ("int", 2, False),
    "uint32_t": ("int", 4, False),
    "uint64_t": ("int", 8, False),
    "size_t": ("int", 8, False),
    "char": ("char", 1, True),
    "float": ("float", 4, True),
    "double": ("float", 8, True),
}

_FAKE_STDDEF = "typedef unsigned long size_t;\n"
_FAKE_STDINT = "".join(
    f"typedef {c} {n};\n"
    for n, c in [
        ("int8_t", "signed char"),
        ("int16_t", "short"),
        ("int32_t", "int"),
        ("int64_t", "long"),
        ("uint8_t", "unsigned char"),
        ("uint16_t", "unsigned short"),
        ("uint32_t", "unsigned int"),
        ("uint64_t", "unsigned long"),
    ]
)


@dataclass(frozen=True)
class CType:
    """A C type: ``kind`` is scalar (``name`` in SCALARS), void, struct (``name``), pointer or
    array (``target``, ``length``), function (a callback: never allowed), union, or other."""

    kind: str
    name: str = ""
    const: bool = False
    target: "CType | None" = None
    length: int | None = None

    def canonical(self) -> str:
        """Layout-level spelling: scalars by kind and size, structs by name, const ignored."""
        if self.kind == "scalar":
            kind, size, signed = SCALARS[self.name]
            return f"{kind}{size * 8}" + ("" if kind != "int" else ("s" if signed else "u"))
        if self.kind == "pointer":
            return f"ptr({self.target.canonical()})"
        if self.kind == "array":
            return f"{self.target.canonical()}[{self.length}]"
        return f"{self.kind}:{self.name}" if self.name else self.kind

    def __str__(self) -> str:
        if self.kind == "pointer":
            return f"{self.target}{' const' if self.const else ''} *"
        if self.kind == "array":
            return f"{self.target}[{self.length}]"
        return ("const " if self.const else "") + (self.name or self.kind)


@dataclass
class Function:
    name: str
    returns: CType
    params: list[tuple[str, CType]]
    variadic: bool = False


@dataclass
class Struct:
    name: str
    fields: list[tuple[str, CType]] = field(default_factory=list)
    opaque: bool = True
    bitfields: list[str] = field(default_factory=list)


@dataclass
class Header:
    functions: dict[str, Function]
    structs: dict[str, Struct]
    enums: dict[str, dict[str, int]]
    aliases: dict[str, CType]  # typedef name -> type (e.g. OceanNavStatus -> int32_t)
    problems: list[str]  # constructs found while parsing that no FFI parser should meet
    source: str  # the header as written
    preprocessed: str


def preprocess(header: Path = HEADER, *, empty_std_headers: bool = False) -> str:
    """The header after `cc -E -std=c99`, with tiny stand-ins for the standard headers (empty
    ones when the consumer, like cffi, knows size_t and int32_t itself)."""
    compiler = os.environ.get("CC", "cc")
    if shutil.which(compiler) is None:
        raise RuntimeError(f"C compiler {compiler!r} not found (needed to preprocess the header)")
    with tempfile.TemporaryDirectory() as tmp:
        Path(tmp, "stddef.h").write_text("" if empty_std_headers else _FAKE_STDDEF)
        Path(tmp, "stdint.h").write_text("" if empty_std_headers else _FAKE_STDINT)
        out = subprocess.run(
            [compiler, "-E", "-P", "-std=c99", "-nostdinc", "-I", tmp, str(header)], check=True, capture_output=True, text=True
        )
    return out.stdout


class _Builder:
    def __init__(self):
        self.structs: dict[str, Struct] = {}
        self.enums: dict[str, dict[str, int]] = {}
        self.aliases: dict[str, CType] = {}
        self.problems: list[str] = []
        self.functions: dict[str, Function] = {}
        # The header writes each enumeration as `typedef int32_t Name;` followed by an anonymous
        # `enum { ... };` of its constants: the enum is recorded under that typedef's name.
        self.last_typedef: str | None = None

    # Types ---------------------------------------------------------------------------------

    def ctype(self, node, where: str) -> CType:
        if isinstance(node, c_ast.TypeDecl):
            const = "const" in node.quals
            inner = node.type
            if isinstance(inner, c_ast.IdentifierType):
                name = " ".join(inner.names)
                if name in SCALARS:
                    return CType("scalar", name, const)
                if name == "void":
                    return CType("void", "", const)
                if name in self.aliases:
                    alias = self.aliases[name]
                    return CType(alias.kind, alias.name, const or alias.const, alias.target, alias.length)
                return CType("other", name, const)
            if isinstance(inner, c_ast.Struct):
                self.struct(inner, where)
                return CType("struct", inner.name or "", const)
            if isinstance(inner, c_ast.Union):
                self.problems.append(f"{where}: union")
                return CType("union", inner.name or "", const)
            if isinstance(inner, c_ast.Enum):
                self.enum(inner)
                return CType("scalar", "int32_t", const)
        if isinstance(node, c_ast.PtrDecl):
            return CType("pointer", "", "const" in node.quals, self.ctype(node.type, where))
        if isinstance(node, c_ast.ArrayDecl):
            length = int(node.dim.value, 0) if isinstance(node.dim, c_ast.Constant) else None
            return CType("array", "", False, self.ctype(node.type, where), length)
        if isinstance(node, c_ast.FuncDecl):
            self.problems.append(f"{where}: function type (callback)")
            return CType("function", "")
        return CType("other", type(node).__name__)

    def struct(self, node: c_ast.Struct, where: str) -> None:
        if node.name is None:
            return
        entry = self.structs.setdefault(node.name, Struct(node.name))
        if node.decls is not None:
            entry.opaque = False
            entry.fields = []
            for decl in node.decls:
                if decl.bitsize is not None:
                    entry.bitfields.append(decl.name)
                    self.problems.append(f"{node.name}.{decl.name}: bit field")
                entry.fields.append((decl.name, self.ctype(decl.type, f"{node.name}.{decl.name}")))

    def enum(self, node: c_ast.Enum) -> None:
        if node.values is None:
            return
        values: dict[str, int] = {}
        last = -1
        for e in node.values.enumerators:
            last = int(e.value.value, 0) if e.value is not None else last + 1
            values[e.name] = last
        name = node.name or self.last_typedef or f"<anonymous {len(self.enums)}>"
        self.last_typedef = None
        self.enums[name] = values

    # Declarations --------------------------------------------------------------------------

    def typedef(self, node: c_ast.Typedef) -> None:
        t = node.type
        self.last_typedef = node.name
        if isinstance(t, c_ast.TypeDecl) and isinstance(t.type, c_ast.Struct):
            s = t.type
            if s.name is None:  # typedef struct { ... } Name;
                s.name = node.name
            self.struct(s, node.name)
            if s.name != node.name:
                self.structs.setdefault(node.name, self.structs[s.name])
            self.aliases[node.name] = CType("struct", node.name if s.name is None else s.name)
            return
        if isinstance(t, c_ast.TypeDecl) and isinstance(t.type, c_ast.IdentifierType) and node.name in SCALARS:
            return  # the stand-in <stdint.h>
        self.aliases[node.name] = self.ctype(t, node.name)

    def decl(self, node: c_ast.Decl) -> None:
        if not isinstance(node.type, c_ast.Enum):
            self.last_typedef = None
        if isinstance(node.type, c_ast.FuncDecl):
            f = node.type
            params: list[tuple[str, CType]] = []
            variadic = False
            for i, p in enumerate(f.args.params if f.args else []):
                if isinstance(p, c_ast.EllipsisParam):
                    variadic = True
                    self.problems.append(f"{node.name}: variadic")
                    continue
                t = self.ctype(p.type, f"{node.name}({p.name})")
                if t.kind == "void" and p.name is None:
                    continue  # f(void)
                params.append((p.name or f"arg{i}", t))
            self.functions[node.name] = Function(node.name, self.ctype(f.type, f"{node.name} return"), params, variadic)
        elif isinstance(node.type, c_ast.Enum):
            self.enum(node.type)
        elif isinstance(node.type, c_ast.Struct):
            self.struct(node.type, node.type.name or "struct")
        elif isinstance(node.type, c_ast.Union):
            self.problems.append(f"union {node.type.name}")
        else:
            self.problems.append(f"{node.name}: global variable")


def parse(header: Path = HEADER) -> Header:
    """Parses the header; raises pycparser's ParseError on anything that is not plain C99."""
    text = preprocess(header)
    ast = c_parser.CParser().parse(text, filename=str(header))
    b = _Builder()
    for node in ast.ext:
        if isinstance(node, c_ast.Typedef):
            b.typedef(node)
        elif isinstance(node, c_ast.Decl):
            b.decl(node)
        elif isinstance(node, c_ast.FuncDef):
            b.problems.append(f"{node.decl.name}: function body (inline definition) in the header")
        else:
            b.problems.append(f"unexpected {type(node).__name__}")
    return Header(b.functions, b.structs, b.enums, b.aliases, b.problems, header.read_text(), text)


def doc_comment_before(source: str, function: str) -> str | None:
    """The `/** ... */` comment that directly precedes ``function``'s declaration in the header
    as written, or None."""
    lines = source.splitlines()
    pattern = re.compile(rf"\b{re.escape(function)}\s*\(")
    for i, line in enumerate(lines):
        if pattern.search(line) and not line.lstrip().startswith(("*", "/*", "//")):
            j = i - 1
            if j < 0 or lines[j].strip() != "*/":
                return None
            k = j
            while k >= 0 and not lines[k].lstrip().startswith("/**"):
                k -= 1
            if k < 0:
                return None
            body = [ln.strip().lstrip("/*").strip() for ln in lines[k : j + 1]]
            return " ".join(p for p in body if p)
    return None
