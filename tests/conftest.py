"""Shared test helpers: run the CLI in-process and capture exit code, stdout and stderr."""
import json

import pytest


@pytest.fixture
def cli(capsys):
    """Call ``trackvib`` with a list of arguments; returns (code, stdout, stderr)."""
    from comparisons.cli import main

    def call(*argv):
        try:
            main([str(a) for a in argv])
        except SystemExit as exc:
            code = exc.code
        out = capsys.readouterr()
        return code, out.out, out.err

    return call


@pytest.fixture
def cli_json(cli):
    """Call ``trackvib ... --json`` and return the parsed object (asserts exit 0)."""
    def call(*argv):
        code, out, err = cli(*argv, "--json")
        assert code == 0, err
        return json.loads(out)
    return call
