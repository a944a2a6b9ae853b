"""Output of trackvib: atomic writes (files, JSON, figures, report folders) and the figure backend.

Everything trackvib writes goes to a temporary path first and is renamed, so an interrupted run
(Ctrl-C, kill, exception) leaves earlier results intact and no half-written file behind.
:func:`pyplot` is the one place that selects matplotlib's non-interactive ``Agg`` backend; every
study and command that draws a figure gets ``matplotlib.pyplot`` from it.
"""
from __future__ import annotations

import json
import os
import shutil
import tempfile
from contextlib import contextmanager
from pathlib import Path


@contextmanager
def atomic_path(target, suffix=None):
    """Yield a temporary file path next to ``target``; rename it onto ``target`` on success."""
    target = Path(target)
    target.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", suffix=suffix or target.suffix,
                               dir=target.parent)
    os.close(fd)
    try:
        yield Path(tmp)
        os.replace(tmp, target)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def write_text(target, text: str) -> None:
    """Write ``text`` to ``target`` atomically."""
    with atomic_path(target) as tmp:
        tmp.write_text(text)


def write_json(target, obj) -> None:
    """Write ``obj`` as indented JSON atomically."""
    write_text(target, json.dumps(obj, indent=2) + "\n")


def pyplot():
    """``matplotlib.pyplot`` on the non-interactive ``Agg`` backend (figures are only written to files)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def save_figure(fig, target, dpi=110) -> None:
    """Save a matplotlib figure atomically (format from the target's suffix)."""
    plt = pyplot()
    with atomic_path(target) as tmp:
        fig.savefig(tmp, dpi=dpi, format=Path(target).suffix.lstrip(".") or "png")
    plt.close(fig)


@contextmanager
def atomic_directory(target):
    """Yield a fresh temporary directory; on success it replaces ``target`` as a whole.

    The previous ``target`` is moved aside and removed only after the new one is in place, so
    an interruption at any point leaves either the old or the new folder, never a mix.
    """
    target = Path(target).resolve()
    target.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".{target.name}.tmp.", dir=target.parent))
    try:
        yield tmp
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    old = None
    if target.exists():
        old = Path(tempfile.mkdtemp(prefix=f".{target.name}.old.", dir=target.parent))
        os.rmdir(old)
        os.replace(target, old)
    os.replace(tmp, target)
    if old is not None:
        shutil.rmtree(old, ignore_errors=True)
