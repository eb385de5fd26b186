"""The valid range of every number a robot command carries, decided in one place.

A selector case's parameters get their ranges from what they feed: a parameter that reaches
``move_lin``'s ``speed`` may only carry speeds the cell allows (the range the operation catalogue,
``actgen.catalogue.operations``, declares, bounded by the cell file's ``limits``); a parameter
feeding two operations gets both ranges' intersection; a number that feeds no ranged operation
keeps the wire's range. Every pose parameter must lie in the cell's workspace box. Literals and
defaults that the robot would refuse are errors here, at generation time, naming the model element;
a value the robot cannot check before the case starts (computed on the robot) is an error too, so
no motion instruction ever gets an unchecked number.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import replace
from typing import TYPE_CHECKING, Any

from actgen.catalogue.operations import argument_ranges, motion_targets
from actgen.codegen import ir
from actgen.codegen.backends.base import codegen_error
from actgen.wire.protocol import VALUE_LIMIT
from actgen.wire.skilltable import Box, Interval, Signature, SlotKind

if TYPE_CHECKING:  # annotations only: the plain defaults (actgen.cell_defaults) have the same fields
    from actgen.cell import LimitsSpec

WIRE = Interval(-VALUE_LIMIT, VALUE_LIMIT)


def _interval(key: tuple[str, str]) -> Callable[[LimitsSpec], Interval]:
    declared = argument_ranges()[key]
    return lambda limits: Interval(*declared.bounds(limits))


# (operation, argument) -> its valid range for a cell's limits, from the operation catalogue.
OP_RANGES: dict[tuple[str, str], Callable[[LimitsSpec], Interval]] = {key: _interval(key) for key in argument_ranges()}
# Pose arguments the robot moves to: literals there must lie in the workspace.
MOTION_TARGETS = motion_targets()


def workspace(limits: LimitsSpec) -> Box:
    box = Box(tuple(limits.workspace_min), tuple(limits.workspace_max))  # type: ignore[arg-type]
    if any(lo >= hi for lo, hi in zip(box.lo, box.hi)):
        raise codegen_error(
            f"cell limits: workspace_min {list(box.lo)} must lie below workspace_max {list(box.hi)} on every axis"
        )
    return box


def bound_signature(case: ir.Case, limits: LimitsSpec, defaults: Mapping[str, Any]) -> Signature:
    """``case.signature`` with a range on every number and the workspace on every pose.

    ``defaults`` maps parameter names to their model default (the PC sends it when the caller
    gives none), checked against the range the parameter ends up with."""
    box = workspace(limits)
    ranges: dict[str, Interval] = {}
    assigned = {s.target.name: s.value for s in ir.walk(case.body) if isinstance(s, ir.Assign)}
    for stmt in ir.walk(case.body):
        if not isinstance(stmt, ir.DeviceOp):
            continue
        for arg, expr in stmt.args.items():
            key = (stmt.op, arg)
            what = f"{case.signature.name}: {stmt.op}.{arg} at {stmt.path}"
            if key in OP_RANGES:
                _bound(stmt, what, _source(expr, assigned), OP_RANGES[key](limits), ranges)
            elif key in MOTION_TARGETS:
                _check_target(stmt, what, _source(expr, assigned), box)
    slots = []
    for slot in case.signature.params:
        if slot.kind in (SlotKind.FLOAT, SlotKind.INT):
            bounds = ranges.get(slot.name, WIRE)
            default = defaults.get(slot.name)
            if isinstance(default, (int, float)) and not isinstance(default, bool) and default not in bounds:
                raise codegen_error(
                    f"{case.signature.name}: default {slot.name} = {default:g} is outside {bounds}: the robot would "
                    "refuse it",
                    case.where,
                    slot.name,
                )
            slot = replace(slot, range=bounds)
        elif slot.kind in (SlotKind.POSE, SlotKind.POSE_LIST):
            slot = replace(slot, workspace=box)
        slots.append(slot)
    return replace(case.signature, params=tuple(slots))


def _source(expr: ir.Expr, assigned: Mapping[str, ir.Expr]) -> ir.Expr:
    """Follow ``value`` nodes (assignments on the robot) back to a parameter or literal."""
    for _ in range(len(assigned) + 1):
        if not (isinstance(expr, ir.Var) and expr.name in assigned):
            break
        expr = assigned[expr.name]
    return expr


def _bound(stmt: ir.DeviceOp, what: str, expr: ir.Expr, bounds: Interval, ranges: dict[str, Interval]) -> None:
    if bounds.empty:
        raise codegen_error(f"{what}: the cell's limits leave no valid value (range {bounds})", stmt.where, stmt.node)
    if isinstance(expr, ir.Param):
        narrowed = ranges.get(expr.name, bounds).intersect(bounds)
        if narrowed.empty:
            raise codegen_error(
                f"{what}: parameter {expr.name!r} feeds operations whose ranges do not overlap", stmt.where, stmt.node
            )
        ranges[expr.name] = narrowed
        return
    if isinstance(expr, ir.Lit):
        value = expr.value
        if isinstance(value, bool) or not isinstance(value, (int, float)) or value not in bounds:
            raise codegen_error(
                f"{what}: {str(value)[:40]} is outside {bounds}: the robot would refuse it", stmt.where, stmt.node
            )
        return
    raise codegen_error(
        f"{what} is computed on the robot and cannot be range-checked before the case moves; pass it as a parameter",
        stmt.where,
        stmt.node,
    )


def _check_target(stmt: ir.DeviceOp, what: str, expr: ir.Expr, box: Box) -> None:
    if not isinstance(expr, ir.Lit):
        return  # a parameter: its slot gets the workspace; a variable: a pose the case computed
    poses = expr.value if isinstance(expr.value, list) else [expr.value]
    for pose in poses:
        position = pose.get("position") if isinstance(pose, dict) else None
        if position is not None and len(position) == 3 and not box.contains(position):
            raise codegen_error(
                f"{what}: position {list(position)} is outside the cell's workspace", stmt.where, stmt.node
            )
