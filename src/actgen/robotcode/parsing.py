"""Grammar loading, syntax errors and tree building shared by the three parsers.

Each language's one grammar is ``languages/<name>/grammar.lark``, built on first use and kept
(``LanguageDescription.grammar``). A syntax error becomes a
``ProgramRefused`` naming the file, the line and what the parser expected, as a controller's
compiler would report it. ``Builder`` turns the rules the grammars share into ``ast`` nodes; each
language's builder adds its own rules and overrides those its syntax shapes differently.
"""

from __future__ import annotations

import threading
from collections.abc import Callable
from functools import cache, partial
from pathlib import Path
from typing import Any

from lark import Token, Transformer, Tree, v_args
from lark.exceptions import UnexpectedCharacters, UnexpectedEOF, UnexpectedInput, UnexpectedToken

from actgen.loaders.limited import read_limited
from actgen.robotcode import ast as A
from actgen.robotcode.errors import ProgramRefused
from actgen.wire.language import LanguageDescription

MAX_SOURCE_BYTES = 2_000_000
_TOKENS: tuple[type, ...] = (Token,)  # and lark-cython's, once the check's parser is made


def read_source(path: str | Path) -> str:
    """A program file as text: robot controllers store Latin-1 or UTF-8; both are read."""
    p = Path(path)
    try:
        data = read_limited(p, MAX_SOURCE_BYTES)
    except OSError as exc:
        raise ProgramRefused(f"cannot read program file: {exc.strerror}", str(p), None, "io") from None
    if len(data) > MAX_SOURCE_BYTES:
        raise ProgramRefused(f"program file is larger than {MAX_SOURCE_BYTES} bytes", str(p), None, "too-large")
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError:
        return data.decode("latin-1")


def parse(language: LanguageDescription, text: str, file: str, positions: bool = True) -> Tree:
    """Parse ``text`` with the language's grammar; a newline is added so the last statement ends.
    ``positions=False`` (the generated-code check) skips line bookkeeping: syntax errors keep it."""
    if not text.endswith("\n"):
        text += "\n"
    try:
        return language.grammar(positions).parse(text)
    except UnexpectedInput as exc:
        raise ProgramRefused(_describe(exc, text), file, _line(exc, text), "syntax") from None


def parse_built(language: LanguageDescription, builder: type[Builder], text: str, file: str) -> Any:
    """What ``builder(file).transform(parse(...))`` makes of ``text``, built while lark reduces
    (no tree made and walked again: twice as fast), without source positions: the check of
    generated code. The same grammar and tables, so the same programs parse and fail."""
    if not text.endswith("\n"):
        text += "\n"
    parser, inline = _inline_parser(language, builder)
    with _INLINE_LOCK:  # one builder per parser: its file is this parse's
        inline.target.file = file
        try:
            return parser.parse(text)
        except UnexpectedInput as exc:
            raise ProgramRefused(_describe(exc, text), file, _line(exc, text), "syntax") from None
        finally:
            inline.forget()


_INLINE_LOCK = threading.Lock()


class _Inline:
    """A builder's rules as lark's reduce callbacks: ``rule(children)`` -> ``rule(meta, children)``
    with no meta (``meta_line`` reads it as line 0, as when positions are off). A leaf rule's node
    (``Builder.LEAVES``) is made once per token text and parse: without positions, equal texts
    build equal nodes, and the nodes are frozen (a big selector has some 30,000 leaves and a few
    hundred distinct ones)."""

    def __init__(self, target: Builder):
        self.target = target
        self.memos: list[dict[str, Any]] = []
        for name in _rules(type(target)):
            build = partial(getattr(target, name).base_func, None)
            setattr(self, name, self._remembered(build) if name in target.LEAVES else build)

    def _remembered(self, build: Callable[[list], Any]) -> Callable[[list], Any]:
        memo: dict[str, Any] = {}
        self.memos.append(memo)

        def leaf(children: list) -> Any:
            if len(children) != 1 or not isinstance(children[0], _TOKENS):
                return build(children)  # not the one token a leaf rule has
            text = str(children[0])
            node = memo.get(text)
            if node is None:
                node = memo[text] = build(children)
            return node

        return leaf

    def forget(self) -> None:
        """Drop the leaves of the last parse (a parse's nodes are not shared with the next's)."""
        for memo in self.memos:
            memo.clear()


