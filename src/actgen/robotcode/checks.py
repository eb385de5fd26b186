"""Checks a controller makes before it selects a program: every problem is reported, none runs.

Unknown instructions and functions, undeclared variables (KRL, RAPID), identifiers longer than
the language allows or spelled like one of its reserved words (case-insensitively in KRL and
RAPID), declarations after the first instruction (KRL), statements the interpreter does not
support. All are collected with their lines and raised as one ``ProgramRefused``.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Iterator
from collections.abc import Set as AbstractSet
from typing import Any

from actgen.robotcode import ast as A
from actgen.robotcode.core import Semantics
from actgen.robotcode.errors import ProgramError, ProgramRefused


def walk(node: Any, skip: AbstractSet[int] = frozenset()) -> Iterator[Any]:
    """Every syntax node inside ``node`` (itself included), depth first, in program order; not
    into the nodes or statement tuples whose ``id`` is in ``skip``. A node's parts are visited
    after it is yielded, so a caller may add them to ``skip`` (a set) to pass them by."""
    stack = [node]
    while stack:
        item = stack.pop()
        if skip and id(item) in skip:
            continue
        if isinstance(item, (tuple, list)):
            stack.extend(reversed(item))
            continue
        names = _FIELDS.get(type(item))
        if names is None:
            if not dataclasses.is_dataclass(item) or isinstance(item, type):
                continue
            names = _FIELDS.setdefault(type(item), tuple(f.name for f in dataclasses.fields(item)))
        yield item
        for name in reversed(names):
            child = getattr(item, name)
            if child is not None and not isinstance(child, _LEAVES):
                stack.append(child)


_FIELDS: dict[type, tuple[str, ...]] = {}  # a node class -> its field names (dataclasses.fields is slow)
_LEAVES = (str, int, float, bool)


def check(program: A.Program, dialect: Semantics, system_names: set[str], decl_first: bool = False) -> None:
    """Raise ``ProgramRefused`` listing every problem of ``program``; return when there is none."""
    fold = dialect.fold
    problems: list[ProgramError] = []

    def problem(message: str, file: str, line: int | None, code: str) -> None:
        problems.append(ProgramError(message, file, line, code))

    global_names = {fold(n) for n in system_names} | set(dialect.constants)
    for stmt in program.globals:
        if isinstance(stmt, A.Decl):
            _identifier(stmt.name, dialect, program.files.get("dat", program.file), stmt.line, problem)
            global_names.add(fold(stmt.name))
    global_names |= _assigned(program.top, fold) if not dialect.declarations_required else set()
    for stmt in walk(program.globals):
        if isinstance(stmt, A.Unsupported):
            problem(
                f"unsupported statement: {stmt.text}", program.files.get("dat", program.file), stmt.line, "unsupported"
            )
    for routine in program.routines.values():
        _identifier(routine.name, dialect, routine.file, routine.line, problem)
        _check_routine(program, routine, dialect, global_names, decl_first, problem)
    if program.top:
        top = A.Routine("<top>", (), program.top, file=program.file)
        _check_routine(program, top, dialect, global_names, False, problem)
    if problems:
        unique = {(p.file, p.line, p.message): p for p in problems}  # a URScript program body is also its function
        raise ProgramRefused.of(sorted(unique.values(), key=lambda p: (p.file, p.line or 0)))


def _identifier(name: str, dialect: Semantics, file: str, line: int | None, problem) -> None:
    if dialect.fold(name) in dialect.reserved:
        problem(
            f"{name!r} is a reserved word of {dialect.name.upper() if dialect.name != 'urscript' else 'URScript'}; "
            "it cannot name a routine, parameter or variable",
            file,
            line,
            "reserved-word",
        )
    limit = dialect.max_identifier
    if limit is not None and len(name) > limit:
        problem(
            f"identifier {name!r} has {len(name)} characters; at most {limit} are allowed",
            file,
            line,
            "identifier-length",
        )


def _assigned(body: Any, fold) -> set[str]:
    names = set()
    for node in walk(body):
        if isinstance(node, A.Assign) and isinstance(node.target, A.Var):
            names.add(fold(node.target.name))
        elif isinstance(node, A.For):
            names.add(fold(node.var))
        elif isinstance(node, A.Decl):
            names.add(fold(node.name))
    return names


def _check_routine(
    program: A.Program, routine: A.Routine, dialect: Semantics, global_names: set[str], decl_first: bool, problem
) -> None:
    fold = dialect.fold
    file = routine.file or program.file
    params = {fold(p.name) for p in routine.params}
    for param in routine.params:
        _identifier(param.name, dialect, file, getattr(param, "line", None) or routine.line, problem)
    local = set(params)
    declared: set[str] = set()
    seen_statement = False
    for stmt in routine.body:
        if isinstance(stmt, A.Decl):
            if decl_first and seen_statement:
                problem(f"declaration of {stmt.name} after the first instruction", file, stmt.line, "declaration-order")
            if fold(stmt.name) in declared or (fold(stmt.name) in local and fold(stmt.name) not in params):
                problem(f"{stmt.name} is declared twice", file, stmt.line, "duplicate")
            declared.add(fold(stmt.name))
            _identifier(stmt.name, dialect, file, stmt.line, problem)
            local.add(fold(stmt.name))
        else:
            seen_statement = True
    if not dialect.declarations_required:
        local |= _assigned(routine.body, fold)
    if dialect.for_declares:
        local |= {fold(n.var) for n in walk(routine.body) if isinstance(n, A.For)}
    known = local | global_names
    bodies = [routine.body, routine.error_handler or ()]
    for node in walk(bodies):
        if isinstance(node, A.Var) and fold(node.name) not in known:
            problem(f"variable {node.name!r} is not declared", file, node.line, "undeclared")
        elif isinstance(node, A.For) and dialect.declarations_required and fold(node.var) not in known:
            problem(f"loop counter {node.var!r} is not declared", file, node.line, "undeclared")
        elif isinstance(node, A.Call):
            key = fold(node.name)
            if key in dialect.unsupported:
                problem(f"unsupported statement: {node.name}", file, node.line, "unsupported")
            elif key not in program.routines and key not in dialect.builtins:
                problem(f"unknown instruction or function {node.name!r}", file, node.line, "unknown-instruction")
        elif isinstance(node, A.Unsupported):
            problem(f"unsupported statement: {node.text}", file, node.line, "unsupported")
