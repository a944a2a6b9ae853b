"""Where a result came from: git revision, package version, hashes of the code and the inputs.

The git revision is read from the checkout when there is one (``git rev-parse HEAD``), else from
the revision that ``setuptools-scm`` recorded at build time in ``comparisons/_version.py``
(``pip install .`` from a git checkout), so a non-editable install still names its commit.
"""
from __future__ import annotations

import hashlib
import subprocess
from pathlib import Path

_PACKAGES = ("continuum", "multibody", "comparisons")


def package_version() -> str:
    """Installed version of the ``trackvib`` distribution ("unknown" without metadata)."""
    try:
        from importlib.metadata import version
        return version("trackvib")
    except Exception:  # noqa: BLE001 - not installed
        return "unknown"


def _checkout_revision() -> str | None:
    root = Path(__file__).resolve().parent.parent
    if not (root / ".git").exists():
        return None
    try:
        out = subprocess.run(["git", "rev-parse", "HEAD"], cwd=root, capture_output=True, text=True, timeout=10)
        dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"], cwd=root,
                               capture_output=True, text=True, timeout=10)
    except (OSError, subprocess.SubprocessError):
        return None
    if out.returncode != 0:
        return None
    rev = out.stdout.strip()
    return rev + ("-dirty" if dirty.returncode == 0 and dirty.stdout.strip() else "")


def _built_revision() -> str | None:
    try:
        from comparisons import _version
    except ImportError:
        return None
    commit = getattr(_version, "__commit_id__", None) or getattr(_version, "commit_id", None)
    if commit:
        commit = str(commit)
        return commit[1:] if commit.startswith("g") else commit
    ver = str(getattr(_version, "__version__", ""))
    if "+g" in ver:
        return ver.split("+g", 1)[1].split(".", 1)[0]
    return None


def git_revision() -> str:
    """The commit the running code comes from: checkout HEAD, else the build-time record."""
    return _checkout_revision() or _built_revision() or "unknown"


def tree_sha256(paths) -> str:
    """sha256 over the files (sorted by relative name; name and bytes both hashed)."""
    h = hashlib.sha256()
    files = []
    for base in paths:
        base = Path(base)
        files += [(p.relative_to(base.parent).as_posix(), p) for p in sorted(base.rglob("*"))
                  if p.is_file() and "__pycache__" not in p.parts and p.suffix != ".pyc"]
    for name, p in sorted(files):
        h.update(name.encode())
        h.update(b"\0")
        h.update(p.read_bytes())
        h.update(b"\0")
    return h.hexdigest()


def code_sha256() -> str:
    """sha256 of the three code packages as imported (source tree or site-packages)."""
    import importlib
    return tree_sha256([Path(importlib.import_module(n).__file__).parent for n in _PACKAGES])


def inputs_sha256() -> str:
    """sha256 of the data folder the code reads."""
    from continuum.shared.tables import data_dir
    return tree_sha256([data_dir()])
