"""One module per study of the fidelity report.

Each module defines ``KEY`` (short name), ``TITLE`` and ``run(ctx) -> StudyResult``
(:mod:`comparisons.report`).  A study whose model is not built yet returns
``StudyResult.missing(...)`` so the report says so explicitly instead of failing.
"""

# Order of the report's sections; paper_reproduction runs last (it reads the others' results).
ORDER = ("table1", "accuracy", "circuit", "forced", "error_budget", "contact_sensitivity", "modecount", "sensitivity", "paper_reproduction")
