"""Fast construction of frozen slotted dataclasses, for loaders that build one per model element.

A frozen dataclass's ``__init__`` sets each field through ``object.__setattr__`` (0.3 us a field:
5 us for a 13-field node, most of loading 100,000 of them). ``fast_builder(cls)`` returns a plain
class with the same slots: its ``__init__`` assigns them directly, then hands the finished object
over to ``cls`` (``__class__`` assignment, allowed between classes of the same layout) and runs
``cls.__post_init__``. Same arguments, defaults and result as ``cls(...)``; frozen from then on.
"""

from __future__ import annotations

import dataclasses
from typing import Any


def fast_builder(cls: type, post_init: bool = True) -> type:
    """A callable that makes ``cls`` records (``cls`` a frozen dataclass with ``slots=True``).
    ``post_init`` False skips ``__post_init__``: for a caller that passes every value already in
    the form it would make (a loader's checked fast path), where it would only cost time."""
    fields = dataclasses.fields(cls)
    scope: dict[str, Any] = {"_cls": cls, "_MISSING": dataclasses.MISSING}
    params, body = [], []
    for f in fields:
        if f.default is not dataclasses.MISSING:
            scope[f"_d_{f.name}"] = f.default
            params.append(f"{f.name}=_d_{f.name}")
            body.append(f"    self.{f.name} = {f.name}")
        elif f.default_factory is not dataclasses.MISSING:
            scope[f"_f_{f.name}"] = f.default_factory
            params.append(f"{f.name}=_MISSING")
            body.append(f"    self.{f.name} = _f_{f.name}() if {f.name} is _MISSING else {f.name}")
        else:
            params.append(f.name)
            body.append(f"    self.{f.name} = {f.name}")
    body.append("    self.__class__ = _cls")
    if post_init and hasattr(cls, "__post_init__"):
        body.append("    _cls.__post_init__(self)")
    # the source is made of the dataclass's own field names, as dataclasses itself does
    exec(f"def __init__(self, {', '.join(params)}):\n" + "\n".join(body), scope)  # noqa: S102
    slots = tuple(f.name for f in fields)
    return type(f"_Build{cls.__name__}", cls.__bases__, {"__slots__": slots, "__init__": scope["__init__"]})
