"""The generated-code check parses with lark-cython and builds while it reduces
(``robotcode.parsing.parse_built``); the interpreter builds from lark's tree. Both must accept the
same programs, build the same syntax tree (no lexer token left inside it: the check's tokens are
not ``str``), and refuse the same broken text with the same message and line."""

from __future__ import annotations

import dataclasses
import subprocess
import sys
from pathlib import Path

import pytest

from actgen.languages.krl import LANGUAGE as KRL
from actgen.languages.krl import parser as krl
from actgen.languages.rapid import LANGUAGE as RAPID
from actgen.languages.rapid import parser as rapid
from actgen.languages.urscript import LANGUAGE as URSCRIPT
from actgen.languages.urscript import parser as urscript
from actgen.robotcode.errors import ProgramRefused
from actgen.robotcode.parsing import is_token, parse

ROOT = Path(__file__).resolve().parents[2]
LANGUAGES = {".src": (KRL, krl), ".dat": (KRL, krl), ".mod": (RAPID, rapid), ".script": (URSCRIPT, urscript)}
PROGRAMS = sorted(
    p for folder in ("tests/data/robotcode", "generated") for p in (ROOT / folder).rglob("*") if p.suffix in LANGUAGES
)


def tree_path(path: Path, text: str) -> list:
    language, module = LANGUAGES[path.suffix]
    return module._Builder(str(path)).transform(parse(language, text, str(path), positions=False))


def same(a, b, where="") -> None:
    """Equal values of exactly the same types, all the way down (a token equals its text)."""
    assert not is_token(b), f"a lexer token left in the syntax tree at {where}: {b!r}"
    assert type(a) is type(b), f"{where}: {type(a).__name__} != {type(b).__name__}"
    if dataclasses.is_dataclass(a):
        for field in dataclasses.fields(a):
            same(getattr(a, field.name), getattr(b, field.name), f"{where}.{field.name}")
    elif isinstance(a, (list, tuple)):
        assert len(a) == len(b), where
        for k, (x, y) in enumerate(zip(a, b)):
            same(x, y, f"{where}[{k}]")
    elif isinstance(a, dict):
        assert a.keys() == b.keys(), where
        for key in a:
            same(a[key], b[key], f"{where}[{key!r}]")
    else:
        assert a == b, where


def test_the_corpus_is_there():
    assert {p.suffix for p in PROGRAMS} == set(LANGUAGES) and len(PROGRAMS) >= 16


@pytest.mark.parametrize("path", PROGRAMS, ids=lambda p: str(p.relative_to(ROOT)))
def test_the_check_builds_the_interpreters_syntax_tree(path):
    text = path.read_text(encoding="utf-8", errors="replace")
    same(tree_path(path, text), LANGUAGES[path.suffix][1].parse_units_fast(text, str(path)), path.name)


def _broken(text: str) -> dict[str, str]:
    """Damage a program as a template bug would: a line lost, a stray character, cut short."""
    lines = text.splitlines()
    middle = len(lines) // 2
    return {
        "line lost": "\n".join(lines[:middle] + lines[middle + 1 :]),
        "stray character": "\n".join(lines[:middle] + [lines[middle] + " ?@"] + lines[middle + 1 :]),
        "cut short": "\n".join(lines[: middle + 1]),
        "keyword doubled": "\n".join(lines[:middle] + [lines[middle], lines[middle]] + lines[middle + 1 :])
        if lines[middle].strip().upper().startswith(("IF", "WHILE", "FOR", "if", "while"))
        else text.replace("(", "((", 1),
    }


@pytest.mark.parametrize("path", PROGRAMS, ids=lambda p: str(p.relative_to(ROOT)))
def test_the_check_refuses_broken_text_as_the_interpreter_does(path):
    text = path.read_text(encoding="utf-8", errors="replace")
    fast = LANGUAGES[path.suffix][1].parse_units_fast
    refused = 0
    for damage, broken in _broken(text).items():
        try:
            expected = tree_path(path, broken)
        except ProgramRefused as exc:
            with pytest.raises(ProgramRefused) as caught:
                fast(broken, str(path))
            assert (str(caught.value), caught.value.line) == (str(exc), exc.line), damage
            refused += 1
        else:
            same(expected, fast(broken, str(path)), damage)
    assert refused >= 1  # at least one damage is a syntax error in every program


def test_without_lark_cython_the_check_uses_lark_and_builds_the_same_tree():
    """Where lark-cython has no wheel, the check falls back to lark's own loop (same tables)."""
    code = (
        "import sys; sys.modules['lark_cython'] = None\n"
        "from pathlib import Path\n"
        "from actgen.languages.krl import LANGUAGE, parser\n"
        "from actgen.robotcode.parsing import parse, _inline_parser\n"
        f"text = Path({str(ROOT / 'generated/krl/actgen_selector.src')!r}).read_text()\n"
        "fast = parser.parse_units_fast(text, 'x.src')\n"
        "assert fast == parser._Builder('x.src').transform(parse(LANGUAGE, text, 'x.src', positions=False))\n"
        "print(type(_inline_parser(LANGUAGE, parser._Builder)[0].parser.parser).__module__)\n"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip().startswith("lark.")


def test_the_check_uses_the_compiled_parser_where_it_is_installed():
    from actgen.robotcode.parsing import _inline_parser

    for language, module in ((KRL, krl), (RAPID, rapid), (URSCRIPT, urscript)):
        assert type(_inline_parser(language, module._Builder)[0].parser.parser).__module__ == "lark_cython.lark_cython"


@pytest.mark.parametrize(
    "suffix, text",
    [
        (".src", "DEF a()\n  x = 1.5\n  y = 1.5\n  z = 15\n  x = y\nEND\n"),
        (
            ".mod",
            "MODULE m\n  PROC a()\n    x := 1.5;\n    y := 1.5;\n    z := 15;\n    x := y;\n  ENDPROC\nENDMODULE\n",
        ),
        (".script", "def a():\n  x = 1.5\n  y = 1.5\n  z = 15\n  x = y\nend\n"),
    ],
    ids=["krl", "rapid", "urscript"],
)
def test_the_check_makes_a_leaf_once_per_text_and_parse(suffix, text):
    """Equal token texts share one frozen node within a parse (``Builder.LEAVES``), other texts
    do not, and the next parse makes its own: the tree equals the interpreter's either way."""
    module = LANGUAGES[suffix][1]

    def assigns() -> list:
        unit = module.parse_units_fast(text, "x")[0]
        routine = unit[2][0] if isinstance(unit, tuple) else unit  # RAPID: (module, data, routines)
        return [s for s in routine.body if hasattr(s, "value")]

    body, again = assigns(), assigns()
    assert body[0].value is body[1].value and body[0].value != body[2].value  # 1.5 twice, then 15
    assert body[3].value is body[1].target and body[0].target is body[3].target  # y read, x written
    assert body[0].value is not again[0].value and body == again
    same(tree_path(Path("x" + suffix), text), module.parse_units_fast(text, "x" + suffix))
