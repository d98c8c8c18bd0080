"""Result files: atomic writes, CSV tables and JSON sidecars.

This module owns how hbfric puts results on disk. Results do not write themselves:
each result type gives its data as columns (``columns()``) and a JSON-ready sidecar
(``sidecar()``), and :func:`write_table` writes the two as a verifiable pair. Every file is written to a temporary
file in the target folder and renamed into place, so a crash never leaves a
half-written result, and an unwritable path fails before any work is lost with a
clear :class:`~hbfric.errors.ValidationError` naming the path.
"""

from __future__ import annotations

import csv
import hashlib
import io
import json
import math
import os
import platform
import sys
import tempfile
from pathlib import Path
from typing import Iterable, Mapping

import numpy as np

from ..errors import ValidationError

try:
    import fcntl
except ImportError:  # pragma: no cover - not POSIX: pairs are written without the lock
    fcntl = None


#: Figure formats the plotting module writes (from the path's suffix).
FIGURE_SUFFIXES = (".png", ".pdf", ".svg")


def check_path_text(path, field: str = "path", *, allow_stdout: bool = False) -> str:
    """The rules a typed output path must follow before anything is computed: not
    empty, not ``-`` (unless ``allow_stdout``), not ending in a folder separator."""
    text = os.fspath(path) if isinstance(path, os.PathLike) else path
    if not isinstance(text, str) or not text.strip():
        raise ValidationError(field, text, "must be a file path (not empty)")
    if text == "-" and not allow_stdout:
        raise ValidationError(field, text, "cannot write to stdout ('-' is accepted by --json only)")
    if text.endswith(("/", os.sep)):
        raise ValidationError(field, text, "names a folder; give a file path (e.g. folder/result.csv)")
    return text


def check_writable(path: str | os.PathLike, field: str = "path") -> Path:
    """Raise :class:`ValidationError` unless a file can be written at ``path``.

    The folder must exist, and a file must be creatable in it: the check creates and
    removes a probe file, so a folder that permissions, a read-only mount or a
    pseudo file system (``/proc``) make unwritable is found before the work. A symlink
    is followed: its target's folder is the one written.
    """
    check_path_text(path, field, allow_stdout=False)
    p = Path(path)
    if p.is_dir():
        raise ValidationError(field, str(path), "is a directory, not a file path")
    target = _target(p)
    folder = target.parent if str(target.parent) else Path(".")
    if not folder.exists():
        raise ValidationError(field, str(path), f"folder {str(folder)!r} does not exist")
    if not folder.is_dir():
        raise ValidationError(field, str(path), f"{str(folder)!r} is not a folder")
    try:
        fd, probe = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".probe", dir=str(folder))
    except OSError as exc:
        raise ValidationError(field, str(path), f"folder {str(folder)!r} is not writable ({exc.strerror})") from None
    os.close(fd)
    os.unlink(probe)
    return p


def check_figure_path(path, field: str = "plot") -> Path:
    """:func:`check_writable` plus a figure suffix (:data:`FIGURE_SUFFIXES`)."""
    p = check_writable(path, field)
    if p.suffix.lower() not in FIGURE_SUFFIXES:
        raise ValidationError(field, str(path), f"must end in {', '.join(FIGURE_SUFFIXES)}")
    return p


def ensure_dir(path: str | os.PathLike, field: str = "out") -> Path:
    """Create the output folder ``path`` (and parents); clear error if impossible."""
    p = Path(path)
    try:
        p.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise ValidationError(field, str(path), f"cannot create folder: {exc.strerror}") from None
    if not os.access(p, os.W_OK):
        raise ValidationError(field, str(path), "folder is not writable")
    return p


def _target(p: Path) -> Path:
    """The file a write to ``p`` changes: ``p`` itself, or a symlink's final target."""
    return Path(os.path.realpath(p)) if p.is_symlink() else p


def _umask() -> int:
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


