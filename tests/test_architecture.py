"""The package's layering rules, checked on the source (``ast``, nothing is imported).

A *unit* is a subpackage (a directory under ``src/hbfric``) or the top level (the
modules directly in ``src/hbfric``, and the package ``__init__``). Across units only
public names are used:

- no ``from X import _name`` and no ``X._name`` (``X`` a module of another unit), and no
  import of a module whose dotted path has a private part (``hbfric.a._b``) from another
  unit (dunder names such as ``__version__`` are public);
- the generated code ``hbfric._generated`` is imported by ``hbfric.kernels`` only (its
  numerical interface; ``_generated`` is produced by ``derivations/generate.py``);
- the continuation reads the harmonic balance and the time domain through the names
  those packages export (``hbfric.harmonic_balance``, ``hbfric.timedomain``), never
  through their modules (``harmonic_balance.events``, ...).
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parents[1] / "src" / "hbfric"

#: units that may import ``hbfric._generated``
GENERATED_READERS = {"kernels", "_generated"}
#: packages the continuation reads through their exported names only
CONTINUATION_SOURCES = ("harmonic_balance", "timedomain")


def _private(name: str) -> bool:
    return name.startswith("_") and not (name.startswith("__") and name.endswith("__"))


def _module_of(path: Path) -> tuple:
    """Dotted name of a source file as a tuple (``("hbfric", "continuation", "problem")``)."""
    parts = ("hbfric",) + path.relative_to(SRC).with_suffix("").parts
    return parts[:-1] if parts[-1] == "__init__" else parts


def _is_package(mod: tuple) -> bool:
    return (SRC.joinpath(*mod[1:]) / "__init__.py").is_file()


def _is_module(mod: tuple) -> bool:
    """``mod`` is a module or package of the source tree."""
    if mod == ("hbfric",):
        return True
    return mod[0] == "hbfric" and (_is_package(mod) or SRC.joinpath(*mod[1:]).with_suffix(".py").is_file())


def unit_of(mod: tuple) -> str:
    """The unit of a module: its subpackage's name, or ``""`` for the top level."""
    if len(mod) > 1 and (SRC / mod[1]).is_dir():
        return mod[1]
    return ""


class _Imports(ast.NodeVisitor):
    """The violations of one file (``(line, text)``)."""

    def __init__(self, mod: tuple, is_pkg: bool):
        self.mod, self.unit = mod, unit_of(mod)
        self.pkg = mod if is_pkg else mod[:-1]
        self.bound: dict[str, tuple] = {}  # local name -> hbfric module it names
        self.found: list[tuple] = []
        self.deep: list[tuple] = []  # imports of another package's modules

    def _foreign(self, target: tuple) -> bool:
        return target[0] == "hbfric" and unit_of(target) != self.unit

    def _check_target(self, node, target: tuple):
        if not self._foreign(target):
            return
        text = ".".join(target)
        if "_generated" in target:
            if self.unit not in GENERATED_READERS:
                self.found.append((node.lineno, f"imports {text} (only hbfric.kernels reads the generated code)"))
        elif any(_private(p) for p in target[1:]):
            self.found.append((node.lineno, f"imports the private module {text}"))
        if len(target) > 2 and _is_module(target):
            self.deep.append((node.lineno, text))

    def visit_Import(self, node):
        for a in node.names:
            target = tuple(a.name.split("."))
            if target[0] != "hbfric":
                continue
            self._check_target(node, target)
            if a.asname:
                self.bound[a.asname] = target
            else:
                self.bound[target[0]] = target[:1]

    def visit_ImportFrom(self, node):
        if node.level:
            base = self.pkg[: len(self.pkg) - node.level + 1]
            target = base + (tuple(node.module.split(".")) if node.module else ())
        else:
            target = tuple(node.module.split(".")) if node.module else ()
        if not target or target[0] != "hbfric":
            return
        self._check_target(node, target)
        for a in node.names:
            sub = target + (a.name,)
            if self._foreign(sub) and _private(a.name):
                self.found.append((node.lineno, f"from {'.'.join(target)} import {a.name}"))
            elif _is_module(sub):
                self._check_target(node, sub)
            if _is_module(sub):
                self.bound[a.asname or a.name] = sub

    def _resolve(self, node):
        """The hbfric module an expression names (``None`` if not a module)."""
        if isinstance(node, ast.Name):
            return self.bound.get(node.id)
        if isinstance(node, ast.Attribute):
            base = self._resolve(node.value)
            if base is not None and _is_module(base + (node.attr,)):
                return base + (node.attr,)
        return None

    def visit_Attribute(self, node):
        if _private(node.attr):
            owner = self._resolve(node.value)
            if owner is not None and self._foreign(owner):
                self.found.append((node.lineno, f"uses {'.'.join(owner)}.{node.attr}"))
        self.generic_visit(node)


