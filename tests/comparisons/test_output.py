"""Atomic writes: an interrupted write or report leaves the previous result intact."""
import json

import pytest

from comparisons import output, report


def test_atomic_path_keeps_old_file_on_failure(tmp_path):
    target = tmp_path / "r.json"
    output.write_json(target, {"a": 1})
    with pytest.raises(RuntimeError):
        with output.atomic_path(target) as tmp:
            tmp.write_text("half")
            raise RuntimeError("interrupted")
    assert json.loads(target.read_text()) == {"a": 1}
    assert [p.name for p in tmp_path.iterdir()] == ["r.json"]  # no temp left behind


def test_report_writer_interrupted_leaves_previous_report(tmp_path, monkeypatch):
    out = tmp_path / "rep"
    s = report.StudyResult("demo", "Demo study", findings="x", results={"demo_value": 1.0})
    meta = {"git_revision": "r", "versions": {}, "inputs": []}
    report.write_report([s], out, meta)
    before = (out / "results.json").read_text()

    def boom(*a, **k):
        raise KeyboardInterrupt

    monkeypatch.setattr(report, "render_html", boom)   # dies after results.json was written to tmp
    s2 = report.StudyResult("demo", "Demo study", findings="y", results={"demo_value": 2.0})
    with pytest.raises(KeyboardInterrupt):
        report.write_report([s2], out, meta)
    assert (out / "results.json").read_text() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["rep"]


def test_report_contains_sections_and_tables(tmp_path):
    import pandas as pd
    s = report.StudyResult("demo", "Demo study", findings="finding text",
                           tables={"t": pd.DataFrame({"mode": [1, 2], "f_hz": [1.5, 3.25]})})
    missing = report.StudyResult.unavailable("other", "Other", "model not built")
    report.write_report([s, missing], tmp_path / "r", {"git_revision": "r", "versions": {}, "inputs": []})
    md = (tmp_path / "r" / "report.md").read_text()
    assert "finding text" in md and "| 1 | 1.5 |" in md and "model not built" in md
    res = json.loads((tmp_path / "r" / "results.json").read_text())
    assert res["studies_missing"] == {"other": "model not built"}
    assert (tmp_path / "r" / "tables" / "demo_t.csv").exists()


def test_killed_report_run_leaves_previous_report(tmp_path):
    """A real ``trackvib report`` process killed (SIGKILL, no cleanup possible) while it computes
    leaves the previous report byte-identical; only a hidden temp folder may remain beside it."""
    import os
    import signal
    import subprocess
    import sys
    import time

    out = tmp_path / "rep"
    s = report.StudyResult("demo", "Demo study", findings="x", results={"demo_value": 1.0})
    report.write_report([s], out, {"git_revision": "r", "versions": {}, "inputs": []})
    before = {p.relative_to(out): p.read_bytes() for p in out.rglob("*") if p.is_file()}
    proc = subprocess.Popen([sys.executable, "-m", "comparisons.cli", "report", "--quick", "--out", str(out),
                             "--workers", "1"], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    time.sleep(4.0)
    assert proc.poll() is None, "the quick report finished within 4 s: the kill test needs a longer job"
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    after = {p.relative_to(out): p.read_bytes() for p in out.rglob("*") if p.is_file()}
    assert after == before
    assert all(p.name == "rep" or p.name.startswith(".rep.") for p in tmp_path.iterdir())
