"""The rules code generation, the generated controllers and the cell enforce, checked first.

``check(library, deployment)`` returns every violation as a diagnostic with the node's file,
line and id and a fix hint; ``validate`` reports them and ``generate`` refuses to start on them,
so a model either fails here, early and all at once, or generates. Each rule reads the operation
catalogue (``actgen.catalogue.operations``) and the cell's deployment facts (robot lane, I/O
names, limits); none re-declares what an operation takes.
"""

from __future__ import annotations

import math
import re
from collections.abc import Callable, Iterator, Mapping
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

from actgen.catalogue.feeds import Feeds
from actgen.catalogue.operations import OPERATIONS, Argument, Operation, Placement
from actgen.cell_defaults import DEFAULT_LIMITS, Limits
from actgen.errors import Diagnostic, Severity, SourceLocation
from actgen.library import Library
from actgen.model import expr as mexpr
from actgen.model.elements import PURE_OPS, Activity, EdgeKind, Node, NodeKind
from actgen.model.types import ValueType, is_pose_literal, parse_type, value_matches
from actgen.semantics.builtins import BUILTINS
from actgen.suggest import did_you_mean

if TYPE_CHECKING:  # a cell's limits; without a cell the plain defaults (no pydantic to validate one model)
    from actgen.cell import LimitsSpec

ROBOT_LANGUAGES = ("krl", "urscript", "rapid")
UNSUPPORTED = "unsupported:"
_IDENT_UNSAFE = re.compile(r"[^A-Za-z0-9_]")  # the XMI loader's placeholder ops (already reported there)
WIRE_TYPES = frozenset({ValueType.POSE, ValueType.POSE_LIST, ValueType.FLOAT, ValueType.INT, ValueType.BOOL})


@dataclass(frozen=True)
class Deployment:
    """What the rules need to know of the cell (defaults: ``generate`` without ``--cell``);
    ``actgen.codegen.generator.deployment`` builds it from a cell's generation config."""

    robot_lane: str = "robot"
    languages: tuple[str, ...] = ROBOT_LANGUAGES  # robot targets the program must exist in
    io_inputs: Mapping[str, int] = field(default_factory=lambda: {"vacuum_ok": 1})
    io_outputs: Mapping[str, int] = field(default_factory=lambda: {"vacuum": 1})
    limits: LimitsSpec | Limits = DEFAULT_LIMITS


def identifier(seed: str) -> str:
    """The identifier every generator derives from a model name: unsafe characters become ``_``,
    and a name not starting with a letter gets an ``x`` in front."""
    name = _IDENT_UNSAFE.sub("_", seed)
    return name if name and name[0].isalpha() else "x" + name


def lane_of(activity: Activity, node: Node) -> str | None:
    return node.lane or (activity.lanes[0].name if len(activity.lanes) == 1 else None)


def runs_on_robot(activity: Activity, robot_lane: str) -> bool:
    """Every node in the robot lane: the activity becomes one skill-selector case (inlined)."""
    return bool(activity.nodes) and {lane_of(activity, n) for n in activity.nodes} == {robot_lane}


def wire_problem(activity: Activity) -> str | None:
    """Why the activity's parameters and outputs cannot cross the robot protocol (None: they can)."""
    for item in (*activity.parameters, *activity.outputs):
        if parse_type(item.type) not in WIRE_TYPES:
            return f"{item.name!r} has type {item.type}, which the protocol cannot carry"
    if sum(parse_type(p.type) is ValueType.POSE_LIST for p in activity.parameters) > 1:
        return "at most one PoseList parameter can cross the wire"
    if any(parse_type(p.type) in (ValueType.POSE, ValueType.POSE_LIST) for p in activity.outputs):
        return "robot cases reply with numbers and flags only (no pose outputs)"
    return None


class _Context:
    """One library under one deployment: which activities are cases, what parameters feed."""

    def __init__(self, library: Library, deployment: Deployment):
        self.library, self.deployment = library, deployment
        lane = deployment.robot_lane
        self.robot = {name for name, a in library.activities.items() if runs_on_robot(a, lane)}
        self.cases = {name for name in self.robot if wire_problem(library.activities[name]) is None}
        self.inlined: set[str] = set()
        for name in sorted(self.cases):
            self.inlined |= library.call_closure(name)
        self.feeds = Feeds(library)