def _new_file_mode(target: Path) -> int:
    """The mode a result file gets: an existing file keeps its mode; a new one gets
    ``0o666`` less the umask, as ``open()`` would give it."""
    try:
        return os.stat(target).st_mode & 0o7777
    except OSError:
        return 0o666 & ~_umask()


def _stage(path: str | os.PathLike, raw: bytes, field: str) -> tuple[Path, str]:
    """Write ``raw`` to a temporary file beside the target of ``path`` (flushed to
    disk, with the target's mode); returns the target and the temporary path."""
    p = check_writable(path, field)
    target = _target(p)
    folder = target.parent if str(target.parent) else Path(".")
    fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".tmp", dir=str(folder))
    try:
        with os.fdopen(fd, "wb") as fh:
            fh.write(raw)
            fh.flush()
            os.fsync(fh.fileno())
        os.chmod(tmp, _new_file_mode(target))
    except BaseException:
        _unlink(tmp)
        raise
    return target, tmp


def _unlink(path) -> None:
    try:
        os.unlink(path)
    except OSError:
        pass


def write_atomic(path: str | os.PathLike, data: bytes | str, field: str = "path") -> Path:
    """Write ``data`` to ``path`` atomically (temporary file + rename).

    The file gets the mode of the file it replaces, or ``0o666`` less the umask when
    new. When ``path`` is a symlink, its target is replaced and the link is kept.
    """
    raw = data.encode("utf-8") if isinstance(data, str) else data
    target, tmp = _stage(path, raw, field)
    try:
        os.replace(tmp, target)
    except BaseException:
        _unlink(tmp)
        raise
    return Path(path)


# -- verifiable CSV + JSON sidecar pairs --------------------------------------------
#: Sidecar key of the CSV's identity: ``{"sha256": ..., "rows": ..., "bytes": ...}``.
PAIR_KEY = "csv_check"


def _digest(raw: bytes) -> str:
    return hashlib.sha256(raw).hexdigest()


def _lock(csv_target: Path, exclusive: bool):
    """An advisory lock (POSIX ``flock``) on the folder of ``csv_target``: it serialises
    the writers of the pairs in one folder and keeps a reader out of a writer's two
    renames, without leaving a lock file behind. ``None`` where the folder cannot be
    opened or locked (the digest still catches a mixed pair)."""
    if fcntl is None:  # pragma: no cover - not POSIX
        return None
    folder = csv_target.parent if str(csv_target.parent) else Path(".")
    try:
        fd = os.open(str(folder), os.O_RDONLY)
    except OSError:
        return None
    try:
        fcntl.flock(fd, fcntl.LOCK_EX if exclusive else fcntl.LOCK_SH)
    except OSError:
        os.close(fd)
        return None
    return fd


def _unlock(fd) -> None:
    if fd is not None:
        os.close(fd)


def write_pair(csv_path, csv_content: str, sidecar: dict, json_path=None,
               csv_field: str = "csv", json_field: str = "json") -> tuple[Path, Path]:
    """Write a CSV and its JSON sidecar as a verifiable pair.

    The sidecar records the CSV's SHA-256 digest, byte count and data-row count
    (:data:`PAIR_KEY`), so :func:`read_pair` refuses a CSV beside another write's
    sidecar. Both files are staged first; the CSV is renamed into place, then the
    sidecar, under an exclusive lock on the folder. A concurrent writer therefore
    waits, and a writer killed between the two renames leaves a new CSV beside the old
    sidecar, which every reader rejects (the digest differs).
    """
    raw = csv_content.encode("utf-8")
    rows = max(csv_content.count("\n") - 1, 0)
    side = dict(sidecar)
    side[PAIR_KEY] = {"sha256": _digest(raw), "rows": rows, "bytes": len(raw)}
    csv_p = check_writable(csv_path, csv_field)
    json_p = check_writable(json_path or str(csv_path) + ".json", json_field)
    csv_t = _target(csv_p)
    lock = _lock(csv_t, exclusive=True)
    staged = []
    try:
        c_target, c_tmp = _stage(csv_p, raw, csv_field)
        staged.append(c_tmp)
        j_target, j_tmp = _stage(json_p, to_json(side).encode("utf-8"), json_field)
        staged.append(j_tmp)
        os.replace(c_tmp, c_target)
        staged.remove(c_tmp)
        os.replace(j_tmp, j_target)
        staged.remove(j_tmp)
    finally:
        for t in staged:
            _unlink(t)
        _unlock(lock)
    return csv_p, json_p


