"""A disk cache of compiled casadi Functions, so a new process does not rebuild them.

Building the event balance's casadi Function of one structure (its expression graph,
two Jacobians and the common-subexpression elimination) costs tenths of a second to
seconds; loading its serialized form costs about a tenth of that
(``benchmarks/casadi_cache.py``). A process that computes one branch pays the build
once per structure, so without the cache the build is a large part of its time.

The cache is an optimisation, never a source of results it cannot vouch for:

- **key**: the caller's name and structure key (e.g. topology, H, excitation orders,
  tail), the casadi, hbfric, numpy and Python versions, and a digest of every Python
  source file of the installed hbfric package (:func:`source_fingerprint`), so any
  change of the code that builds an expression makes a new entry instead of reusing a
  stale one;
- **verified**: each file holds its full key and the SHA-256 digest of its payload; a
  file whose key or digest does not match, or that casadi cannot read, is ignored
  (and removed), and the Function is built;
- **atomic**: written to a temporary file in the cache folder and renamed into place,
  so a reader never sees half a file; concurrent writers of one key write the same
  content, the last rename wins;
- **safe fallback**: a folder that cannot be created or written, or a full disk, only
  means the Function is built (nothing is raised); the cache is bounded
  (:data:`MAX_BYTES`, the least recently used entries are removed first), and a
  Function too large to gain from it (:data:`MAX_INSTRUCTIONS`) is not stored.

Where: ``$HBFRIC_CACHE_DIR`` if set (an empty value, ``0`` or ``off`` disables the
cache), else ``$XDG_CACHE_HOME/hbfric``, else ``~/.cache/hbfric``; created with mode
``0o700``.
"""

from __future__ import annotations

import functools
import hashlib
import os
import tempfile
import time
from pathlib import Path

#: Environment variable naming the cache folder (empty, ``0`` or ``off``: no cache).
ENV_DIR = "HBFRIC_CACHE_DIR"

#: Upper bound of the cache's size on disk (bytes); beyond it the least recently used
#: entries are removed after a write.
MAX_BYTES = 256 * 1024 * 1024

#: Largest Function stored, in casadi instructions (about 86 bytes each serialized, so
#: about 17 MB): a larger graph takes seconds to serialize and loads only about twice as
#: fast as it builds, and a few such entries would fill the cache; it is built in each
#: process instead.
MAX_INSTRUCTIONS = 200_000

#: File format tag (first line of every entry); a change of layout changes it.
MAGIC = b"hbfric-casadi-function 1\n"

SUFFIX = ".casadi"

_DISABLED = {"", "0", "off", "no", "false"}


def cache_dir() -> Path | None:
    """The cache folder (not created), or ``None`` when the cache is disabled."""
    env = os.environ.get(ENV_DIR)
    if env is not None:
        return None if env.strip().lower() in _DISABLED else Path(env).expanduser()
    xdg = os.environ.get("XDG_CACHE_HOME")
    base = Path(xdg) if xdg and os.path.isabs(xdg) else Path.home() / ".cache"
    return base / "hbfric"


@functools.lru_cache(maxsize=1)
def source_fingerprint() -> str:
    """SHA-256 over the relative paths and contents of the package's ``.py`` files.

    Computed once per process (a few milliseconds): the cache key changes with any edit of the
    code, whatever the version number says.
    """
    root = Path(__file__).resolve().parent
    h = hashlib.sha256()
    for path in sorted(root.rglob("*.py")):
        h.update(path.relative_to(root).as_posix().encode())
        h.update(b"\0")
        h.update(path.read_bytes())
        h.update(b"\0")
    return h.hexdigest()


def full_key(name: str, key: tuple) -> str:
    """The text every entry is identified by: name, structure key, the versions of
    casadi, hbfric, numpy and Python (numpy and the math library evaluate the constants
    of an expression), and the digest of the sources."""
    import platform

    import casadi as ca
    import numpy as np

    from . import __version__

    return repr(("casadi-function", name, tuple(key), ca.__version__, __version__, np.__version__,
                 platform.python_version(), source_fingerprint()))


def entry_path(folder: Path, name: str, key: tuple) -> Path:
    """The file of one entry in ``folder`` (named by a digest of its full key)."""
    digest = hashlib.sha256(full_key(name, key).encode()).hexdigest()[:40]
    safe = "".join(c if c.isalnum() or c in "-_" else "_" for c in name)[:40]
    return folder / f"{safe}-{digest}{SUFFIX}"


