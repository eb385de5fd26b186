"""Python: the task controller module, every activity one function, robot cases over TCP.

Literals are written with ``repr`` (always a valid Python literal, whatever the model text),
model names only appear inside string literals and sanitised comments; function names are
checked identifiers.
"""

from __future__ import annotations

import keyword
from collections.abc import Callable
from typing import Any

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
    finite,
    located,
    sanitize_comment,
    tidy,
)
from actgen.errors import SourceLocation
from actgen.wire import protocol
from actgen.wire.language import PY_OPERATORS

# The Python task controller is not a robot language (no grammar, no interpreter, no robot lane):
# its spelling is declared here, in codegen, beside its one backend.
DIALECT = Spelling(
    name="Python",
    max_ident=255,
    case_insensitive=False,
    reserved=frozenset(keyword.kwlist) | {"support", "sys", "main", "ACTIVITIES", "SKILL_TABLE"},
    comment="#",
    operators=PY_OPERATORS,
    true="True",
    false="False",
)


def literal(value: Any) -> str:
    """A Python literal of a model value (JSON-like data only; floats must be finite)."""
    if value is None or isinstance(value, (bool, str)):
        return repr(value)
    if isinstance(value, (int, float)):
        finite(value)
        return repr(value)
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(literal(v) for v in value) + "]"
    if isinstance(value, dict):
        return "{" + ", ".join(f"{literal(str(k))}: {literal(v)}" for k, v in value.items()) + "}"
    raise codegen_error(f"value {str(value)[:60]!r} cannot be written as a Python literal")


class PyExprRenderer(ExprRenderer):
    """Python holds every model literal (strings, poses, lists): ``literal`` spells them all."""

    def __call__(self, expr: ir.Expr) -> str:
        if isinstance(expr, ir.Lit):
            return literal(expr.value)
        return super().__call__(expr)


class PythonBackend:
    files = (("task_controller.py.j2", "task_controller.py"),)

    def __init__(self, program: ir.Program, config: GenerateConfig):
        self.program, self.config = program, config
        self.names = Names(DIALECT)
        self.functions = {f.name: self.names.ident(f"act_{f.name}", f.name, f.where) for f in program.functions}
        self.where = {f.name: f.where for f in program.functions}
        self.current: str | None = None  # the function being rendered (``fn`` opens each one)
        self.branches: dict[int, list[str]] = {}
        self.env = environment(TEMPLATE_ROOT / "python", self.filters())

    def filters(self) -> dict[str, Callable]:
        return {
            "expr": PyExprRenderer(DIALECT, self.leaf).__call__,
            "lit": literal,
            "args": lambda args: "{" + ", ".join(f"{literal(k)}: {self.expr(v)}" for k, v in args.items()) + "}",
            "fn": self.function_name,
            "comment": sanitize_comment,
            "branch_names": self.branch_names,
        }

    def function_name(self, name: str) -> str:
        self.current = name
        return self.functions[name]

    def expr(self, expr: ir.Expr) -> str:
        return PyExprRenderer(DIALECT, self.leaf)(expr)

    def leaf(self, expr: ir.Expr) -> str:
        if isinstance(expr, ir.Param):
            return f"p[{literal(expr.name)}]"
        if isinstance(expr, ir.Var):
            if expr.pin is None:
                return self.names.ident(expr.name)
            return f"v[{literal(expr.name)}][{literal(expr.pin)}]"
        if isinstance(expr, ir.Lit):
            return literal(expr.value)
        raise codegen_error(f"cannot render {expr!r} in Python")

    def branch_names(self, stmt: ir.Parallel) -> list[str]:
        names = self.branches.setdefault(
            id(stmt), [f"_branch_{len(self.branches) + 1}_{i}" for i in range(1, len(stmt.branches) + 1)]
        )
        return names

    def render(self, check: bool = True) -> dict[str, str]:
        """The controller module; ``check`` compiles it (a syntax error is a generator bug)."""
        by_id = {s.id: s for s in self.program.signatures}
        context = {
            "config": self.config,
            "functions": self.program.functions,
            "signatures": self.program.signatures,
            "by_id": by_id,
            "library_hash": self.program.library_hash,
            "version": protocol.PROTOCOL_VERSION,
        }
        out = {}
        for template, name in self.files:
            self.branches.clear()
            try:
                out[name] = tidy(self.env.get_template(template).render(context), max_blank=2)
            except CodegenError as exc:
                raise located(exc, self.where.get(self.current or "", SourceLocation()), self.current) from None
            if check:
                try:
                    compile(out[name], name, "exec")
                except SyntaxError as exc:
                    from actgen.codegen.parsecheck import GeneratedCodeError  # the interpreter core only when checking

                    raise GeneratedCodeError(
                        f"{name}:{exc.lineno}: generated Python does not compile: {exc.msg}"
                    ) from None
        return out
