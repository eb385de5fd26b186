"""Lower a library into the structured IR: robot-lane selector cases and Python functions.

A robot-lane activity (every node in the robot lane) becomes one selector case with its callees
inlined, so every motion of the program sits inside a case. Every activity also becomes a
Python function of the task controller: robot cases are sent over the protocol, PC lanes run
their device operations through an injected device object, forks run as threads.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import replace
from typing import TYPE_CHECKING, Any

from actgen.catalogue.constraints import runs_on_robot, wire_problem
from actgen.cell_defaults import DEFAULT_LIMITS, Limits
from actgen.codegen import ir
from actgen.codegen.ranges import bound_signature
from actgen.codegen.structure import SBlock, SIf, SLoop, SPar, SStep, structure
from actgen.errors import Diagnostic, ModelError, Severity, SourceLocation
from actgen.library import Library
from actgen.model import expr as mexpr
from actgen.model.elements import PURE_OPS, VALUE_OP, Activity, EdgeKind, Layer, Node, NodeKind, is_boundary_ref
from actgen.model.types import ValueType, parse_type
from actgen.wire.skilltable import Signature, Slot, SlotKind, assign_ids, library_hash

if TYPE_CHECKING:  # a cell's limits (annotations only)
    from actgen.cell import LimitsSpec

SLOT_OF_TYPE: dict[ValueType, SlotKind] = {
    ValueType.POSE: SlotKind.POSE,
    ValueType.POSE_LIST: SlotKind.POSE_LIST,
    ValueType.FLOAT: SlotKind.FLOAT,
    ValueType.INT: SlotKind.INT,
    ValueType.BOOL: SlotKind.BOOL,
}
VAR_KIND: dict[SlotKind, str] = {
    SlotKind.POSE: "pose",
    SlotKind.FLOAT: "float",
    SlotKind.INT: "int",
    SlotKind.BOOL: "bool",
}


def _error(activity: Activity, node: Node | None, message: str) -> ModelError:
    loc = node.loc if node is not None else activity.loc
    return ModelError([Diagnostic("codegen", f"{activity.name}: {message}", loc, node.id if node else activity.name)])


def _where(node_or_activity: Any) -> SourceLocation:
    """The element's own location (file, line, XMI id), carried typed through the IR."""
    return node_or_activity.loc


is_robot_activity = runs_on_robot  # the catalogue's rule: every node in the robot lane


def _slot(param) -> Slot | None:
    kind = SLOT_OF_TYPE.get(parse_type(param.type) or ValueType.ANY)
    return Slot(param.name, kind) if kind is not None else None


def signature_slots(activity: Activity) -> tuple[tuple[Slot, ...], tuple[Slot, ...]] | str:
    """The wire layout of an activity, or the reason it cannot cross the wire (the catalogue's)."""
    problem = wire_problem(activity)
    if problem is not None:
        return problem
    params = [_slot(p) for p in activity.parameters]
    outputs = [_slot(p) for p in activity.outputs]
    paths = [s for s in params if s is not None and s.kind is SlotKind.POSE_LIST]
    fixed = tuple(s for s in params if s is not None and s.kind is not SlotKind.POSE_LIST)
    return fixed + tuple(paths), tuple(s for s in outputs if s is not None)


# --- expressions ---------------------------------------------------------------------------------


def lower_guard(text: str, resolve) -> ir.Expr:
    return _lower_expr(mexpr.parse(text), resolve)


def _lower_expr(node: mexpr.Expr, resolve) -> ir.Expr:
    if isinstance(node, mexpr.Literal):
        return ir.Lit(node.value)
    if isinstance(node, mexpr.Name):
        return resolve(node.name)
    if isinstance(node, mexpr.Unary):
        return ir.Unary(node.op, _lower_expr(node.operand, resolve))
    return ir.Binary(node.op, _lower_expr(node.left, resolve), _lower_expr(node.right, resolve))


def _negate(expr: ir.Expr) -> ir.Expr:
    return ir.Unary("not", expr)


