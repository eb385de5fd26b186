"""Skill pre- and postconditions derived from each skill's activity, so they cannot drift from
what the skill does: a skill that runs the gripper's grip operation (``vacuum_on``) has the role
``grip``; one that only releases (``vacuum_off``, ``actgen.recipe.placement``) ``release``; one
that estimates a pose (``estimate_pose``) ``localize``. What the roles need and leave, and the
world state itself, are ``actgen.wire.worldstate`` (the generated controller tracks it too).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from actgen.library import Library
from actgen.model.elements import Activity, NodeKind
from actgen.recipe.placement import RELEASE_OPS
from actgen.wire.worldstate import (
    GRIP,
    LOCALIZE,
    RELEASE,
    Fact,
    SkillConditions,
    State,
    conditions_of,
    describe,
    evaluate,
    join_all,
    output_sources,
)

GRIP_OPS = frozenset({"vacuum_on"})
LOCALIZE_OPS = frozenset({"estimate_pose"})
MAX_CALL_DEPTH = 32

__all__ = [
    "GRIP_OPS",
    "LOCALIZE_OPS",
    "Fact",
    "SkillConditions",
    "State",
    "describe",
    "evaluate",
    "join_all",
    "lanes_used",
    "operations",
    "output_sources",
    "roles_of",
    "skill_conditions",
    "skill_roles",
]


def operations(library: Library, activity: Activity | None, depth: int = 0) -> set[str]:
    """Every device operation ``activity`` runs, itself or through its callees."""
    if activity is None or depth > MAX_CALL_DEPTH:
        return set()
    ops: set[str] = set()
    for node in activity.nodes:
        if node.kind is NodeKind.ACTION and node.op:
            ops.add(node.op)
        elif node.kind is NodeKind.CALL:
            ops |= operations(library, library.callee(node), depth + 1)
    return ops


def lanes_used(library: Library, activity: Activity | None, depth: int = 0) -> set[str]:
    """The lanes a skill keeps busy: those of its timed actions (instant arithmetic excluded)."""
    if activity is None or depth > MAX_CALL_DEPTH:
        return set()
    lanes: set[str] = set()
    for node in activity.nodes:
        if node.kind is NodeKind.ACTION and node.lane and node.duration not in (0, 0.0):
            lanes.add(node.lane)
        elif node.kind is NodeKind.CALL:
            lanes |= lanes_used(library, library.callee(node), depth + 1)
    return lanes


def roles_of(ops: set[str]) -> tuple[str, ...]:
    """The roles (``actgen.wire.worldstate``) of a skill that runs these device operations."""
    roles = [LOCALIZE] if ops & LOCALIZE_OPS else []
    if ops & GRIP_OPS:
        roles.append(GRIP)
    elif ops & RELEASE_OPS:
        roles.append(RELEASE)
    return tuple(roles)


def skill_roles(library: Library, skill_type: str, cache: dict[str, set[str]] | None = None) -> tuple[str, ...]:
    """The roles of a skill type, from the operations its activity runs; ``cache`` keeps each
    type's operations across the skills of one recipe."""
    cache = {} if cache is None else cache
    if skill_type not in cache:
        cache[skill_type] = operations(library, library.activities.get(skill_type))
    return roles_of(cache[skill_type])


def skill_conditions(
    library: Library,
    skill_type: str,
    part: str,
    order: int,
    parameters: Mapping[str, Any],
    cache: dict[str, set[str]] | None = None,
) -> SkillConditions:
    """The conditions of one recipe skill (its type's activity, its part, its inputs)."""
    return conditions_of(skill_roles(library, skill_type, cache), part, order, parameters)
