"""Result files and study files.

- :mod:`hbfric.io.files`: atomic writes, the rules a typed output path must follow,
  CSV tables with a verifiable JSON sidecar (:func:`write_table` / :func:`read_table`),
  JSON, and the version record of a sidecar. It depends on nothing but
  :mod:`hbfric.errors`, so every layer may write through it.
- :mod:`hbfric.io.study`: the TOML study file of ``hbfric continue`` (schema,
  validation, the default study). It reads the continuation's options, so it sits
  above :mod:`hbfric.continuation` and is imported by its full name
  (``from hbfric.io.study import load_study``), not from here: the continuation
  records :func:`versions` through this package, and importing the study here would
  make that a cycle.

Results do not write themselves: a result gives ``columns()`` and ``sidecar()``, and
:func:`write_table` (or :func:`save_result`) puts them on disk.
"""

from .files import (
    FIGURE_SUFFIXES,
    PAIR_KEY,
    check_figure_path,
    check_path_text,
    check_writable,
    csv_text,
    ensure_dir,
    read_pair,
    read_table,
    save_result,
    to_json,
    versions,
    write_atomic,
    write_csv,
    write_json,
    write_pair,
    write_table,
)

__all__ = [
    "FIGURE_SUFFIXES",
    "PAIR_KEY",
    "check_figure_path",
    "check_path_text",
    "check_writable",
    "csv_text",
    "ensure_dir",
    "read_pair",
    "read_table",
    "save_result",
    "to_json",
    "versions",
    "write_atomic",
    "write_csv",
    "write_json",
    "write_pair",
    "write_table",
]