def read_pair(csv_path, json_path=None, field: str = "branch") -> tuple[str, dict]:
    """Read and verify a pair written by :func:`write_pair`: ``(csv_text, sidecar)``.

    Raises
    ------
    ValidationError
        Naming the file and the fault: a missing file, a sidecar that is not a JSON
        object, a CSV that is not UTF-8 text, or a CSV whose digest, size or row count
        differs from its sidecar's record (truncated, edited, or from another write).
    """
    p = Path(csv_path)
    jp = Path(json_path) if json_path else Path(str(p) + ".json")
    for q, name in ((p, "csv"), (jp, "json")):
        if not q.exists():
            raise ValidationError(name, str(q), "file does not exist")
        if q.is_dir():
            raise ValidationError(name, str(q), "is a directory, not a file")
    lock = _lock(_target(p), exclusive=False)
    try:
        side_raw = jp.read_bytes()
        raw = p.read_bytes()
    finally:
        _unlock(lock)
    try:
        side = json.loads(side_raw.decode("utf-8"))
    except (UnicodeDecodeError, ValueError):
        raise ValidationError(field, str(jp), "sidecar is not JSON text") from None
    if not isinstance(side, dict):
        raise ValidationError(field, str(jp), "sidecar must be a JSON object")
    check = side.pop(PAIR_KEY, None)
    if not isinstance(check, dict) or not {"sha256", "rows", "bytes"} <= set(check):
        raise ValidationError(field, str(jp), f"sidecar has no valid '{PAIR_KEY}' record of its CSV "
                              "(not written by hbfric, or by an older version: write it again)")
    if len(raw) != check["bytes"] or _digest(raw) != check["sha256"]:
        raise ValidationError(field, str(p), f"does not match its sidecar {jp.name} (size {len(raw)} bytes, "
                              f"recorded {check['bytes']}; the digest differs): truncated, edited, or written "
                              "by another run; write the pair again")
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError:
        raise ValidationError(field, str(p), "is not UTF-8 text") from None
    rows = max(text.count("\n") - 1, 0)
    if rows != check["rows"]:
        raise ValidationError(field, str(p), f"has {rows} rows, its sidecar records {check['rows']}")
    return text, side


