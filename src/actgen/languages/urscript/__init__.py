"""Universal Robots URScript: the language's one description; backend and interpreter here.

One ``.script``; ``if``/``elif`` dispatch inside ``dispatch``; poses in m and rotation vectors;
case-sensitive names (actgen emits at most 63 characters); lists from 0; digital outputs 0..7.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from actgen.wire.language import PY_OPERATORS, CaseShape, Interpretation, LanguageDescription

HERE = Path(__file__).resolve().parent


def backend() -> type:
    from actgen.languages.urscript.backend import UrscriptBackend

    return UrscriptBackend


def interpretation() -> Interpretation:
    from actgen.languages.urscript import parser

    return Interpretation(parser.load, parser.parse_units_fast, _runtime)


def _runtime(bridge: Any, **options: Any) -> Any:
    """The controller runtime, imported only when a program runs (not named ``runtime``: the
    submodule of that name would replace it on the package): the parse check of ``generate``
    needs the parser alone, not the interpreter's devices, cell and geometry."""
    from actgen.languages.urscript.runtime import UrRuntime

    return UrRuntime(bridge, **options)


LANGUAGE = LanguageDescription(
    name="urscript",
    title="URScript",
    suffixes=(".script", ".urscript"),
    wire_encoding="urscript",
    frame_encoding="ascii",
    array_base=0,
    max_ident=63,
    case_insensitive=False,
    words_file=HERE / "reserved_words.txt",
    comment="#",
    operators=PY_OPERATORS,
    true="True",
    false="False",
    io_range=(0, 7),
    grammar_file=HERE / "grammar.lark",
    case_shape=CaseShape("if_chain", "send_reply", frozenset({"movej", "movel"}), routine="dispatch"),
    backend=backend,
    interpreter=interpretation,
)
