"""The generated-code check's parser without lark's Python layers on its hottest path: reduce.

An LALR parse of a big selector reduces about five times per token (most of them unit steps such
as ``postfix -> unary -> arith -> comparison -> expr``), and for every reduction lark looks the
rule's callback up by the ``Rule`` object, whose ``__hash__`` and ``__eq__`` are Python methods
(the tables loaded from the cache hold other ``Rule`` objects than the callback table), then calls
a chain of Python wrappers: ``ExpandSingleChild`` for a ``?rule``, a child filter, the builder.
For 45,000 tokens that is some 250,000 lookups and 150,000 unit calls per file.

``streamline(parser)`` rewrites a loaded parser in place, keeping its grammar, tables and results:

- a rule whose callback can only ever hand back one child (a ``?rule`` alternative that keeps one
  symbol after lark's child filter, which ``ExpandSingleChild`` then returns unwrapped) gets
  ``operator.itemgetter(i)`` of that child, a C call;
- a child filter that keeps some children in place (drops the rule's tokens, adds no placeholder
  and inlines no ``_rule``) is one closure over ``operator.itemgetter`` in front of the builder;
- a step of a repetition (``stmt*`` becomes ``__body_star: item | __body_star item``, a plain tree
  its parent inlines) appends to the tree the step before made instead of making a new one (lark
  makes one per item, some 10,000 per big selector, and keeps only the last); a parent that
  inlines one such tree and keeps nothing else hands its children to the builder directly;
- the parse table's reduce entries name a stand-in per rule that hashes and compares by identity
  (C) and carries what the LALR loop reads of a rule: its ``expansion`` and ``origin``.

Only the check's parser (built with callbacks, see ``wire.language``) is rewritten; the
interpreter's keeps lark's own. A parser of another shape (another lark version) is left as it is:
``streamline`` returns how many rules it shortened and how many entries it re-pointed, which the
tests read.
"""

from __future__ import annotations

import operator
from functools import partial
from typing import Any


class RuleKey:
    """A rule as the LALR loop sees it: hashed by identity, its expansion and origin kept."""

    __slots__ = ("expansion", "origin", "rule")

    def __init__(self, rule: Any):
        self.expansion, self.origin, self.rule = rule.expansion, rule.origin, rule

    def __repr__(self) -> str:
        return f"RuleKey({self.rule!r})"


def streamline(parser: Any) -> tuple[int, int]:
    """Rewrite ``parser`` (a loaded ``lark.Lark`` with a transformer) in place; returns (rules
    whose callback became one C call, parse-table entries re-pointed to identity keys)."""
    try:
        callbacks: dict[Any, Any] = parser._callbacks
        states: dict[int, dict[str, tuple[Any, Any]]] = parser.parser.parser._parse_table.states
    except AttributeError:
        return 0, 0
    if any(isinstance(key, RuleKey) for key in callbacks):
        return 0, 0  # streamlined already
    keys: dict[Any, RuleKey] = {}
    shortened = 0
    rules = [(rule, cb) for rule, cb in callbacks.items() if not isinstance(rule, str) and hasattr(rule, "expansion")]
    plain = _plain_trees(rules)
    for rule, callback in rules:  # not a terminal's callback (token -> value)
        single = _single_child(rule, callback)
        shortened += single is not None
        keys[rule] = RuleKey(rule)
        quick = single or _repetition_step(rule, callback, plain) or _filtered(callback)
        callbacks[keys[rule]] = quick  # the rule's own key stays: both lookups work
    repointed = 0
    for actions in states.values():
        for token, (action, argument) in actions.items():
            key = keys.get(argument) if not isinstance(argument, int) else None
            if key is not None:
                actions[token] = (action, key)
                repointed += 1
    return shortened, repointed


