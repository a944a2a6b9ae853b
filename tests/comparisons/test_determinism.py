"""Same inputs -> identical JSON (no timings or dates in command output)."""
import pytest

COMMANDS = [
    ("modes", "--model", "continuum", "--case", "circuit"),
    ("modes", "--model", "continuum", "--case", "test-span", "--stretching", "dynamic"),
    ("modes", "--model", "multibody", "--case", "test-span"),
    ("frf", "--model", "continuum", "--points", "50"),
    ("polygonal", "--model", "continuum", "--points", "20"),
]


@pytest.mark.parametrize("argv", COMMANDS, ids=[" ".join(c) for c in COMMANDS])
def test_identical_json_on_repeat(cli, argv):
    first = cli(*argv, "--json")
    second = cli(*argv, "--json")
    assert first[0] == 0, first[2]
    assert first[1] == second[1]