def _scan(path: Path) -> _Imports:
    v = _Imports(_module_of(path), path.name == "__init__.py")
    v.visit(ast.parse(path.read_text(encoding="utf-8"), filename=str(path)))
    return v


SOURCES = sorted(SRC.rglob("*.py"))


def test_sources_found():
    assert len(SOURCES) > 30 and (SRC / "continuation" / "problem.py") in SOURCES


@pytest.mark.parametrize("path", SOURCES, ids=lambda p: str(p.relative_to(SRC)))
def test_no_private_names_across_units(path):
    found = _scan(path).found
    assert not found, "\n".join(f"{path.relative_to(SRC.parent)}:{line}: {text}" for line, text in found)


@pytest.mark.parametrize("path", sorted((SRC / "continuation").glob("*.py")), ids=lambda p: p.name)
def test_continuation_reads_exported_names_only(path):
    deep = [(line, text) for line, text in _scan(path).deep
            if text.split(".")[1] in CONTINUATION_SOURCES]
    assert not deep, "\n".join(f"{path.relative_to(SRC.parent)}:{line}: imports the module {text}"
                               for line, text in deep)


# -- the checker itself, on small sources -----------------------------------------------
def _violations(source: str, module: str = "hbfric.continuation.problem") -> list:
    mod = tuple(module.split("."))
    v = _Imports(mod, _is_package(mod))
    v.visit(ast.parse(source))
    return [text for _, text in v.found]


@pytest.mark.parametrize("source", [
    "from ..harmonic_balance.events import _compiled",
    "from hbfric.harmonic_balance.events import _Evaluator as E",
    "from ..harmonic_balance import events as hbm\nhbm._newton(1)",
    "import hbfric.harmonic_balance.events as hbm\nx = hbm._g",
    "import hbfric\nx = hbfric.harmonic_balance.events._pieces",
    "from .. import harmonic_balance\nharmonic_balance.events._ordered(1)",
    "from .._generated import tails",
    "from hbfric import _generated",
    "from ..validation import _short",
])
def test_checker_finds(source):
    assert _violations(source)


@pytest.mark.parametrize("source, module", [
    ("from ..harmonic_balance import EventBalance, guess_from_steady_state", "hbfric.continuation.problem"),
    ("from .branch import _private_helper", "hbfric.continuation.problem"),  # same unit
    ("from . import events as _ev\n_ev._compiled(1)", "hbfric.harmonic_balance.problem"),  # same unit
    ("from hbfric._generated import tails", "hbfric.kernels.tails"),  # the generated code's reader
    ("from hbfric import __version__", "hbfric.cli"),  # dunder
    ("import numpy as np\nx = np._NoValue", "hbfric.continuation.problem"),  # not hbfric
    ("from ..model import Track\nTrack._fields", "hbfric.continuation.problem"),  # a class, not a module
])
def test_checker_allows(source, module):
    assert not _violations(source, module)
