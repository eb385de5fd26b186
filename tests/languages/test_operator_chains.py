"""The grammars parse binary operators as flat chains (all of KRL's; RAPID's and URScript's
logical and arithmetic ones, around their NOT and single comparison), and the builder nests them by
priority. They must nest as one rule per priority did: random expression trees are printed with
only the parentheses the language's priorities need, parsed back (by the interpreter's parser and
by the generated-code check) and compared; what the language forbids stays a syntax error."""

from __future__ import annotations

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from actgen.languages.krl import parser as krl
from actgen.languages.rapid import parser as rapid
from actgen.languages.urscript import parser as urscript
from actgen.robotcode import ast as A
from actgen.robotcode.errors import ProgramRefused
from actgen.robotcode.parsing import parse

ATOMIC = 99


class Language:
    """Priorities low to high: binary levels, the prefix NOT's level, the non-associative level."""

    def __init__(self, name, levels, not_word, not_level, compare_level, program, value, upper=True):
        self.name, self.not_word, self.not_level, self.compare_level = name, not_word, not_level, compare_level
        self.priority = {op: level for level, ops in enumerate(levels) for op in ops}
        self.program, self.value, self.upper = program, value, upper


def _krl_value(units):
    return units[0].body[0].value


def _rapid_value(units):
    return units[0][2][0].body[0].value


KRL = Language(
    "krl",
    [
        ["==", "<>", "<=", ">=", "<", ">"],
        ["OR", "B_OR"],
        ["EXOR", "B_EXOR"],
        ["AND", "B_AND"],
        ["+", "-"],
        ["*", "/", ":"],
    ],
    "NOT",
    ATOMIC,
    None,
    lambda e: f"DEF t()\nx = {e}\nEND\n",
    _krl_value,
)
RAPID = Language(
    "rapid",
    [["OR", "XOR"], ["AND"], [], ["=", "<>", "<", ">", "<=", ">="], ["+", "-"], ["*", "/", "DIV", "MOD"]],
    "NOT",
    2,
    3,
    lambda e: f"MODULE m\nPROC main()\nx := {e};\nENDPROC\nENDMODULE\n",
    _rapid_value,
)
URSCRIPT = Language(
    "urscript",
    [["or"], ["and"], [], ["==", "!=", "<", ">", "<=", ">="], ["+", "-"], ["*", "/", "%"]],
    "not",
    2,
    3,
    lambda e: f"def t():\n  x = {e}\nend\n",
    _krl_value,
    upper=False,
)
PARSERS = {"krl": (krl, "t.src"), "rapid": (rapid, "t.mod"), "urscript": (urscript, "t.script")}


def trees(language: Language) -> st.SearchStrategy:
    leaves = st.one_of(
        st.sampled_from(["a", "b", "c"]).map(lambda n: ("var", n)), st.integers(0, 9).map(lambda v: ("lit", v))
    )
    return st.recursive(
        leaves,
        lambda inner: st.one_of(
            st.tuples(st.just("bin"), st.sampled_from(sorted(language.priority)), inner, inner),
            st.tuples(st.just("un"), st.sampled_from([language.not_word, "-"]), inner),
        ),
        max_leaves=16,
    )


def text(language: Language, tree) -> tuple[str, int]:
    """Source with the fewest parentheses, and the priority of its top operator."""
    kind = tree[0]
    if kind in ("var", "lit"):
        return str(tree[1]), ATOMIC
    if kind == "un":
        inner, level = text(language, tree[2])
        if tree[1] == "-":
            return f"-{inner if level == ATOMIC else f'({inner})'}", ATOMIC
        level_needed = language.not_level
        return f"{tree[1]} {inner if level >= level_needed else f'({inner})'}", level_needed
    _, op, left, right = tree
    p = language.priority[op]
    (left_text, left_level), (right_text, right_level) = text(language, left), text(language, right)
    chains = p != language.compare_level  # left-associative; the comparison does not chain
    left_text = left_text if (left_level >= p if chains else left_level > p) else f"({left_text})"
    right_text = right_text if right_level > p else f"({right_text})"
    return f"{left_text} {op} {right_text}", p


