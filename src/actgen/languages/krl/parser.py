"""KUKA KRL: parse a ``.src`` with its ``.dat`` into the shared syntax tree.

The ``.dat`` (``DEFDAT name ... ENDDAT``) holds the module's data; its declarations become the
program's globals, initialised before ``DEF name()`` runs. Motion statements become calls of the
built-ins ``PTP``, ``LIN``, ``PTP_REL``, ``LIN_REL`` (``krl_runtime``), so the loop stays generic.
"""

from __future__ import annotations

from pathlib import Path

from lark import v_args

from actgen.languages.krl import LANGUAGE
from actgen.robotcode import ast as A
from actgen.robotcode.errors import ProgramRefused
from actgen.robotcode.parsing import Builder, is_token, meta_line, parse, parse_built, read_source


def fold(name: str) -> str:
    return name.upper()


def _unglobal(ch: list) -> list:
    """A routine's children without the ``GLOBAL`` keyword before ``DEF``/``DEFFCT``."""
    return ch[1:] if is_token(ch[0], "GLOBAL") else ch


@v_args(meta=True)
class _Builder(Builder):
    """Lark tree -> ``ast`` nodes for one KRL file."""

    # -- units
    def proc(self, meta, ch):
        name, params, body = _unglobal(ch)
        return A.Routine(str(name), tuple(params or ()), tuple(body), "PROC", None, None, self.file, meta_line(meta))

    def fct(self, meta, ch):
        rtype, name, params, body = _unglobal(ch)
        return A.Routine(str(name), tuple(params or ()), tuple(body), "FUNC", rtype, None, self.file, meta_line(meta))

    def defdat(self, meta, ch):
        decls = [d for c in ch if isinstance(c, list) for d in c]
        unsupported = [c for c in ch if isinstance(c, A.Unsupported)]
        return ("DEFDAT", str(ch[0]), decls, unsupported)

    def param(self, meta, ch):
        mode = str(ch[1]).upper() if len(ch) > 1 and ch[1] is not None else "OUT"  # KRL passes by reference by default
        return A.Param(str(ch[0]), None, mode)

    def body(self, meta, ch):
        out = []
        for c in ch:
            if isinstance(c, list):
                out.extend(c)
            elif c is not None:
                out.append(c)
        return out

    # -- declarations
    def type_name(self, meta, ch):
        return str(ch[0])

    def decl(self, meta, ch):
        names = [c for c in ch if not is_token(c, "GLOBAL")]
        type_name, items = names[0], names[1:]
        storage = "GLOBAL" if any(is_token(c, "GLOBAL") for c in ch) else "VAR"
        return [A.Decl(n, type_name, dims, init, storage, meta_line(meta)) for n, dims, init in items]

    def decl_simple(self, meta, ch):
        return [A.Decl(n, str(ch[0]), dims, init, "VAR", meta_line(meta)) for n, dims, init in ch[1:]]

    def unsupported_decl(self, meta, ch):
        return A.Unsupported(f"{ch[0]} {str(ch[1]).strip()}".strip(), meta_line(meta))

    def decl_item(self, meta, ch):
        name, *rest = ch
        init = rest[-1] if rest else None
        dims = tuple(x for x in rest[:-1] if x is not None) if len(rest) > 1 else ()
        return (str(name), dims, init)

    # -- statements
    def wait_for(self, meta, ch):
        return A.Wait(ch[0], meta_line(meta))

    def wait_sec(self, meta, ch):
        return A.CallStmt(A.Call("WAIT_SEC", (A.Arg(None, ch[0]),), meta_line(meta)), meta_line(meta))

    def motion(self, meta, ch):
        kind, target, approx = ch[0], ch[1], ch[2] if len(ch) > 2 else None
        args = [A.Arg(None, target)]
        if approx is not None:
            args.append(A.Arg("APPROX", A.Lit(str(approx).upper(), meta_line(meta))))
        return A.CallStmt(A.Call(str(kind).upper(), tuple(args), meta_line(meta)), meta_line(meta))

    def approx(self, meta, ch):
        return ch[0]

    def exit(self, meta, ch):
        return A.Exit(meta_line(meta))

    def continue_(self, meta, ch):
        return None  # CONTINUE only stops the advance run pointer: nothing to do here

    def interrupt_decl(self, meta, ch):
        number, cond, call = [c for c in ch if not is_token(c)]
        return A.InterruptDecl(number, cond, call, meta_line(meta))

    def interrupt_switch(self, meta, ch):
        action, number = ch[1], ch[2]
        return A.CallStmt(
            A.Call(f"INTERRUPT {str(action).upper()}", (A.Arg(None, number),), meta_line(meta)), meta_line(meta)
        )

    def brake(self, meta, ch):
        return A.CallStmt(A.Call("BRAKE", (), meta_line(meta)), meta_line(meta))

    def resume(self, meta, ch):
        return A.Resume(meta_line(meta))

    def unsupported(self, meta, ch):
        text = " ".join(str(c).strip() for c in ch if c is not None)
        return A.Unsupported(text.strip(), meta_line(meta))

    def if_stmt(self, meta, ch):
        cond, then, *rest = ch
        return A.If(((cond, tuple(then)),), tuple(rest[0]) if rest else (), meta_line(meta))

    def switch_stmt(self, meta, ch):
        subject, *parts = ch
        cases = tuple(p for p in parts if isinstance(p, tuple) and p[0] == "case")
        default = next((p[1] for p in parts if isinstance(p, tuple) and p[0] == "default"), None)
        return A.Switch(subject, tuple((c[1], c[2]) for c in cases), default, meta_line(meta))

    def loop_stmt(self, meta, ch):
        return A.Loop(tuple(ch[0]), meta_line(meta))

    def repeat_stmt(self, meta, ch):
        return A.Repeat(tuple(ch[0]), ch[1], meta_line(meta))

    # -- expressions: the KSS manual's priorities, comparisons lowest
    PRECEDENCE = {"COMPARE": 1, "OR_OP": 2, "EXOR_OP": 3, "AND_OP": 4, "ADD_OP": 5, "MUL_OP": 6}

    def unop(self, meta, ch):
        return A.Un(str(ch[0]).upper(), ch[1], meta_line(meta))

    def string(self, meta, ch):
        return A.Lit(str(ch[0])[1:-1], meta_line(meta))

    def enum(self, meta, ch):
        return A.Lit(str(ch[0]).upper(), meta_line(meta))

    def bits(self, meta, ch):
        text = str(ch[0])[1:-1]
        return A.Lit(int(text[1:], 2 if text[0] in "bB" else 16), meta_line(meta))

    def index(self, meta, ch):
        return A.Index(ch[0], tuple(c for c in ch[1:] if c is not None), meta_line(meta))

    def call(self, meta, ch):
        return A.Call(str(ch[0]), tuple(A.Arg(None, c) for c in ch[1:] if c is not None), meta_line(meta))

    def aggregate(self, meta, ch):
        agg_type, *items = ch
        return A.Agg(tuple(items), agg_type, meta_line(meta))

    def agg_type(self, meta, ch):
        return str(ch[0])

    def agg_item(self, meta, ch):
        return (str(ch[0]), ch[1])


