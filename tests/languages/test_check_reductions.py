"""The check's parser reduces without lark's Python layers (``wire.lark_reduce.streamline``): a
unit step is one C call, a child filter that only picks children is one closure, the parse table
names identity-hashed rule keys, and what it builds and refuses is what the same grammar builds
and refuses without the rewrite."""

from __future__ import annotations

import operator
import subprocess
import sys
from pathlib import Path

import lark
import pytest
from lark import Transformer

from actgen.languages.krl import LANGUAGE as KRL
from actgen.languages.krl import parser as krl
from actgen.languages.rapid import LANGUAGE as RAPID
from actgen.languages.rapid import parser as rapid
from actgen.languages.urscript import LANGUAGE as URSCRIPT
from actgen.languages.urscript import parser as urscript
from actgen.robotcode.parsing import _inline_parser
from actgen.wire import lark_tables
from actgen.wire.lark_reduce import RuleKey, streamline

ROOT = Path(__file__).resolve().parents[2]

# every shape the rewrite reads: a ?rule of one symbol, of one kept symbol among tokens, of several
# children; an aliased ?rule alternative; an inlined _rule; [optional] placeholders; a plain rule;
# a repetition (its steps extend one tree) with a dropped token among its items, empty or not
GRAMMAR = r"""
start: stmt+
?stmt: expr ";"
     | "let" NAME "=" expr ";"       -> let
     | "call" NAME "(" [args] ")" ";" -> call
     | "{" (stmt | ",")* "}"           -> block
_args: expr ("," expr)*
args: _args
?expr: term
     | expr "+" term                  -> add
?term: atom
     | "-" term                       -> neg
?atom: NUMBER                          -> number
     | NAME                           -> var
     | "(" expr ")"
     | "[" [expr] "]"                 -> box
NAME: /[a-z]+/
NUMBER: /[0-9]+/
%ignore " "
"""
TEXTS = ["1;", "let a = (((2)));", "call f(1, -a, (b + 3));", "call g();", "[];[4 + x];", "- - 5 + (6);"]
TEXTS += ["{}", "{ 1; , 2; { x; } ,, }", "{,} { let b = 3; call h(b); }"]
BROKEN = ["let = 1;", "call f(1,);", "(1;", "1 + ;", "[1 2];", "{ 1; ", "{ 1 }", "{ , 2; } }"]


class Build(Transformer):
    """Tuples with their rule's name, so that any child lost, added or reordered shows."""

    def __default__(self, data, children, meta):
        return (str(data), *children)


class Callbacks:
    """The check's way in: one method per rule, called with the rule's children."""

    def __getattr__(self, name):
        if not name.islower() or name.startswith("_"):  # a rule's name, not a terminal's or a dunder
            raise AttributeError(name)
        return lambda children: (name, *children)


def _outcome(parser, text):
    try:
        return "ok", parser.parse(text)
    except lark.exceptions.UnexpectedInput as exc:
        return "refused", type(exc).__name__, exc.line, exc.column


def _parsers(tmp_path: Path):
    """The toy grammar as the check loads it (tables from the cache) and built in process."""
    path = tmp_path / "toy.lark"
    path.write_text(GRAMMAR)
    built = lark.Lark(GRAMMAR, parser="lalr", maybe_placeholders=True, transformer=Callbacks())
    loaded = lark_tables.parser(path, transformer=Callbacks())
    return built, loaded


def test_streamlined_parsers_build_and_refuse_as_before(tmp_path, monkeypatch):
    monkeypatch.setenv("ACTGEN_CACHE_DIR", str(tmp_path / "cache"))
    for parser, reference in zip(_parsers(tmp_path), _parsers(tmp_path)):
        shortened, repointed = streamline(parser)
        assert shortened >= 4 and repointed > 0  # number, var, the one-symbol expr/term and the "(" expr ")"
        for text in TEXTS + BROKEN:
            assert _outcome(parser, text) == _outcome(reference, text), text
        tree = lark.Lark(GRAMMAR, parser="lalr", maybe_placeholders=True)
        for text in TEXTS:  # and the same as lark's own tree, transformed afterwards
            assert parser.parse(text) == Build().transform(tree.parse(text)), text


