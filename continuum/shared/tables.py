"""The one reader of ``data/`` files: TOML tables and CSV rows, with errors naming file and key.

Every loader of the project (parameters, geometry, multibody modelling choices, running-track
settings, identification, vehicle) reads through :func:`table` / :func:`read_csv`, so that a
missing or malformed entry always gives the same one-line message::

    trackvib: error: data file .../data/running.toml: missing key 'time_step_s' in [running]
"""
from __future__ import annotations

import csv
import tomllib
from pathlib import Path

from .errors import TrackvibError


def data_dir() -> Path:
    """Folder holding the data files (installed ``trackvib_data`` or the source tree's ``data/``)."""
    try:
        import trackvib_data  # installed package (pip install .)
        return Path(trackvib_data.DATA_DIR)
    except ImportError:  # running from a source checkout without install
        return Path(__file__).resolve().parents[2] / "data"


def read_toml(name: str) -> dict:
    """Parse ``data/<name>``; a missing or malformed file raises TrackvibError naming it."""
    path = data_dir() / name
    try:
        with open(path, "rb") as fh:
            return tomllib.load(fh)
    except FileNotFoundError:
        raise TrackvibError(f"data file {path} is missing") from None
    except tomllib.TOMLDecodeError as exc:
        raise TrackvibError(f"data file {path} is malformed: {exc}") from None


class Table(dict):
    """One ``[section]`` of a data file: a dict whose missing keys raise a named TrackvibError.

    ``table[key]`` and :meth:`require` name the file and section; ``values()``-style access
    is the plain dict's.  Keys ending in ``_source`` (provenance notes) are kept but skipped by
    :meth:`numbers`.
    """

    def __init__(self, values: dict, file: str, section: str | None):
        super().__init__(values)
        self.file = file
        self.section = section

    def _where(self) -> str:
        sec = f" in [{self.section}]" if self.section else ""
        return f"data file {data_dir() / self.file}{sec}"

    def __missing__(self, key):
        raise TrackvibError(f"{self._where()}: missing key {key!r}")

    def require(self, *keys) -> "Table":
        """Raise naming every missing key at once; returns self."""
        missing = [k for k in keys if k not in self]
        if missing:
            raise TrackvibError(f"{self._where()}: missing key{'s' if len(missing) > 1 else ''} "
                                f"{', '.join(repr(k) for k in missing)}")
        return self

    def sub(self, key: str) -> "Table":
        """The nested table ``[section.key]``."""
        value = self[key]
        if not isinstance(value, dict):
            raise TrackvibError(f"{self._where()}: {key!r} must be a table")
        return Table(value, self.file, f"{self.section}.{key}" if self.section else key)

    def number(self, key: str) -> float:
        """``float(self[key])`` with a named error for a non-numeric entry."""
        value = self[key]
        try:
            return float(value)
        except (TypeError, ValueError):
            raise TrackvibError(f"{self._where()}: {key!r} must be a number, got {value!r}") from None

    def numbers(self) -> dict:
        """The entries without the ``*_source`` provenance notes."""
        return {k: v for k, v in self.items() if not k.endswith("_source")}


def table(file: str, section: str | None = None) -> Table:
    """``[section]`` of ``data/<file>`` (the whole file when ``section`` is None)."""
    raw = read_toml(file)
    if section is None:
        return Table(raw, file, None)
    if section not in raw or not isinstance(raw[section], dict):
        raise TrackvibError(f"data file {data_dir() / file}: missing table [{section}]")
    return Table(raw[section], file, section)


def read_csv(name: str, required: tuple[str, ...]) -> list[dict]:
    """Rows of ``data/<name>`` as dicts; checks that every ``required`` column is present."""
    path = data_dir() / name
    try:
        with open(path, newline="") as fh:
            reader = csv.DictReader(fh)
            rows = list(reader)
            columns = reader.fieldnames or []
    except FileNotFoundError:
        raise TrackvibError(f"data file {path} is missing") from None
    for col in required:
        if col not in columns:
            raise TrackvibError(f"data file {path}: missing column {col!r} (columns: {', '.join(columns)})")
    return rows


def csv_float(row: dict, col: str, file: str) -> float:
    """``float(row[col])`` with a named error for a non-numeric cell."""
    try:
        return float(row[col])
    except (TypeError, ValueError):
        raise TrackvibError(f"data file {data_dir() / file}: column {col!r} has non-numeric value {row[col]!r}") from None
