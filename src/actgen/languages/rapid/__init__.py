"""ABB RAPID: the language's one description; backend and interpreter in this folder.

One ``.mod``; ``TEST`` dispatch; poses in mm and unit quaternions (w first); case-insensitive
names of at most 32 characters; arrays from 1; named signals aliased to ``DO_n``/``DI_n``.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from actgen.wire.language import WORD_OPERATORS, CaseShape, Interpretation, LanguageDescription

HERE = Path(__file__).resolve().parent


def backend() -> type:
    from actgen.languages.rapid.backend import RapidBackend

    return RapidBackend


def interpretation() -> Interpretation:
    from actgen.languages.rapid import parser

    return Interpretation(parser.load, parser.parse_units_fast, _runtime)


def _runtime(bridge: Any, **options: Any) -> Any:
    """The controller runtime, imported only when a program runs (not named ``runtime``: the
    submodule of that name would replace it on the package): the parse check of ``generate``
    needs the parser alone, not the interpreter's devices, cell and geometry."""
    from actgen.languages.rapid.runtime import RapidRuntime

    return RapidRuntime(bridge, **options)


LANGUAGE = LanguageDescription(
    name="rapid",
    title="RAPID",
    suffixes=(".mod", ".modx", ".prg"),
    wire_encoding="rapid",
    frame_encoding="delimited",
    array_base=1,
    max_ident=32,
    case_insensitive=True,
    words_file=HERE / "reserved_words.txt",
    comment="!",
    operators={**WORD_OPERATORS, "==": "=", "%": "MOD"},
    true="TRUE",
    false="FALSE",
    io_range=(0, 65535),
    grammar_file=HERE / "grammar.lark",
    case_shape=CaseShape("switch", "SendReply", frozenset({"MOVEJ", "MOVEL", "MOVEABSJ"})),
    backend=backend,
    interpreter=interpretation,
    decl_first=True,
)
