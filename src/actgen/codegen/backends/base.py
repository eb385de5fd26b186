"""What every backend shares: identifier tables, comment and literal sanitising, jinja2 setup.

A backend renders with a ``Spelling`` (identifier rules, comment syntax, operators, literal
spellings: for a robot language derived from its ``LanguageDescription``) and its own jinja2
environment over a template folder; subclasses only add the language's own filters and context. Formatting and
escaping happen here, in Python, so templates stay declarative and run with StrictUndefined.
"""

from __future__ import annotations

import math
import re
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import jinja2

from actgen.catalogue.constraints import identifier
from actgen.cell_defaults import DEFAULT_LIMITS, IDENTITY_POSE, Limits, Pose
from actgen.codegen import ir
from actgen.codegen.templatecache import COMPILED
from actgen.errors import Diagnostic, ModelError, Severity, SourceLocation
from actgen.wire.language import LanguageDescription

if TYPE_CHECKING:  # a cell's values; without a cell the plain defaults (no pydantic for generate or validate)
    from actgen.cell import LimitsSpec, PoseSpec
    from actgen.geometry.armspec import ArmSpec

TEMPLATE_ROOT = Path(__file__).resolve().parent.parent.parent / "templates"
_COMMENT_SAFE = re.compile(r"[^A-Za-z0-9 .,:()/+\-=_%*'?]")
COMMENT_WIDTH = 90


class CodegenError(ModelError):
    """A model that cannot become legal code in a target (bad name, unsupported construct)."""


def codegen_error(message: str, where: SourceLocation | str = "", element: str | None = None) -> CodegenError:
    """A code-generation problem at ``where``: the IR's typed location, or a plain file name (the cell)."""
    loc = where if isinstance(where, SourceLocation) else SourceLocation(where)
    return CodegenError([Diagnostic("codegen", message, loc, element)])


def located(exc: CodegenError, where: SourceLocation | str, element: str | None) -> CodegenError:
    """``exc`` with the unit being rendered (a case, a function) as the place of every problem
    that had none: a filter deep in a template knows the value, the renderer knows the element."""
    if all(d.location.file for d in exc.diagnostics):
        return exc
    loc = codegen_error("", where).diagnostics[0].location
    return CodegenError(
        [d if d.location.file else d.replace(location=loc, element=d.element or element) for d in exc.diagnostics]
    )


@dataclass(frozen=True)
class Spelling:
    """How one target spells identifiers, comments, operators and booleans."""

    name: str  # as messages spell the language
    max_ident: int
    case_insensitive: bool
    reserved: frozenset[str]  # reserved words and predefined names no generated identifier may take
    comment: str
    operators: Mapping[str, str]
    true: str
    false: str

    @classmethod
    def of(cls, language: LanguageDescription, also_reserved: frozenset[str] = frozenset()) -> Spelling:
        """A robot language's spelling, from its description (plus names the templates use)."""
        words = language.words()
        return cls(
            language.title,
            language.max_ident,
            language.case_insensitive,
            words.reserved | words.predefined | also_reserved,
            language.comment,
            language.operators,
            language.true,
            language.false,
        )