class _Scope:
    """Name resolution inside one activity: its parameters and the outputs produced so far."""

    def __init__(self, activity: Activity, params: Mapping[str, ir.Expr], values: dict[tuple[str, str], ir.Expr]):
        self.activity, self.params, self.values = activity, params, values

    def resolve(self, name: str) -> ir.Expr:
        if "." in name:
            node, pin = name.split(".", 1)
            if (node, pin) in self.values:
                return self.values[(node, pin)]
            raise _error(
                self.activity,
                self.activity.node_map.get(node),
                f"guard reads {name!r} before that node has run on this path",
            )
        if name in self.params:
            return self.params[name]
        pins = [value for (_node, pin), value in self.values.items() if pin == name]
        if len(pins) == 1:
            return pins[0]
        raise _error(self.activity, None, f"guard name {name!r} is ambiguous or not produced yet; write node.pin")

    def source(self, edge) -> ir.Expr:
        if is_boundary_ref(edge.source):
            return self.params[edge.source[1:]]
        key = (edge.source, edge.source_pin or "")
        if key not in self.values:
            raise _error(
                self.activity,
                self.activity.node_map.get(edge.source),
                f"object flow {edge.describe()} reads a value not produced before it",
            )
        return self.values[key]

    def args(self, node: Node, callee_params: Mapping[str, Any]) -> dict[str, ir.Expr]:
        result: dict[str, ir.Expr] = {}
        for name, value in node.args.items():
            if isinstance(value, str) and value.startswith("$"):
                result[name] = self.params[value[1:]]
            else:
                param = callee_params.get(name)
                result[name] = ir.Lit(value, param.type if param is not None else "any")
        for edge in self.activity.incoming(node.id):
            if edge.kind is EdgeKind.OBJECT and edge.target_pin:
                result[edge.target_pin] = self.source(edge)
        return result

    def outputs(self) -> tuple[tuple[str, ir.Expr | None], ...]:
        found: dict[str, ir.Expr | None] = {p.name: None for p in self.activity.outputs}
        for edge in self.activity.edges:
            if edge.kind is EdgeKind.OBJECT and is_boundary_ref(edge.target) and edge.target[1:] in found:
                if is_boundary_ref(edge.source) or (edge.source, edge.source_pin or "") in self.values:
                    found[edge.target[1:]] = self.source(edge)
        return tuple(found.items())


def _if_chain(branches: list[tuple[Any, tuple[ir.Stmt, ...]]], resolve) -> tuple[ir.Stmt, ...]:
    """Decision branches as nested if/else; the else branch (guard ``else``) closes the chain."""
    if not branches:
        return ()
    edge, block = branches[0]
    if edge.is_else or edge.guard is None:
        return block
    return (ir.If(lower_guard(edge.guard, resolve), block, _if_chain(branches[1:], resolve)),)


# --- robot cases ---------------------------------------------------------------------------------


class _Structures(dict):
    """Each activity's structured body, computed once per lowering (callees are inlined often)."""

    def of(self, activity: Activity) -> SBlock:
        if activity.name not in self:
            self[activity.name] = structure(activity)
        return self[activity.name]