def _diag(
    code: str,
    message: str,
    node: Node | Activity,
    hint: str,
    severity: Severity = Severity.ERROR,
    loc: SourceLocation | None = None,
) -> Diagnostic:
    element = node.id if isinstance(node, Node) else node.name
    return Diagnostic(code, message, loc or node.loc, element, severity, hint=hint)


# --- where operations run ------------------------------------------------------------------------


def check_operations(ctx: _Context, activity: Activity) -> Iterator[Diagnostic]:
    lane_name = ctx.deployment.robot_lane
    for node in activity.nodes:
        if node.kind is not NodeKind.ACTION or not node.op or node.op in PURE_OPS:
            continue
        op, lane = OPERATIONS.get(node.op), lane_of(activity, node)
        if op is None and (node.op in BUILTINS or node.op.startswith(UNSUPPORTED)):
            if lane == lane_name:  # fUML library functions are computed on the PC only
                yield _diag(
                    "op-placement",
                    f"{node.op} is computed by the executor and the PC, not by a robot program",
                    node,
                    "put the node in a PC lane such as 'task_controller'",
                )
            continue  # on a PC lane: the executor computes it (placeholders are the loader's warning)
        if op is None:
            on_robot = lane == lane_name
            yield _diag(
                "unknown-op",
                f"unknown device operation {node.op!r}{did_you_mean(node.op, OPERATIONS)}",
                node,
                f"known operations: {', '.join(sorted(OPERATIONS))}"
                + ("" if on_robot else "; on a PC lane the cell's devices decide at run time"),
                Severity.ERROR if on_robot else Severity.WARNING,
            )
            continue
        if op.placement is Placement.ROBOT and lane != lane_name:
            yield _diag(
                "op-placement",
                f"{op.name} runs on the robot controller, but this node is in lane {lane!r}",
                node,
                f"put the node in lane {lane_name!r} (the lane the cell deploys to the robot controller)",
            )
        elif op.placement is Placement.PC and lane == lane_name:
            yield _diag(
                "op-placement",
                f"{op.name} runs on the PC (task controller, vision), not on the robot controller",
                node,
                "put the node in a PC lane such as 'vision' or 'task_controller'",
            )
        elif op.placement is Placement.ROBOT and activity.name not in ctx.robot:
            yield _diag(
                "robot-op-multilane",
                f"robot operation {op.name} in an activity that also uses other lanes",
                node,
                f"move the node into a primitive whose only lane is {lane_name!r} and call that primitive",
            )
        elif op.io_output is not None and op.io_output[0] not in ctx.deployment.io_outputs:
            known = ctx.deployment.io_outputs
            yield _diag(
                "io-name",
                f"{op.name} switches digital output {op.io_output[0]!r}, which the cell's io table lacks",
                node,
                f"add {op.io_output[0]!r} to the cell's io outputs (it has: {', '.join(sorted(known)) or 'none'})",
            )
        elif activity.name in ctx.inlined:
            missing = [t for t in ctx.deployment.languages if t not in op.targets]
            if missing:
                yield _diag(
                    "op-target",
                    f"{op.name} has no {', '.join(missing)} implementation",
                    node,
                    "use one of the robot operations: "
                    f"{', '.join(sorted(n for n, o in OPERATIONS.items() if o.targets >= set(missing)))}",
                )
        yield from _check_op_arguments(ctx, activity, node, op)


def _check_op_arguments(ctx: _Context, activity: Activity, node: Node, op: Operation) -> Iterator[Diagnostic]:
    declared = op.argument_map
    fed = {e.target_pin for e in activity.incoming(node.id) if e.kind is EdgeKind.OBJECT and e.target_pin}
    for name in [*node.args, *sorted(n for n in fed if n not in node.args)]:
        if name not in declared:
            yield _diag(
                "unknown-argument",
                f"{op.name} has no argument {name!r}{did_you_mean(name, declared)}",
                node,
                f"its arguments: {', '.join(declared) or 'none'}",
            )
    for arg in op.arguments:
        if not arg.has_default and arg.name not in node.args and arg.name not in fed:
            yield _diag(
                "missing-argument",
                f"{op.name} needs argument {arg.name!r} ({arg.type.value})",
                node,
                f"add args: {{{arg.name}: ...}} or an object flow into {node.id}.{arg.name}",
            )
    if op.placement is Placement.ROBOT:
        pins = {p.name for p in node.outputs}
        for out in op.outputs:
            if out.name not in pins:
                yield _diag(
                    "missing-pin",
                    f"{op.name} produces {out.name!r}, which this node does not declare",
                    node,
                    f"add outputs: [{{name: {out.name}, type: {out.type.value}}}] to the node",
                )


