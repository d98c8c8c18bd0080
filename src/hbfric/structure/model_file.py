"""Model files: a :class:`~hbfric.structure.system.Structure` written as TOML.

This module owns the schema of a model file, its validation (an unknown key, a wrong
type, a broken rule: one :class:`~hbfric.errors.ValidationError` naming the file, the
table and the key) and the assembly of named elements into the matrices of
:class:`Structure`. A file is in one of two forms.

**Named elements** (absolute vertical coordinates, SI units)::

    name = "y25-2dof"            # optional (default: the file's stem)
    primary_dof = "carbody"      # optional: the DOF whose acceleration is the headline
    reference_mass = 2325.0      # optional (default: the sum of the masses and bodies), kg
    g = 9.80665                  # optional, m/s^2
    speed_m_s = 20.0             # only with wheelsets placed by x_m

    [[mass]]                     # a point mass: one DOF, its vertical displacement z
    name = "carbody"
    m = 1925.0                   # kg

    [[body]]                     # a rigid body with pitch: DOFs "<name>.bounce", "<name>.pitch"
    name = "frame"
    m = 2600.0                   # kg
    J = 1300.0                   # pitch inertia about its centre of mass, kg m^2

    [[wheelset]]                 # a track input: it follows eta(t - delay)
    name = "wheelset"
    m = 650.0                    # kg (its inertia enters its wheel-rail force dQ only)
    delay_s = 0.0                # or x_m (longitudinal position, m, forward positive)
    static_load_N = 22818.0      # optional Q0 (default below)

    [[spring]]                   # k (N/m) between two points
    between = ["carbody", "frame"]
    k = 8.0e6
    [[damper]]                   # c (N s/m) between two points
    between = ["carbody", "frame"]
    c = 2000.0
    [[friction]]                 # a friction contact, g = z(first) - z(second)
    name = "lenoir"
    between = ["frame", "wheelset"]
    mu_s = 0.204
    mu_k = 0.17
    N = 9126.0                   # normal force, N

A *point* is the name of a mass, of a body (its centre of mass), of a wheelset, the word
``"ground"``, or an inline table ``{ at = "frame", x = 1.25 }``: the point of body
``frame`` at ``x`` metres forward of its centre, whose vertical displacement is
``z + x theta`` (``z`` the bounce, m, up positive; ``theta`` the pitch, rad, positive
when the front rises). The DOFs are the masses in file order, then
the bodies (bounce, pitch) in file order. Assembly, with ``d_P`` the DOF vector of point
``P`` (``z_P = d_P^T x``):

- a spring ``k`` between structure points ``P, Q``: ``K += k (d_P - d_Q)(d_P - d_Q)^T``
  (``d_Q = 0`` for the ground); a damper likewise into ``C``;
- a spring/damper between a structure point ``P`` and a wheelset: a
  :class:`~hbfric.structure.system.TrackInput` ``(b = d_P, k, c, delay)`` (a spring and
  a damper on the same point and wheelset form one input);
- a friction contact between ``P`` and ``Q``: ``g = z_P - z_Q``, a
  :class:`~hbfric.structure.system.Contact` ``g = w^T x - e eta(t - d)`` with
  ``w = d_P - d_Q`` (``d = 0`` for the ground and a wheelset), ``e = +1`` when ``Q``
  is a wheelset, ``-1`` when ``P`` is one (``0`` otherwise) and ``d`` its delay; the
  friction force ``f`` pushes ``P`` by ``-f`` and ``Q`` by ``+f``;
- every wheelset gets a :class:`~hbfric.structure.system.WheelLoad`: ``dQ = m eta'' -``
  (the upward pull of its springs, dampers and contacts). Its default static load is
  ``Q0 = m g + `` the load its springs carry at the static equilibrium under gravity
  with every friction contact unloaded (``K x_s = -g m_vec``, ``Q0 = m g - kx^T x_s``).
- wheelset delays: ``delay_s`` each, or ``x_m`` each with ``speed_m_s``:
  ``delay = (max x_m - x_m) / speed`` (the leading wheelset meets the track first).

**Plain matrices** (any coordinates, e.g. relative ones with the inertial load)::

    dofs = ["u"]
    M = [[2325.0]]
    K = [[830e3]]
    C = [[0.0]]                  # optional
    inertial = [1.0]             # optional r: the load -M r eta''
    [[contact]]                  # name, w, mu_s, mu_k, N, track_gain, delay_s
    [[input]]                    # name, b, k, c, delay_s
    [[wheel]]                    # name, m, static_load_N, kx, cx, friction, k_track, c_track, delay_s

with the meaning of :class:`Structure`'s fields. The two forms do not mix.
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import ValidationError
from ..model import G_STANDARD
from .system import Contact, Structure, TrackInput, WheelLoad

__all__ = ["load_model", "parse_model", "GROUND"]

#: The name of the fixed ground as a point.
GROUND = "ground"

_TOP_COMMON = {"name", "primary_dof", "reference_mass", "g"}
_ELEMENT_TABLES = {"mass", "body", "wheelset", "spring", "damper", "friction"}
_ELEMENT_TOP = _TOP_COMMON | _ELEMENT_TABLES | {"speed_m_s"}
_MATRIX_TOP = _TOP_COMMON | {"dofs", "M", "K", "C", "inertial", "contact", "input", "wheel"}

_KEYS = {
    "mass": {"name", "m"},
    "body": {"name", "m", "J"},
    "wheelset": {"name", "m", "delay_s", "x_m", "static_load_N"},
    "spring": {"name", "between", "k"},
    "damper": {"name", "between", "c"},
    "friction": {"name", "between", "mu_s", "mu_k", "N"},
    "contact": {"name", "w", "mu_s", "mu_k", "N", "track_gain", "delay_s"},
    "input": {"name", "b", "k", "c", "delay_s"},
    "wheel": {"name", "m", "static_load_N", "kx", "cx", "friction", "k_track", "c_track", "delay_s"},
}
_REQUIRED = {
    "mass": ("name", "m"),
    "body": ("name", "m", "J"),
    "wheelset": ("name",),
    "spring": ("between", "k"),
    "damper": ("between", "c"),
    "friction": ("between", "mu_s", "mu_k", "N"),
    "contact": ("w", "mu_s", "mu_k", "N"),
    "input": ("b", "k"),
    "wheel": ("name", "static_load_N", "kx"),
}


class _Reader:
    """Typed access to the tables of one file; every error names ``file: table.key``."""

    def __init__(self, source: str):
        self.source = source

    def error(self, where: str, value, rule: str) -> ValidationError:
        return ValidationError(f"{self.source}: {where}", value, rule)

    def keys(self, where: str, table, allowed, required=()):
        if not isinstance(table, dict):
            raise self.error(where, table, "must be a table")
        for k in table:
            if k not in allowed:
                raise self.error(f"{where}.{k}" if where else k, table[k],
                                 f"unknown key; allowed: {', '.join(sorted(allowed))}")
        for k in required:
            if k not in table:
                raise self.error(f"{where}.{k}" if where else k, None, "is required")

    def number(self, where: str, value, *, lo: float | None = None, lo_open: bool = False) -> float:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise self.error(where, value, "must be a number")
        try:
            x = float(value)
        except OverflowError:
            raise self.error(where, f"{str(value)[:20]}...", "must be a number within the float range") from None
        if not math.isfinite(x):
            raise self.error(where, value, "must be finite")
        if lo is not None and (x <= lo if lo_open else x < lo):
            raise self.error(where, x, f"must be {'>' if lo_open else '>='} {lo:g}")
        return x

    def text(self, where: str, value) -> str:
        if not isinstance(value, str) or not value.strip():
            raise self.error(where, value, "must be a non-empty string")
        return value

    def vector(self, where: str, value, n: int | None = None) -> list:
        if not isinstance(value, list):
            raise self.error(where, value, "must be an array of numbers")
        out = [self.number(f"{where}[{i}]", v) for i, v in enumerate(value)]
        if n is not None and len(out) != n:
            raise self.error(where, out, f"must have {n} entries")
        return out

    def matrix(self, where: str, value, n: int) -> np.ndarray:
        if not isinstance(value, list) or len(value) != n:
            raise self.error(where, "(matrix)" if isinstance(value, list) else value,
                             f"must be an array of {n} rows (one per DOF)")
        return np.array([self.vector(f"{where}[{i}]", row, n) for i, row in enumerate(value)], dtype=float)

    def tables(self, data: dict, key: str) -> list:
        v = data.get(key, [])
        if isinstance(v, dict):
            v = [v]
        if not isinstance(v, list) or not all(isinstance(t, dict) for t in v):
            raise self.error(key, v, f"must be tables [[{key}]]")
        for i, t in enumerate(v):
            self.keys(f"{key}[{i}]", t, _KEYS[key], _REQUIRED[key])
        return v


def load_model(path) -> Structure:
    """The :class:`Structure` a TOML model file describes (the module docstring).

    Parameters
    ----------
    path : str or os.PathLike

    Raises
    ------
    ValidationError
        An unreadable file, invalid TOML, an unknown key, a wrong type or a broken rule;
        the field names the file, the table and the key (``y25.toml: spring[0].k``).
    """
    p = Path(path)
    try:
        raw = p.read_bytes()
    except OSError as exc:
        raise ValidationError("model file", str(path), f"cannot read it: {exc.strerror or exc}") from None
    try:
        data = tomllib.loads(raw.decode("utf-8"))
    except UnicodeDecodeError:
        raise ValidationError("model file", str(path), "is not a UTF-8 text file (a TOML model file is)") from None
    except tomllib.TOMLDecodeError as exc:
        raise ValidationError("model file", str(path), f"is not valid TOML: {exc}") from None
    return parse_model(data, source=str(path), default_name=p.stem)


def parse_model(data: dict, source: str = "model", default_name: str = "custom") -> Structure:
    """The :class:`Structure` of parsed TOML ``data``; errors name ``source: table.key``."""
    r = _Reader(source)
    if not isinstance(data, dict):
        raise r.error("", data, "must be a table")
    elements = _ELEMENT_TABLES & set(data)
    matrices = {"dofs", "M", "K", "C", "inertial", "contact", "input", "wheel"} & set(data)
    if elements and matrices:
        a, b = sorted(matrices)[0], sorted(elements)[0]
        raise r.error(a, "(given)", f"the matrix form ({a}) cannot be combined with named elements ({b}): "
                                    "write the model one way")
    if matrices:
        r.keys("", data, _MATRIX_TOP)
        fields = _matrix_form(r, data)
    else:
        r.keys("", data, _ELEMENT_TOP)
        fields = _element_form(r, data)
    name = r.text("name", data["name"]) if "name" in data else default_name
    g = r.number("g", data["g"], lo=0.0, lo_open=True) if "g" in data else G_STANDARD
    dofs = fields["dofs"]
    primary = 0
    if "primary_dof" in data:
        pd = r.text("primary_dof", data["primary_dof"])
        if pd not in dofs:
            raise r.error("primary_dof", pd, f"must name a DOF; known: {', '.join(dofs)}")
        primary = dofs.index(pd)
    ref = fields.pop("reference_mass", None)
    if "reference_mass" in data:
        ref = r.number("reference_mass", data["reference_mass"], lo=0.0, lo_open=True)
    try:
        return Structure(name=name, g=g, primary_dof=primary, reference_mass=ref, **fields)
    except ValidationError as exc:
        field = exc.field
        if not matrices and field == "K":
            raise r.error("spring", "(stiffness)", "the springs (with those to the wheelsets) must hold every "
                                                   "DOF: the stiffness has a free rigid-body mode") from None
        raise r.error(field, exc.value, exc.rule) from None


# ------------------------------------------------------------------ matrix form
def _matrix_form(r: _Reader, data: dict) -> dict:
    for key in ("dofs", "M", "K"):
        if key not in data:
            raise r.error(key, None, "is required in the matrix form (with M and K)")
    dofs = data["dofs"]
    if not isinstance(dofs, list) or not dofs:
        raise r.error("dofs", dofs, "must be a non-empty array of DOF names")
    dofs = [r.text(f"dofs[{i}]", d) for i, d in enumerate(dofs)]
    n = len(dofs)
    out = {"dofs": tuple(dofs), "M": r.matrix("M", data["M"], n), "K": r.matrix("K", data["K"], n)}
    if "C" in data:
        out["C"] = r.matrix("C", data["C"], n)
    if "inertial" in data:
        out["inertial"] = tuple(r.vector("inertial", data["inertial"], n))
    contacts = []
    for i, t in enumerate(r.tables(data, "contact")):
        w = f"contact[{i}]"
        name = r.text(f"{w}.name", t["name"]) if "name" in t else f"contact{i + 1}"
        contacts.append(_build(r, w, Contact, name=name, w=tuple(r.vector(f"{w}.w", t["w"], n)),
                               mu_s=r.number(f"{w}.mu_s", t["mu_s"], lo=0, lo_open=True),
                               mu_k=r.number(f"{w}.mu_k", t["mu_k"], lo=0, lo_open=True),
                               N=r.number(f"{w}.N", t["N"], lo=0, lo_open=True),
                               track_gain=r.number(f"{w}.track_gain", t.get("track_gain", 0.0)),
                               delay_s=r.number(f"{w}.delay_s", t.get("delay_s", 0.0), lo=0)))
    if not contacts:
        raise r.error("contact", None, "needs at least one [[contact]] table (a friction contact)")
    inputs = []
    for i, t in enumerate(r.tables(data, "input")):
        w = f"input[{i}]"
        name = r.text(f"{w}.name", t["name"]) if "name" in t else f"input{i + 1}"
        inputs.append(_build(r, w, TrackInput, name=name, b=tuple(r.vector(f"{w}.b", t["b"], n)),
                             k=r.number(f"{w}.k", t["k"], lo=0), c=r.number(f"{w}.c", t.get("c", 0.0), lo=0),
                             delay_s=r.number(f"{w}.delay_s", t.get("delay_s", 0.0), lo=0)))
    wheels = []
    m = len(contacts)
    for i, t in enumerate(r.tables(data, "wheel")):
        w = f"wheel[{i}]"
        wheels.append(_build(r, w, WheelLoad, name=r.text(f"{w}.name", t["name"]),
                             m=r.number(f"{w}.m", t.get("m", 0.0), lo=0),
                             static_load_N=r.number(f"{w}.static_load_N", t["static_load_N"], lo=0, lo_open=True),
                             kx=tuple(r.vector(f"{w}.kx", t["kx"], n)),
                             cx=tuple(r.vector(f"{w}.cx", t.get("cx", [0.0] * n), n)),
                             friction=tuple(r.vector(f"{w}.friction", t.get("friction", [0.0] * m), m)),
                             k_track=r.number(f"{w}.k_track", t.get("k_track", 0.0)),
                             c_track=r.number(f"{w}.c_track", t.get("c_track", 0.0)),
                             delay_s=r.number(f"{w}.delay_s", t.get("delay_s", 0.0), lo=0)))
    out.update(contacts=tuple(contacts), inputs=tuple(inputs), wheels=tuple(wheels))
    return out


def _build(r: _Reader, where: str, kind, **kw):
    """``kind(**kw)``, its own validation errors renamed to the table they came from."""
    try:
        return kind(**kw)
    except ValidationError as exc:
        key = exc.field.rsplit(" ", 1)[-1]
        raise r.error(f"{where}.{key}" if key in _KEYS.get(where.split("[")[0], ()) else where,
                      exc.value, exc.rule) from None


# ----------------------------------------------------------------- element form
@dataclass(frozen=True)
class _Point:
    """A point of the model: ``z = d^T x`` on the structure, a wheelset's track input,
    or the ground."""

    label: str
    d: tuple | None = None      # DOF vector (structure point)
    wheelset: str | None = None

    @property
    def ground(self) -> bool:
        return self.d is None and self.wheelset is None


def _element_form(r: _Reader, data: dict) -> dict:
    masses = r.tables(data, "mass")
    bodies = r.tables(data, "body")
    wheelsets = r.tables(data, "wheelset")
    if not masses and not bodies:
        raise r.error("mass", None, "needs at least one [[mass]] or [[body]] table (or the matrix form: dofs, M, K)")
    dofs, mass_diag, owners = [], [], {}
    translational = []
    for i, t in enumerate(masses):
        w = f"mass[{i}]"
        name = _owner_name(r, f"{w}.name", t["name"], owners, w)
        owners[name] = ("mass", len(dofs))
        dofs.append(name)
        m = r.number(f"{w}.m", t["m"], lo=0, lo_open=True)
        mass_diag.append(m)
        translational.append(m)
    for i, t in enumerate(bodies):
        w = f"body[{i}]"
        name = _owner_name(r, f"{w}.name", t["name"], owners, w)
        owners[name] = ("body", len(dofs))
        dofs += [f"{name}.bounce", f"{name}.pitch"]
        m = r.number(f"{w}.m", t["m"], lo=0, lo_open=True)
        mass_diag += [m, r.number(f"{w}.J", t["J"], lo=0, lo_open=True)]
        translational += [m, 0.0]
    if len(set(dofs)) != len(dofs):
        dup = next(d for d in dofs if dofs.count(d) > 1)
        raise r.error("mass", dup, "a mass is named like a body's DOF: names must be unique")
    n = len(dofs)
    # wheelsets and their delays
    ws = {}
    placed = [("x_m" in t) for t in wheelsets]
    if any(placed) and not all(placed):
        i = placed.index(False)
        raise r.error(f"wheelset[{i}].x_m", None, "is required when another wheelset gives x_m (place every "
                                                  "wheelset by x_m, or give each a delay_s)")
    speed = None
    if any(placed):
        if "speed_m_s" not in data:
            raise r.error("speed_m_s", None, "is required with wheelsets placed by x_m (their delays are "
                                             "distance / speed)")
        speed = r.number("speed_m_s", data["speed_m_s"], lo=0, lo_open=True)
    elif "speed_m_s" in data:
        raise r.error("speed_m_s", data["speed_m_s"], "is used only with wheelsets placed by x_m")
    xs = []
    for i, t in enumerate(wheelsets):
        w = f"wheelset[{i}]"
        if "x_m" in t and "delay_s" in t:
            raise r.error(f"{w}.delay_s", t["delay_s"], "cannot be combined with x_m (give one)")
        if "x_m" in t:
            xs.append(r.number(f"{w}.x_m", t["x_m"]))
    x_lead = max(xs) if xs else 0.0
    for i, t in enumerate(wheelsets):
        w = f"wheelset[{i}]"
        name = _owner_name(r, f"{w}.name", t["name"], owners, w)
        if name in dofs:
            raise r.error(f"{w}.name", name, "is already a DOF's name: names must be unique")
        owners[name] = ("wheelset", i)
        delay = (x_lead - xs[i]) / speed if speed is not None else r.number(f"{w}.delay_s", t.get("delay_s", 0.0), lo=0)
        ws[name] = {"m": r.number(f"{w}.m", t.get("m", 0.0), lo=0), "delay": delay, "where": w,
                    "Q0": (r.number(f"{w}.static_load_N", t["static_load_N"], lo=0, lo_open=True)
                           if "static_load_N" in t else None),
                    "kx": np.zeros(n), "cx": np.zeros(n), "friction": [], "k": 0.0, "c": 0.0, "used": False}

    def point(where, ref) -> _Point:
        if isinstance(ref, str):
            if ref == GROUND:
                return _Point(GROUND)
            if ref not in owners:
                raise r.error(where, ref, f"unknown point; known: {', '.join(list(owners) + [GROUND])}")
            kind, idx = owners[ref]
            if kind == "wheelset":
                return _Point(ref, wheelset=ref)
            d = np.zeros(n)
            d[idx] = 1.0
            return _Point(ref, d=tuple(d))
        if isinstance(ref, dict):
            r.keys(where, ref, {"at", "x"}, ("at", "x"))
            at = r.text(f"{where}.at", ref["at"])
            x = r.number(f"{where}.x", ref["x"])
            if at not in owners or owners[at][0] != "body":
                bodies_ = [k for k, v in owners.items() if v[0] == "body"]
                raise r.error(f"{where}.at", at, "must name a [[body]] (a point at x lies on a rigid body); "
                                                 f"bodies: {', '.join(bodies_) or 'none'}")
            d = np.zeros(n)
            d[owners[at][1]] = 1.0
            d[owners[at][1] + 1] = x
            return _Point(f"{at}@{x:g}", d=tuple(d))
        raise r.error(where, ref, f"must be a point: a name, \"{GROUND}\", or {{ at = BODY, x = METRES }}")

    def ends(where, t):
        b = t["between"]
        if not isinstance(b, list) or len(b) != 2:
            raise r.error(f"{where}.between", b, "must be an array of two points")
        p, q = point(f"{where}.between[0]", b[0]), point(f"{where}.between[1]", b[1])
        if p.d is None and q.d is None:
            raise r.error(f"{where}.between", b, "connects no DOF of the structure (one end must be a mass "
                                                 "or a body)")
        if p.wheelset and q.wheelset:
            raise r.error(f"{where}.between", b, "connects two wheelsets")
        return p, q

    K = np.zeros((n, n))
    C = np.zeros((n, n))
    inputs = {}  # (wheelset, d) -> [k, c, labels]

    def linear(table, coef):
        for i, t in enumerate(r.tables(data, table)):
            w = f"{table}[{i}]"
            p, q = ends(w, t)
            val = r.number(f"{w}.{coef}", t[coef], lo=0)
            ws_end = p if p.wheelset else q if q.wheelset else None
            if ws_end is None:
                d = np.asarray(p.d if p.d is not None else np.zeros(n)) - np.asarray(q.d if q.d is not None else np.zeros(n))
                if not d.any():
                    raise r.error(f"{w}.between", t["between"], "joins a point to itself")
                (K if coef == "k" else C)[...] += val * np.outer(d, d)
                continue
            s = q if ws_end is p else p
            rec = ws[ws_end.wheelset]
            rec["used"] = True
            key = (ws_end.wheelset, s.d)
            entry = inputs.setdefault(key, {"k": 0.0, "c": 0.0, "label": s.label})
            entry[coef] += val
            rec["kx" if coef == "k" else "cx"] += val * np.asarray(s.d)
            rec["k" if coef == "k" else "c"] += val

    linear("spring", "k")
    linear("damper", "c")
    contacts = []
    frictions = r.tables(data, "friction")
    if not frictions:
        raise r.error("friction", None, "needs at least one [[friction]] table (a friction contact)")
    for j, t in enumerate(frictions):
        w = f"friction[{j}]"
        p, q = ends(w, t)
        name = r.text(f"{w}.name", t["name"]) if "name" in t else f"friction{j + 1}"
        if name in [c.name for c in contacts]:
            raise r.error(f"{w}.name", name, "names must be unique among the friction contacts")
        zero = np.zeros(n)
        wv = np.asarray(p.d if p.d is not None else zero) - np.asarray(q.d if q.d is not None else zero)
        if not wv.any():
            raise r.error(f"{w}.between", t["between"], "joins a point to itself")
        gain, delay = 0.0, 0.0
        for end, sign in ((p, -1.0), (q, 1.0)):
            if end.wheelset:
                rec = ws[end.wheelset]
                rec["used"] = True
                gain, delay = sign, rec["delay"]
        for name_ws, rec in ws.items():
            rec["friction"].append(1.0 if q.wheelset == name_ws else -1.0 if p.wheelset == name_ws else 0.0)
        contacts.append(_build(r, w, Contact, name=name, w=tuple(wv),
                               mu_s=r.number(f"{w}.mu_s", t["mu_s"], lo=0, lo_open=True),
                               mu_k=r.number(f"{w}.mu_k", t["mu_k"], lo=0, lo_open=True),
                               N=r.number(f"{w}.N", t["N"], lo=0, lo_open=True),
                               track_gain=gain, delay_s=delay))
    for name_ws, rec in ws.items():
        if not rec["used"]:
            raise r.error(f"{rec['where']}.name", name_ws, "is connected to no spring, damper or friction contact")
    per_ws = {}
    for (wname, _), _e in inputs.items():
        per_ws[wname] = per_ws.get(wname, 0) + 1
    track_inputs = []
    for (wname, d), e in inputs.items():
        label = wname if per_ws[wname] == 1 else f"{wname}/{e['label']}"
        track_inputs.append(TrackInput(label, d, e["k"], e["c"], ws[wname]["delay"]))
    g = r.number("g", data["g"], lo=0.0, lo_open=True) if "g" in data else G_STANDARD
    Mm = np.diag(mass_diag)
    Kasm = K + sum((it.k * np.outer(it.b, it.b) for it in track_inputs), np.zeros((n, n)))
    wheels = []
    x_static = None
    for name_ws, rec in ws.items():
        Q0 = rec["Q0"]
        if Q0 is None:
            if x_static is None:
                try:
                    x_static = np.linalg.solve(Kasm, -g * np.asarray(translational))
                except np.linalg.LinAlgError:
                    raise r.error("spring", "(stiffness)", "the springs (with those to the wheelsets) must hold "
                                                           "every DOF: the stiffness has a free rigid-body mode") from None
            Q0 = rec["m"] * g - float(rec["kx"] @ x_static)
            if not Q0 > 0:
                raise r.error(f"{rec['where']}.static_load_N", None,
                              f"the static load the springs put on it is {Q0:.6g} N (not > 0): give static_load_N")
        wheels.append(_build(r, rec["where"], WheelLoad, name=name_ws, m=rec["m"], static_load_N=Q0,
                             kx=tuple(rec["kx"]), cx=tuple(rec["cx"]), friction=tuple(rec["friction"]),
                             k_track=rec["k"], c_track=rec["c"], delay_s=rec["delay"]))
    return {"dofs": tuple(dofs), "M": Mm, "K": K, "C": C, "contacts": tuple(contacts),
            "inputs": tuple(track_inputs), "wheels": tuple(wheels),
            "reference_mass": float(sum(translational))}


def _owner_name(r: _Reader, where: str, value, owners: dict, table: str) -> str:
    name = r.text(where, value)
    if name == GROUND:
        raise r.error(where, name, f"'{GROUND}' names the fixed ground: choose another name")
    if "@" in name:
        raise r.error(where, name, "must not contain '@'")
    if name in owners:
        raise r.error(where, name, "names must be unique among masses, bodies and wheelsets")
    return name
