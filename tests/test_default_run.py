"""The default test run (README command = .ci/run) holds every check of a few seconds (issue 18 item 3).

`slow` marks report-scale runs only; the checks that used to hide behind it (the vehicle time-step
convergence that data/vehicle.toml cites for its step, the circuit pitch refinement and time
integration, the Dask sweep) must stay in the default run.
"""
import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
MUST_RUN_BY_DEFAULT = {
    ("multibody/test_vehicle.py", "test_time_step_convergence"),
    ("multibody/test_circuit.py", "test_pitch_refinement_second_order_with_and_without_gravity"),
    ("multibody/test_circuit.py", "test_time_integration_small_amplitude_at_several_frequencies"),
    ("comparisons/test_accuracy.py", "test_dask_sweep_identical_to_serial"),
}


def _slow_marked():
    out = set()
    for path in (ROOT / "tests").rglob("test_*.py"):
        tree = ast.parse(path.read_text())
        for node in ast.walk(tree):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)):
                for dec in node.decorator_list:
                    if "mark.slow" in ast.unparse(dec):
                        out.add((str(path.relative_to(ROOT / "tests")), node.name))
    return out


def test_named_checks_are_not_marked_slow():
    found = {(f, n) for f, n in MUST_RUN_BY_DEFAULT if (ROOT / "tests" / f).exists()}
    assert found == MUST_RUN_BY_DEFAULT, "a check named here was moved or renamed: update this list"
    assert not (_slow_marked() & MUST_RUN_BY_DEFAULT)


def test_default_run_deselects_only_slow():
    text = (ROOT / "pyproject.toml").read_text()
    addopts = [line for line in text.splitlines() if line.strip().startswith("addopts")]
    assert addopts in ([], ["addopts = \"-m 'not slow'\""]), addopts
