"""URScript: parse a script into the shared syntax tree.

A script is usually ``def prog(): ... end`` followed by ``prog()``. The program's variables are
those of that outer function, so its body runs as the top level (its variables are globals) and
functions defined inside it are hoisted; ``global x`` inside a function then simply names them.
"""

from __future__ import annotations

from pathlib import Path

from lark import v_args

from actgen.languages.urscript import LANGUAGE
from actgen.robotcode import ast as A
from actgen.robotcode.errors import ProgramRefused
from actgen.robotcode.parsing import Builder, meta_line, parse_built, parse_file


def fold(name: str) -> str:
    return name


@v_args(meta=True)
class _Builder(Builder):
    def start(self, meta, ch):
        return [c for c in ch if c is not None]

    def funcdef(self, meta, ch):
        name, params, body = ch
        return A.Routine(str(name), tuple(params or ()), tuple(body), "FUNC", None, None, self.file, meta_line(meta))

    def thread(self, meta, ch):
        name, body = ch
        return A.Routine(str(name), (), tuple(body), "THREAD", None, None, self.file, meta_line(meta))

    def param(self, meta, ch):
        return A.Param(str(ch[0]), None, "IN", False, ch[1] if len(ch) > 1 else None)

    def global_decl(self, meta, ch):
        init = ch[1] if len(ch) > 1 else None
        if init is None:
            return None  # "global x" inside a function: x already is a program variable
        return A.Decl(str(ch[0]), "", (), init, "GLOBAL", meta_line(meta))

    def local_decl(self, meta, ch):
        return A.Decl(str(ch[0]), "", (), ch[1], "LOCAL", meta_line(meta))

    def break_(self, meta, ch):
        return A.Exit(meta_line(meta))

    def continue_(self, meta, ch):
        return A.Unsupported("continue", meta_line(meta))

    def pass_(self, meta, ch):
        return None

    def unsupported(self, meta, ch):
        return A.Unsupported(" ".join(str(c).strip() for c in ch if c is not None), meta_line(meta))

    def elif_part(self, meta, ch):
        return ("elif", ch[0], tuple(ch[1]))

    PRECEDENCE = {"OR_KW": 1, "AND_KW": 2, "ADD_OP": 3, "MUL_OP": 4}  # "and" before "or", * / % before + -

    def binary(self, op, left, right, line):
        return A.Bin(str(op), left, right, line)

    def not_(self, meta, ch):
        return A.Un("not", ch[0], meta_line(meta))

    def binop(self, meta, ch):
        return A.Bin(str(ch[1]), ch[0], ch[2], meta_line(meta))

    def string(self, meta, ch):
        return A.Lit(_unescape(str(ch[0])[1:-1]), meta_line(meta))

    def true(self, meta, ch):
        return A.Lit(True, meta_line(meta))

    def false(self, meta, ch):
        return A.Lit(False, meta_line(meta))

    def index(self, meta, ch):
        return A.Index(ch[0], (ch[1],), meta_line(meta))

    def call(self, meta, ch):
        return A.Call(str(ch[0]), tuple(c for c in ch[1:] if c is not None), meta_line(meta))

    def run_thread(self, meta, ch):
        return A.Call("run", (A.Arg(None, A.Lit(str(ch[1]), meta_line(meta))),), meta_line(meta))

    def named_arg(self, meta, ch):
        return A.Arg(str(ch[0]), ch[1])

    def pose(self, meta, ch):
        return A.Agg(tuple((None, c) for c in ch[1:] if c is not None), "pose", meta_line(meta))

    def list_(self, meta, ch):
        return A.Agg(tuple((None, c) for c in ch if c is not None), "list", meta_line(meta))


def _unescape(text: str) -> str:
    return text.replace("\\n", "\n").replace("\\t", "\t").replace('\\"', '"').replace("\\'", "'").replace("\\\\", "\\")


def _hoist(body: tuple, routines: dict[str, A.Routine], file: str) -> tuple:
    """Move function definitions out of ``body`` into ``routines``; return the other statements."""
    kept = []
    for stmt in body:
        if isinstance(stmt, A.Routine):
            if stmt.name in routines:
                raise ProgramRefused(f"function {stmt.name} is defined twice", file, stmt.line, "duplicate")
            inner = _hoist(stmt.body, routines, file)
            routines[stmt.name] = A.Routine(stmt.name, stmt.params, inner, stmt.kind, None, None, stmt.file, stmt.line)
        else:
            kept.append(stmt)
    return tuple(kept)


def parse_units_fast(text: str, file: str) -> list:
    """The units of one file without source positions, built while parsing: the check of generated code."""
    return parse_built(LANGUAGE, _Builder, text, file)


def load(path: str | Path) -> A.Program:
    file = str(path)
    units = parse_file(LANGUAGE, path, _Builder)
    routines: dict[str, A.Routine] = {}
    outer = {u.name: u for u in units if isinstance(u, A.Routine)}
    bodies = {name: _hoist(r.body, routines, file) for name, r in outer.items()}
    for name, r in outer.items():
        if name in routines:
            raise ProgramRefused(f"function {name} is defined twice", file, r.line, "duplicate")
        routines[name] = A.Routine(name, r.params, bodies[name], "FUNC", None, None, file, r.line)
    top: list[A.Stmt] = []
    for unit in units:
        if isinstance(unit, A.Routine):
            continue
        call = unit.call if isinstance(unit, A.CallStmt) else None
        if call is not None and call.name in outer and not call.args:
            top.extend(bodies[call.name])  # the program function's body is the top level
        else:
            top.append(unit)
    if not top:
        raise ProgramRefused("the script defines functions but never calls one", file, 1, "syntax")
    return A.Program(Path(file).stem, "urscript", file, routines, [], "", tuple(top))
