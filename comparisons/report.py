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
import os
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

from continuum.shared.metrics import json_clean

from .output import atomic_directory
from .studies import ORDER


def table_file(key: str, name: str) -> str:
    """File name of a study's table in ``tables/``: ``<key>_<name>.csv``, or ``<key>.csv`` when the
    table is named like its study (e.g. ``error_budget``, issue 16)."""
    return f"{key}.csv" if name == key else f"{key}_{name}.csv"


@dataclass
class StudyResult:
    """What a study hands to the report.

    Attributes
    ----------
    key, title : str
        Section name and heading.
    summary : str
        2-4 plain sentences of findings, shown first (default: the first sentences of ``findings``).
    findings : str
        The long paragraph (derivations, every number); shown below as "Details".
    settings : list of str
        The choices the section's results rest on (k_t, pitch, geometry, damping, modes of each
        model), shown under the summary.
    tables : dict of str -> pandas.DataFrame
        Written to ``tables/<key>_<name>.csv`` (``tables/<key>.csv`` for a table named like its
        study, :func:`table_file`); shown in the section when short (at most
        ``INLINE_ROWS`` rows and not in ``linked``), else linked.
    linked : tuple of str
        Table names only linked (CSV), never inline.
    shown : dict of str -> list of str
        Columns shown on the page for a table (the CSV keeps every column).
    figures : dict of str -> matplotlib Figure
        Written to ``figures/<key>_<name>.png`` and shown inline.
    captions : dict of str -> str
        Figure captions (what to look at and what it shows); keyed like ``figures``.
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
    summary: str = ""
    settings: list = field(default_factory=list)
    captions: dict = field(default_factory=dict)
    linked: tuple = ()
    shown: dict = field(default_factory=dict)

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
    bar = tqdm(keys, desc="report", disable=not ctx.progress, file=sys.stderr)
    for key in bar:
        bar.set_postfix_str(key)
        mod = importlib.import_module(f"comparisons.studies.{key}")
        t0 = time.perf_counter()
        res = mod.run(ctx)
        res.elapsed_s = time.perf_counter() - t0
        ctx.results[key] = res
        out.append(res)
    return out


# ----------------------------------------------------------------------------- metadata
#: Tables with more rows than this are linked (CSV), not shown inline.
INLINE_ROWS = 40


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
            rows.append({"file": path.name, "sha256": hashlib.sha256(path.read_bytes()).hexdigest()})
    return rows


def _execution(sweeper) -> dict:
    """Scheduler, workers and thread policy of the run (:func:`continuum.shared.sweep.thread_policy`)."""
    from continuum.shared import sweep as sw

    policy = getattr(sw, "thread_policy", None)
    info = {}
    if callable(policy):
        try:
            info = dict(policy(sweeper))
        except Exception:  # noqa: BLE001 - provenance must not fail the report
            info = {}
    mode = info.get("mode", getattr(sweeper, "mode", "serial") if sweeper is not None else "serial")
    if mode == "serial":
        scheduler, workers = "serial (this process)", 0
    else:
        scheduler = info.get("scheduler") or getattr(sweeper, "scheduler", None) or "local Dask cluster"
        workers = info.get("workers", getattr(sweeper, "workers", None)) or (os.cpu_count() or 1)
    if not info:
        env = {v: os.environ.get(v) for v in getattr(sw, "_THREAD_VARS", ())}
        info = {"name": "unknown", "env": env, "pools": [], "mode": mode}
    info.update(workers=workers, scheduler=scheduler)
    return {"scheduler": scheduler, "workers": workers, "threads": info}


def _threads_sentence(threads) -> str:
    """The rendered page's sentence for results.json ``threads`` (a dict; older reports: text)."""
    if isinstance(threads, dict):
        from continuum.shared.sweep import policy_sentence
        return policy_sentence(threads)
    return str(threads or "")


def _takes_argument(fn) -> bool:
    import inspect
    try:
        return len(inspect.signature(fn).parameters) >= 1
    except (TypeError, ValueError):
        return False


def build_metadata(studies, ctx, command=None, started=None, elapsed_s=0.0) -> dict:
    """results.json ``metadata``: how, when and from what the report was made."""
    from . import provenance
    import datetime

    meta = {"command": command or " ".join(["trackvib", *sys.argv[1:]]),
            "quick": bool(ctx.quick),
            "mode": "quick" if ctx.quick else "full",
            "date": (started or datetime.datetime.now(datetime.timezone.utc)).isoformat(timespec="seconds"),
            "elapsed_s": round(float(elapsed_s), 3),
            "study_elapsed_s": {s.key: round(getattr(s, "elapsed_s", 0.0), 3) for s in studies},
            "git_revision": provenance.git_revision(),
            "package_version": provenance.package_version(),
            "code_sha256": provenance.code_sha256(),
            "inputs_sha256": provenance.inputs_sha256(),
            "versions": _versions(), "inputs": _inputs()}
    meta.update(_execution(ctx.sweeper))
    return meta


