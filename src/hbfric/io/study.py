"""Study files: everything the ``hbfric continue`` flags say, as TOML.

This module owns the schema of a study (model, branches, options, outputs), its
validation (an unknown key or a wrong type is an error naming the key), the built-in
default study (the seed paper's Fig. 8: the Y25 wagon at 6 and 9 Hz over ``A`` from
0 to 5), the file names of its branches, and what one branch of it runs
(:func:`run_branch`); writing the results is the caller's (:mod:`hbfric.io.files`).

Example::

    [model]
    preset = "y25-empty"      # then optional overrides: M, m, k, c, mu_s, mu_k, N

    [options]
    harmonics = 25
    tail = true

    [[branch]]                # amplitude branch: A range or amplitude range (m)
    freq_hz = 6.0
    A_from = 0.0
    A_to = 5.0

    [[branch]]                # frequency branch at a fixed amplitude
    amp_m = 1e-3
    freq_from_hz = 2.0
    freq_to_hz = 12.0

    [output]
    dir = "hbfric-out"        # CSV + JSON per branch, and the figure
    plot = "fig8.png"         # relative to dir; "" for none
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

from ..continuation import Branch, ContinuationOptions, continue_amplitude, continue_frequency
from ..errors import ValidationError
from ..model import MAX_A, Oscillator, preset
from ..validation import harmonics, integer, short_value

_MODEL_KEYS = {"preset": str, "M": float, "m": float, "k": float, "c": float, "mu_s": float, "mu_k": float,
               "N": float}
_BRANCH_KEYS = {"freq_hz": float, "A_from": float, "A_to": float, "amp_from_m": float, "amp_to_m": float,
                "amp_m": float, "freq_from_hz": float, "freq_to_hz": float, "name": str}
_OPTION_KEYS = ContinuationOptions.flat_keys()
_OUTPUT_KEYS = {"dir": str, "plot": str}
_TOP_KEYS = {"model", "options", "branch", "output"}


@dataclass(frozen=True)
class BranchSpec:
    """One branch of a study: over ``A`` (or the amplitude in m) at ``freq_hz``, or over
    the frequency at ``amp_m``."""

    kind: str  # "amplitude" or "frequency"
    freq_hz: float | None = None
    A_from: float | None = None
    A_to: float | None = None
    amp_m: float | None = None
    freq_from_hz: float | None = None
    freq_to_hz: float | None = None
    name: str = ""

    @property
    def label(self) -> str:
        if self.name:
            return self.name
        if self.kind == "amplitude":
            return f"{self.freq_hz:g} Hz"
        return f"η0 = {self.amp_m * 1e6:g} µm"


@dataclass(frozen=True)
class Study:
    model: Oscillator
    branches: tuple
    options: ContinuationOptions = field(default_factory=ContinuationOptions)
    out_dir: str = "hbfric-out"
    plot: str = "fig8.png"


def default_study(out_dir: str = "hbfric-out") -> Study:
    """The seed paper's Fig. 8: Y25 empty wagon, 6 and 9 Hz, ``A`` from 0 to 5."""
    return Study(
        model=preset("y25-empty"),
        branches=(BranchSpec("amplitude", freq_hz=6.0, A_from=0.0, A_to=5.0),
                  BranchSpec("amplitude", freq_hz=9.0, A_from=0.0, A_to=5.0)),
        out_dir=out_dir,
    )


def _typed(section: str, key: str, value, kind):
    where = f"{section}.{key}" if section else key
    if kind is float:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ValidationError(where, value, "must be a number")
        try:
            x = float(value)
        except OverflowError:
            raise ValidationError(where, short_value(value), "must be a number within the float range") from None
        if not math.isfinite(x):
            raise ValidationError(where, value, "must be finite")
        return x
    if kind is int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise ValidationError(where, value, "must be an integer")
        if key == "harmonics":
            return harmonics(where, value)
        return integer(where, value, lo=1, hi=10**9)
    if kind is bool:
        if not isinstance(value, bool):
            raise ValidationError(where, value, "must be true or false")
        return value
    if kind is str:
        if not isinstance(value, str):
            raise ValidationError(where, value, "must be a string")
        return value
    return value