class _CaseBuilder:
    def __init__(self, library: Library, robot_lane: str, structures: _Structures):
        self.library, self.robot_lane, self.structures = library, robot_lane, structures
        self.variables: dict[str, ir.Var] = {}
        self.origins: dict[str, tuple[SourceLocation, str]] = {}  # variable -> (location, node id) it comes from
        self.top: Node | None = None  # the case activity's node being inlined (names start with its id)
        self.loops = 0

    def var(self, name: str, kind: str, node: Node | None = None) -> ir.Var:
        variable = ir.Var(name, kind)
        self.variables.setdefault(name, variable)
        origin = self.top or node
        if origin is not None:
            self.origins.setdefault(name, (_where(origin), origin.id))
        return variable

    def inline(self, activity: Activity, params: Mapping[str, ir.Expr], prefix: str, depth: int = 0):
        if depth > 50:
            raise _error(activity, None, "calls nest deeper than 50 levels")
        scope = _Scope(activity, params, {})
        body = self.block(activity, self.structures.of(activity), scope, prefix, depth)
        return body, scope.outputs()

    def block(self, activity: Activity, block: SBlock, scope: _Scope, prefix: str, depth: int) -> tuple[ir.Stmt, ...]:
        out: list[ir.Stmt] = []
        for item in block:
            if isinstance(item, SStep):
                out.extend(self.step(activity, activity.node(item.node), scope, prefix, depth))
            elif isinstance(item, SIf):
                branches = [(edge, self.block(activity, sub, scope, prefix, depth)) for edge, sub in item.branches]
                out.extend(_if_chain(branches, scope.resolve))
            elif isinstance(item, SLoop):
                self.loops += 1
                flag = self.var(f"{prefix}loop{self.loops}", "bool")
                body = self.block(activity, item.body, scope, prefix, depth)
                cond = self.loop_cond(item, scope)
                out.append(ir.Loop(flag, body, cond, self.block(activity, item.back, scope, prefix, depth)))
            elif isinstance(item, SPar):  # one robot lane: branches run one after the other
                for branch in item.branches:
                    out.extend(self.block(activity, branch, scope, prefix, depth))
        return tuple(out)

    @staticmethod
    def loop_cond(item: SLoop, scope: _Scope) -> ir.Expr:
        if item.back_edge.is_else:
            return _negate(lower_guard(item.exit_edge.guard or "true", scope.resolve))
        return lower_guard(item.back_edge.guard or "true", scope.resolve)

    def step(self, activity: Activity, node: Node, scope: _Scope, prefix: str, depth: int) -> list[ir.Stmt]:
        path = f"{prefix}{node.id}"
        if depth == 0:
            self.top = node
        if node.kind is NodeKind.CALL:
            callee = self.library.callee(node)
            if callee is None:
                raise _error(activity, node, f"call to unknown behaviour {node.behavior!r}")
            args = scope.args(node, callee.parameter_map)
            params = {p.name: args.get(p.name, ir.Lit(p.default, p.type)) for p in callee.parameters}
            body, outputs = self.inline(callee, params, f"{path}_", depth + 1)
            for name, value in outputs:
                scope.values[(node.id, name)] = value if value is not None else ir.Lit(None)
            return [ir.Comment(f"{node.id}: {callee.name}"), *body]
        if node.kind is NodeKind.ACTION:
            args = scope.args(node, {})
            if node.op == VALUE_OP:
                pins = [p.name for p in node.outputs] or ["result"]
                value = args.get("value", ir.Lit(None))
                stmts: list[ir.Stmt] = []
                for pin in pins:
                    target = self.var(f"{path}_{pin}", _kind_of(value), node)
                    scope.values[(node.id, pin)] = target
                    stmts.append(ir.Assign(target, value))
                return stmts
            if node.op in PURE_OPS or not node.op:
                return []
            outputs = {p.name: self.var(f"{path}_{p.name}", _pin_kind(p.type), node) for p in node.outputs}
            for pin, variable in outputs.items():
                scope.values[(node.id, pin)] = variable
            return [ir.DeviceOp(node.op, args, outputs, self.robot_lane, path, _where(node), node.id)]
        raise _error(
            activity,
            node,
            f"a {node.kind.value} node cannot run inside a robot skill-selector case (signals cross lanes)",
        )


def _pin_kind(type_name: str) -> str:
    kind = SLOT_OF_TYPE.get(parse_type(type_name) or ValueType.ANY)
    return VAR_KIND.get(kind, "any") if kind else "any"


def _kind_of(value: ir.Expr) -> str:
    if isinstance(value, ir.Lit):
        if isinstance(value.value, bool):
            return "bool"
        if isinstance(value.value, (int, float)):
            return "float"
    return "any"


# --- Python functions ----------------------------------------------------------------------------