# ----------------------------------------------------------------------------- rendering
def _md_table(df) -> str:
    cols = [str(c) for c in df.columns]
    lines = ["| " + " | ".join(cols) + " |", "|" + "---|" * len(cols)]
    for _, row in df.iterrows():
        lines.append("| " + " | ".join(_cell(v) for v in row.values) + " |")
    return "\n".join(lines)


def _number(x) -> str:
    """A float for reading: 4 significant digits, no exponent between 1e-4 and 1e7."""
    if x != x:
        return ""
    ax = abs(x)
    if ax >= 1e4 and ax < 1e7:
        return f"{x:.0f}"
    return f"{x:.4g}"


def _cell(v) -> str:
    if isinstance(v, float):
        return _number(v)
    return str(v)


def _summary_of(s) -> str:
    """The study's opening sentences: its ``summary``, else the first three sentences of ``findings``."""
    if s.summary:
        return s.summary
    import re
    sentences = re.split(r"(?<=[.!?])\s+(?=[A-Z])", s.findings.strip())
    return " ".join(sentences[:3])


def _details_of(s) -> str:
    """The long paragraph shown as "Details" (empty when it only repeats the summary)."""
    text = s.findings.strip()
    if not s.summary and text == _summary_of(s):
        return ""
    return text


def _inline(s, name, df) -> bool:
    return name not in s.linked and len(df) <= INLINE_ROWS


def _caption(s, name) -> str:
    return s.captions.get(name) or f"{s.title}: {name.replace('_', ' ')}."


def _summary_section(ctx):
    """(validity DataFrame, headline DataFrame, scorecard sentence) of the run, or Nones when a study broke."""
    from . import summary as sm
    try:
        return sm.validity_table(ctx), sm.headline_table(ctx), sm.scorecard_sentence(sm.scorecard_counts(ctx))
    except Exception as exc:  # noqa: BLE001 - the summary must not lose the report
        return None, None, f"Summary not available: {type(exc).__name__}: {exc}"


_INTRO = ("Continuum track model (the paper's) against the exudyn multibody reference. Errors are fractions "
          "e = continuum / multibody − 1 (so −0.05 = 5 % low) unless a table says otherwise; measured-data errors "
          "are relative to the measurement.")


def _no_budget(validity) -> bool:
    from .summary import NOT_YET
    return bool((validity["corrected_continuum"] == NOT_YET).any())


def _budget_note() -> str:
    from .summary import NOT_YET_NOTE
    return NOT_YET_NOTE


def _validity_view(df):
    return df.drop(columns=["key"]).rename(columns={
        "use": "use of the model", "paper_continuum_accuracy": "paper's continuum vs multibody",
        "worst_abs_error": "worst |e|", "corrected_continuum": "corrected continuum", "conditions": "conditions"})


def _provenance_lines(meta) -> list:
    v = meta.get("versions", {})
    return [("report", f"{meta.get('mode', 'quick' if meta.get('quick') else 'full')} "
                       f"({'--quick: shortened runs; each section says what it skipped' if meta.get('quick') else 'full runs'})"),
            ("command", meta.get("command", "")),
            ("date (UTC)", meta.get("date", "")),
            ("elapsed", f"{meta.get('elapsed_s', 0):.1f} s"),
            ("scheduler", str(meta.get("scheduler", ""))), ("workers", str(meta.get("workers", ""))),
            ("threads", _threads_sentence(meta.get("threads"))),
            ("git revision", meta.get("git_revision", "")),
            ("trackvib", meta.get("package_version", v.get("trackvib", ""))),
            ("python / numpy / scipy / exudyn", " / ".join(v.get(k, "-") for k in ("python", "numpy", "scipy", "exudyn"))),
            ("code sha256", meta.get("code_sha256", "")), ("inputs sha256", meta.get("inputs_sha256", ""))]