def _check_keys(section: str, table, allowed):
    if not isinstance(table, dict):
        raise ValidationError(section, table, "must be a table")
    for k in table:
        if k not in allowed:
            raise ValidationError(f"{section}.{k}" if section else k, table[k],
                                  f"unknown key; allowed: {', '.join(sorted(allowed))}")


def parse_study(data: dict, base_dir: str | Path = ".") -> Study:
    """A :class:`Study` from the parsed TOML ``data`` (see the module docstring)."""
    _check_keys("", data, _TOP_KEYS)
    mt = data.get("model", {})
    _check_keys("model", mt, _MODEL_KEYS)
    try:
        m = preset(_typed("model", "preset", mt.get("preset", "y25-empty"), str))
    except ValidationError as exc:
        raise _dotted("model", exc) from None
    over = {k: _typed("model", k, v, _MODEL_KEYS[k]) for k, v in mt.items() if k != "preset"}
    if over:
        over["name"] = f"{m.name}+overrides ({', '.join(f'{k}={v:g}' for k, v in over.items())})"
        try:
            m = m.with_(**over)
        except ValidationError as exc:
            raise _dotted("model", exc) from None
    ot = data.get("options", {})
    _check_keys("options", ot, _OPTION_KEYS)
    try:
        opts = ContinuationOptions.from_flat(**{k: _typed("options", k, v, _OPTION_KEYS[k] if _OPTION_KEYS[k] is not float
                                                else float) for k, v in ot.items()})
    except ValidationError as exc:
        raise _dotted("options", exc) from None
    bl = data.get("branch", [])
    if isinstance(bl, dict):
        bl = [bl]
    if not isinstance(bl, list) or not bl:
        raise ValidationError("branch", bl, "needs at least one [[branch]] table")
    branches = []
    for i, bt in enumerate(bl):
        sec = f"branch[{i}]"
        _check_keys(sec, bt, _BRANCH_KEYS)
        b = {k: _typed(sec, k, v, _BRANCH_KEYS[k]) for k, v in bt.items()}
        if "freq_hz" in b and "amp_m" in b:
            raise ValidationError(f"{sec}.amp_m", b["amp_m"], "cannot be combined with freq_hz: a branch runs over "
                                  "A at freq_hz, or over the frequency at amp_m")
        for k in ("A_from", "A_to"):
            if k in b and not 0 <= b[k] <= MAX_A:
                raise ValidationError(f"{sec}.{k}", b[k], f"must lie in [0, {MAX_A:g}]")
        if "freq_hz" in b and ({"A_from", "A_to"} & set(b)) and ({"amp_from_m", "amp_to_m"} & set(b)):
            raise ValidationError(f"{sec}.amp_from_m", b.get("amp_from_m", b.get("amp_to_m")),
                                  "cannot be combined with A_from/A_to (give the range one way)")
        try:
            _check_branch_excitation(m, sec, b)
        except ValidationError as exc:
            raise exc from None
        if "freq_hz" in b:
            if "amp_from_m" in b or "amp_to_m" in b:
                if not ("amp_from_m" in b and "amp_to_m" in b):
                    raise ValidationError(f"{sec}.amp_to_m", None, "amp_from_m and amp_to_m go together")
                b["A_from"] = m.amplitude_ratio(b.pop("amp_from_m"), b["freq_hz"])
                b["A_to"] = m.amplitude_ratio(b.pop("amp_to_m"), b["freq_hz"])
            if "A_from" not in b or "A_to" not in b:
                raise ValidationError(f"{sec}.A_to", None, "an amplitude branch needs A_from and A_to (or amp_from_m, amp_to_m)")
            branches.append(BranchSpec("amplitude", **b))
        elif "amp_m" in b:
            if "freq_from_hz" not in b or "freq_to_hz" not in b:
                raise ValidationError(f"{sec}.freq_to_hz", None, "a frequency branch needs freq_from_hz and freq_to_hz")
            branches.append(BranchSpec("frequency", **b))
        else:
            raise ValidationError(sec, bt, "needs freq_hz (amplitude branch) or amp_m (frequency branch)")
    seen = {}
    for i, spec in enumerate(branches):
        stem = branch_file_stem(spec)
        if stem in seen:
            raise ValidationError(f"branch[{i}].name", spec.name or spec.label,
                                  f"writes the same file {stem}.csv as branch[{seen[stem]}]: give each branch its "
                                  "own name")
        seen[stem] = i
    out = data.get("output", {})
    _check_keys("output", out, _OUTPUT_KEYS)
    out_dir = _typed("output", "dir", out.get("dir", "hbfric-out"), str)
    if not Path(out_dir).is_absolute():
        out_dir = str(Path(base_dir) / out_dir)
    return Study(m, tuple(branches), opts, out_dir, _typed("output", "plot", out.get("plot", "fig8.png"), str))


