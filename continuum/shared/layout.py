"""The loop layout: the single authority for spans, wheels, rollers and polygonal sites.

Read from ``data/layout.toml``.  Every span map ("1" .. "5"), wheel list and site list of the
code reads :data:`LAYOUT` (or :func:`load_layout`), so that a sixth span or a third roller is a
data change plus the physics, not a hunt through the tree.

Conventions
-----------
- ``loop_wheels``: the wrapped wheels in loop order, front roadwheel first, rear roadwheel last.
- Free span ``i`` (1-based) runs from ``loop_wheels[i-1]`` to ``loop_wheels[i]``; there are
  ``len(loop_wheels) - 1`` free spans, the lower run closes the loop.
- ``upper_wheels``: the wheels between the spans (idler, rollers, sprocket) — the free wheels of
  the continuum circuit, the wheel index 1 .. n of ``data/wheels.csv``.
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

from .errors import TrackvibError
from .tables import table

LAYOUT_FILE = "layout.toml"


@dataclass(frozen=True)
class LoopLayout:
    """Names and roles of the loop's wheels and spans.

    Attributes
    ----------
    loop_wheels : tuple of str
        Wrapped wheels in loop order (front roadwheel ... rear roadwheel).
    roadwheels : tuple of str
        The two roadwheels that bound the upper circuit (front, rear).
    rollers : tuple of str
        Support rollers (the upper run rests on them).
    idler, sprocket : str
    polygonal_sites : tuple of str
        Sites of polygonal action (CLI spelling, with hyphens).
    """

    loop_wheels: tuple
    roadwheels: tuple
    rollers: tuple
    idler: str
    sprocket: str
    polygonal_sites: tuple

    def __post_init__(self):
        wheels = set(self.loop_wheels)
        if len(wheels) != len(self.loop_wheels) or len(self.loop_wheels) < 3:
            raise TrackvibError(f"data file {LAYOUT_FILE}: loop_wheels must be >= 3 distinct names")
        if tuple(self.roadwheels) != (self.loop_wheels[0], self.loop_wheels[-1]):
            raise TrackvibError(f"data file {LAYOUT_FILE}: roadwheels must be the first and last loop wheels")
        for name in (*self.rollers, self.idler, self.sprocket):
            if name not in self.upper_wheels:
                raise TrackvibError(f"data file {LAYOUT_FILE}: {name!r} is not an upper loop wheel "
                                    f"(valid: {', '.join(self.upper_wheels)})")

    # -- spans
    @property
    def n_spans(self) -> int:
        """Number of free upper spans."""
        return len(self.loop_wheels) - 1

    @property
    def spans(self) -> tuple:
        """Span numbers 1 .. n_spans."""
        return tuple(range(1, self.n_spans + 1))

    @property
    def span_keys(self) -> tuple:
        """Span numbers as JSON keys "1" .. "n"."""
        return tuple(str(s) for s in self.spans)

    def span_ends(self, span: int) -> tuple:
        """(wheel the span leaves, wheel it reaches) for span 1 .. n."""
        if span not in self.spans:
            raise TrackvibError(f"span must be one of {self.spans[0]}..{self.spans[-1]}, got {span!r}")
        return self.loop_wheels[span - 1], self.loop_wheels[span]

    # -- wheels
    @property
    def upper_wheels(self) -> tuple:
        """Wheels between the spans (the continuum's free wheels), in loop order."""
        return tuple(self.loop_wheels[1:-1])

    def wheel_index(self, name: str) -> int:
        """Position of ``name`` in ``loop_wheels`` (0 = front roadwheel)."""
        if name not in self.loop_wheels:
            raise TrackvibError(f"unknown wheel {name!r}; valid: {', '.join(self.loop_wheels)}")
        return self.loop_wheels.index(name)

    @property
    def roller_indices(self) -> tuple:
        """Loop indices of the rollers."""
        return tuple(self.wheel_index(r) for r in self.rollers)

    def spans_over(self, wheel: str) -> tuple:
        """(span arriving at, span leaving) the upper wheel ``wheel``."""
        i = self.wheel_index(wheel)
        return i, i + 1

    def span_map(self, values) -> dict:
        """``{"1": values[0], ...}`` — the CLI/JSON span map of a per-span sequence."""
        values = list(values)
        if len(values) != self.n_spans:
            raise TrackvibError(f"a span map needs {self.n_spans} values, got {len(values)}")
        return dict(zip(self.span_keys, values))


@lru_cache(maxsize=None)
def load_layout() -> LoopLayout:
    """The layout of ``data/layout.toml`` (cached)."""
    t = table(LAYOUT_FILE, "layout").require("loop_wheels", "roadwheels", "rollers", "idler", "sprocket",
                                              "polygonal_sites")
    return LoopLayout(loop_wheels=tuple(t["loop_wheels"]), roadwheels=tuple(t["roadwheels"]),
                      rollers=tuple(t["rollers"]), idler=str(t["idler"]), sprocket=str(t["sprocket"]),
                      polygonal_sites=tuple(t["polygonal_sites"]))


#: The layout of the paper's vehicle (``data/layout.toml``), loaded once at import.
LAYOUT = load_layout()