# --- calls across the robot protocol -------------------------------------------------------------


def check_calls(ctx: _Context, activity: Activity) -> Iterator[Diagnostic]:
    lane = ctx.deployment.robot_lane
    for node in activity.calls():
        callee = ctx.library.callee(node)
        if callee is None:
            continue
        if activity.name in ctx.robot and activity.name in ctx.inlined and callee.name not in ctx.robot:
            yield _diag(
                "case-calls-pc",
                f"{activity.name!r} runs on the robot but calls {callee.name!r}, which uses other lanes",
                node,
                f"a robot-lane activity may only call activities whose nodes are all in lane {lane!r}",
            )
        if activity.name not in ctx.robot and callee.name in ctx.robot and callee.name not in ctx.cases:
            reason = wire_problem(callee)
            users = sorted(
                n for n in ctx.cases if any(c.behavior == callee.name for c in ctx.library.activities[n].calls())
            )
            example = f" (as {users[0]!r} does)" if users else ""
            yield _diag(
                "not-deployable",
                f"{callee.name!r} runs only on the robot but cannot be a skill-selector case ({reason}), "
                f"so the task controller cannot call it from {activity.name!r}",
                node,
                f"call {callee.name!r} from a skill whose nodes are all in lane {lane!r}{example}, "
                "where it is inlined into that skill's case",
            )


def check_signals(ctx: _Context, activity: Activity) -> Iterator[Diagnostic]:
    if activity.name not in ctx.robot or activity.name not in ctx.inlined:
        return
    for node in activity.nodes:
        if node.kind in (NodeKind.SEND, NodeKind.ACCEPT):
            yield _diag(
                "case-signal",
                f"a {node.kind.value} node cannot run inside a robot skill-selector case",
                node,
                "signals synchronise lanes: put the send/accept in a PC lane of the calling skill",
            )
    for edge in activity.edges:
        if edge.guard and not edge.is_else:
            bad = _non_numeric_literal(edge.guard)
            if bad is not None:
                yield _diag(
                    "case-literal",
                    f"guard {edge.guard!r} compares with {bad}, which a robot program cannot hold",
                    activity,
                    "robot-side guards compare numbers and flags only",
                    loc=edge.loc,
                )


def _non_numeric_literal(guard: str) -> str | None:
    try:
        tree = mexpr.parse(guard)
    except mexpr.ExpressionError:
        return None
    stack = [tree]
    while stack:
        item = stack.pop()
        if isinstance(item, mexpr.Literal) and not isinstance(item.value, (bool, int, float)):
            return repr(item.value)
        stack.extend(getattr(item, name) for name in ("operand", "left", "right") if hasattr(item, name))
    return None


# --- values: literals and defaults against what they feed ----------------------------------------


def check_values(ctx: _Context, activity: Activity) -> Iterator[Diagnostic]:
    for node in activity.nodes:
        for name, value in node.args.items():
            if isinstance(value, str) and value.startswith("$"):
                continue
            targets = ctx.feeds.of_argument(node, name)
            for problem in _value_problems(ctx, value, targets):
                yield _diag(
                    "argument-value", f"argument {name!r} = {_short(value)}: {problem}", node, _value_hint(targets)
                )
    for param in activity.parameters:
        if not param.has_default or param.default is None:
            continue
        for problem in _value_problems(ctx, param.default, ctx.feeds.of(activity.name, param.name)):
            yield _diag(
                "default-value",
                f"default of parameter {param.name!r} = {_short(param.default)}: {problem}",
                activity,
                _value_hint(ctx.feeds.of(activity.name, param.name)),
                loc=param.loc,
            )


