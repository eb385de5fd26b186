"""The small world state of a task tree, and the rules of skill pre- and postconditions over it.

One module for every party that reasons about it: ``recipe validate`` walks the tree with it
statically (``actgen.recipe.conditions`` derives each skill's *roles* from its activity), and both
runners track it at run time with ``World``: the task interpreter (``actgen.runtime.tree_run``)
and the generated Python task controller (``actgen.wire.support``, its roles written into the
generated module). A skill's roles say what it does to the world:

- ``grip`` (it runs the gripper's grip operation): needs an empty gripper, ends holding its part;
- ``release`` (only lets go): needs its part held, ends with the gripper empty, the part at target;
- ``localize`` (it estimates a pose): ends with its part localized.

A skill that takes an earlier skill's output (``output_of``) needs that skill to have succeeded;
a failed skill leaves the world as it found it. Facts are tuples: ``("holding", P)``,
``("empty",)``, ``("localized", P)``, ``("at_target", P)`` and ``("ok", ORDER)``. A ``State`` maps
facts to ``True``, ``False`` or ``None`` (unknown: paths through the tree disagree); the run-time
state is the same class, never unknown.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass, field
from typing import Any, NamedTuple

GRIP, RELEASE, LOCALIZE = "grip", "release", "localize"
Fact = tuple


def describe(fact: Fact) -> str:
    """A fact as the docs write it: ``holding(block/block_1|assembly)``."""
    if fact[0] == "empty":
        return "gripper empty"
    if fact[0] == "ok":
        return f"skill {fact[1]} succeeded"
    return f"{fact[0]}({fact[1]})"


@dataclass
class State:
    """The world state: facts that are true, false or unknown (None); absent facts are false,
    except ``("empty",)``, which starts true (the gripper holds nothing)."""

    facts: dict[Fact, bool | None] = field(default_factory=dict)

    def get(self, fact: Fact) -> bool | None:
        if fact in self.facts:
            return self.facts[fact]
        return fact == ("empty",)

    def copy(self) -> State:
        return State(dict(self.facts))

    def apply(self, effects: Mapping[Fact, bool]) -> State:
        result = self.copy()
        result.facts.update(effects)
        return result

    def join(self, other: State | None) -> State:
        """What is known after either of two paths: facts they agree on, the rest unknown (only
        the facts whose entries differ are looked at: states along a long sequence share most)."""
        if other is None:
            return self.copy()
        result = dict(self.facts)
        for fact, _value in self.facts.items() ^ other.facts.items():
            mine, theirs = self.get(fact), other.get(fact)
            result[fact] = mine if mine == theirs else None
        return State(result)

    def same(self, other: State) -> bool:
        return all(self.get(f) == other.get(f) for f, _v in self.facts.items() ^ other.facts.items())


def join_all(states: Iterable[State | None]) -> State | None:
    result: State | None = None
    for state in states:
        if state is not None:
            result = state.copy() if result is None else result.join(state)
    return result


@dataclass(frozen=True)
class SkillConditions:
    """What a skill needs (``pre``: facts that must be true) and what it makes true or false."""

    pre: tuple[Fact, ...]
    post: tuple[tuple[Fact, bool], ...]

    def unmet(self, state: State) -> list[tuple[Fact, bool | None]]:
        """The preconditions that are not true in ``state``, with their value (False or None)."""
        return [(fact, state.get(fact)) for fact in self.pre if state.get(fact) is not True]

    def effects(self) -> dict[Fact, bool]:
        return dict(self.post)


def output_sources(parameters: Mapping[str, Any]) -> list[int]:
    """Orders of the skills whose outputs a skill's parameters take."""
    found = []
    for value in parameters.values():
        if isinstance(value, dict) and isinstance(value.get("output_of"), dict):
            order = value["output_of"].get("order")
            if isinstance(order, int) and not isinstance(order, bool):
                found.append(order)
    return found


def conditions_of(roles: Iterable[str], part: str, order: int, parameters: Mapping[str, Any]) -> SkillConditions:
    """The conditions of one recipe skill with these roles, this part and these parameters."""
    roles = set(roles)
    pre: list[Fact] = [("ok", source) for source in output_sources(parameters)]
    post: list[tuple[Fact, bool]] = [(("ok", order), True)]
    if LOCALIZE in roles:
        post.append((("localized", part), True))
    if GRIP in roles:
        pre.append(("empty",))
        post += [(("holding", part), True), (("empty",), False), (("at_target", part), False)]
    elif RELEASE in roles:
        pre.append(("holding", part))
        post += [(("holding", part), False), (("empty",), True), (("at_target", part), True)]
    return SkillConditions(tuple(pre), tuple(post))


class Cond(NamedTuple):
    """A tree condition read from recipe JSON (``actgen.recipe.tree.Condition`` has the same fields)."""

    kind: str
    arg: Any
    equals: Any = True


def condition_of(raw: Mapping[str, Any]) -> Cond:
    """``{"holding": P}``, ``{"output": {...}, "equals": V}``, ``{"not": C}`` ... as a ``Cond``."""
    if "not" in raw:
        return Cond("not", condition_of(raw["not"]))
    ((kind, arg),) = ((k, v) for k, v in raw.items() if k != "equals")
    return Cond(kind, arg, raw.get("equals", True))


def evaluate(condition: Any, state: State, outputs: Mapping[int, Mapping[str, Any]] | None = None) -> bool | None:
    """A tree condition (``kind``, ``arg``, ``equals``) in ``state``; None when unknown
    (statically, without ``outputs``, every ``output`` condition is unknown)."""
    kind, arg = condition.kind, condition.arg
    if kind == "not":
        inner = evaluate(arg, state, outputs)
        return None if inner is None else not inner
    if kind == "gripper_empty":
        return state.get(("empty",))
    if kind == "succeeded":
        return state.get(("ok", arg))
    if kind == "output":
        if outputs is None:  # statically: a skill's ok / found is true exactly when it succeeded
            succeeded = state.get(("ok", arg["order"])) if arg["output"] in ("ok", "found") else None
            if succeeded is None or not isinstance(condition.equals, bool):
                return None
            return succeeded == condition.equals
        return outputs.get(arg["order"], {}).get(arg["output"]) == condition.equals
    return state.get((kind, arg))


class World:
    """The run-time world state of one tree run, the same for both runners: ``check`` before an
    attempt (the first unmet precondition, as the message that fails the skill before any
    motion), ``ended`` after it, ``holds`` for an ``if`` condition. ``roles(skill_type)`` says
    what a skill type does (from the library, or from the generated controller's table)."""

    def __init__(self, roles: Callable[[str], Iterable[str]]):
        self.roles = roles
        self.state = State()

    def conditions(self, step: Mapping[str, Any]) -> SkillConditions:
        return conditions_of(
            self.roles(str(step.get("type"))), str(step.get("part", "")), step["order"], step.get("parameters") or {}
        )

    def check(self, step: Mapping[str, Any]) -> str | None:
        unmet = self.conditions(step).unmet(self.state)
        if not unmet:
            return None
        return f"precondition {describe(unmet[0][0])} does not hold: not started (no motion)"

    def ended(self, step: Mapping[str, Any], succeeded: bool) -> None:
        effects = self.conditions(step).effects() if succeeded else {("ok", step["order"]): False}
        self.state = self.state.apply(effects)

    def holds(self, raw: Mapping[str, Any], produced: Mapping[int, Mapping[str, Any]]) -> bool:
        return evaluate(condition_of(raw), self.state, produced) is True