def render_markdown(studies, meta, summary=(None, None, "")) -> str:
    validity, headlines, score = summary
    parts = ["# trackvib fidelity report", "", _INTRO, ""]
    parts += ["## Summary: when can the continuum replace the multibody model?", ""]
    if validity is not None:
        parts += ["**Validity**", "", _md_table(_validity_view(validity)), ""]
        if _no_budget(validity):
            parts += [_budget_note(), ""]
    if headlines is not None and len(headlines):
        parts += ["**Headline numbers** (value, range = uncertainty)", "", _md_table(headlines), ""]
    parts += [score, ""]
    parts += ["**Run:** " + "; ".join(f"{k}: {v}" for k, v in _provenance_lines(meta)[:7]), ""]
    parts.append("## Contents\n")
    parts += [f"- {s.title}" + (" — *not available*" if s.missing else "") for s in studies]
    for s in studies:
        parts += ["", f"## {s.title}", "", _summary_of(s), ""]
        if s.settings:
            parts += ["Settings used here:", ""] + [f"- {x}" for x in s.settings] + [""]
        for name in s.figures:
            parts += [f"![{s.key} {name}](figures/{s.key}_{name}.png)", "",
                      f"*Figure {s.key}/{name}.* {_caption(s, name)}", ""]
        for name, df in s.tables.items():
            if _inline(s, name, df):
                parts += [f"**Table {s.key}/{name}** (`tables/{table_file(s.key, name)}`)", "", _md_table(df), ""]
            else:
                parts += [f"**Table {s.key}/{name}**: {len(df)} rows, in [`tables/{table_file(s.key, name)}`]"
                          f"(tables/{table_file(s.key, name)})", ""]
        details = _details_of(s)
        if details:
            parts += [f"**Details.** {details}", ""]
    parts += ["", "## Provenance", ""] + [f"- {k}: `{v}`" for k, v in _provenance_lines(meta)]
    parts += [f"- {k}: {v}" for k, v in meta.get("versions", {}).items()]
    parts += ["", "Data files (sha256):", ""] + [f"- `{r['file']}` {r['sha256']}" for r in meta.get("inputs", [])]
    return "\n".join(parts) + "\n"


def _html_table(df) -> str:
    return ("<div class='scroll'>" + df.to_html(index=False, float_format=_number, na_rep="", border=0)
            + "</div>")


_STYLE = ("body{font-family:sans-serif;max-width:1150px;margin:auto;padding:1em;line-height:1.4}"
          ".scroll{overflow-x:auto;max-width:100%;margin:0.4em 0 1em}"
          "table{border-collapse:collapse;font-size:85%;width:max-content}td,th{border:1px solid #ccc;padding:2px 6px;"
          "max-width:26em;"
          "vertical-align:top;text-align:left}th{background:#eee}"
          ".summary table{width:100%}.summary td,.summary th{max-width:none}.lead{font-size:105%}"
          ".figs{display:flex;flex-wrap:wrap;gap:1em 1.5em;align-items:flex-start}"
          "figure{margin:0.5em 0;flex:1 1 520px;max-width:560px}figure img{width:100%}"
          "figcaption{font-size:88%;color:#333}"
          "details{margin:0.5em 0 1.5em;color:#222}summary{cursor:pointer;font-weight:bold}"
          ".settings{background:#f6f6f0;border-left:3px solid #cc9;padding:0.3em 0.8em;font-size:92%}"
          ".prov td:first-child{white-space:nowrap;font-weight:bold}code{word-break:break-all}")