def _roles(library: Library, activity: Activity) -> tuple[str, ...]:
    """A skill's roles for the world state the controller tracks (one derivation, the validator's)."""
    if activity.layer is not Layer.SKILL:
        return ()
    from actgen.recipe.conditions import skill_roles  # same floor; only generation pays the recipe import

    return skill_roles(library, activity.name)


class _PyBuilder:
    def __init__(self, library: Library, robot_lane: str, case_ids: Mapping[str, int], structures: _Structures):
        self.library, self.robot_lane, self.case_ids, self.structures = library, robot_lane, case_ids, structures

    def function(self, activity: Activity) -> ir.PyFunction:
        params = tuple((p.name, p.default, p.has_default) for p in activity.parameters)
        case_id = self.case_ids.get(activity.name)
        roles = _roles(self.library, activity)
        if is_robot_activity(activity, self.robot_lane):
            return ir.PyFunction(
                activity.name,
                activity.layer.value,
                activity.doc,
                params,
                (),
                (),
                case_id,
                _where(activity),
                True,
                roles,
            )
        scope = _Scope(activity, {p.name: ir.Param(p.name) for p in activity.parameters}, {})
        body = self.block(activity, self.structures.of(activity), scope)
        return ir.PyFunction(
            activity.name,
            activity.layer.value,
            activity.doc,
            params,
            body,
            scope.outputs(),
            None,
            _where(activity),
            roles=roles,
        )

    def block(self, activity: Activity, block: SBlock, scope: _Scope) -> tuple[ir.Stmt, ...]:
        out: list[ir.Stmt] = []
        for item in block:
            if isinstance(item, SStep):
                out.extend(self.step(activity, activity.node(item.node), scope))
            elif isinstance(item, SIf):
                branches = [(edge, self.block(activity, sub, scope)) for edge, sub in item.branches]
                out.extend(_if_chain(branches, scope.resolve))
            elif isinstance(item, SLoop):
                flag = ir.Var(f"loop_{len(out)}", "bool")
                body = self.block(activity, item.body, scope)
                cond = _CaseBuilder.loop_cond(item, scope)
                out.append(ir.Loop(flag, body, cond, self.block(activity, item.back, scope)))
            elif isinstance(item, SPar):
                out.append(ir.Parallel(tuple(self.block(activity, b, scope) for b in item.branches)))
        return tuple(out)

    def step(self, activity: Activity, node: Node, scope: _Scope) -> list[ir.Stmt]:
        lane = node.lane or (activity.lanes[0].name if activity.lanes else "")
        if node.kind is NodeKind.CALL:
            callee = self.library.callee(node)
            if callee is None:
                raise _error(activity, node, f"call to unknown behaviour {node.behavior!r}")
            args = scope.args(node, callee.parameter_map)
            for out in callee.outputs:
                scope.values[(node.id, out.name)] = ir.Var(node.id, _pin_kind(out.type), out.name)
            return [ir.Call(callee.name, node.id, args, lane, callee.name in self.case_ids)]
        if node.kind in (NodeKind.SEND, NodeKind.ACCEPT):
            return [ir.Signal(node.kind.value, node.signal or node.id, f"{activity.name}/{node.id}")]
        args = scope.args(node, {})
        pins = [p.name for p in node.outputs]
        if node.op == VALUE_OP:
            for pin in pins or ["result"]:
                scope.values[(node.id, pin)] = ir.Var(node.id, "any", pin)
            return [
                ir.Assign(ir.Var(node.id, "any", pin), args.get("value", ir.Lit(None))) for pin in pins or ["result"]
            ]
        if node.op in PURE_OPS or not node.op:
            return []
        if lane == self.robot_lane:
            raise _error(
                activity,
                node,
                f"robot-lane device operation {node.op!r} in a multi-lane activity: move it into a robot-lane "
                "primitive",
            )
        outputs = {p.name: ir.Var(node.id, _pin_kind(p.type), p.name) for p in node.outputs}
        scope.values.update({(node.id, pin): var for pin, var in outputs.items()})
        return [ir.DeviceOp(node.op, args, outputs, lane, f"{activity.name}/{node.id}", _where(node), node.id)]