def test_a_rule_that_can_return_more_than_one_child_keeps_its_wrappers(tmp_path, monkeypatch):
    monkeypatch.setenv("ACTGEN_CACHE_DIR", str(tmp_path / "cache"))
    parser = _parsers(tmp_path)[1]
    streamline(parser)
    quick = {key.rule.origin.name for key, cb in parser._callbacks.items() if isinstance(cb, operator.itemgetter)}
    assert {"expr", "term", "atom", "stmt"} <= quick
    assert "start" not in quick and "args" not in quick  # several children: not a single child
    keyed = [(key.rule, cb) for key, cb in parser._callbacks.items() if isinstance(key, RuleKey)]
    filters = {rule.alias or rule.origin.name: type(cb).__name__ for rule, cb in keyed}
    assert filters["let"] == filters["add"] == "function"  # children picked by one closure, then built
    assert filters["call"] == filters["box"] == "ChildFilterLALR"  # a placeholder: lark's own filter
    assert parser.parse("(7);") == ("start", ("number", "7"))  # the kept child, not the parenthesis
    steps = [cb for rule, cb in keyed if rule.origin.name.startswith("__") and rule.expansion[0] == rule.origin]
    assert steps and all(type(cb).__name__ == "function" for cb in steps)  # extend the tree, no new one
    blocks = [cb for rule, cb in keyed if rule.alias == "block" and len(rule.expansion) == 3]
    assert blocks and type(blocks[0]).__name__ == "function"  # the inlined repetition's children, built
    assert parser.parse("{ 1; , { } 2; }") == ("start", ("block", ("number", "1"), ("block",), ("number", "2")))


def test_streamline_is_applied_once_and_leaves_an_unknown_object_alone(tmp_path, monkeypatch):
    monkeypatch.setenv("ACTGEN_CACHE_DIR", str(tmp_path / "cache"))
    parser = _parsers(tmp_path)[1]
    first = streamline(parser)
    assert first[0] > 0 and streamline(parser) == (0, 0)
    assert streamline(object()) == (0, 0)


@pytest.mark.parametrize(
    "language, module", [(KRL, krl), (RAPID, rapid), (URSCRIPT, urscript)], ids=["krl", "rapid", "urscript"]
)
def test_the_checks_parser_of_every_language_is_streamlined(language, module):
    parser, _ = _inline_parser(language, module._Builder)
    reduces = [arg for actions in parser.parser.parser._parse_table.states.values() for _, arg in actions.values()]
    rules = [arg for arg in reduces if not isinstance(arg, int)]
    assert rules and all(isinstance(arg, RuleKey) for arg in rules)
    quick = [
        cb for key, cb in parser._callbacks.items() if isinstance(key, RuleKey) and type(cb) is operator.itemgetter
    ]
    assert len(quick) >= 8  # the expression tiers' unit steps among them


def test_lowering_and_the_check_import_neither_the_device_bridge_nor_the_recipe_model():
    """Code generation reads the skills' roles and parses robot code: the interpreter's device
    bridge (numpy, geometry) and the recipe model (pydantic) are left to the commands that use them."""
    code = (
        "import sys\n"
        "from actgen.library import Library\n"
        "from actgen.codegen.lowering import lower\n"
        "from actgen.languages.krl import LANGUAGE, parser\n"
        f"library = Library.load([{str(ROOT / 'activity_models')!r}])\n"
        "program = lower(library, 'robot', {})\n"
        f"parser.parse_units_fast(open({str(ROOT / 'generated/krl/actgen_selector.src')!r}).read(), 'x.src')\n"
        "assert program.cases and program.functions\n"
        "print(sorted(m for m in ('actgen.robotcode.device', 'actgen.recipe.model', 'numpy') if m in sys.modules))\n"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == "[]"
