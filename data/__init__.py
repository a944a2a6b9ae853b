"""trackvib's data files (installed as the package ``trackvib_data``).

Only files live here; :mod:`continuum.shared.params` is the one loader that turns them into typed
parameter objects.  See ``README.md`` in this folder for provenance and conversions.
"""
from pathlib import Path

DATA_DIR = Path(__file__).resolve().parent