def _single_child(rule: Any, callback: Any) -> Any:
    """``itemgetter(i)`` when ``callback`` always returns its ``i``-th child unwrapped, else None."""
    from lark.parse_tree_builder import ChildFilter, ChildFilterLALR_NoPlaceholders, ExpandSingleChild

    if type(callback) is ExpandSingleChild:  # no filter: every child is kept
        return operator.itemgetter(0) if len(rule.expansion) == 1 else None
    if not isinstance(callback, (ChildFilter, ChildFilterLALR_NoPlaceholders)):
        return None
    if type(callback.node_builder) is not ExpandSingleChild:
        return None
    kept = [(entry[0], entry[1], entry[2] if len(entry) > 2 else 0) for entry in callback.to_include]
    nones = sum(n for _, _, n in kept) + (getattr(callback, "append_none", 0) or 0)
    if len(kept) != 1 or nones or kept[0][1]:  # more than one child, a placeholder, or an inlined rule
        return None
    return operator.itemgetter(kept[0][0])


def _filtered(callback: Any) -> Any:
    """``callback`` (lark's child filter in front of a builder) as one closure over an
    ``itemgetter`` when the filter only picks children; any other callback as it is."""
    from lark.parse_tree_builder import ChildFilter, ChildFilterLALR_NoPlaceholders

    if not isinstance(callback, (ChildFilter, ChildFilterLALR_NoPlaceholders)):
        return callback
    entries = callback.to_include
    if any(entry[1] or (len(entry) > 2 and entry[2]) for entry in entries) or getattr(callback, "append_none", 0):
        return callback  # an inlined rule or a placeholder: lark's own loop
    build, picked = callback.node_builder, [entry[0] for entry in entries]
    if not picked:
        return lambda children: build([])
    if len(picked) == 1:
        pick = picked[0]
        return lambda children: build([children[pick]])
    getter = operator.itemgetter(*picked)
    return lambda children: build(list(getter(children)))


def _tree_name(callback: Any) -> Any:
    """The rule name when ``callback`` (its child filter's builder) makes a plain lark ``Tree``."""
    from lark import Tree

    build = getattr(callback, "node_builder", callback)
    if type(build) is partial and isinstance(build.func, type) and issubclass(build.func, Tree):
        if len(build.args) == 1 and not build.keywords:
            return build.args[0]
    return None


def _plain_trees(rules: list[tuple[Any, Any]]) -> set[str]:
    """The rules every alternative of which makes a new plain ``Tree`` of the rule's name (lark's
    repetitions and ``_rules`` when the builder has no method for them): only their trees may be
    extended in place, as no other node holds them (LALR builds every node once)."""
    made: dict[str, bool] = {}
    for rule, callback in rules:
        name = rule.origin.name
        made[name] = made.get(name, True) and _tree_name(callback) == name and not rule.alias
    return {name for name, plain in made.items() if plain}


def _repetition_step(rule: Any, callback: Any, plain: set[str]) -> Any:
    """For ``rep: rep kept...`` of a plain-tree rule (``plain``): append the kept children to the
    tree ``rep`` made the step before and hand it on, which is what lark's filter and new ``Tree``
    amount to (it extends that tree's list of children too). For a parent that only inlines one
    plain tree: its children, built directly. Any other rule: None."""
    from lark.parse_tree_builder import ChildFilterLALR_NoPlaceholders

    if type(callback) is not ChildFilterLALR_NoPlaceholders:
        return None
    entries, expansion = [tuple(e) for e in callback.to_include], rule.expansion
    inlined = [i for i, expand in entries if expand]
    if any(expansion[i].is_term or expansion[i].name not in plain for i in inlined):
        return None
    if rule.origin.name in plain and inlined == [0] and entries[0] == (0, True) and expansion[0] == rule.origin:
        kept = [i for i, _ in entries[1:]]
        if len(kept) == 1:
            pick = kept[0]
            return lambda children: _appended(children[0], children[pick])
        getter = operator.itemgetter(*kept) if kept else None
        return lambda children: _extended(children[0], getter(children) if getter else ())
    if len(entries) == 1 and inlined == [entries[0][0]]:
        build, pick = callback.node_builder, entries[0][0]
        return lambda children: build(children[pick].children)
    return None


def _appended(tree: Any, child: Any) -> Any:
    tree.children.append(child)
    return tree


def _extended(tree: Any, children: Any) -> Any:
    tree.children.extend(children)
    return tree