_INLINE: dict[tuple[Path, type], tuple[Any, _Inline]] = {}


def _inline_parser(language: LanguageDescription, builder: type[Builder]) -> tuple[Any, _Inline]:
    global _TOKENS
    key = (language.grammar_file, builder)
    if key not in _INLINE:
        try:
            import lark_cython  # the compiled parser only where generated code is checked

            _TOKENS = (Token, lark_cython.Token)
        except ImportError:
            pass  # lark's own parser then (wire.language._lark): its tokens are lark's
        inline = _Inline(builder("<generated>"))
        _INLINE[key] = (language.grammar(False, inline), inline)
    return _INLINE[key]


def _line(exc: UnexpectedInput, text: str) -> int:
    line = getattr(exc, "line", None)
    if isinstance(line, int) and line > 0:
        return line
    return text.count("\n") or 1


def _describe(exc: UnexpectedInput, text: str) -> str:
    if isinstance(exc, UnexpectedEOF):
        return f"syntax error: the program ends early; expected {_expected(exc.expected)}"
    if isinstance(exc, UnexpectedCharacters):
        char = text[exc.pos_in_stream] if exc.pos_in_stream < len(text) else "?"
        return f"syntax error: unexpected character {char!r} at column {exc.column}"
    if isinstance(exc, UnexpectedToken):
        token = exc.token
        if token.type == "$END":
            return f"syntax error: the program ends early; expected {_expected(exc.expected)}"
        shown = "end of line" if token.type.endswith("_NL") or str(token).strip() == "" else repr(str(token).strip())
        return f"syntax error: unexpected {shown} at column {token.column}; expected {_expected(exc.expected)}"
    return "syntax error"


_FRIENDLY = {
    "_NL": "end of line",
    "NAME": "a name",
    "NUMBER": "a number",
    "STRING": "a string",
    "LPAR": "'('",
    "RPAR": "')'",
    "COLON": "':'",
    "SEMICOLON": "';'",
    "COMMA": "','",
    "EQUAL": "'='",
}


def _expected(names: set[str] | frozenset[str] | list[str]) -> str:
    shown = []
    for name in sorted(names):
        if name.startswith("__ANON") or name == "$END":
            continue
        text = _FRIENDLY.get(name, name.strip("_").replace("_", " ") if name.isupper() else name)
        if text not in shown:
            shown.append(text)
    if not shown:
        return "something else"
    if len(shown) > 8:
        shown = shown[:8] + ["..."]
    return ", ".join(shown)


def parse_file(language: LanguageDescription, path: str | Path, builder: Callable[[str], Transformer]) -> Any:
    """Read, parse and build one program file: what ``builder(file)`` makes of its tree."""
    file = str(path)
    return builder(file).transform(parse(language, read_source(path), file))


def is_token(value: Any, kind: str | None = None) -> bool:
    """A lexer token (of type ``kind``): lark's (a ``str``) or lark-cython's (the check's, not a
    ``str``), so a builder never tells them apart by ``isinstance(value, str)``."""
    return isinstance(value, _TOKENS) and (kind is None or value.type == kind)


def meta_line(meta: Any) -> int:
    """The source line of a tree node; 0 where lark kept no position (an empty rule) or where the
    parse keeps none (``None``: the check of generated code, some 60,000 calls per big file)."""
    if meta is None:
        return 0
    return getattr(meta, "line", 0) if not getattr(meta, "empty", True) else 0


@cache
def _rules(builder: type) -> tuple[str, ...]:
    """The rule methods of a builder class (those lark's ``v_args`` wrapped)."""
    return tuple(
        n for n in dir(builder) if not n.startswith("_") and hasattr(getattr(builder, n, None), "visit_wrapper")
    )