def built(language: Language, tree):
    kind = tree[0]
    if kind == "var":
        return A.Var(tree[1], 0)
    if kind == "lit":
        return A.Lit(float(tree[1]) if language.name == "rapid" else tree[1], 0)
    if kind == "un":
        return A.Un(tree[1], built(language, tree[2]), 0)
    return A.Bin(tree[1].upper() if language.upper else tree[1], built(language, tree[2]), built(language, tree[3]), 0)


def without_lines(node):
    if isinstance(node, A.Bin):
        return A.Bin(node.op, without_lines(node.left), without_lines(node.right), 0)
    if isinstance(node, A.Un):
        return A.Un(node.op, without_lines(node.operand), 0)
    return A.Var(node.name, 0) if isinstance(node, A.Var) else A.Lit(node.value, 0)


# Statements one after another in a language's program: many expressions parsed in one program.
JOIN = {"krl": "\nx = ", "rapid": ";\nx := ", "urscript": "\n  x = "}


def both(language: Language, source: str) -> list:
    return parsed(language, language.program(source))


def parsed(language: Language, program: str) -> list:
    """The program's units by the interpreter's parser and by the generated-code check's."""
    module, file = PARSERS[language.name]
    if module is krl:
        return [krl.parse_units(program, file), krl.parse_units_fast(program, file)]
    tree_path = module._Builder(file).transform(parse(module.LANGUAGE, program, file))
    return [tree_path, module.parse_units_fast(program, file)]


@pytest.mark.parametrize("language", [KRL, RAPID, URSCRIPT], ids=lambda lang: lang.name)
def test_expressions_nest_by_the_languages_priorities(language):
    @settings(max_examples=60, deadline=None)  # random deep trees; every operator pair is the exhaustive test below
    @given(trees(language))
    def check(tree):
        source, _ = text(language, tree)
        expected = built(language, tree)
        for units in both(language, source):
            assert without_lines(language.value(units)) == expected, source

    check()


@pytest.mark.parametrize("language", [KRL, RAPID, URSCRIPT], ids=lambda lang: lang.name)
def test_every_pair_of_operators_nests_by_priority(language):
    """Each operator beside each other one, on either side, alone and under NOT and minus."""
    a, b, c = ("var", "a"), ("var", "b"), ("var", "c")
    trees = []
    for first in sorted(language.priority):
        for second in sorted(language.priority):
            shapes = [("bin", first, a, ("bin", second, b, c)), ("bin", second, ("bin", first, a, b), c)]
            shapes += [
                ("un", language.not_word, shapes[0]),
                ("bin", first, ("un", "-", a), ("un", language.not_word, b)),
            ]
            trees += shapes
    sources = [text(language, tree)[0] for tree in trees]
    # one statement per expression in one program (a program per expression cost most of the time)
    for units in parsed(language, language.program(JOIN[language.name].join(sources))):
        body = units[0][2][0].body if language.name == "rapid" else units[0].body
        assert len(body) == len(trees)
        for source, tree, statement in zip(sources, trees, body):
            assert without_lines(statement.value) == built(language, tree), source


@pytest.mark.parametrize(
    "language, source",
    [
        (RAPID, "a < b < c"),
        (RAPID, "a = NOT b"),
        (RAPID, "a + NOT b"),
        (RAPID, "-NOT a"),
        (URSCRIPT, "a < b < c"),
        (URSCRIPT, "a == not b"),
        (URSCRIPT, "a * not b"),
        (URSCRIPT, "-not a"),
    ],
)
def test_what_the_language_forbids_stays_a_syntax_error(language, source):
    with pytest.raises(ProgramRefused, match="syntax error"):
        both(language, source)


def test_a_chain_is_nested_left_to_right_and_keeps_its_lines():
    units = krl.parse_units("DEF t()\n\nx = a - b - c * d OR e\nEND\n", "t.src")
    value = units[0].body[0].value
    assert value.op == "OR" and value.left.op == "-" and value.left.left.op == "-"
    assert value.left.right.op == "*" and {value.line, value.left.line, value.left.right.line} == {3}
    program = "MODULE m\nPROC main()\nx := a\n  + b *\n  c;\nENDPROC\nENDMODULE\n"
    units = rapid._Builder("t.mod").transform(parse(rapid.LANGUAGE, program, "t.mod"))
    value = units[0][2][0].body[0].value
    assert (value.op, value.line, value.right.op, value.right.line) == ("+", 3, "*", 4)
