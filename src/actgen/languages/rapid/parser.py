"""ABB RAPID: parse a module (``MODULE ... ENDMODULE``) into the shared syntax tree.

Module data (``VAR``/``PERS``/``CONST``) become the program's globals; ``PROC main()`` is where the
program starts. Optional arguments (``\\Str:=rx``, a bare ``\\Exp`` switch) are named arguments.
String literals longer than RAPID's 80 characters are refused when the module loads.
"""

from __future__ import annotations

import re
from pathlib import Path

from lark import v_args

from actgen.languages.rapid import LANGUAGE
from actgen.robotcode import ast as A
from actgen.robotcode.checks import walk
from actgen.robotcode.errors import ProgramError, ProgramRefused
from actgen.robotcode.parsing import Builder, is_token, meta_line, parse_built, parse_file

MAX_STRING = 80
_ESCAPE = re.compile(r'""|\\\\|\\([0-9A-Fa-f]{2})')


def fold(name: str) -> str:
    return name.upper()


def _unquote(text: str) -> str:
    def replace(match: re.Match) -> str:
        if match.group(0) == '""':
            return '"'
        if match.group(0) == "\\\\":
            return "\\"
        return chr(int(match.group(1), 16))

    return _ESCAPE.sub(replace, text[1:-1])


def _strip_scope(ch: list) -> list:
    return [c for c in ch if not is_token(c, "SCOPE")]


@v_args(meta=True)
class _Builder(Builder):
    def module(self, meta, ch):
        name, *rest = ch
        decls = [c for c in rest if isinstance(c, A.Decl)]
        routines = [c for c in rest if isinstance(c, A.Routine)]
        return (str(name), decls, routines)

    def module_attrs(self, meta, ch):
        return None

    def data_decl(self, meta, ch):
        storage, type_name, name, *rest = _strip_scope(ch)
        dims = next((r for r in rest if isinstance(r, tuple)), ())
        init = next((r for r in rest if r is not None and not isinstance(r, tuple)), None)
        return A.Decl(str(name), str(type_name), dims, init, str(storage).upper(), meta_line(meta))

    def dims(self, meta, ch):
        return tuple(ch)

    def proc(self, meta, ch):
        name, params, body, *handler = _strip_scope(ch)
        return A.Routine(
            str(name),
            tuple(params or ()),
            tuple(body),
            "PROC",
            None,
            handler[0] if handler else None,
            self.file,
            meta_line(meta),
        )

    def func(self, meta, ch):
        rtype, name, params, body, *handler = _strip_scope(ch)
        return A.Routine(
            str(name),
            tuple(params or ()),
            tuple(body),
            "FUNC",
            str(rtype),
            handler[0] if handler else None,
            self.file,
            meta_line(meta),
        )

    def trap(self, meta, ch):
        name, body, *handler = _strip_scope(ch)
        return A.Routine(
            str(name), (), tuple(body), "TRAP", None, handler[0] if handler else None, self.file, meta_line(meta)
        )

    def params(self, meta, ch):
        return [p for group in ch for p in group]

    def param_group(self, meta, ch):
        return [p if len(ch) == 1 else A.Param(p.name, p.type, p.mode, True) for p in ch]

    def param(self, meta, ch):
        optional = any(is_token(c, "OPT") for c in ch)
        mode = next((str(c).upper() for c in ch if is_token(c, "PMODE")), None)
        names = [c for c in ch if is_token(c, "NAME")]
        is_array = any(c == "array" for c in ch)
        type_name = None if is_array else str(names[0])
        return A.Param(str(names[1]), type_name, "INOUT" if mode else "IN", optional)

    def array_dims(self, meta, ch):
        return "array"

    def error_clause(self, meta, ch):
        return tuple(ch[-1])

    def proc_call(self, meta, ch):
        name, args = str(ch[0]), (ch[1] if len(ch) > 1 else None) or []
        if fold(name) == "STOP":
            return A.Halt(meta_line(meta))
        return A.CallStmt(A.Call(name, tuple(args), meta_line(meta)), meta_line(meta))

    def call_args(self, meta, ch):
        return list(ch)

    fargs = call_args

    def opt_arg(self, meta, ch):
        return A.Arg(str(ch[0]), ch[1] if len(ch) > 1 else None)

    def compact_if(self, meta, ch):
        return A.If(((ch[0], (ch[1],)),), (), meta_line(meta))

    def elseif(self, meta, ch):
        return ("elif", ch[0], tuple(ch[1]))

    def test_stmt(self, meta, ch):
        subject, *parts = ch
        cases = tuple((p[1], p[2]) for p in parts if p[0] == "case")
        default = next((p[1] for p in parts if p[0] == "default"), None)
        return A.Switch(subject, cases, default, meta_line(meta))

    def retry(self, meta, ch):
        return A.ErrorFlow("RETRY", None, meta_line(meta))

    def trynext(self, meta, ch):
        return A.ErrorFlow("TRYNEXT", None, meta_line(meta))

    def raise_(self, meta, ch):
        return A.ErrorFlow("RAISE", ch[0] if ch else None, meta_line(meta))

    def exit(self, meta, ch):
        return A.Halt(meta_line(meta))

    def unsupported(self, meta, ch):
        words = [
            c.name if isinstance(c, A.Var) else str(c).strip() for c in ch if is_token(c) or isinstance(c, (str, A.Var))
        ]
        return A.Unsupported(" ".join(words), meta_line(meta))

    PRECEDENCE = {"OR_OP": 1, "AND_OP": 2, "ADD_OP": 3, "MUL_OP": 4, "DIVMOD": 4}  # AND before OR/XOR

    def unop(self, meta, ch):
        return A.Un("NOT", ch[1], meta_line(meta))

    def number(self, meta, ch):
        text = str(ch[0])
        return A.Lit(float(text), meta_line(meta))

    def string(self, meta, ch):
        return A.Lit(_unquote(str(ch[0])), meta_line(meta))

    def index(self, meta, ch):
        return A.Index(ch[0], tuple(ch[1:]), meta_line(meta))

    def func_call(self, meta, ch):
        return A.Call(str(ch[0]), tuple(ch[1] or ()), meta_line(meta))

    def aggregate(self, meta, ch):
        return A.Agg(tuple((None, c) for c in ch if c is not None), None, meta_line(meta))


def parse_units_fast(text: str, file: str) -> list:
    """The units of one file without source positions, built while parsing: the check of generated code."""
    return parse_built(LANGUAGE, _Builder, text, file)


def load(path: str | Path) -> A.Program:
    file = str(path)
    modules = parse_file(LANGUAGE, path, _Builder)
    globals_: list[A.Stmt] = []
    routines: dict[str, A.Routine] = {}
    for _name, decls, module_routines in modules:
        globals_.extend(decls)
        for routine in module_routines:
            if fold(routine.name) in routines:
                raise ProgramRefused(f"routine {routine.name} is defined twice", file, routine.line, "duplicate")
            routines[fold(routine.name)] = routine
    too_long = [
        ProgramError(
            f"string of {len(n.value)} characters; RAPID strings hold at most {MAX_STRING}",
            file,
            n.line,
            "string-length",
        )
        for n in walk([globals_, list(routines.values())])
        if isinstance(n, A.Lit) and isinstance(n.value, str) and len(n.value) > MAX_STRING
    ]
    if too_long:
        raise ProgramRefused.of(too_long)
    if "MAIN" not in routines:
        raise ProgramRefused("the module has no PROC main()", file, 1, "no-main")
    return A.Program(Path(file).stem, "rapid", file, routines, globals_, "MAIN")