def _value_problems(ctx: _Context, value: Any, targets: frozenset[tuple[str, str]]) -> Iterator[str]:
    if not _finite(value):
        yield "not a finite number"
        return
    for op_name, arg_name in sorted(targets):
        arg = OPERATIONS[op_name].argument_map.get(arg_name) if op_name in OPERATIONS else None
        if arg is None:
            continue
        problem = _argument_problem(ctx, value, arg)
        if problem:
            yield f"{op_name}.{arg_name} {problem}"


def _argument_problem(ctx: _Context, value: Any, arg: Argument) -> str | None:
    if not value_matches(value, arg.type):
        return f"expects {arg.type.value}" + (f" ({arg.unit})" if arg.unit else "")
    limits = ctx.deployment.limits
    if arg.range is not None and isinstance(value, (int, float)):
        low, high = arg.range.bounds(limits)
        if not low <= value <= high:
            return (
                f"must lie in [{low:g}, {high:g}]{' ' + arg.unit if arg.unit else ''} (cell limit "
                f"{arg.range.high_limit}); the robot would refuse it"
            )
    if arg.motion_target:
        for pose in value if isinstance(value, list) else [value]:
            position = pose.get("position") if is_pose_literal(pose) else None
            if position and not all(
                lo <= v <= hi for lo, v, hi in zip(limits.workspace_min, position, limits.workspace_max)
            ):
                return (
                    f"position {list(position)} is outside the cell's workspace "
                    f"{list(limits.workspace_min)}..{list(limits.workspace_max)}"
                )
    if arg.choices is not None and value not in arg.choices:
        return f"must be one of {', '.join(map(repr, arg.choices))}{did_you_mean(str(value), map(str, arg.choices))}"
    if arg.max_items is not None and isinstance(value, list) and not 1 <= len(value) <= arg.max_items:
        return f"carries {len(value)} items; one command takes 1 to {arg.max_items}"
    if arg.io_input and isinstance(value, str) and value not in ctx.deployment.io_inputs:
        known = ctx.deployment.io_inputs
        return (
            f"names no digital input of the cell{did_you_mean(value, known)} (inputs: "
            f"{', '.join(sorted(known)) or 'none'})"
        )
    return None


def _value_hint(targets: frozenset[tuple[str, str]]) -> str:
    parts = []
    for op_name, arg_name in sorted(targets):
        arg = OPERATIONS[op_name].argument_map.get(arg_name) if op_name in OPERATIONS else None
        if arg is not None:
            parts.append(f"{op_name}.{arg_name}: {arg.type.value}" + (f" in {arg.unit}" if arg.unit else ""))
    return ("it feeds " + "; ".join(parts)) if parts else "give a finite number"


def _finite(value: Any) -> bool:
    if isinstance(value, float):
        return math.isfinite(value)
    if isinstance(value, (list, tuple)):
        return all(_finite(v) for v in value)
    if isinstance(value, dict):
        return all(_finite(v) for v in value.values())
    return True


def _short(value: Any) -> str:
    if is_pose_literal(value):
        return f"pose at {list(value['position'])}"
    return repr(value)[:60]


def check_names(ctx: _Context) -> Iterator[Diagnostic]:
    """Activities become Python functions ``act_<name>``: two names that differ only in
    punctuation would be one function."""
    seen: dict[str, str] = {}
    for name in sorted(ctx.library.activities):
        ident = identifier(f"act_{name}")
        if ident in seen:
            yield _diag(
                "identifier-clash",
                f"activities {seen[ident]!r} and {name!r} both become the Python function {ident}",
                ctx.library.activities[name],
                "rename one of them (names that differ only in punctuation collide)",
            ).replace(activity=name)
        seen.setdefault(ident, name)


Rule = Callable[[_Context, Activity], Iterator[Diagnostic]]
RULES: tuple[Rule, ...] = (check_operations, check_calls, check_signals, check_values)


def check(library: Library, deployment: Deployment | None = None) -> list[Diagnostic]:
    """Every rule on every activity; problems of a file that failed to load are the loader's."""
    ctx = _Context(library, deployment or Deployment())
    found: list[Diagnostic] = []
    for name in sorted(library.activities):
        activity = library.activities[name]
        for rule in RULES:
            found.extend(d if d.activity else d.replace(activity=name) for d in rule(ctx, activity))
    found.extend(check_names(ctx))
    return found
