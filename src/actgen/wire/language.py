"""What a robot language is to actgen: one ``LanguageDescription`` per language folder.

The code generator, the parse check of generated code, the interpreter, the PC side of the link
and the CLI all read a language's facts here, declared once in ``languages/<name>/__init__.py``:
file suffixes, the wire encoding of poses, identifier and reserved-word rules, array base, I/O
numbers, its one grammar, the shape of its skill selector, and (imported on first use) its
code-generation backend and interpreter. The class sits in ``wire`` because the generator and the
interpreters (one floor up) both take a description; the folders that declare them sit above both.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from functools import cache
from pathlib import Path
from typing import Any

from actgen.wire.encodings import PoseEncoding, encoding
from actgen.wire.words import WordList, read_words

# Operator spellings: Python and URScript share one table; KRL and RAPID spell the logic words.
PY_OPERATORS: dict[str, str] = {
    op: op for op in ("and", "or", "not", "==", "!=", "<", "<=", ">", ">=", "+", "-", "*", "/", "%")
}
WORD_OPERATORS: dict[str, str] = {**PY_OPERATORS, "and": "AND", "or": "OR", "not": "NOT", "!=": "<>"}


@dataclass(frozen=True)
class CaseShape:
    """Where a selector's cases are: ``switch`` statements (KRL SWITCH, RAPID TEST) or the
    ``if``/``elif`` chain on ``subject == N`` inside routine ``routine`` (URScript); every case
    ends with a call of ``reply``; a call in ``motions`` moves the robot."""

    kind: str  # "switch" | "if_chain"
    reply: str
    motions: frozenset[str]
    routine: str | None = None
    subject: str = "cmd"
    in_place: str | None = None  # a motion to this variable stays where the robot is (KRL BCO run to $AXIS_ACT)


@dataclass(frozen=True)
class LanguageDescription:
    """One robot language; ``backend`` and ``interpreter`` are functions of the language's folder
    that import its generator backend and interpreter on first use (describing costs nothing)."""

    name: str  # target, controller and templates/<name>/ folder
    title: str  # as messages spell it
    suffixes: tuple[str, ...]  # program files the interpreter loads
    wire_encoding: str  # actgen.wire.encodings name of its pose values
    frame_encoding: str  # actgen.wire.protocol.Encoding value: how its messages are framed (xml, ascii, delimited)
    array_base: int
    max_ident: int  # longest identifier the generator emits
    case_insensitive: bool
    words_file: Path  # reserved words and predefined names (actgen.wire.words format)
    comment: str
    operators: Mapping[str, str]  # IR operator -> spelling
    true: str
    false: str
    io_range: tuple[int, int]  # digital I/O numbers the controller has
    grammar_file: Path  # the one grammar: interpreter and generated-code parse check
    case_shape: CaseShape
    backend: Callable[[], Any]  # -> the code-generation backend class (codegen RobotBackend)
    interpreter: Callable[[], Interpretation]  # -> parser and controller runtime
    decl_first: bool = False  # declarations before the first statement (KRL, RAPID)
    templates: Path | None = None  # template folder (default: actgen's templates/<name>/)

    def fold(self, name: str) -> str:
        return name.upper() if self.case_insensitive else name

    @property
    def encoding(self) -> PoseEncoding:
        return encoding(self.wire_encoding)

    @property
    def pose_size(self) -> int:
        return self.encoding.size

    def words(self) -> WordList:
        return read_words(self.words_file, self.name, self.case_insensitive)

    def grammar(self, positions: bool = True, callbacks: Any = None) -> Any:
        """The language's LALR parser, built on first use and kept for the process. ``callbacks``
        (an object with a method per rule, called with the rule's children) makes a parser that
        builds its result while it reduces, without positions: no tree is made and walked."""
        return _lark(self.grammar_file, positions and callbacks is None, callbacks)

    def interpretation(self) -> Interpretation:
        return self.interpreter()


@dataclass(frozen=True)
class Interpretation:
    """The interpreter side of a language: read a program file, parse generated text into its
    units (for the parse check), and make the controller runtime (``(bridge, **options)``)."""

    load: Callable[[Path], Any]
    units: Callable[[str, str], list]
    runtime: Callable[..., Any]


@cache
def _lark(path: Path, positions: bool, callbacks: Any = None) -> Any:
    """The interpreter's parser (lark's own tokens and trees), or with ``callbacks`` the check's:
    lark-cython's compiled LALR loop and lexer over the same grammar and tables (its tokens are
    not ``str``: builders test them with ``robotcode.parsing.is_token``), its reductions streamlined
    (``wire.lark_reduce``). The tables come from the user cache when an earlier process built them
    (``wire.lark_tables``)."""
    from actgen.wire.lark_tables import parser  # the parser library only when a program is parsed

    plugins = {}
    if callbacks is not None:
        try:
            import lark_cython
        except ImportError:  # a platform without its wheel: lark's own loop, the same results
            lark_cython = None
        plugins = lark_cython.plugins if lark_cython is not None else {}
    built = parser(path, propagate_positions=positions, transformer=callbacks, _plugins=plugins)
    if callbacks is not None:  # the check's parser: reductions without lark's Python layers
        from actgen.wire.lark_reduce import streamline

        streamline(built)
    return built
