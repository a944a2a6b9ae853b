"""The fidelity report: ``trackvib report [--out DIR] [--quick]``.

Runs every study of :mod:`comparisons.studies` (in ``ORDER``), then writes ``index.html`` and
``report.md`` (same content), ``results.json``, ``figures/*.png`` and ``tables/*.csv`` into a
temporary folder that replaces ``DIR`` only when everything succeeded
(:func:`comparisons.output.atomic_directory`): a failed or interrupted run leaves the previous
report untouched.  Numbers are computed, never copied; the only non-deterministic part of
``results.json`` is its ``metadata`` entry (versions, git revision, timings).
"""
from __future__ import annotations

import html
import importlib
import json
import subprocess
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

from continuum.shared.metrics import json_clean

from .output import atomic_directory
from .studies import ORDER


@dataclass
class StudyResult:
    """What a study hands to the report.

    Attributes
    ----------
    key, title : str
        Section name and heading.
    findings : str
        One paragraph of findings (plain text / light Markdown).
    tables : dict of str -> pandas.DataFrame
        Written to ``tables/<key>_<name>.csv`` and shown in the section.
    figures : dict of str -> matplotlib Figure
        Written to ``figures/<key>_<name>.png`` and shown inline.
    results : dict
        Merged into ``results.json`` at top level (JSON-serialisable).
    missing : str or None
        If set, the study could not run (model not built); the section says why.
    """

    key: str
    title: str
    findings: str = ""
    tables: dict = field(default_factory=dict)
    figures: dict = field(default_factory=dict)
    results: dict = field(default_factory=dict)
    missing: str | None = None

    @classmethod
    def unavailable(cls, key, title, reason):
        return cls(key, title, findings=f"Not available: {reason}", missing=reason)


@dataclass
class ReportContext:
    """Shared settings and the results of the studies run so far."""

    quick: bool = False
    sweeper: object = None
    progress: bool = True
    results: dict = field(default_factory=dict)   # study key -> StudyResult


def run_studies(ctx: ReportContext, only=None) -> list:
    """Run the studies in order; a study whose model is missing reports that, others continue."""
    from tqdm import tqdm

    out = []
    keys = [k for k in ORDER if only is None or k in only]
    for key in tqdm(keys, desc="report", disable=not ctx.progress, file=sys.stderr):
        mod = importlib.import_module(f"comparisons.studies.{key}")
        t0 = time.perf_counter()
        res = mod.run(ctx)
        res.elapsed_s = time.perf_counter() - t0
        ctx.results[key] = res
        out.append(res)
    return out


# ----------------------------------------------------------------------------- metadata
def _git_revision() -> str:
    root = Path(__file__).resolve().parents[1]
    try:
        rev = subprocess.run(["git", "rev-parse", "HEAD"], cwd=root, capture_output=True, text=True,
                             timeout=5)
        dirty = subprocess.run(["git", "status", "--porcelain"], cwd=root, capture_output=True,
                               text=True, timeout=5)
        if rev.returncode == 0:
            return rev.stdout.strip() + ("-dirty" if dirty.stdout.strip() else "")
    except (OSError, subprocess.SubprocessError):
        pass
    return "unknown"


def _versions() -> dict:
    out = {"python": sys.version.split()[0]}
    for name in ("trackvib", "exudyn", "numpy", "scipy", "pandas", "matplotlib", "dask", "distributed"):
        try:
            from importlib.metadata import version
            out[name] = version(name)
        except Exception:  # noqa: BLE001 - a missing optional package is just not listed
            pass
    return out


def _inputs() -> list:
    from continuum.shared.params import data_dir
    import hashlib
    rows = []
    for path in sorted(data_dir().glob("*")):
        if path.suffix in (".csv", ".toml"):
            rows.append({"file": path.name, "sha256": hashlib.sha256(path.read_bytes()).hexdigest()[:16]})
    return rows


# ----------------------------------------------------------------------------- rendering
def _md_table(df) -> str:
    cols = [str(c) for c in df.columns]
    lines = ["| " + " | ".join(cols) + " |", "|" + "---|" * len(cols)]
    for _, row in df.iterrows():
        lines.append("| " + " | ".join(_cell(v) for v in row.values) + " |")
    return "\n".join(lines)


def _cell(v) -> str:
    if isinstance(v, float):
        return "" if v != v else f"{v:.4g}"
    return str(v)


