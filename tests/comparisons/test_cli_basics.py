"""CLI plumbing: one-line errors with exit 2 and no traceback; README and .ci/run agree."""
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def test_unknown_command_is_one_line_exit_2(cli):
    code, out, err = cli("nonsense")
    assert code == 2 and out == ""
    assert err.startswith("trackvib: error:") and err.count("\n") == 1


def test_unknown_model_lists_valid(cli):
    code, _, err = cli("modes", "--model", "fem", "--case", "circuit")
    assert code == 2 and "continuum" in err and "multibody" in err and "Traceback" not in err


def test_readme_test_command_is_what_ci_runs():
    readme = (ROOT / "README.md").read_text().splitlines()[:10]
    test_line = next(l for l in readme if "pytest" in l).split("#")[0].strip()
    assert test_line in (ROOT / ".ci" / "run").read_text()
