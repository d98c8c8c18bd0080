"""A :class:`~hbfric.continuation.branch.Branch` as files: CSV columns plus a JSON
sidecar, written and read atomically as a pair by :func:`hbfric.io.write_pair` and
:func:`hbfric.io.read_pair`. The conversion (branch <-> columns and sidecar) is here;
the file mechanics are the I/O module's.

Columns: :data:`~hbfric.continuation.branch.COLUMNS`, the Floquet multipliers
``multiplier<i>_re/_im``, ``wheel_unloading``, the events ``events_rad`` and
``event_kinds`` (``;``-separated), the harmonics of ``u`` ``u<n>_re_m/_im_m``, and for a
multi-DOF structure the named columns ``<quantity>[<name>]`` of every DOF, contact and
wheel (``rms_acc_m_s2[carbody]``, ``stick_fraction[lenoir]``, ...). Every
switched branch goes beside its parent as ``<stem>_<name>.csv`` (+ ``.json``), listed in
the parent's sidecar under ``"switched_branches"``.
"""

from __future__ import annotations

import csv
import io
import math
from pathlib import Path

import numpy as np

from ..io import files
from ..errors import ValidationError
from .branch import COLUMNS, Branch, SpecialPoint

__all__ = ["branch_columns", "branch_from_columns", "load_branch", "save_branch"]


def branch_columns(branch: Branch) -> dict:
    """The CSV columns of ``branch`` (name -> sequence of cells)."""
    n = len(branch)
    cols = {k: branch.columns[k] if k in branch.columns else np.full(n, math.nan) for k in COLUMNS}
    lam = (np.full((n, 2), np.nan + 0j) if branch.floquet_multipliers is None
           else np.asarray(branch.floquet_multipliers, complex).reshape(n, -1))
    for i in range(lam.shape[1]):
        cols[f"multiplier{i + 1}_re"] = lam[:, i].real
        cols[f"multiplier{i + 1}_im"] = lam[:, i].imag
    cols["wheel_unloading"] = np.asarray(cols["dq_over_q0"], float) >= 1.0
    cols.update({k: v for k, v in branch.columns.items() if _named(k)})
    cols["events_rad"] = [";".join(repr(float(x)) for x in ev) for ev in branch.event_tau]
    cols["event_kinds"] = [";".join(k) for k in branch.event_kind]
    H = branch.u_harmonics.shape[1] - 1 if branch.u_harmonics.size else 0
    for m in range(H + 1):
        cols[f"u{m}_re_m"] = branch.u_harmonics[:, m].real
        cols[f"u{m}_im_m"] = branch.u_harmonics[:, m].imag
    return cols


def _named(key: str) -> bool:
    """A named column of a structure's branch, ``<quantity>[<name>]``."""
    return key.endswith("]") and "[" in key


def _sidecar(branch: Branch, csv_name: str, children: list) -> dict:
    side = dict(branch.meta)
    # the package versions that wrote the file (read when writing, not while computing)
    side.setdefault("versions", files.versions())
    side.update({
        "parameter": branch.parameter,
        "stop_reason": branch.stop_reason,
        "message": branch.message,
        "special_points": [dict(s.__dict__, multipliers=[list(m) for m in s.multipliers]) for s in branch.special],
        "csv": csv_name,
        "switched_branches": children,
    })
    return side


def save_branch(branch: Branch, csv_path, json_path=None):
    """Write ``branch`` as CSV plus a JSON sidecar (atomically, both or neither), and
    every switched branch beside it. Returns the paths ``(csv, json)`` of this branch."""
    csv_path = files.check_writable(csv_path, "csv")
    json_path = files.check_writable(json_path or str(csv_path) + ".json", "json")
    p = Path(csv_path)
    children = []
    for child in branch.switched:
        cp = p.with_name(f"{p.stem}_{child.meta.get('name', 'switched')}{p.suffix or '.csv'}")
        save_branch(child, cp)
        children.append({"csv": cp.name, **child.meta.get("switched_from", {})})
    return files.write_pair(csv_path, files.csv_text(branch_columns(branch)), _sidecar(branch, csv_path.name, children),
                            json_path)


def branch_from_columns(rows: list, side: dict, children: tuple = ()) -> Branch:
    """A branch from its CSV rows (dicts of strings) and its sidecar (consumed)."""
    if not rows:
        raise ValueError("no points")
    cols = {}
    for k in COLUMNS:
        if k not in rows[0] and k in ("stable", "max_abs_multiplier"):
            # a branch written without stability
            cols[k] = np.full(len(rows), False) if k == "stable" else np.full(len(rows), math.nan)
            continue
        vals = [r[k] for r in rows]
        if k == "topology":
            cols[k] = np.array(vals, dtype=object)
        elif k in ("consistent", "stable"):
            cols[k] = np.array([v == "True" for v in vals], dtype=bool)
        elif k in ("n_stick", "iterations"):
            cols[k] = np.array([int(v) for v in vals])
        else:
            cols[k] = np.array([float(v) for v in vals])
    for k in (k for k in rows[0] if _named(k)):
        vals = [r[k] for r in rows]
        if k.startswith("topology["):
            cols[k] = np.array(vals, dtype=object)
        elif all(v in ("True", "False") for v in vals):
            cols[k] = np.array([v == "True" for v in vals], dtype=bool)
        else:
            cols[k] = np.array([float(v) if v != "" else math.nan for v in vals])
    nm = 0
    while f"multiplier{nm + 1}_re" in rows[0]:
        nm += 1
    lam = (np.array([[complex(float(r[f"multiplier{i + 1}_re"]), float(r[f"multiplier{i + 1}_im"]))
                      for i in range(nm)] for r in rows], dtype=complex).reshape(len(rows), nm) if nm else None)
    ev = tuple(np.array([float(x) for x in r["events_rad"].split(";") if x]) for r in rows)
    kinds = tuple(tuple(x for x in r["event_kinds"].split(";") if x) for r in rows)
    H = 0
    while f"u{H + 1}_re_m" in rows[0]:
        H += 1
    uh = np.array([[complex(float(r[f"u{m}_re_m"]), float(r[f"u{m}_im_m"])) for m in range(H + 1)] for r in rows])
    special = tuple(SpecialPoint(**s) for s in side.pop("special_points", []))
    parameter = side.pop("parameter")
    stop = side.pop("stop_reason")
    msg = side.pop("message")
    side.pop("csv", None)
    side.pop("switched_branches", None)
    return Branch(parameter, cols, ev, kinds, uh, special, stop, msg, side, lam, tuple(children))


def load_branch(csv_path, json_path=None) -> Branch:
    """Read a branch written by :func:`save_branch` (the pair is verified by
    :func:`hbfric.io.read_pair`; a damaged file raises ValidationError)."""
    try:
        p = Path(csv_path)
        text, side = files.read_pair(csv_path, json_path, "branch")
        rows = list(csv.DictReader(io.StringIO(text, newline="")))
        if not rows:
            raise ValidationError("branch", str(csv_path), "has no points")
        children = tuple(load_branch(p.with_name(c["csv"])) for c in side.get("switched_branches", []))
        return branch_from_columns(rows, side, children)
    except (KeyError, ValueError, TypeError, AttributeError) as exc:
        if isinstance(exc, ValidationError):
            raise
        raise ValidationError("branch", str(csv_path), f"is not a branch file written by hbfric "
                              f"({type(exc).__name__}: {exc})") from None
