""" "Did you mean" for mistyped names: the closest known names, by difflib's similarity ratio."""

from __future__ import annotations

from collections.abc import Iterable


def close_names(name: str, known: Iterable[str], limit: int = 3) -> list[str]:
    import difflib  # only a mistyped name pays for it (and its heapq), not every command's start

    return difflib.get_close_matches(str(name), sorted(set(known)), n=limit, cutoff=0.6)


def did_you_mean(name: str, known: Iterable[str]) -> str:
    """``"; did you mean 'move_ptp'?"`` (to append to a message), or "" when nothing is close."""
    matches = close_names(name, known)
    if not matches:
        return ""
    return "; did you mean " + " or ".join(repr(m) for m in matches) + "?"
