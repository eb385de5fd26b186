"""Compile a recipe's task tree into a task activity, so that ``simulate``, ``verify`` and the
Gantt chart treat a task with retries, fallbacks and parallel blocks like any other activity.

Each tree node becomes a fragment with one entry and two exits (succeeded, failed):

- a skill: a call node on the task controller's lane and a decision on its outcome (its ``ok``
  or ``found`` output: ``s4.ok`` / ``else``); a skill without either output always succeeds;
- sequence / fallback: fragments chained on success / on failure, the other exits merged;
- retry: one copy of the body in a loop with a counter (``_retry``): the attempt's outcome is
  recorded, the count (an object token, fUML's decision-merge loop) goes up by one, and a
  decision leaves on success, goes round while ``count < times`` and leaves failed otherwise;
  so the activity has the same size for 3 attempts as for 1000;
- parallel: a fork, each branch ending in a ``value`` action that records whether it succeeded
  (fresh each time the block runs, also inside a loop), a join, and a decision on the success
  policy over those records (all / any / N);
- if: a decision on the condition: an ``output`` condition reads the skill's pin, a world-state
  condition a task parameter ``if_N`` (default: its static value; ``verify`` explores both);
- for_each: its body once per part; invert swaps the exits.

The task ends in ``succeeded`` or ``failed`` with its ``ok`` output set. Output references
(``output_of``) are data the interpreter fills at run time; here the skill takes the reference's
``local`` value, since the activity models control flow and lanes, not the camera's numbers.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from itertools import combinations
from typing import Any

from actgen.library import Library
from actgen.model.elements import Activity, Edge, EdgeKind, Lane, Layer, Node, NodeKind, Parameter, Pin
from actgen.model.wellformed import check_activity
from actgen.recipe.conditions import State, evaluate, lanes_used
from actgen.recipe.tree import (
    FallbackNode,
    ForEachNode,
    IfNode,
    InvertNode,
    ParallelNode,
    RetryNode,
    SequenceNode,
    SkillNode,
    TreeNode,
    skill_orders,
)
from actgen.recipe.tree_check import body_part
from actgen.wire.taskwalk import substitute

LANE = "task_controller"
BLOCK_ITEMS = 12  # a long top-level sequence is split into composite skills of this many items


@dataclass(frozen=True)
class BlockNode(TreeNode):
    """A call of one compiled block (a composite skill holding part of a long sequence)."""

    activity: str = ""


Ports = list[tuple[str, str | None]]  # (source node, guard) of edges still to connect
OUTCOME_PINS = ("ok", "found")


class _Builder:
    def __init__(self, library: Library, skills: Mapping[int, Mapping[str, Any]]):
        self.library, self.skills = library, skills
        self.nodes: list[Node] = []
        self.kinds: dict[str, NodeKind] = {}
        self.edges: list[Edge] = []
        self.parameters: list[Parameter] = []
        self.count = 0
        self.mapping: dict[str, str] = {}
        self.suffix = ""
        self.latest: dict[int, str] = {}  # skill order -> its call compiled last (for_each copies it)

    def fresh(self, stem: str) -> str:
        self.count += 1
        return (
            f"{stem}{self.suffix}_{self.count}"
            if stem.startswith(("merge", "fork", "join", "dec", "if", "rec", "retry"))
            else f"{stem}{self.suffix}"
        )

    def node(self, node_id: str, kind: NodeKind, lane: str | None = LANE, **fields: Any) -> str:
        """A node on the task controller's lane; actions (the outcome records and the loop's
        values: instant bookkeeping) and the counter's call are on no lane."""
        lane = None if kind is NodeKind.ACTION else lane
        self.nodes.append(Node(id=node_id, kind=kind, lane=lane, **fields))
        self.kinds[node_id] = kind
        return node_id

    def flag(self, node_id: str, value: bool) -> str:
        """An instant action whose ``result`` is ``value``: how an outcome is recorded as data."""
        return self.node(node_id, NodeKind.ACTION, **_value_action(value, "bool"))

    def connect(self, ports: Ports, target: str) -> None:
        ports = self.merged(ports)  # several ways in: a merge (a call with two control edges in would wait for both)
        for source, guard in ports:
            self._edge(source, target, guard)

    def _edge(self, source: str, target: str, guard: str | None) -> None:
        self.edges.append(Edge(source=source, target=target, guard=guard))

    def merged(self, ports: Ports) -> Ports:
        """One port for several (a merge node), so that later connections stay simple."""
        if len(ports) <= 1:
            return ports
        merge = self.node(self.fresh("merge"), NodeKind.MERGE)
        for source, guard in ports:
            self._edge(source, merge, guard)
        return [(merge, None)]

    def fragment(self, node: TreeNode) -> tuple[str, Ports, Ports]:
        return _COMPILERS[type(node)](self, node)

    def _skill(self, node: SkillNode) -> tuple[str, Ports, Ports]:
        raw = substitute(self.skills[node.order], self.mapping)
        # the values are shared with the skills (read-only: an activity never changes its args)
        args = {name: _literal(value) for name, value in (raw.get("parameters") or {}).items()}
        call = self.latest[node.order] = self.node(
            self.fresh(f"s{node.order}"),
            NodeKind.CALL,
            behavior=raw["type"],
            args=args,
            name=f"{node.order}:{raw['type']}",
            doc=str(raw.get("part", "")),
        )
        activity = self.library.activities.get(raw["type"])
        flag = next((f for f in OUTCOME_PINS if activity is not None and f in activity.output_map), None)
        if flag is None:
            return call, [(call, None)], []
        decision = self.node(self.fresh("dec"), NodeKind.DECISION)
        self._edge(call, decision, None)
        return call, [(decision, f"{call}.{flag} == true")], [(decision, "else")]

    def _block(self, node: BlockNode) -> tuple[str, Ports, Ports]:
        call = self.node(node.activity, NodeKind.CALL, behavior=node.activity)
        decision = self.node(self.fresh("dec"), NodeKind.DECISION)
        self._edge(call, decision, None)
        return call, [(decision, f"{call}.ok == true")], [(decision, "else")]

    def _sequence(self, node: SequenceNode) -> tuple[str, Ports, Ports]:
        entry, success, failure = self._chain(node.items, go_on_success=True)
        return entry, success, failure

    def _fallback(self, node: FallbackNode) -> tuple[str, Ports, Ports]:
        entry, failure, success = self._chain(node.items, go_on_success=False)
        return entry, success, failure

    def _chain(self, items: tuple[TreeNode, ...], go_on_success: bool) -> tuple[str, Ports, Ports]:
        """Children one after another: a sequence goes on after a success and ends on the first
        failure, a fallback the other way round. Returns (entry, go-on ports of the last child,
        the merged ports of every early end)."""
        entry, go_on, ends = None, [], []
        for child in items:
            child_entry, success, failure = self.fragment(child)
            if entry is None:
                entry = child_entry
            else:
                self.connect(go_on, child_entry)
            go_on, end = (success, failure) if go_on_success else (failure, success)
            ends += end
        return entry, go_on, self.merged(ends)

    def _retry(self, node: RetryNode) -> tuple[str, Ports, Ports]:
        """One copy of the body in a loop with a counter (the fUML decision-merge loop): the
        count starts at 0, each attempt's outcome is recorded, the count goes up by one and a
        decision on both leaves on success, goes round again while ``count < times``, and leaves
        failed otherwise. The count travels as an object token, so every exit consumes it."""
        entry, success, failure = self.fragment(node.body)
        if not failure or node.times == 1:
            return entry, success, failure  # nothing to retry: the body cannot fail, or one attempt
        loop = self.fresh("retry")
        zero = self.node(f"{loop}_zero", NodeKind.ACTION, **_value_action(0, "int"))
        counts = self.node(f"{loop}_counts", NodeKind.MERGE)
        again = self.node(f"{loop}_again", NodeKind.MERGE)
        self._object(zero, counts)
        self._edge(zero, again, None)
        self._edge(again, entry, None)
        outcome = self.outcome(f"{loop}_outcome", success, failure)
        count = self.node(f"{loop}_count", NodeKind.CALL, behavior="IntegerPlus", args={"y": 1}, lane=None)
        self._object(counts, count, pin="x")
        self._edge(outcome, count, None)
        decide = self.node(f"{loop}_attempts", NodeKind.DECISION)
        self._object(count, decide)
        retry = self.node(f"{loop}_retry", NodeKind.ACTION, **_value_action(None, "int"))
        done = self.node(f"{loop}_succeeded", NodeKind.ACTION, op="noop", duration=0.0)
        spent = self.node(f"{loop}_spent", NodeKind.ACTION, op="noop", duration=0.0)
        self._object(decide, done, pin="x", guard=f"{outcome}.result == true")
        self._object(decide, retry, pin="value", guard=f"{outcome}.result == false and value < {node.times}")
        self._object(decide, spent, pin="x", guard="else")
        self._object(retry, counts)
        self._edge(retry, again, None)
        return zero, [(done, None)], [(spent, None)]

    def outcome(self, stem: str, success: Ports, failure: Ports) -> str:
        """An action whose ``result`` says which way a fragment ended: a ``true`` or ``false``
        flag (only for the exits the fragment has) merged into one record, fresh at every run of
        the fragment (a loop around it reads this run's outcome, not an earlier one's)."""
        record = self.node(stem, NodeKind.ACTION, **_value_action(None, "bool"))
        values = self.node(f"{stem}_of", NodeKind.MERGE)
        for ports, value, name in ((success, True, "yes"), (failure, False, "no")):
            if ports:
                flag = self.flag(f"{stem}_{name}", value)
                self.connect(ports, flag)
                self._object(flag, values)
        self._object(values, record, pin="value")
        return record

    def _object(self, source: str, target: str, pin: str | None = None, guard: str | None = None) -> None:
        """An object flow: from an action's ``result`` (or from a control node passing a value on)."""
        source_pin = "result" if self.kinds[source] in (NodeKind.ACTION, NodeKind.CALL) else None
        self.edges.append(
            Edge(source=source, target=target, source_pin=source_pin, target_pin=pin, guard=guard, kind=EdgeKind.OBJECT)
        )

    def _parallel(self, node: ParallelNode) -> tuple[str, Ports, Ports]:
        fork = self.node(self.fresh("fork"), NodeKind.FORK)
        join = self.node(self.fresh("join"), NodeKind.JOIN)
        records = []
        for branch in node.branches:
            entry, success, failure = self.fragment(branch)
            self._edge(fork, entry, None)
            record = self.outcome(self.fresh("rec"), success, failure)
            self._edge(record, join, None)
            records.append(record)
        decision = self.node(self.fresh("dec"), NodeKind.DECISION)
        self._edge(join, decision, None)
        return fork, [(decision, _policy_guard(records, node.needed))], [(decision, "else")]

    def _invert(self, node: InvertNode) -> tuple[str, Ports, Ports]:
        entry, success, failure = self.fragment(node.body)
        return entry, failure, success

    def _if(self, node: IfNode) -> tuple[str, Ports, Ports]:
        decision = self.node(self.fresh("if"), NodeKind.DECISION)
        condition = node.condition
        if condition.kind == "output":  # the skill's copy compiled last: in a for_each, this part's
            call = self.latest.get(condition.arg["order"], f"s{condition.arg['order']}")
            guard = f"{call}.{condition.arg['output']} == {_guard_literal(condition.equals)}"
        else:
            name = f"if_{len(self.parameters) + 1}"
            static = evaluate(condition, State())
            self.parameters.append(
                Parameter(
                    name=name,
                    type="bool",
                    default=static is not False,
                    has_default=True,
                    doc=f"the condition at {node.where}",
                )
            )
            guard = f"{name} == true"
        then_entry, then_success, then_failure = self.fragment(node.then)
        self._edge(decision, then_entry, guard)
        if node.otherwise is None:
            return decision, then_success + [(decision, "else")], then_failure
        else_entry, else_success, else_failure = self.fragment(node.otherwise)
        self._edge(decision, else_entry, "else")
        return decision, self.merged(then_success + else_success), self.merged(then_failure + else_failure)

    def _for_each(self, node: ForEachNode) -> tuple[str, Ports, Ports]:
        template = body_part(node.body, self.skills)
        saved, saved_suffix = dict(self.mapping), self.suffix
        entry, success, failures = None, [], []
        for index, part in enumerate(node.parts, 1):
            self.mapping = {**saved, **({template: part} if template else {})}
            self.suffix = f"{saved_suffix}_each{index}"
            child_entry, child_success, child_failure = self.fragment(node.body)
            if entry is None:
                entry = child_entry
            else:
                self.connect(success, child_entry)
            success = child_success
            failures += child_failure
        self.mapping, self.suffix = saved, saved_suffix
        return entry, success, self.merged(failures)