@dataclass
class GenerateConfig:
    """Deployment facts the generated code needs (from the cell file, else defaults)."""

    cell: str = "default"
    program: str = "actgen_selector"
    host: str = "127.0.0.1"
    port: int = 54600
    robot_lane: str = "robot"
    robot_language: str = "krl"
    io_outputs: dict[str, int] = field(default_factory=lambda: {"vacuum": 1})
    io_inputs: dict[str, int] = field(default_factory=lambda: {"vacuum_ok": 1})
    limits: LimitsSpec | Limits = DEFAULT_LIMITS
    tcp: PoseSpec | Pose = IDENTITY_POSE  # the mounted tool's centre point in the flange frame (cell ``tool.tcp``)
    token: str | None = None  # the robot link's pre-shared token (cell deployment or ACTGEN_ROBOT_TOKEN)
    tool_mass: float = 0.0  # kg (cell ``tool.mass``)
    part_mass: float = 0.0  # kg: the heaviest movable part of the cell, the payload after a pick
    part_height: float = 0.0  # m: that part's height (its centre of mass hangs half of it below the TCP)
    robot_model: str = "kuka_iiwa/model.urdf"  # cell ``robot.urdf``
    robot_flange: str = "lbr_iiwa_link_7"  # cell ``robot.flange_link``
    home_joints: tuple[float, ...] = ()  # cell ``robot.home_joints``: the work posture whose configuration PTP keeps
    max_joint_speed: float = 1.5  # rad/s at move_ptp speed 1.0 (cell ``robot.max_joint_speed``)
    pc_address: str | None = None  # the PC as the robot reaches it (deployment pc_address; default host)
    eki_flags: tuple[int, int, int] = (1, 2, 3)  # KRL: header, data, alive
    timers: tuple[int, int] = (1, 2)  # KRL: frame, wait
    interrupt: int = 20  # KRL: link-loss interrupt number
    tool_number: int | None = None  # KRL: TOOL_DATA[n] holds the cell's TCP (deployment tool_number)
    base_number: int | None = None  # KRL: BASE_DATA[n] is the frame of the PC's targets (deployment base_number)
    tool_name: str | None = None  # RAPID: the controller's tooldata holding the cell's TCP (deployment tool_name)
    wobj_name: str | None = None  # RAPID: the controller's wobjdata of the PC's targets
    from_cell: bool = False  # False: defaults only, no robot program may be generated by the CLI
    warnings: list[Diagnostic] = field(default_factory=list)

    @property
    def arm(self) -> ArmSpec | None:
        """The cell's arm as the PC side needs it to choose each target's configuration."""
        if not self.from_cell:
            return None
        from actgen.geometry.armspec import ArmSpec  # plain data: the kinematics only where a target is solved

        return ArmSpec.of(self.robot_model, self.robot_flange, self.home_joints, self.tcp.position, self.tcp.quaternion)

    @property
    def robot_host(self) -> str:
        """The address written into the robot program (where the robot connects)."""
        return self.pc_address or self.host


def sanitize_comment(text: Any) -> str:
    """One line of comment text: whitelisted characters only, so no text can end the comment."""
    flat = _COMMENT_SAFE.sub(" ", str(text))
    flat = " ".join(flat.split())
    return flat[:COMMENT_WIDTH].rstrip()


class Names:
    """The identifiers of one generated file: legal, within the length limit, not reserved, and
    unique (case-insensitively where the language is). Problems are errors naming the element."""

    def __init__(self, dialect: Spelling):
        self.dialect = dialect
        fold = str.lower if dialect.case_insensitive else str
        self.reserved = frozenset(fold(r) for r in dialect.reserved)
        self.by_key: dict[str, tuple[str, str]] = {}
        self.by_seed: dict[str, str] = {}

    def ident(self, seed: str, element: str = "", where: SourceLocation | str = "") -> str:
        if seed in self.by_seed:
            return self.by_seed[seed]
        element = repr(element or seed)[1:-1][:120]
        name = identifier(seed)  # the catalogue's derivation, which validate checks too
        d = self.dialect
        if len(name) > d.max_ident:
            raise codegen_error(
                f"identifier {name!r} (from {element!r}) is longer than {d.name}'s limit of {d.max_ident} characters; "
                "use a shorter name",
                where,
                element,
            )
        key = name.lower() if d.case_insensitive else name
        if key in self.reserved:
            raise codegen_error(
                f"identifier {name!r} (from {element!r}) is a reserved word or predefined name in {d.name}",
                where,
                element,
            )
        if key in self.by_key:
            other, other_where = self.by_key[key]
            how = "case-insensitively " if d.case_insensitive else ""
            raise codegen_error(
                f"identifier {name!r} (from {element!r}) collides {how}with the one from {other!r} at {other_where} in "
                f"{d.name}",
                where,
                element,
            )
        self.by_key[key] = (element, str(where) or "?")
        self.by_seed[seed] = name
        return name


