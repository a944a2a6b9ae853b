"""One module per study of the fidelity report.

Each module defines ``KEY`` (short name), ``TITLE`` and ``run(ctx) -> StudyResult``
(:mod:`comparisons.report`).  A study whose model is not built yet returns
``StudyResult.missing(...)`` so the report says so explicitly instead of failing.
"""

# Order of the report's sections; paper_reproduction runs last (it reads the others' results).
# contact_sensitivity runs before forced: forced widens its Fig 9 verdicts by the running track's
# engagement-model spread measured there (comparisons.studies.forced.engagement_spread).
ORDER = ("table1", "accuracy", "circuit", "contact_sensitivity", "forced", "error_budget", "modecount", "sensitivity",
         "paper_reproduction")
