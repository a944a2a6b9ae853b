"""One module per CLI command and model: ``<command>_<model>.py`` exposing ``run(args) -> dict``.

Optional module-level functions: ``table(result) -> str`` (readable output) and
``plot(result, args) -> matplotlib.figure.Figure`` (for ``--plot``).  A missing module means the
model is not built yet for that command, which the CLI reports as a user error.
"""