def finite(value: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise codegen_error(f"literal {value!r} is not a finite number")
    return float(value)


def number(value: Any, digits: int = 6) -> str:
    text = f"{finite(value):.{digits}f}".rstrip("0").rstrip(".")
    text = "0" if text in ("-0", "") else text
    return text if "." in text else text + ".0"


class ExprRenderer:
    """Renders IR expressions for one dialect; ``leaf`` spells parameters and variables.
    ``where``/``element`` (the case or function being rendered) locate its errors."""

    def __init__(self, dialect: Spelling, leaf: Callable[[ir.Expr], str], where: str = "", element: str | None = None):
        self.dialect, self.leaf, self.where, self.element = dialect, leaf, where, element

    def __call__(self, expr: ir.Expr) -> str:
        if isinstance(expr, ir.Lit):
            value = expr.value
            if isinstance(value, bool):
                return self.dialect.true if value else self.dialect.false
            if isinstance(value, (int, float)):
                return number(value)
            raise codegen_error(
                f"literal {str(value)[:60]!r} cannot appear in a {self.dialect.name} expression",
                self.where,
                self.element,
            )
        if isinstance(expr, ir.Unary):
            inner = self(expr.operand)
            return f"({self.op('not')} {inner})" if expr.op == "not" else f"(-{inner})"
        if isinstance(expr, ir.Binary):
            return f"({self(expr.left)} {self.op(expr.op)} {self(expr.right)})"
        return self.leaf(expr)

    def op(self, op: str) -> str:
        try:
            return self.dialect.operators[op]
        except KeyError:
            raise codegen_error(
                f"operator {op!r} has no {self.dialect.name} equivalent", self.where, self.element
            ) from None


def environment(folder: Path, filters: Mapping[str, Callable]) -> jinja2.Environment:
    """A new environment for one backend instance: its templates, its filters, nothing shared,
    so two backends (two cells, two threads) never see each other's filters."""
    env = jinja2.Environment(
        loader=jinja2.FileSystemLoader(str(folder)),
        undefined=jinja2.StrictUndefined,
        autoescape=False,
        keep_trailing_newline=True,
        trim_blocks=True,
        lstrip_blocks=True,
        bytecode_cache=COMPILED,  # compiled once per template source: in memory and in the user cache
    )
    env.tests.update(
        {
            "op": lambda s: isinstance(s, ir.DeviceOp),
            "ifstmt": lambda s: isinstance(s, ir.If),
            "loop": lambda s: isinstance(s, ir.Loop),
            "assign": lambda s: isinstance(s, ir.Assign),
            "comment": lambda s: isinstance(s, ir.Comment),
            "call": lambda s: isinstance(s, ir.Call),
            "parallel": lambda s: isinstance(s, ir.Parallel),
            "signal": lambda s: isinstance(s, ir.Signal),
        }
    )
    env.filters.update({name: _unfoldable(f) for name, f in filters.items()})
    return env


def _unfoldable(function: Callable) -> Callable:
    """The filter as a context filter, which Jinja never constant-folds: ``{{ "vacuum"|io_out }}``
    would otherwise be computed once, when the template is compiled, and a cached template would
    then write the first cell's I/O number into every later program."""

    @jinja2.pass_context
    def call(context: Any, *args: Any, **kwargs: Any) -> Any:
        return function(*args, **kwargs)

    return call


def tidy(text: str, max_blank: int = 1) -> str:
    """No trailing spaces, at most ``max_blank`` blank lines in a row, one newline at the end."""
    lines = [line.rstrip() for line in text.split("\n")]
    out: list[str] = []
    blank = 0
    for line in lines:
        blank = blank + 1 if not line else 0
        if out and blank <= max_blank or line:
            out.append(line)
    while out and not out[-1]:
        out.pop()
    return "\n".join(out) + "\n"


def warn(config: GenerateConfig, message: str, where: str = "", element: str | None = None) -> None:
    file, _, line = where.rpartition(":")
    loc = SourceLocation(file, int(line)) if line.isdigit() else SourceLocation(where)
    config.warnings.append(Diagnostic("codegen-warning", message, loc, element, Severity.WARNING))