def load(name: str, key: tuple):
    """The cached casadi Function of ``(name, key)``, or ``None`` (absent, disabled,
    unreadable, or not verified: a bad entry is removed)."""
    folder = cache_dir()
    if folder is None:
        return None
    path = entry_path(folder, name, key)
    try:
        raw = path.read_bytes()
    except OSError:
        return None
    fun = _decode(raw, full_key(name, key))
    if fun is None:
        _unlink(path)
        return None
    try:
        os.utime(path)  # recently used: the size bound removes the oldest first
    except OSError:
        pass
    return fun


def store(name: str, key: tuple, fun) -> bool:
    """Write ``fun`` as the entry of ``(name, key)``; ``False`` when it is not written
    (no cache, more than :data:`MAX_INSTRUCTIONS`, unwritable folder, full disk:
    nothing is raised)."""
    folder = cache_dir()
    if folder is None or fun.n_instructions() > MAX_INSTRUCTIONS:
        return False
    try:
        payload = fun.serialize().encode("utf-8")
        data = _encode(payload, full_key(name, key))
        folder.mkdir(mode=0o700, parents=True, exist_ok=True)
        path = entry_path(folder, name, key)
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=str(folder))
        try:
            with os.fdopen(fd, "wb") as fh:
                fh.write(data)
            os.replace(tmp, path)
        except BaseException:
            _unlink(tmp)
            raise
    except (OSError, RuntimeError, UnicodeError):
        return False
    prune(folder)
    return True


def function(name: str, key: tuple, build):
    """The Function of ``(name, key)``: from the cache, or ``build()`` and stored.

    Returns ``(fun, seconds, from_cache)``; ``seconds`` is the time spent (loading or
    building and storing).
    """
    t0 = time.perf_counter()
    fun = load(name, key)
    if fun is not None:
        return fun, time.perf_counter() - t0, True
    fun = build()
    store(name, key, fun)
    return fun, time.perf_counter() - t0, False


def select(fun, outputs, name: str):
    """A Function of ``fun``'s inputs returning only its outputs ``outputs`` (indices),
    the same expressions (an SX Function is inlined, so dead outputs cost nothing)."""
    import casadi as ca

    ins = fun.sx_in() if fun.is_a("SXFunction") else fun.mx_in()
    outs = fun.call(ins)
    return ca.Function(name, ins, [outs[i] for i in outputs])


def prune(folder: Path, max_bytes: int | None = None) -> None:
    """Remove the least recently used entries until the cache holds ``max_bytes``
    (default :data:`MAX_BYTES`); temporary files older than an hour go too."""
    limit = MAX_BYTES if max_bytes is None else max_bytes
    try:
        items = []
        now = time.time()
        for e in os.scandir(folder):
            if not e.is_file(follow_symlinks=False):
                continue
            st = e.stat(follow_symlinks=False)
            if e.name.endswith(".tmp") and now - st.st_mtime > 3600:
                _unlink(e.path)
            elif e.name.endswith(SUFFIX):
                items.append((st.st_mtime, st.st_size, e.path))
    except OSError:
        return
    total = sum(s for _, s, _ in items)
    for _, size, path in sorted(items):
        if total <= limit:
            break
        _unlink(path)
        total -= size


def _encode(payload: bytes, key_text: str) -> bytes:
    return b"".join((MAGIC, key_text.encode("utf-8"), b"\n",
                     hashlib.sha256(payload).hexdigest().encode(), b"\n", payload))


def _decode(raw: bytes, key_text: str):
    """The Function in an entry's bytes, or ``None`` unless format, key and digest match."""
    if not raw.startswith(MAGIC):
        return None
    rest = raw[len(MAGIC):]
    parts = rest.split(b"\n", 2)
    if len(parts) != 3:
        return None
    key_line, digest, payload = parts
    if key_line != key_text.encode("utf-8") or digest != hashlib.sha256(payload).hexdigest().encode():
        return None
    import casadi as ca

    try:
        return ca.Function.deserialize(payload.decode("utf-8"))
    except (RuntimeError, UnicodeDecodeError):
        return None


def _unlink(path) -> None:
    try:
        os.unlink(path)
    except OSError:
        pass


__all__ = ["ENV_DIR", "MAX_BYTES", "MAX_INSTRUCTIONS", "cache_dir", "function", "load", "prune", "select", "source_fingerprint", "store"]
