"""The part of the three robot backends that is the same: case views, values, checks.

A backend gets its language's ``LanguageDescription`` (identifier rules, array base, pose encoding,
I/O range, grammar and case shape); a subclass adds the pose spellings and its file list.
Templates receive one ``CaseView`` per selector case and call the filters defined here
(``num``, ``cond``, ``pose``, ``io_out``, ``io_in``, ``ident``, ``comment``).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from actgen.catalogue.operations import OPERATIONS
from actgen.codegen import ir
from actgen.codegen.backends.base import (
    TEMPLATE_ROOT,
    CodegenError,
    ExprRenderer,
    GenerateConfig,
    Names,
    Spelling,
    codegen_error,
    environment,
    located,
    number,
    sanitize_comment,
    tidy,
)
from actgen.linktoken import token_groups
from actgen.wire import protocol
from actgen.wire.language import LanguageDescription
from actgen.wire.skilltable import SlotKind

# Names the templates use themselves; a program name from the cell may not take one of them.
TEMPLATE_NAMES = frozenset(
    """rx_v tx_v fld rx_t rx_seq rx_cmd rx_n rd st tgt ptp_tgt spd sock serving conn_ok timed_out frame last_seq
    i_path t_wait eki_ret tActgen ldPart LinkLost LinkCheck link_watch link_watcher link_lost in_case probe r_path
    LIB_HASH PC_HOST PC_PORT ConnectPc FramesOk frames_ok ReadCommand SplitFrame Dispatch ParPose PoseOk
    PathOk BoolOk IntOk NumOk CountOk ClearTx SendFrame SendHeader SendData SendReply par_pose pose_ok path_ok
    bool_ok int_ok num_ok count_ok send_frame send_header send_reply clear_tx read_command dispatch""".split()
)


PATH_BLEND_MM = 5  # follow_path: approximation distance at every pose but the last (RAPID zone z5)


@dataclass
class CaseView:
    case: ir.Case
    id: int
    name: str
    doc: str
    fixed: int  # numbers of the fixed parameters
    has_path: bool
    offsets: dict[str, int]  # parameter -> index of its first number (array base applied)
    checks: list[tuple[str, int]]  # (slot kind, index) of the values the robot checks first
    ranges: list[tuple[int, str, str]]  # (index, low, high) of every number with a range
    body: tuple[ir.Stmt, ...]
    outputs: list[tuple[str, ir.Expr | None]]  # (slot kind, value)
    variables: list[tuple[str, str]]  # (identifier, kind)
    idents: dict[str, str]


class RobotBackend:
    files: tuple[tuple[str, str, bool], ...]  # (template, output name with {program}, parse-check it)
    selector_file: str  # the template whose output holds the selector (its structure is checked)

    @staticmethod
    def prepare() -> None:
        """Import what a render needs beyond the backend's own modules: the conversions of pose
        literals (``geometry.pose``: numpy), before the targets' workers fork, so they inherit it."""
        import actgen.geometry.pose  # noqa: F401

    def __init__(self, program: ir.Program, config: GenerateConfig, language: LanguageDescription):
        self.program, self.config, self.description = program, config, language
        self.language = language.name
        self.base = language.array_base  # first index of an array (1 in KRL and RAPID, 0 in URScript)
        self.dialect = Spelling.of(language, TEMPLATE_NAMES)
        self.names = Names(self.dialect)
        self.pose_size = language.pose_size
        self.program_name = self.names.ident(config.program, "program name (cell deployment)", config.cell)
        self.current: CaseView | None = None  # the case a filter last rendered for (error locations)
        self.views = [self.view(case) for case in program.cases]
        self.env = environment(language.templates or TEMPLATE_ROOT / language.name, self.filters())

    # --- views ------------------------------------------------------------------------------

    def view(self, case: ir.Case) -> CaseView:
        offsets: dict[str, int] = {}
        checks: list[tuple[str, int]] = []
        ranges: list[tuple[int, str, str]] = []
        index = self.base
        for slot in case.signature.params:
            offsets[slot.name] = index
            if slot.kind is SlotKind.POSE_LIST:
                continue
            if slot.kind in (SlotKind.POSE, SlotKind.BOOL, SlotKind.INT):
                checks.append((slot.kind.value, index))
            if slot.range is not None:
                ranges.append((index, number(slot.range.lo), number(slot.range.hi)))
            index += slot.size(self.description.wire_encoding)
        signature = case.signature
        origins = dict(case.origins)
        idents = {
            v.name: self._variable(signature.id, v.name, origins.get(v.name, (case.where, signature.name)))
            for v in case.variables
        }
        kinds = {s.name: s.kind.value for s in signature.outputs}
        return CaseView(
            case,
            signature.id,
            sanitize_comment(signature.name),
            sanitize_comment(case.doc),
            signature.fixed_size(self.description.wire_encoding),
            signature.path_slot is not None,
            offsets,
            checks,
            ranges,
            case.body,
            [(kinds[name], value) for name, value in case.outputs],
            [(idents[v.name], v.kind) for v in case.variables],
            idents,
        )

    def _variable(self, case_id: int, name: str, origin: tuple[str, str]) -> str:
        """A case variable's identifier; a problem names the model node the variable comes from."""
        where, node = origin
        try:
            return self.names.ident(f"v{case_id}_{name}", f"{node} ({name})", where)
        except CodegenError as exc:
            raise CodegenError([d.replace(element=node) for d in exc.diagnostics]) from None

    # --- filters ----------------------------------------------------------------------------

    def filters(self) -> dict[str, Callable]:
        return {
            "num": self.scalar,
            "cond": self.condition,
            "pose": self.pose,
            "io_out": self.io_out,
            "io_in": self.io_in,
            "comment": sanitize_comment,
            "number": number,
            "var": lambda var, view: self._at(view).idents[var.name],
        }

    def leaf(self, view: CaseView) -> Callable[[ir.Expr], str]:
        def render(expr: ir.Expr) -> str:
            if isinstance(expr, ir.Param):
                return self.param(expr, view)
            if isinstance(expr, ir.Var):
                return view.idents[expr.name]
            raise codegen_error(f"cannot use {expr!r} as a value in {self.dialect.name}")

        return render

    def param(self, expr: ir.Param, view: CaseView) -> str:
        index = view.offsets[expr.name]
        if expr.kind is SlotKind.BOOL:
            return f"({self.value_ref(index)} > 0.5)"
        if expr.kind in (SlotKind.FLOAT, SlotKind.INT):
            return self.value_ref(index)
        raise codegen_error(f"parameter {expr.name!r} ({expr.kind}) cannot be used as a number in {self.dialect.name}")

    def _at(self, view: CaseView) -> CaseView:
        self.current = view
        return view

    def scalar(self, expr: ir.Expr, view: CaseView) -> str:
        self._at(view)
        return ExprRenderer(self.dialect, self.leaf(view), view.case.where, view.case.signature.name)(expr)

    condition = scalar

    def pose(self, expr: ir.Expr, view: CaseView) -> str:
        self._at(view)
        if isinstance(expr, ir.Param) and expr.kind is SlotKind.POSE:
            return self.pose_ref(str(view.offsets[expr.name]))
        if isinstance(expr, ir.Lit):
            return self.pose_literal(expr.value)
        if isinstance(expr, ir.Var) and expr.kind == "pose":
            return view.idents[expr.name]
        raise codegen_error(f"{expr!r} is not a pose for {self.dialect.name}")

    def io_out(self, name: str) -> int:
        return self._io(self.config.io_outputs, name, "output")

    def io_in(self, expr: ir.Expr) -> int:
        if not isinstance(expr, ir.Lit) or not isinstance(expr.value, str):
            raise codegen_error("wait_input needs its input named by a literal (an I/O name of the cell)")
        return self._io(self.config.io_inputs, expr.value, "input")

    def _io(self, table: dict[str, int], name: str, what: str) -> int:
        if name not in table:
            known = ", ".join(sorted(table)) or "none"
            raise codegen_error(f"digital {what} {name!r} is not in the cell's io table; known: {known}")
        number = int(table[name])
        low, high = self.description.io_range
        if not low <= number <= high:  # never emit $OUT[-1] or set_standard_digital_out(99999)
            raise codegen_error(
                f"digital {what} {name!r} = {number}: {self.dialect.name} has {what}s {low}..{high} only",
                f"cell {self.config.cell or '(default)'}",
                f"io.{what}s.{name}",
            )
        return number

    # --- language hooks ---------------------------------------------------------------------

    def value_ref(self, index: int) -> str:
        raise NotImplementedError

    def pose_ref(self, index: str) -> str:
        raise NotImplementedError

    def pose_literal(self, value: Any) -> str:
        raise NotImplementedError

    # --- rendering --------------------------------------------------------------------------

    def check_ops(self) -> None:
        ops = self.env.get_template("ops.j2").module
        for view in self.views:
            for stmt in ir.walk(view.body):
                if isinstance(stmt, ir.DeviceOp) and not hasattr(ops, f"op_{stmt.op}"):
                    known = ", ".join(sorted(n for n, op in OPERATIONS.items() if self.language in op.targets))
                    raise codegen_error(
                        f"device operation {stmt.op!r} has no {self.dialect.name} template; known: {known}",
                        stmt.where,
                        stmt.path,
                    )

    def _where(self) -> tuple[str, str | None]:
        view = self.current or (self.views[0] if self.views else None)
        return (view.case.where, view.case.signature.name) if view is not None else (self.config.cell, None)

    def context(self) -> dict[str, Any]:
        return {
            "program": self.program_name,
            "config": self.config,
            "cases": self.views,
            "library_hash": self.program.library_hash,
            "hello_token": token_groups(self.config.token),  # the HELLO's pre-shared token (docs/security.md)
            "version": protocol.PROTOCOL_VERSION,
            "p": protocol,
            "pose_size": self.pose_size,
            "max_values": protocol.MAX_VALUES,
            "base": self.base,
            "workspace": self.workspace(),
            "tool": self.tool_literal(),
            "load": self.load_literals(),
            "blend_mm": PATH_BLEND_MM,
            "max_joint_speed": self.config.max_joint_speed,
        }

    def loads(self) -> tuple[tuple[float, float], tuple[float, float]]:
        """(mass kg, centre of mass along the flange z axis, m) with the tool alone and with the
        tool holding the cell's heaviest movable part (its centre half its height below the TCP)."""
        config = self.config
        tcp_z = float(config.tcp.position[2])
        tool = (config.tool_mass, tcp_z / 2)
        total = config.tool_mass + config.part_mass
        if total <= 0:
            return tool, tool
        cog = (config.tool_mass * tcp_z / 2 + config.part_mass * (tcp_z + config.part_height / 2)) / total
        return tool, (total, cog)

    def load_literals(self) -> dict[str, str]:
        """The language's spellings of the two loads (``tool``, ``held``); see ``loads``."""
        (tool_m, tool_z), (held_m, held_z) = self.loads()
        return {
            "tool_mass": number(tool_m, 4),
            "tool_cog": number(tool_z, 4),
            "held_mass": number(held_m, 4),
            "held_cog": number(held_z, 4),
        }

    def tool_literal(self) -> str:
        """The cell's TCP in the flange frame, as the language's tool data (the PC sends TCP poses)."""
        tcp = self.config.tcp
        return self.pose_literal({"position": list(tcp.position), "quaternion": list(tcp.quaternion)})

    def workspace(self) -> dict[str, list[str]] | None:
        """The pose slots' workspace box in this language's position units, for ``PoseOk``."""
        boxes = {s.workspace for c in self.program.cases for s in c.signature.params if s.workspace is not None}
        if len(boxes) > 1:
            raise codegen_error("pose parameters with different workspaces in one program")
        if not boxes:
            return None
        box, scale = boxes.pop(), self.description.encoding.position_scale
        return {"lo": [number(v * scale) for v in box.lo], "hi": [number(v * scale) for v in box.hi]}

    def render(self, check: bool = True) -> dict[str, str]:
        """Render every file, then (``check``) parse it and check the selector's structure."""
        self.check_ops()
        context = self.context()
        files = {}
        for template, name, parsed in self.files:
            try:
                text = tidy(self.env.get_template(template).render(context))
            except CodegenError as exc:
                raise located(exc, *self._where()) from None
            filename = name.format(program=self.program_name)
            if check and parsed:
                from actgen.codegen import parsecheck  # the grammar and interpreter core only when checking

                units = parsecheck.parse(self.description, text, filename)
                if template == self.selector_file:
                    parsecheck.check_selector(
                        self.description, units, [s.id for s in self.program.signatures], filename
                    )
            files[filename] = text
        return files
