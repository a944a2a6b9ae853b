"""Table-driven bad input through the CLI: exit 2, one line naming the parameter, nothing written.

Every row also passes ``--plot`` (or ``--out``) into a temporary folder, which must stay empty:
validation happens before any work or output.
"""
import pytest

ROWS = [
    # (argv, word the message must contain)
    ("modes --model continuum --case circuit --fmax -1", "fmax"),
    ("modes --model continuum --case circuit --fmax nan", "fmax"),
    ("modes --model continuum --case circuit --fmax 0", "fmax"),
    ("modes --model continuum --case test-span --tension 0", "tension"),
    ("modes --model continuum --case test-span --tension inf", "tension"),
    ("modes --model continuum --case test-span --span-length -2", "span-length"),
    ("modes --model continuum --case circuit --pitches 7", "pitches"),
    ("modes --model continuum --case circuit --stretching elastic", "stretching"),
    ("modes --model continuum --case tower", "case"),
    ("modes --model fem --case circuit", "model"),
    ("modes --model multibody --case test-span --pitches 1", "pitches"),
    ("modes --model multibody --case test-span --bending-stiffness -1", "bending-stiffness"),
    ("modes --model multibody --case test-span --tension -5", "tension"),
    ("modes --model multibody --case test-span --span-length 0", "span-length"),
    ("frf --model continuum --fmin 5 --fmax 2", "fmin"),
    ("frf --model continuum --fmin -1", "fmin"),
    ("frf --model continuum --points 1", "points"),
    ("frf --model continuum --modes 0", "modes"),
    ("frf --model continuum --modes 100000", "modes"),
    ("frf --model continuum --damping 1", "damping"),
    ("frf --model continuum --damping -0.1", "damping"),
    ("frf --model continuum --amplitude -1", "amplitude"),
    ("frf --model continuum --amplitude inf", "amplitude"),
    ("frf --model continuum --input idler", "input"),
    ("frf --model continuum --direction sideways", "direction"),
    ("frf --model multibody --case test-span --points 1", "points"),
    ("frf --model multibody --case test-span --damping 2", "damping"),
    ("polygonal --model continuum --vmin-mph 0", "vmin"),
    ("polygonal --model continuum --workers 2", "workers"),
    ("polygonal --model continuum --scheduler tcp://127.0.0.1:1", "scheduler"),
    ("bump --model continuum --ensemble 4", "ensemble"),
    ("polygonal --model continuum --vmin-mph 3 --vmax-mph 2", "vmin"),
    ("polygonal --model continuum --points 1", "points"),
    ("polygonal --model continuum --damping 1.5", "damping"),
    ("bump --model continuum --duration 0", "duration"),
    ("bump --model continuum --duration -3", "duration"),
    ("bump --model continuum --sample-rate -5", "sample-rate"),
    ("bump --model continuum --modes 0", "modes"),
    ("export --modes 0", "modes"),
    ("report --workers -1", "workers"),
]


@pytest.mark.parametrize("argv,word", ROWS, ids=[r[0] for r in ROWS])
def test_bad_input_exit_2_one_line_nothing_written(cli, tmp_path, argv, word):
    args = argv.split()
    if args[0] in ("export", "report"):
        args += ["--out", str(tmp_path / "out")]
    else:
        args += ["--plot", str(tmp_path / "fig.png")]
    code, out, err = cli(*args)
    assert code == 2, err
    assert out == ""
    assert err.startswith("trackvib: error:") and err.count("\n") == 1, err
    assert "Traceback" not in err
    assert word.lstrip("-").split("-")[0] in err.lower(), err
    assert list(tmp_path.iterdir()) == []