def render_html(studies, meta, summary=(None, None, "")) -> str:
    e = html.escape
    validity, headlines, score = summary
    body = ["<h1>trackvib fidelity report</h1>", f"<p>{e(_INTRO)}</p>",
            "<section id='summary'><h2>Summary: when can the continuum replace the multibody model?</h2>"]
    if validity is not None:
        body.append("<h3>Validity</h3><div class='summary'>" + _html_table(_validity_view(validity)) + "</div>")
        if _no_budget(validity):
            body.append(f"<p>{e(_budget_note())}</p>")
    if headlines is not None and len(headlines):
        body.append("<h3>Headline numbers</h3><p>Value with its range (the uncertainty named in the last "
                    "column).</p>" + _html_table(headlines))
    body.append(f"<p>{e(score)}</p>")
    body.append("<p class='settings'>" + "; ".join(f"<b>{e(k)}</b>: {e(str(v))}"
                                                   for k, v in _provenance_lines(meta)[:7]) + "</p></section>")
    body.append("<h2>Contents</h2><ul>")
    body += [f"<li><a href='#{s.key}'>{e(s.title)}</a>{' — <em>not available</em>' if s.missing else ''}</li>"
             for s in studies]
    body.append("<li><a href='#provenance'>Provenance</a></li></ul>")
    for s in studies:
        body.append(f"<section id='{s.key}'><h2>{e(s.title)}</h2><p class='lead'>{e(_summary_of(s))}</p>")
        if s.settings:
            body.append("<div class='settings'><b>Settings used here</b><ul>"
                        + "".join(f"<li>{e(x)}</li>" for x in s.settings) + "</ul></div>")
        if s.figures:
            body.append("<div class='figs'>")
            for name in s.figures:
                body.append(f"<figure id='fig-{s.key}-{name}'><a href='figures/{s.key}_{name}.png'>"
                            f"<img src='figures/{s.key}_{name}.png' alt='{e(s.key)} {e(name)}'></a>"
                            f"<figcaption><b>Figure {e(s.key)}/{e(name)}.</b> {e(_caption(s, name))}</figcaption>"
                            "</figure>")
            body.append("</div>")
        for name, df in s.tables.items():
            link = f"<a href='tables/{table_file(s.key, name)}'>csv</a>"
            if _inline(s, name, df):
                view = df[[c for c in s.shown[name] if c in df]] if name in s.shown else df
                more = (f"; the csv adds {', '.join(c for c in df.columns if c not in view.columns)}"
                        if view.shape[1] < df.shape[1] else "")
                body.append(f"<h4>Table {e(s.key)}/{e(name)} ({link}{e(more)})</h4>" + _html_table(view))
            else:
                body.append(f"<p><b>Table {e(s.key)}/{e(name)}</b>: {len(df)} rows, columns "
                            f"{e(', '.join(map(str, df.columns)))} — <a href='tables/{table_file(s.key, name)}'>"
                            f"tables/{table_file(s.key, name)}</a></p>")
        details = _details_of(s)
        if details:
            body.append(f"<details><summary>Details</summary><p>{e(details)}</p></details>")
        body.append("</section>")
    body.append("<section id='provenance'><h2>Provenance</h2><table class='prov'>")
    body += [f"<tr><td>{e(k)}</td><td><code>{e(str(v))}</code></td></tr>" for k, v in _provenance_lines(meta)]
    body += [f"<tr><td>{e(k)}</td><td>{e(str(v))}</td></tr>" for k, v in meta.get("versions", {}).items()]
    body.append("</table><h4>Data files (sha256)</h4><ul>")
    body += [f"<li><code>{e(r['file'])}</code> <code>{r['sha256']}</code></li>" for r in meta.get("inputs", [])]
    body.append("</ul></section>")
    return (f"<!DOCTYPE html><html><head><meta charset='utf-8'><title>trackvib report</title>"
            f"<style>{_STYLE}</style></head><body>{''.join(body)}</body></html>\n")


def write_report(studies, out_dir, meta, summary=(None, None, "")) -> Path:
    """Write the whole report folder atomically; returns the final path."""
    from .output import pyplot
    plt = pyplot()

    validity, headlines, _ = summary
    results = {}
    for s in studies:
        results.update(json_clean(s.results))
    if validity is not None:
        results["summary"] = json_clean({"validity": validity.to_dict("records"),
                                         "headlines": headlines.to_dict("records") if headlines is not None else []})
    results["studies_missing"] = {s.key: s.missing for s in studies if s.missing}
    results["metadata"] = meta
    with atomic_directory(out_dir) as tmp:
        (tmp / "figures").mkdir()
        (tmp / "tables").mkdir()
        if validity is not None:
            validity.to_csv(tmp / "tables" / "summary_validity.csv", index=False)
            if headlines is not None:
                headlines.to_csv(tmp / "tables" / "summary_headlines.csv", index=False)
        for s in studies:
            for name, df in s.tables.items():
                df.to_csv(tmp / "tables" / table_file(s.key, name), index=False)
            for name, fig in s.figures.items():
                fig.savefig(tmp / "figures" / f"{s.key}_{name}.png", dpi=100)
                plt.close(fig)
        (tmp / "results.json").write_text(json.dumps(json_clean(results), indent=2, allow_nan=False) + "\n")
        (tmp / "report.md").write_text(render_markdown(studies, meta, summary))
        (tmp / "index.html").write_text(render_html(studies, meta, summary))
    return Path(out_dir)


def make_report(out_dir="trackvib-report", quick=False, sweeper=None, progress=True, only=None,
                command=None) -> dict:
    """Run the studies and write the report; returns a short summary dict (``index`` = the page)."""
    import datetime
    started = datetime.datetime.now(datetime.timezone.utc)
    t0 = time.perf_counter()
    ctx = ReportContext(quick=quick, sweeper=sweeper, progress=progress)
    studies = run_studies(ctx, only=only)
    summary = _summary_section(ctx)
    meta = build_metadata(studies, ctx, command=command, started=started, elapsed_s=time.perf_counter() - t0)
    path = write_report(studies, out_dir, meta, summary)
    return {"out": str(path.resolve()), "index": str((path / "index.html").resolve()),
            "studies": [s.key for s in studies],
            "missing": {s.key: s.missing for s in studies if s.missing},
            "elapsed_s": round(time.perf_counter() - t0, 2)}
