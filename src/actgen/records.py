"""Frozen records without ``dataclasses``: what the metamodel and the diagnostics are made of.

A frozen dataclass costs twice on the load path: its ``__init__`` sets each field through
``object.__setattr__`` (0.3 us a field: most of building 100,000 nodes), and making the classes
at import (``dataclasses`` and the ``inspect`` it pulls, plus an ``exec`` per generated method)
was a quarter of ``actgen validate`` of one small file. A record here is a class with
``__slots__`` named in ``FIELDS`` and a hand-written ``_fill`` that stores each field with a plain
attribute store; ``frozen`` makes ``cls.build``, a twin class of the same layout whose ``__init__``
is ``_fill`` and that hands the object over to ``cls`` at its end (``__class__`` assignment): the
loaders' builder, as fast as a plain class. ``cls(...)`` goes through it too, and the class gets
dataclass behaviour: equality and hash over the fields, the same ``repr``, ``replace``,
``copy``/``pickle`` and refused assignment.
"""

from __future__ import annotations

TYPE_CHECKING = False  # (typing.TYPE_CHECKING without importing typing: start-up time)
if TYPE_CHECKING:
    from typing import Any, ClassVar


class Record:
    """The behaviour every record shares; a subclass names its fields in ``FIELDS`` (in the
    order of its constructor's parameters) and is finished by ``frozen``."""

    __slots__ = ()
    FIELDS: ClassVar[tuple[str, ...]] = ()
    model_fields: ClassVar[dict[str, Any]] = {}  # the field names, as code written for pydantic reads them

    def values(self) -> tuple:
        """The fields' values in order (what equality, hash and copies use)."""
        return tuple(getattr(self, name) for name in self.FIELDS)

    def __eq__(self, other: object) -> bool:
        if other.__class__ is not self.__class__:
            return NotImplemented
        return self.values() == other.values()  # type: ignore[attr-defined]

    def __hash__(self) -> int:
        return hash(self.values())

    def __repr__(self) -> str:
        shown = ", ".join(f"{name}={getattr(self, name)!r}" for name in self.FIELDS)
        return f"{self.__class__.__qualname__}({shown})"

    def __reduce__(self) -> tuple:
        return self.__class__, self.values()  # copy, deepcopy and pickle rebuild through the constructor

    def replace(self, **changes: Any) -> Any:
        """A copy with ``changes`` applied (``dataclasses.replace``); an unknown name is a TypeError."""
        return self.__class__(**{name: getattr(self, name) for name in self.FIELDS} | changes)

    def model_copy(self, update: dict[str, Any] | None = None, deep: bool = False) -> Any:
        """``replace`` under pydantic's name; ``deep`` copies the values first. A new record:
        tables an activity caches (``node_map``) are built again for it."""
        if deep:
            import copy

            return copy.deepcopy(self).replace(**(update or {}))
        return self.replace(**(update or {}))


def _refuse(self: Any, name: str, value: Any = None) -> None:
    """Assignment to a frozen record: an AttributeError, as ``dataclasses.FrozenInstanceError`` is
    (a builtin: ``errors``, whose exceptions derive from its root, is made of these records)."""
    raise AttributeError(f"cannot assign to field {name!r} of a frozen {type(self).__name__}")


def _construct(cls: type, *args: Any, **kwargs: Any) -> Any:
    """``Record(...)``: the twin fills the fields and hands the object over."""
    return cls.build(*args, **kwargs)


def frozen(cls: type) -> type:
    """Finish a record class: assignment refused, ``model_fields`` and ``__match_args__`` set; for
    a slotted record with ``_fill``, ``cls.build`` (the twin, see above) and ``cls(...)`` through it."""
    cls.model_fields = dict.fromkeys(cls.FIELDS)
    cls.__match_args__ = cls.FIELDS
    fill = vars(cls).get("_fill")
    if fill is not None:
        cls.build = type(f"_Build{cls.__name__}", cls.__bases__, {"__slots__": cls.__slots__, "__init__": fill})
        cls.__new__ = _construct
    cls.__setattr__ = _refuse
    cls.__delattr__ = _refuse
    return cls


class cached:  # noqa: N801 - used as a decorator, like functools.cached_property
    """``functools.cached_property`` without its lock (3.11 takes one on every first use: a third
    of what an activity's small tables cost): computed on first use, then read from the
    instance's ``__dict__`` (a non-data descriptor, so the stored value shadows it)."""

    def __init__(self, function: Any):
        self.function = function
        self.name = function.__name__
        self.__doc__ = function.__doc__

    def __set_name__(self, owner: type, name: str) -> None:
        self.name = name

    def __get__(self, instance: Any, owner: type | None = None) -> Any:
        if instance is None:
            return self
        value = instance.__dict__[self.name] = self.function(instance)
        return value
