"""Parse every generated robot file with its language's one grammar and check the selector.

The generator runs this before anything is written: a program that does not parse, misses a case,
has a case that can end without replying, or moves the robot outside a case is never deployed.
The grammar and the tree builder are the interpreter's own (``LanguageDescription.interpretation``),
so generated code is checked against exactly what the interpreter will load; the structure check
reads the interpreter's syntax tree (``robotcode.ast``) through the language's ``CaseShape``.
"""

from __future__ import annotations

from collections.abc import Iterable
from typing import Any

from actgen.errors import ActgenError, InputError
from actgen.robotcode import ast as A
from actgen.robotcode.checks import walk
from actgen.wire.language import CaseShape, LanguageDescription


class GeneratedCodeError(ActgenError):
    """Generated code failed its own parse or structure check: a generator bug, exit code 3."""


def parse(language: LanguageDescription, text: str, name: str = "<generated>") -> list:
    """The file's units (routines, data) as the interpreter builds them; a syntax error is a
    ``GeneratedCodeError`` naming the line."""
    try:
        return language.interpretation().units(text, name)
    except InputError as exc:  # the interpreter's ProgramRefused: file, line and what was expected
        line = getattr(exc, "line", None)
        lines = text.splitlines()
        shown = lines[line - 1].strip()[:120] if isinstance(line, int) and 0 < line <= len(lines) else ""
        raise GeneratedCodeError(f"{name}:{line}: does not parse as {language.name}: {shown}") from None


def cases(language: LanguageDescription, units: list) -> dict[int, tuple[A.Stmt, ...]]:
    """Case number -> body of every selector case in ``units``."""
    shape = language.case_shape
    return _switch_cases(units) if shape.kind == "switch" else _chain_cases(units, shape, language.fold)


def _switch_cases(units: list) -> dict[int, tuple[A.Stmt, ...]]:
    """The walk does not enter a case body (``inside``): a case is a selector's, not a statement's
    nested in another case, and the bodies, most of the program, are not read twice."""
    found: dict[int, tuple[A.Stmt, ...]] = {}
    inside: set[int] = set()
    for node in walk(units, inside):
        if isinstance(node, A.Switch):
            for values, body in node.cases:
                numbers = [n for n in map(_integer, values) if n is not None]
                found.update(dict.fromkeys(numbers, body))
                if numbers:
                    inside.add(id(body))
    return found


def _chain_cases(units: list, shape: CaseShape, fold: Any) -> dict[int, tuple[A.Stmt, ...]]:
    found: dict[int, tuple[A.Stmt, ...]] = {}
    inside: set[int] = set()  # as in _switch_cases: case bodies are not entered, by either walk
    for routine in walk(units, inside):
        if not isinstance(routine, A.Routine) or fold(routine.name) != fold(shape.routine or ""):
            continue
        for node in walk(routine.body, inside):
            if isinstance(node, A.If):
                for cond, body in node.branches:
                    number = _case_number(cond, shape.subject)
                    if number is not None:
                        found[number] = body
                        inside.add(id(body))
    return found


def _case_number(cond: Any, subject: str) -> int | None:
    """``subject == N`` -> N."""
    if not isinstance(cond, A.Bin) or cond.op != "==" or not isinstance(cond.left, A.Var) or cond.left.name != subject:
        return None
    return _integer(cond.right)


def _integer(node: Any) -> int | None:
    """The value of an integer literal (RAPID reads every number as ``num``: 3.0 is case 3)."""
    if isinstance(node, A.Lit) and isinstance(node.value, (int, float)) and not isinstance(node.value, bool):
        return int(node.value) if float(node.value).is_integer() else None
    return None


def always_replies(body: tuple[A.Stmt, ...], reply: str, fold: Any = str) -> bool:
    """Every path through ``body`` ends with a call of ``reply``."""
    stmts = [s for s in body if not isinstance(s, A.Decl)]
    if not stmts:
        return False
    last = stmts[-1]
    if isinstance(last, A.CallStmt):
        return fold(last.call.name) == fold(reply)
    if isinstance(last, A.If):
        return (
            bool(last.orelse)
            and all(always_replies(b, reply, fold) for _, b in last.branches)
            and always_replies(last.orelse, reply, fold)
        )
    return False


def motions(node: Any, language: LanguageDescription, skip: frozenset[int] = frozenset()) -> list[A.CallStmt]:
    """The motion statements in ``node`` (not in the parts ``skip`` names by ``id``)."""
    shape, fold = language.case_shape, language.fold
    moves = {fold(m) for m in shape.motions}
    found = [n for n in walk(node, skip) if isinstance(n, A.CallStmt) and fold(n.call.name) in moves]
    return [n for n in found if not _in_place(n.call, shape, fold)]


def _in_place(call: A.Call, shape: CaseShape, fold: Any) -> bool:
    target = call.args[0].value if call.args else None
    return shape.in_place is not None and isinstance(target, A.Var) and fold(target.name) == fold(shape.in_place)


def check_selector(
    language: LanguageDescription, units: list, case_ids: Iterable[int], name: str = "<generated>"
) -> None:
    """Every skill has a case, every case replies on every path, no motion outside a case."""
    shape = language.case_shape
    found = cases(language, units)
    problems = []
    missing = sorted(set(case_ids) - set(found))
    if missing:
        problems.append(f"no case for skill id(s) {', '.join(map(str, missing))}")
    for number, body in sorted(found.items()):
        if not always_replies(body, shape.reply, language.fold):
            problems.append(f"case {number} can end without {shape.reply}")
    outside = motions(units, language, skip=frozenset(id(body) for body in found.values()))
    if outside:
        problems.append(f"{len(outside)} motion statement(s) outside a case")
    if problems:
        raise GeneratedCodeError(f"{name}: generated {language.name} skill selector is unsafe: " + "; ".join(problems))
