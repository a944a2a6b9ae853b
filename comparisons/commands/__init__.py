"""One module per CLI command and model: ``<command>_<model>.py`` exposing ``run(args) -> dict``.

Optional module-level functions: ``table(result) -> str`` (readable output) and
``plot(result, args) -> matplotlib.figure.Figure`` (for ``--plot``).  A missing module means the
model is not built yet for that command, which the CLI reports as a user error.
"""

from continuum.shared.errors import TrackvibError

#: Flags that only the multibody running track uses (ensembles and where its cases run).
MULTIBODY_ONLY_FLAGS = (("ensemble", "--ensemble"), ("workers", "--workers"), ("scheduler", "--scheduler"))


def refuse_multibody_flags(args, model: str = "continuum") -> None:
    """One-line error when a multibody-only flag is given to a continuum command (not silently ignored)."""
    given = [flag for attr, flag in MULTIBODY_ONLY_FLAGS if getattr(args, attr, None) is not None]
    if given:
        raise TrackvibError(f"{', '.join(given)} appl{'y' if len(given) > 1 else 'ies'} to --model multibody only "
                            f"(the {model} model runs in process, deterministically)")