_COMPILERS = {
    BlockNode: _Builder._block,
    SkillNode: _Builder._skill,
    SequenceNode: _Builder._sequence,
    FallbackNode: _Builder._fallback,
    RetryNode: _Builder._retry,
    ParallelNode: _Builder._parallel,
    InvertNode: _Builder._invert,
    IfNode: _Builder._if,
    ForEachNode: _Builder._for_each,
}


def _value_action(value: Any, kind: str) -> dict[str, Any]:
    """The fields of an instant ``value`` action: ``value`` as its literal, or None to pass on the
    token that arrives on its ``value`` pin."""
    return {
        "op": "value",
        "args": {} if value is None else {"value": value},
        "duration": 0.0,
        "outputs": (Pin(name="result", type=kind),),
    }


def _literal(value: Any) -> Any:
    if isinstance(value, dict) and "output_of" in value:
        return value.get("local") if value.get("local") is not None else {"position": [0.0, 0.0, 0.0]}
    return value


def _guard_literal(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (int, float)):
        return repr(value)
    return '"' + str(value).replace('"', "") + '"'


def _policy_guard(records: list[str], needed: int) -> str:
    """All / any / N of the branch records true, as a guard expression."""
    ok = [f"{r}.result == true" for r in records]
    if needed >= len(records):
        return " and ".join(ok)
    if needed <= 1:
        return " or ".join(ok)
    return " or ".join("(" + " and ".join(group) + ")" for group in combinations(ok, needed))