# --- the whole library ---------------------------------------------------------------------------


NOTE_NAMES = 5  # callers a note names; a primitive of a big library has hundreds


def _first_few(names: list[str], shown: int = NOTE_NAMES) -> str:
    """``a, b, c, d, e and 395 more``: a note stays one line however many cases inline the primitive."""
    if len(names) <= shown:
        return ", ".join(names)
    return f"{', '.join(names[:shown])} and {len(names) - shown} more"


def _no_case_diagnostics(
    library: Library, no_case: list[tuple[Activity, str]], cases: Mapping[str, object]
) -> list[Diagnostic]:
    """An activity without a selector case of its own is only news when no robot case inlines it:
    then the PC cannot start it on the robot (a warning); otherwise it is a note."""
    result = []
    for activity, layout in no_case:
        callers = sorted(
            n
            for n in cases
            if any(
                node.kind is NodeKind.CALL and node.behavior == activity.name for node in library.activities[n].nodes
            )
        )
        if callers:
            message = (
                f"{activity.name}: no selector case of its own ({layout}); inlined into the robot cases that call it: "
                f"{_first_few(callers)}"
            )
            result.append(Diagnostic("codegen-inlined", message, activity.loc, activity.name, Severity.NOTE))
        else:
            result.append(
                Diagnostic(
                    "codegen-no-case",
                    f"{activity.name}: no selector case: {layout}",
                    activity.loc,
                    activity.name,
                    Severity.WARNING,
                )
            )
    return result


def lower(
    library: Library,
    robot_lane: str = "robot",
    previous: Mapping[str, int] | None = None,
    limits: LimitsSpec | Limits | None = None,
    deployment: Mapping | None = None,
) -> ir.Program:
    """The IR of every activity of ``library``; ``previous`` keeps the ids of a checked-in table;
    ``limits`` (the cell's, else the defaults) bound every number and pose a case accepts;
    ``deployment`` (the cell facts of ``generator.deployment_facts``) enters the library hash."""
    library.raise_for_errors()
    program = ir.Program()
    layouts: dict[str, tuple[tuple[Slot, ...], tuple[Slot, ...]]] = {}
    no_case: list[tuple[Activity, str]] = []
    for name in sorted(library.activities):
        activity = library.activities[name]
        if not is_robot_activity(activity, robot_lane):
            continue
        layout = signature_slots(activity)
        if isinstance(layout, str):
            no_case.append((activity, layout))
            continue
        layouts[name] = layout
    program.warnings.extend(_no_case_diagnostics(library, no_case, layouts))
    ids = assign_ids(layouts, previous)
    program.retired = {n: i for n, i in (previous or {}).items() if n not in ids}
    for name, (params, outputs) in layouts.items():
        program.signatures.append(Signature(ids[name], name, params, outputs))
    program.signatures.sort(key=lambda s: s.id)
    structures = _Structures()
    for index, signature in enumerate(program.signatures):
        activity = library.activities[signature.name]
        builder = _CaseBuilder(library, robot_lane, structures)
        params: dict[str, ir.Expr] = {s.name: ir.Param(s.name, s.kind) for s in signature.params}
        body, outputs = builder.inline(activity, params, "")
        case = ir.Case(
            signature,
            activity.doc,
            body,
            outputs,
            tuple(builder.variables.values()),
            _where(activity),
            tuple(sorted(builder.origins.items())),
        )
        defaults = {p.name: p.default for p in activity.parameters if p.has_default}
        case = replace(case, signature=bound_signature(case, limits or DEFAULT_LIMITS, defaults))
        program.signatures[index] = case.signature
        program.cases.append(case)
    program.library_hash = library_hash(program.signatures, deployment)
    case_ids = {s.name: s.id for s in program.signatures}
    py = _PyBuilder(library, robot_lane, case_ids, structures)
    program.functions = [py.function(library.activities[n]) for n in sorted(library.activities)]
    return program
