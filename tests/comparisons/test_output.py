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