def load_study(path) -> Study:
    """Read and validate a TOML study file."""
    p = Path(path)
    if not p.exists():
        raise ValidationError("study", str(path), "file does not exist")
    if p.is_dir():
        raise ValidationError("study", str(path), "is a directory, not a study file")
    raw = p.read_bytes()
    if len(raw) > 1_000_000:
        raise ValidationError("study", str(path), f"is {len(raw)} bytes: a study file is a short TOML text")
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise ValidationError("study", str(path), f"is not UTF-8 text (byte {exc.start}): save it as UTF-8 "
                              "TOML") from None
    if "\x00" in text:
        raise ValidationError("study", str(path), "contains NUL characters: not a TOML text file")
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ValidationError("study", str(path), f"is not valid TOML: {exc}") from None
    except RecursionError:
        raise ValidationError("study", str(path), "is nested too deeply to be a study file") from None
    return parse_study(data, base_dir=p.parent)


def _dotted(section: str, exc: ValidationError) -> ValidationError:
    """The error with its field as the study file's dotted key (``model.mu_s``)."""
    if str(exc.field).startswith(section + "."):
        return exc
    return ValidationError(f"{section}.{exc.field}", exc.value, exc.rule)


def _check_branch_excitation(model: Oscillator, sec: str, b: dict) -> None:
    """Every frequency of the branch in the solved range (named by its dotted key)."""
    if "freq_hz" in b:
        model.check_excitation(b["freq_hz"], freq_name=f"{sec}.freq_hz")
        for k in ("amp_from_m", "amp_to_m"):
            if k in b:
                model.check_excitation(b["freq_hz"], amp_m=b[k], freq_name=f"{sec}.freq_hz", amp_name=f"{sec}.{k}")
    elif "amp_m" in b:
        if not b["amp_m"] > 0:
            raise ValidationError(f"{sec}.amp_m", b["amp_m"], "must be > 0 m")
        for k in ("freq_from_hz", "freq_to_hz"):
            if k in b:
                model.check_excitation(b[k], amp_m=b["amp_m"], freq_name=f"{sec}.{k}", amp_name=f"{sec}.amp_m")


def run_branch(study: Study, spec: BranchSpec, progress=None) -> Branch:
    """The continuation one branch of the study asks for (``progress`` as the
    continuation takes it)."""
    if spec.kind == "amplitude":
        return continue_amplitude(study.model, spec.freq_hz, spec.A_from, spec.A_to, study.options, progress=progress)
    return continue_frequency(study.model, spec.amp_m, spec.freq_from_hz, spec.freq_to_hz, study.options,
                              progress=progress)


def branch_file_stem(spec: BranchSpec) -> str:
    """The file name (without suffix) a branch's CSV and sidecar get: its ``name`` with
    anything but letters, digits, ``-`` and ``_`` replaced, else ``branch_6Hz`` /
    ``branch_500um`` (``.`` written ``p``)."""
    if spec.name:
        return "".join(c if c.isalnum() or c in "-_" else "_" for c in spec.name)
    if spec.kind == "amplitude":
        return f"branch_{spec.freq_hz:g}Hz".replace(".", "p")
    return f"branch_{spec.amp_m * 1e6:g}um".replace(".", "p")
