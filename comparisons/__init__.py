"""Comparison harness: canonical cases, studies, the fidelity report and the ``trackvib`` CLI."""
