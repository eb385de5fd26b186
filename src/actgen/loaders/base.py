"""What every loader returns: the activities of one file and every problem found in it."""

from __future__ import annotations

from collections.abc import Callable

from actgen.errors import Diagnostic
from actgen.model.elements import Activity


class LoadResult:
    """The activities a file gave and its diagnostics (a plain class: no ``dataclasses`` import)."""

    __slots__ = ("activities", "diagnostics")

    def __init__(self, activities: list[Activity] | None = None, diagnostics: list[Diagnostic] | None = None):
        self.activities: list[Activity] = [] if activities is None else activities
        self.diagnostics: list[Diagnostic] = [] if diagnostics is None else diagnostics

    def __eq__(self, other: object) -> bool:
        if other.__class__ is not self.__class__:
            return NotImplemented
        return (self.activities, self.diagnostics) == (other.activities, other.diagnostics)  # type: ignore[attr-defined]

    __hash__ = None  # type: ignore[assignment]  # mutable, as the dataclass it replaces

    def __repr__(self) -> str:
        return f"LoadResult(activities={self.activities!r}, diagnostics={self.diagnostics!r})"


Loader = Callable[[str, bytes], LoadResult]
