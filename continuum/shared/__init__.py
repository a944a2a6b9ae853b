"""The layer below both models: it imports neither :mod:`continuum`'s model modules nor :mod:`multibody`.

``errors``   TrackvibError and the argument checks (one-line messages naming the parameter).
``tables``   the one reader of ``data/`` files (TOML / CSV, missing keys named with the file).
``params``   typed parameter objects of the paper (track, wheels, circuit, test span, excitations).
``layout``   the loop layout (spans, wheels, rollers, polygonal sites): the single authority.
``geometry`` the solved track geometry and the circuit parameters on it.
``sweep``    serial / Dask execution of independent cases and the one thread policy.
``metrics``  peaks, harmonic fits, relative errors, JSON cleaning — one definition each.
"""
