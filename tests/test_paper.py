"""Tests of :mod:`hbfric.paper` (the seed paper's cases as data). What the cases show is
checked in ``tests/paper/``; the figures are written by ``tests/test_cli.py``."""

from __future__ import annotations

import ast
from pathlib import Path

from hbfric import paper
from hbfric.io.study import default_study


def test_cases_are_the_figures_of_the_docstring():
    names = [c.name for c in paper.paper_cases()] + [paper.FIG8.name]
    assert names == ["fig3", "fig4", "fig5", "fig6", "fig7", "fig8"]
    for name in names:
        assert f"\n{name} " in paper.__doc__


def test_fig8_case_is_the_default_study():
    st = default_study()
    assert st.model.name == paper.PAPER_MODEL
    assert [(b.freq_hz, b.A_from, b.A_to) for b in st.branches] == \
        [(f, paper.FIG8.A_from, paper.FIG8.A_to) for f in paper.FIG8.freqs_hz]


def test_paper_imports_only_public_names():
    tree = ast.parse(Path(paper.__file__).read_text())
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and node.module != "__future__":
            assert node.col_offset == 0, f"import inside a function: line {node.lineno}"
            assert not any(a.name.startswith("_") for a in node.names), node.lineno
            assert not (node.module or "").split(".")[-1].startswith("_"), node.lineno
