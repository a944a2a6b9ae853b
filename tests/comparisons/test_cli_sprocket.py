"""``--sprocket`` of the continuum's frf / polygonal / bump commands (issue 15: a driven-sprocket
variant of the continuum, the running track's condition).  The numbers are checked in
tests/continuum/test_driven_sprocket.py; here: the flag reaches the model (driven differs from
free where the sprocket matters and not where it cannot), the JSON says which, and bad use is a
one-line error with exit 2."""
import json

import numpy as np
import pytest

from comparisons.cli import main


def _run(capsys, argv):
    with pytest.raises(SystemExit) as exit_:
        main(argv + ["--json"])
    code = exit_.value.code
    out, err = capsys.readouterr()
    return code, (json.loads(out) if code == 0 else None), err


def test_frf_driven_sprocket_changes_the_sprocket_spans(capsys):
    base = ["frf", "--model", "continuum", "--points", "60", "--fmax", "12"]
    _, free, _ = _run(capsys, base)
    _, driven, _ = _run(capsys, base + ["--sprocket", "driven"])
    assert free["sprocket"] == "free" and driven["sprocket"] == "driven"
    a_f = np.array(free["midspan_transverse_amplitude_m"]["5"])
    a_d = np.array(driven["midspan_transverse_amplitude_m"]["5"])
    # a front-roadwheel input cannot reach span 5 through a held sprocket (exactly zero there, see
    # test_driven_sprocket), but it does through the free one
    assert np.max(np.abs(a_d)) < 1e-9 * np.max(np.abs(a_f))
    assert driven["mode_frequencies_hz"] != free["mode_frequencies_hz"]


def test_bump_and_polygonal_report_their_sprocket(capsys):
    _, b, _ = _run(capsys, ["bump", "--model", "continuum", "--duration", "3", "--sprocket", "driven"])
    assert b["sprocket"] == "driven"
    _, p, _ = _run(capsys, ["polygonal", "--model", "continuum", "--points", "20", "--corrections", "boundary"])
    assert p["sprocket"] == "driven"          # boundary beside the running track: its driven sprocket


@pytest.mark.parametrize("argv, words", [
    (["polygonal", "--model", "multibody", "--sprocket", "driven"], "--sprocket applies to --model continuum"),
    (["polygonal", "--model", "continuum", "--corrections", "boundary", "--sprocket", "free"], "contradicts"),
    (["frf", "--model", "continuum", "--case", "test-span", "--sprocket", "driven"], "--case circuit only"),
])
def test_bad_sprocket_use_is_a_one_line_error(capsys, argv, words):
    code, _, err = _run(capsys, argv)
    assert code == 2 and words in err and len(err.strip().splitlines()) == 1