@v_args(meta=True)
class Builder(Transformer):
    """Lark tree -> ``ast`` nodes for the rules that build the same node in every grammar that has
    them (a rule a grammar lacks is never called); a language's builder subclasses this."""

    # rules whose node is a function of their one token's text alone (the check shares such nodes
    # within a parse, ``_Inline``): a language's builder that overrides one keeps it so
    LEAVES = frozenset({"number", "string", "boolean", "enum", "bits", "var"})

    def __init__(self, file: str):
        super().__init__()
        self.file = file
        for name in _rules(type(self)):  # bound once: lark's v_args wraps a method anew at every lookup
            setattr(self, name, getattr(self, name))

    def start(self, meta, ch):
        return ch

    def params(self, meta, ch):
        return list(ch)

    def body(self, meta, ch):
        return [c for c in ch if c is not None]

    # -- statements
    def assign(self, meta, ch):
        return A.Assign(ch[0], ch[1], meta_line(meta))

    def call_stmt(self, meta, ch):
        return A.CallStmt(ch[0], meta_line(meta))

    def return_(self, meta, ch):
        return A.Return(ch[0] if ch else None, meta_line(meta))

    def halt(self, meta, ch):
        return A.Halt(meta_line(meta))

    def label(self, meta, ch):
        return A.Unsupported(f"label {ch[0]}: (GOTO targets)", meta_line(meta))

    def if_stmt(self, meta, ch):
        """``IF`` with ``("elif", cond, body)`` and ``("else", body)`` parts after the first branch."""
        cond, then, *rest = ch
        branches = [(cond, tuple(then))] + [r[1:] for r in rest if r[0] == "elif"]
        orelse = next((r[1] for r in rest if r[0] == "else"), ())
        return A.If(tuple((c, tuple(b)) for c, b in branches), tuple(orelse), meta_line(meta))

    def else_part(self, meta, ch):
        return ("else", tuple(ch[0]))

    def while_stmt(self, meta, ch):
        return A.While(ch[0], tuple(ch[1]), meta_line(meta))

    def for_stmt(self, meta, ch):
        name, start, stop, *rest = ch
        step = rest[0] if len(rest) == 2 else None
        return A.For(str(name), start, stop, step, tuple(rest[-1]), meta_line(meta))

    def case(self, meta, ch):
        *values, body = ch
        return ("case", tuple(values), tuple(body))

    def default(self, meta, ch):
        return ("default", tuple(ch[0]))

    # -- expressions
    PRECEDENCE: dict[str, int] = {}  # operator token type -> priority (higher binds tighter)

    def chain(self, meta, ch):
        """``a op b op c ...``, a grammar's flat chain of left-associative binary operators, nested
        by the language's ``PRECEDENCE`` into the ``Bin`` tree one rule per priority would build.
        A ``Bin`` is on the line where its left operand starts (a later operand's own line: in a
        statement spread over lines, a parenthesis opened a line before its content is not seen)."""
        priority = self.PRECEDENCE
        operands, starts, ops = [ch[0]], [meta_line(meta)], []

        def nest() -> None:
            right, left, start = operands.pop(), operands.pop(), starts[-2]
            del starts[-1]
            operands.append(self.binary(ops.pop(), left, right, start))

        for k in range(1, len(ch), 2):
            while ops and priority[ops[-1].type] >= priority[ch[k].type]:
                nest()
            ops.append(ch[k])
            operands.append(ch[k + 1])
            starts.append(getattr(ch[k + 1], "line", 0) or starts[-1])
        while ops:
            nest()
        return operands[0]

    def binary(self, op: Any, left: Any, right: Any, line: int) -> A.Bin:
        return A.Bin(str(op).upper(), left, right, line)

    def pos_arg(self, meta, ch):
        return A.Arg(None, ch[0])

    def binop(self, meta, ch):
        return A.Bin(str(ch[1]).upper(), ch[0], ch[2], meta_line(meta))

    def neg(self, meta, ch):
        return A.Un("-", ch[0], meta_line(meta))

    def number(self, meta, ch):
        text = str(ch[0])
        return A.Lit(float(text) if "." in text or "e" in text or "E" in text else int(text), meta_line(meta))

    def boolean(self, meta, ch):
        return A.Lit(str(ch[0]).upper() == "TRUE", meta_line(meta))

    def var(self, meta, ch):
        return A.Var(str(ch[0]), meta_line(meta))

    def member(self, meta, ch):
        return A.Member(ch[0], str(ch[1]), meta_line(meta))
