"""KUKA KRL (KSS 8.x): the language's one description; backend and interpreter in this folder.

``.src`` + ``.dat`` + the EthernetKRL channel XML; ``SWITCH`` dispatch; poses as FRAMEs in mm and
A/B/C degrees; case-insensitive names of at most 24 characters; arrays from 1; ``$OUT[1..4096]``.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from actgen.wire.language import WORD_OPERATORS, CaseShape, Interpretation, LanguageDescription

HERE = Path(__file__).resolve().parent


def backend() -> type:
    from actgen.languages.krl.backend import KrlBackend

    return KrlBackend


def interpretation() -> Interpretation:
    from actgen.languages.krl import parser

    return Interpretation(parser.load, parser.parse_units_fast, _runtime)


def _runtime(bridge: Any, **options: Any) -> Any:
    """The controller runtime, imported only when a program runs (not named ``runtime``: the
    submodule of that name would replace it on the package): the parse check of ``generate``
    needs the parser alone, not the interpreter's devices, cell and geometry."""
    from actgen.languages.krl.runtime import KrlRuntime

    return KrlRuntime(bridge, **options)


LANGUAGE = LanguageDescription(
    name="krl",
    title="KRL",
    suffixes=(".src",),
    wire_encoding="krl",
    frame_encoding="xml",
    array_base=1,
    max_ident=24,
    case_insensitive=True,
    words_file=HERE / "reserved_words.txt",
    comment=";",
    operators={k: v for k, v in WORD_OPERATORS.items() if k != "%"},
    true="TRUE",
    false="FALSE",
    io_range=(1, 4096),
    grammar_file=HERE / "grammar.lark",
    case_shape=CaseShape("switch", "SendReply", frozenset({"PTP", "LIN", "PTP_REL", "LIN_REL"}), in_place="$AXIS_ACT"),
    backend=backend,
    interpreter=interpretation,
    decl_first=True,
)
