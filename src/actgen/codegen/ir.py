"""The structured intermediate form every backend renders: expressions and statements.

The lowering builds it once per activity; backends only format it (identifiers, literals,
poses, comment syntax). Nothing in here depends on a target language.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass, field
from typing import Any

from actgen.errors import Diagnostic, SourceLocation
from actgen.wire.skilltable import Signature, SlotKind

# --- expressions ---------------------------------------------------------------------------------


@dataclass(frozen=True)
class Lit:
    """A literal from the model: bool, int, float, str, a pose dict or a list of poses."""

    value: Any
    kind: str = "any"


@dataclass(frozen=True)
class Param:
    """A parameter of the activity being generated (robot side: a slot of the command values)."""

    name: str
    kind: SlotKind | None = None


@dataclass(frozen=True)
class Var:
    """A variable the generated code declares (robot side) or a node output (Python side)."""

    name: str  # robot side: identifier seed (node path); Python side: node id
    kind: str = "any"  # bool | float | int | pose | any
    pin: str | None = None  # Python side: the output pin of node ``name``


@dataclass(frozen=True)
class Unary:
    op: str  # "not" | "-"
    operand: Expr


@dataclass(frozen=True)
class Binary:
    op: str  # == != < <= > >= + - * / % and or
    left: Expr
    right: Expr


Expr = Lit | Param | Var | Unary | Binary


# --- statements ----------------------------------------------------------------------------------


@dataclass(frozen=True)
class DeviceOp:
    """One device operation (a primitive's action node): motion, I/O, vision, frame arithmetic."""

    op: str
    args: dict[str, Expr]
    outputs: dict[str, Var]
    lane: str
    path: str  # node path from the generated unit, for comments and messages
    where: SourceLocation  # the action node's file and line (the model's own location, never parsed back)
    node: str = ""  # the action node's id


@dataclass(frozen=True)
class Call:
    """Python side: call another activity's function and keep its outputs under ``node``."""

    callee: str
    node: str
    args: dict[str, Expr]
    lane: str
    robot: bool  # the callee is a robot-lane case (sent over the protocol)


@dataclass(frozen=True)
class Assign:
    target: Var
    value: Expr


@dataclass(frozen=True)
class Signal:
    """Python side: ``send`` sets, ``accept`` waits for, a named signal between lanes."""

    action: str  # "send" | "accept"
    name: str
    path: str


@dataclass(frozen=True)
class If:
    cond: Expr
    then: tuple[Stmt, ...]
    orelse: tuple[Stmt, ...] = ()


@dataclass(frozen=True)
class Loop:
    """``flag = true; while flag: body; flag = cond; if flag: back``: one form every language has."""

    flag: Var
    body: tuple[Stmt, ...]
    cond: Expr
    back: tuple[Stmt, ...] = ()


@dataclass(frozen=True)
class Parallel:
    """Python side: fork/join branches run concurrently; the robot side never sees one."""

    branches: tuple[tuple[Stmt, ...], ...]


@dataclass(frozen=True)
class Comment:
    text: str


Stmt = DeviceOp | Call | Assign | Signal | If | Loop | Parallel | Comment


def walk(stmts: tuple[Stmt, ...]) -> Iterator[Stmt]:
    """Every statement of a body, nested ones included, in program order."""
    for stmt in stmts:
        yield stmt
        if isinstance(stmt, If):
            yield from walk(stmt.then)
            yield from walk(stmt.orelse)
        elif isinstance(stmt, Loop):
            yield from walk(stmt.body)
            yield from walk(stmt.back)
        elif isinstance(stmt, Parallel):
            for branch in stmt.branches:
                yield from walk(branch)


# --- units of generation -------------------------------------------------------------------------


@dataclass(frozen=True)
class Case:
    """One case of the robot's skill selector: a robot-lane activity, fully inlined."""

    signature: Signature
    doc: str
    body: tuple[Stmt, ...]
    outputs: tuple[tuple[str, Expr | None], ...]  # output name -> value at the end of the case
    variables: tuple[Var, ...]
    where: SourceLocation
    origins: tuple[tuple[str, tuple[SourceLocation, str]], ...] = ()  # variable -> (location, node id) of its node


@dataclass(frozen=True)
class PyFunction:
    """One activity as a Python function of the task controller."""

    name: str
    layer: str
    doc: str
    parameters: tuple[tuple[str, Any, bool], ...]  # name, default, has_default
    body: tuple[Stmt, ...]
    outputs: tuple[tuple[str, Expr | None], ...]
    case_id: int | None  # set when the whole activity runs on the robot
    where: SourceLocation
    robot_only: bool = False  # every node in the robot lane (with or without a case)
    roles: tuple[str, ...] = ()  # a skill's effect on the world state (actgen.recipe.conditions.skill_roles)


@dataclass
class Program:
    """Everything the backends render for one library and cell."""

    cases: list[Case] = field(default_factory=list)
    functions: list[PyFunction] = field(default_factory=list)
    signatures: list[Signature] = field(default_factory=list)
    retired: dict[str, int] = field(default_factory=dict)
    library_hash: int = 0
    warnings: list[Diagnostic] = field(default_factory=list)