def compile_task(
    tree: TreeNode, skills: list[Mapping[str, Any]], library: Library, name: str, doc: str = ""
) -> list[Activity]:
    """The task activity ``name`` of ``tree`` first, then the blocks it calls. A top-level sequence
    longer than ``BLOCK_ITEMS`` is cut into blocks of that many items, each a composite skill
    ``NAME_blockK`` with its own ``ok`` (one level more of the paper's hierarchy): the verifier
    then proves each block once and the task over the blocks, instead of one activity with
    hundreds of calls whose lane pairs it would compare."""
    if not (isinstance(tree, SequenceNode) and len(tree.items) > BLOCK_ITEMS):
        return [compile_tree(tree, skills, library, name, doc)]
    blocks, calls = [], []
    for k in range(0, len(tree.items), BLOCK_ITEMS):
        block = f"{name}_block{k // BLOCK_ITEMS + 1}"
        items = SequenceNode(tree.path, tree.items[k : k + BLOCK_ITEMS])
        blocks.append(
            compile_tree(
                items, skills, library, block, f"items {k + 1}..{k + len(items.items)} of task {name!r}", Layer.SKILL
            )
        )
        calls.append(BlockNode(tree.path, block))
    lanes = {lane.name for block in blocks for lane in block.lanes}
    main = compile_tree(SequenceNode(tree.path, tuple(calls)), skills, library, name, doc, lanes=lanes)
    return [main, *blocks]