def _jsonable(x):
    if isinstance(x, (np.floating,)):
        x = float(x)
    if isinstance(x, float):
        return x if math.isfinite(x) else None
    if isinstance(x, (np.integer,)):
        return int(x)
    if isinstance(x, (np.bool_,)):
        return bool(x)
    if isinstance(x, np.ndarray):
        return [_jsonable(v) for v in x.tolist()]
    if isinstance(x, Mapping):
        return {str(k): _jsonable(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_jsonable(v) for v in x]
    return x


def to_json(obj) -> str:
    """JSON text of ``obj`` (numpy scalars/arrays converted, non-finite -> null)."""
    return json.dumps(_jsonable(obj), indent=2, sort_keys=False) + "\n"


def write_json(path: str | os.PathLike, obj, field: str = "json") -> Path:
    return write_atomic(path, to_json(obj), field)


def csv_text(columns: Mapping[str, Iterable]) -> str:
    """CSV text of equal-length columns (header = the keys)."""
    names = list(columns)
    cols = [list(columns[n]) for n in names]
    n = len(cols[0]) if cols else 0
    for name, c in zip(names, cols):
        if len(c) != n:
            raise ValidationError("columns", name, f"has {len(c)} rows, expected {n}")
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(names)
    for i in range(n):
        w.writerow([_cell(c[i]) for c in cols])
    return buf.getvalue()


def _cell(v):
    if isinstance(v, (float, np.floating)):
        return repr(float(v))
    if isinstance(v, (np.integer,)):
        return int(v)
    return v


def write_csv(path: str | os.PathLike, columns: Mapping[str, Iterable], field: str = "csv") -> Path:
    return write_atomic(path, csv_text(columns), field)


def write_table(csv_path, columns: Mapping[str, Iterable], sidecar: Mapping, json_path=None, *,
                csv_field: str = "csv", json_field: str = "json") -> tuple[Path, Path]:
    """Write a table of equal-length ``columns`` (:func:`csv_text`) and its JSON
    ``sidecar`` as a verifiable pair (:func:`write_pair`); the sidecar goes to
    ``json_path``, by default ``<csv_path>.json``. Returns ``(csv, json)`` paths."""
    return write_pair(csv_path, csv_text(columns), dict(sidecar), json_path, csv_field, json_field)


def read_table(csv_path, json_path=None, field: str = "table") -> tuple[list[dict], dict]:
    """Read and verify a pair written by :func:`write_table`: ``(rows, sidecar)`` with
    each row a ``{column: text}`` dict (the reader converts the cells it knows)."""
    text, side = read_pair(csv_path, json_path, field)
    return list(csv.DictReader(io.StringIO(text, newline=""))), side


def save_result(result, csv_path, json_path=None) -> tuple[Path, Path]:
    """Write any result that gives ``columns()`` and ``sidecar()`` (a cross-check, a
    stick-slip map) with :func:`write_table`."""
    return write_table(csv_path, result.columns(), result.sidecar(), json_path)


def versions() -> dict:
    """Versions of Python, hbfric and its numerical dependencies (for sidecars).

    A module already imported gives its ``__version__``; any other version is read from
    the installed package's metadata (:func:`installed_version`), so recording a version
    never imports a package (sympy and matplotlib cost tenths of a second). ``None``
    for a package that is not installed.
    """
    from .. import __version__

    out = {"python": platform.python_version(), "hbfric": __version__}
    for name in VERSIONED_PACKAGES:
        version = getattr(sys.modules.get(name), "__version__", None)
        out[name] = version if version is not None else installed_version(name)
    return out


#: The packages whose versions a sidecar records.
VERSIONED_PACKAGES = ("numpy", "scipy", "sympy", "casadi", "matplotlib")


def installed_version(name: str) -> str | None:
    """The version of the installed distribution ``name``, or ``None``.

    The metadata folder of an installed wheel is named ``<name>-<version>.dist-info``
    (its ``METADATA`` file repeats the version): the first such folder on ``sys.path``
    answers, as it does for :func:`importlib.metadata.version`, which is the fallback
    for any other layout (it costs about 25 ms to import, this about 1 ms).
    """
    want = _normalised(name)
    for entry in sys.path:
        try:
            names = os.listdir(entry or ".")
        except OSError:
            continue
        for d in names:
            if not d.endswith(".dist-info") or "-" not in d:
                continue
            dist, _, version = d[: -len(".dist-info")].rpartition("-")
            if _normalised(dist) != want:
                continue
            try:
                with open(os.path.join(entry or ".", d, "METADATA"), encoding="utf-8") as fh:
                    head = [fh.readline() for _ in range(8)]
            except OSError:
                break
            for line in head:
                if line.startswith("Version:"):
                    return line.split(":", 1)[1].strip()
            break
    from importlib import metadata

    try:
        return metadata.version(name)
    except metadata.PackageNotFoundError:
        return None


def _normalised(name: str) -> str:
    return name.lower().replace("-", "_").replace(".", "_")