def parse_units(text: str, file: str, positions: bool = True) -> list:
    """The routines and DEFDAT tuples of one KRL file."""
    tree = parse(LANGUAGE, text, file, positions)
    return _Builder(file).transform(tree)


def parse_units_fast(text: str, file: str) -> list:
    """``parse_units`` without source positions, built while parsing: the check of generated code."""
    return parse_built(LANGUAGE, _Builder, text, file)


def load(path: str | Path, dat: str | Path | None = None) -> A.Program:
    """A KRL module: ``name.src`` and, when present (or given), ``name.dat`` beside it."""
    src = Path(path)
    units = parse_units(read_source(src), str(src))
    dat_path = Path(dat) if dat is not None else src.with_suffix(".dat")
    globals_: list[A.Stmt] = []
    files: dict[str, str] = {}
    for unit in units:
        if isinstance(unit, tuple):  # a DEFDAT inside the .src
            globals_.extend(unit[2] + unit[3])
    if dat_path.exists():
        files["dat"] = str(dat_path)
        for unit in parse_units(read_source(dat_path), str(dat_path)):
            if not isinstance(unit, tuple):
                raise ProgramRefused("a .dat file may only hold DEFDAT ... ENDDAT", str(dat_path), unit.line, "syntax")
            if fold(unit[1]) != fold(src.stem):
                raise ProgramRefused(
                    f"DEFDAT {unit[1]} does not match the module name {src.stem}", str(dat_path), 1, "name"
                )
            globals_.extend(unit[2] + unit[3])
    routines = [u for u in units if isinstance(u, A.Routine)]
    if not routines:
        raise ProgramRefused("no DEF in the module", str(src), 1, "syntax")
    table = {fold(r.name): r for r in routines}
    main = fold(src.stem) if fold(src.stem) in table else fold(routines[0].name)
    return A.Program(src.stem, "krl", str(src), table, globals_, main, files=files)
