"""What every backend shares: identifier tables, comment and literal sanitising, jinja2 setup.

A backend is a ``Dialect`` (identifier rules, comment syntax, operators, literal spellings) plus a
template folder; subclasses only add the language's own filters and context. Formatting and
escaping happen here, in Python, so templates stay declarative and run with StrictUndefined.
"""

from __future__ import annotations

import math
import re
from functools import lru_cache
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Mapping

import jinja2

from actgen.cell import IDENTITY, LimitsSpec, PoseSpec
from actgen.codegen import ir
from actgen.errors import Diagnostic, ModelError, Severity, SourceLocation

TEMPLATE_ROOT = Path(__file__).resolve().parent.parent.parent / "templates"
_COMMENT_SAFE = re.compile(r"[^A-Za-z0-9 .,:()/+\-=_%*'?]")
_IDENT_UNSAFE = re.compile(r"[^A-Za-z0-9_]")
COMMENT_WIDTH = 90


class CodegenError(ModelError):
    """A model that cannot become legal code in a target (bad name, unsupported construct)."""


def codegen_error(message: str, where: str = "", element: str | None = None) -> CodegenError:
    file, _, line = where.rpartition(":")
    loc = SourceLocation(file, int(line)) if line.isdigit() else SourceLocation(where)
    return CodegenError([Diagnostic("codegen", message, loc, element)])


# Operator spellings: Python and URScript share one table; KRL and RAPID spell the logic words.
PY_OPERATORS: dict[str, str] = {op: op for op in ("and", "or", "not", "==", "!=", "<", "<=", ">", ">=", "+", "-", "*", "/", "%")}
WORD_OPERATORS: dict[str, str] = {**PY_OPERATORS, "and": "AND", "or": "OR", "not": "NOT", "!=": "<>"}


@dataclass(frozen=True)
class Dialect:
    name: str
    max_ident: int
    case_insensitive: bool
    reserved: frozenset[str]
    comment: str
    operators: Mapping[str, str]
    true: str
    false: str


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
    limits: LimitsSpec = field(default_factory=LimitsSpec)
    tcp: PoseSpec = IDENTITY  # the mounted tool's centre point in the flange frame (cell ``tool.tcp``)
    warnings: list[Diagnostic] = field(default_factory=list)


def sanitize_comment(text: Any) -> str:
    """One line of comment text: whitelisted characters only, so no text can end the comment."""
    flat = _COMMENT_SAFE.sub(" ", str(text))
    flat = " ".join(flat.split())
    return flat[:COMMENT_WIDTH].rstrip()


class Names:
    """The identifiers of one generated file: legal, within the length limit, not reserved, and
    unique (case-insensitively where the language is). Problems are errors naming the element."""

    def __init__(self, dialect: Dialect):
        self.dialect = dialect
        self.by_key: dict[str, tuple[str, str]] = {}
        self.by_seed: dict[str, str] = {}

    def ident(self, seed: str, element: str = "", where: str = "") -> str:
        if seed in self.by_seed:
            return self.by_seed[seed]
        element = repr(element or seed)[1:-1][:120]
        name = _IDENT_UNSAFE.sub("_", seed)
        if not name or not (name[0].isalpha()):
            name = "x" + name
        d = self.dialect
        if len(name) > d.max_ident:
            raise codegen_error(
                f"identifier {name!r} (from {element!r}) is longer than {d.name}'s limit of {d.max_ident} characters; use a shorter name",
                where,
                element,
            )
        key = name.lower() if d.case_insensitive else name
        if key in {r.lower() if d.case_insensitive else r for r in d.reserved}:
            raise codegen_error(f"identifier {name!r} (from {element!r}) is a reserved word or predefined name in {d.name}", where, element)
        if key in self.by_key:
            other, other_where = self.by_key[key]
            how = "case-insensitively " if d.case_insensitive else ""
            raise codegen_error(
                f"identifier {name!r} (from {element!r}) collides {how}with the one from {other!r} at {other_where} in {d.name}",
                where,
                element,
            )
        self.by_key[key] = (element, where or "?")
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
    """Renders IR expressions for one dialect; ``leaf`` spells parameters and variables."""

    def __init__(self, dialect: Dialect, leaf: Callable[[ir.Expr], str]):
        self.dialect, self.leaf = dialect, leaf

    def __call__(self, expr: ir.Expr) -> str:
        if isinstance(expr, ir.Lit):
            value = expr.value
            if isinstance(value, bool):
                return self.dialect.true if value else self.dialect.false
            if isinstance(value, (int, float)):
                return number(value)
            raise codegen_error(f"literal {str(value)[:60]!r} cannot appear in a {self.dialect.name} expression")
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
            raise codegen_error(f"operator {op!r} has no {self.dialect.name} equivalent") from None


def environment(folder: str, filters: Mapping[str, Callable]) -> jinja2.Environment:
    """The folder's environment (compiled templates are cached) with this backend's filters.

    Filters are looked up when a template renders, so one environment serves every backend
    instance of a folder; rendering is not thread-safe across instances of the same folder."""
    env = _environment(folder)
    env.filters.update(filters)
    return env


@lru_cache(maxsize=None)
def _environment(folder: str) -> jinja2.Environment:
    env = jinja2.Environment(
        loader=jinja2.FileSystemLoader(str(TEMPLATE_ROOT / folder)),
        undefined=jinja2.StrictUndefined,
        autoescape=False,
        keep_trailing_newline=True,
        trim_blocks=True,
        lstrip_blocks=True,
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
    return env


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