def compile_tree(
    tree: TreeNode,
    skills: list[Mapping[str, Any]],
    library: Library,
    name: str,
    doc: str = "",
    layer: Layer = Layer.TASK,
    lanes: set[str] | None = None,
) -> Activity:
    """The activity ``name`` of ``tree`` over the recipe's (checked) ``skills``, in one piece."""
    builder = _Builder(library, {s["order"]: s for s in skills})
    start = builder.node("start", NodeKind.INITIAL)
    entry, success, failure = builder.fragment(tree)
    builder.connect([(start, None)], entry)
    for outcome, ports, value in (("succeeded", success, True), ("failed", failure, False)):
        if not ports:
            continue
        result = builder.flag(f"task_{outcome}", value)
        builder.connect(ports, result)
        final = builder.node(outcome, NodeKind.FINAL)
        builder._edge(result, final, None)
        builder.edges.append(Edge(source=result, source_pin="result", target="$ok", kind=EdgeKind.OBJECT))
    used = sorted((lanes or _all_lanes(library, [builder.skills[o] for o in skill_orders(tree)])) | {LANE})
    return Activity(
        name=name,
        layer=layer,
        doc=doc or f"compiled from the task tree of recipe task {name!r}",
        parameters=tuple(builder.parameters),
        outputs=(Parameter(name="ok", type="bool"),),
        lanes=tuple(Lane(name=lane) for lane in used),
        nodes=tuple(builder.nodes),
        edges=tuple(builder.edges),
    )


def _all_lanes(library: Library, skills: list[Mapping[str, Any]]) -> set[str]:
    lanes: set[str] = set()
    for skill in skills:
        lanes |= lanes_used(library, library.activities.get(str(skill.get("type"))))
    return lanes


def recipe_activities(recipe: Any, library: Library, name: str | None = None) -> list[Activity]:
    """The task activity of a checked ``Recipe`` and its blocks (a version-1 recipe compiles as its sequence)."""
    from actgen.recipe.source import Findings
    from actgen.recipe.tree import linear_tree, parse_tree

    data = recipe.to_json()
    orders = {s["order"] for s in data["skills"]}
    findings = Findings("<recipe>")
    tree = parse_tree(data["tree"], findings, orders) if data.get("tree") else linear_tree(sorted(orders))
    if tree is None:  # a checked recipe's tree parses; this guards direct callers
        raise ValueError("the recipe's tree does not parse; run check_recipe first")
    return compile_task(tree, data["skills"], library, name or f"{recipe.task}_tree", recipe.doc)


def library_with_task(library: Library, activities: list[Activity]) -> Library:
    """A library holding ``library``'s activities and the compiled ones (for verify, simulate)."""
    combined = Library(diagnostics=list(library.diagnostics), files=list(library.files))
    combined.activities = dict(library.activities)
    for activity in activities:
        combined._add(activity)
        combined._record(activity.name, check_activity(activity))
    combined.check()
    return combined