def render_markdown(studies, meta) -> str:
    parts = ["# trackvib fidelity report", "",
             "Continuum track model (the paper's) against the exudyn multibody reference. "
             "Errors are e = f_continuum / f_multibody − 1 unless a study says otherwise; "
             "measured-data errors are relative to the measurement.", ""]
    parts.append("## Contents\n")
    parts += [f"- {s.title}" + (" — *not available*" if s.missing else "") for s in studies]
    for s in studies:
        parts += ["", f"## {s.title}", "", s.findings, ""]
        for name, df in s.tables.items():
            parts += [f"**Table {s.key}/{name}** (`tables/{s.key}_{name}.csv`)", "", _md_table(df), ""]
        for name in s.figures:
            parts += [f"![{s.key} {name}](figures/{s.key}_{name}.png)", ""]
    parts += ["", "## Inputs and versions", "", f"- git revision: `{meta['git_revision']}`"]
    parts += [f"- {k}: {v}" for k, v in meta["versions"].items()]
    parts += ["", "Data files (sha256 prefix):", ""] + [f"- `{r['file']}` {r['sha256']}" for r in meta["inputs"]]
    return "\n".join(parts) + "\n"


def render_html(studies, meta) -> str:
    e = html.escape
    body = ["<h1>trackvib fidelity report</h1>",
            "<p>Continuum track model (the paper's) against the exudyn multibody reference. Errors are "
            "e = f<sub>continuum</sub>/f<sub>multibody</sub> − 1 unless a study says otherwise.</p>",
            "<h2>Contents</h2><ul>"]
    body += [f"<li><a href='#{s.key}'>{e(s.title)}</a>{' — <em>not available</em>' if s.missing else ''}</li>"
             for s in studies]
    body.append("</ul>")
    for s in studies:
        body.append(f"<h2 id='{s.key}'>{e(s.title)}</h2><p>{e(s.findings)}</p>")
        for name, df in s.tables.items():
            body.append(f"<h4>Table {e(s.key)}/{e(name)} (<a href='tables/{s.key}_{name}.csv'>csv</a>)</h4>")
            body.append(df.to_html(index=False, float_format=lambda x: f"{x:.4g}", na_rep="", border=0))
        for name in s.figures:
            body.append(f"<figure><img src='figures/{s.key}_{name}.png' style='max-width:100%'>"
                        f"<figcaption>{e(s.key)} {e(name)}</figcaption></figure>")
    body.append("<h2>Inputs and versions</h2><ul>")
    body.append(f"<li>git revision: <code>{e(meta['git_revision'])}</code></li>")
    body += [f"<li>{e(k)}: {e(str(v))}</li>" for k, v in meta["versions"].items()]
    body += [f"<li><code>{e(r['file'])}</code> {r['sha256']}</li>" for r in meta["inputs"]]
    body.append("</ul>")
    style = ("body{font-family:sans-serif;max-width:1100px;margin:auto;padding:1em}"
             "table{border-collapse:collapse;font-size:90%}td,th{border:1px solid #ccc;padding:2px 6px}"
             "th{background:#eee}")
    return (f"<!DOCTYPE html><html><head><meta charset='utf-8'><title>trackvib report</title>"
            f"<style>{style}</style></head><body>{''.join(body)}</body></html>\n")


def write_report(studies, out_dir, meta) -> Path:
    """Write the whole report folder atomically; returns the final path."""
    from .output import pyplot
    plt = pyplot()

    results = {}
    for s in studies:
        results.update(json_clean(s.results))
    results["studies_missing"] = {s.key: s.missing for s in studies if s.missing}
    results["metadata"] = meta
    with atomic_directory(out_dir) as tmp:
        (tmp / "figures").mkdir()
        (tmp / "tables").mkdir()
        for s in studies:
            for name, df in s.tables.items():
                df.to_csv(tmp / "tables" / f"{s.key}_{name}.csv", index=False)
            for name, fig in s.figures.items():
                fig.savefig(tmp / "figures" / f"{s.key}_{name}.png", dpi=100)
                plt.close(fig)
        (tmp / "results.json").write_text(json.dumps(results, indent=2, allow_nan=False) + "\n")
        (tmp / "report.md").write_text(render_markdown(studies, meta))
        (tmp / "index.html").write_text(render_html(studies, meta))
    return Path(out_dir)


def make_report(out_dir="trackvib-report", quick=False, sweeper=None, progress=True, only=None) -> dict:
    """Run the studies and write the report; returns a short summary dict."""
    t0 = time.perf_counter()
    ctx = ReportContext(quick=quick, sweeper=sweeper, progress=progress)
    studies = run_studies(ctx, only=only)
    meta = {"git_revision": _git_revision(), "versions": _versions(), "inputs": _inputs(),
            "quick": quick, "elapsed_s": {s.key: round(getattr(s, "elapsed_s", 0.0), 3) for s in studies},
            "total_elapsed_s": round(time.perf_counter() - t0, 3)}
    path = write_report(studies, out_dir, meta)
    return {"out": str(path), "studies": [s.key for s in studies],
            "missing": {s.key: s.missing for s in studies if s.missing},
            "elapsed_s": round(time.perf_counter() - t0, 2)}
