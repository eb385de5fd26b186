"""A retry compiles to one copy of its body in a loop with a counter (not unrolled): the compiled
activity, simulated on the same fault scripts, takes the same attempts as the task interpreter;
its size does not grow with ``times``; the verifier proves it sound and the Gantt shows every
attempt."""

from __future__ import annotations

import pytest
from tasks_faults import FAULT_SCRIPTS, interpreter_attempts

from actgen.diagrams.gantt import gantt_rows
from actgen.library import Library
from actgen.model.elements import Activity, Edge, Lane, Layer, Node, NodeKind, Parameter, Pin
from actgen.recipe import check_recipe
from actgen.recipe.source import Findings
from actgen.recipe.tree import parse_tree
from actgen.recipe.tree_compile import compile_tree, library_with_task, recipe_activities
from actgen.runtime.faults import parse_fault
from actgen.semantics import execute
from actgen.semantics.devices import DeviceHandler, OpRequest, OpResult
from actgen.verify import verify_activity


def compiled(library, data, name="tree"):
    activities = recipe_activities(check_recipe(data, library).raise_for_errors(), library, name)
    return activities, library_with_task(library, activities)


def test_a_retry_is_one_body_in_a_loop_and_does_not_grow_with_times(library, tasks):
    (three,), _ = compiled(library, tasks)
    calls = [n.id for n in three.nodes if n.kind is NodeKind.CALL and n.behavior in library.activities]
    assert sorted(c for c in calls if c.startswith("s")) == [f"s{k}" for k in range(1, 9)]  # each skill once
    counters = [n for n in three.nodes if n.behavior == "IntegerPlus"]
    assert len(counters) == 2  # the two retries' counters
    tasks["tree"]["sequence"][2]["retry"]["times"] = 50
    (fifty,), _ = compiled(library, tasks)
    assert len(fifty.nodes) == len(three.nodes) and len(fifty.edges) == len(three.edges)
    assert any(e.guard and "value < 50" in e.guard for e in fifty.edges)


def test_the_loop_compiled_task_is_sound_with_guards_read_as_data(library, tasks):
    tasks["tree"]["sequence"][2]["retry"]["times"] = 50
    _, combined = compiled(library, tasks)
    result = verify_activity(combined, "tree")
    assert result.verdict == "sound", [f.message for f in result.findings]
    assert "guards read as constraints" in result.note and not any(f.kind == "livelock" for f in result.findings)


class Attempts(DeviceHandler):
    """Each stand-in skill's one operation answers its next scripted outcome (True when the
    script has run out): ``script`` maps a skill's order to its attempts' outcomes."""

    def __init__(self, script: dict[int, list[bool]]):
        self.left = {order: list(outcomes) for order, outcomes in script.items()}

    @classmethod
    def of_faults(cls, faults: list[str]) -> Attempts:
        return cls({f.order: [False] * f.times for f in map(parse_fault, faults)})

    def run(self, request: OpRequest) -> OpResult:
        left = self.left.get(int(request.op.removeprefix("attempt_")), [])
        ok = left.pop(0) if left else True
        return OpResult(1.0, {pin.name: ok for pin in request.node.outputs})


def attempts_of(run) -> list[tuple[int, bool]]:
    return [
        (int(e.node.removeprefix("s").split("_")[0]), next(iter(e.outputs.values())))  # s4, s1_each2
        for e in run.events
        if e.kind.value == "call" and e.depth == 0 and e.op.startswith("stand_in_")
    ]


def stand_ins(library: Library, task: Activity) -> Library:
    """The compiled task with each skill call replaced by a skill of one operation ``attempt_N``
    that ends with the skill's outcome pin: what decides the tree's path, and nothing else (a
    device operation in a skill breaks the layer rule, which the executor does not need)."""
    stand = Library()
    for activity in library.activities.values():
        stand._add(activity)
    nodes = []
    for node in task.nodes:
        callee = library.activities.get(node.behavior or "")
        if node.kind is NodeKind.CALL and callee is not None and callee.layer is Layer.SKILL:
            order = int(node.id.removeprefix("s").split("_")[0])  # s4, or s1_each2 in a for_each
            flag = "found" if "found" in callee.output_map else "ok"
            if f"stand_in_{order}" not in stand.activities:
                stand._add(
                    Activity(
                        name=f"stand_in_{order}",
                        layer=Layer.SKILL,
                        outputs=(Parameter(name=flag, type="bool"),),
                        lanes=(Lane(name=f"lane_{order}"),),
                        nodes=(
                            Node(id="start", kind=NodeKind.INITIAL),
                            Node(
                                id="act",
                                kind=NodeKind.ACTION,
                                lane=f"lane_{order}",
                                op=f"attempt_{order}",
                                outputs=(Pin(name=flag, type="bool"),),
                            ),
                            Node(id="end", kind=NodeKind.FINAL),
                        ),
                        edges=(
                            Edge(source="start", target="act"),
                            Edge(source="act", target="end"),
                            Edge(source="act", source_pin=flag, target=f"${flag}", kind="object"),
                        ),
                    )
                )
            node = node.model_copy(update={"behavior": f"stand_in_{order}", "args": {}})
        nodes.append(node)
    stand._add(task.model_copy(update={"nodes": tuple(nodes)}))
    stand.check()
    return stand


@pytest.mark.parametrize("faults", FAULT_SCRIPTS)
def test_the_compiled_loop_and_the_interpreter_agree_on_a_fault_script(library, tasks, faults):
    (task,), _ = compiled(library, tasks)
    stand = stand_ins(library, task)
    assert not [d for d in stand.diagnostics if d.activity == "tree"], stand.diagnostics
    run = execute(stand, "tree", devices=Attempts.of_faults(faults))
    assert run.status.value == "completed", run.message
    status, expected = interpreter_attempts(library, tasks, faults)
    assert ("succeeded" if run.outputs["ok"] else "failed", attempts_of(run)) == (status, expected)


def test_a_parallel_block_in_a_loop_judges_each_attempt_by_its_own_branches(library, tasks):
    # attempt 1: branch 2 succeeds, 3 fails; attempt 2: 2 fails, 3 succeeds. Under success "all" both
    # attempts fail: the second must not read the first attempt's record of branch 2.
    tree = {"retry": {"times": 2, "do": {"parallel": {"branches": [{"skill": 2}, {"skill": 3}]}}}}
    activity = compile_tree(parse_tree(tree, Findings("x"), {2, 3}), tasks["skills"], library, "tree")
    run = execute(stand_ins(library, activity), "tree", devices=Attempts({2: [True, False], 3: [False, True]}))
    assert run.status.value == "completed", run.message
    assert sorted(attempts_of(run)) == [(2, False), (2, True), (3, False), (3, True)]
    assert run.outputs["ok"] is False


def test_the_gantt_of_the_compiled_task_shows_each_attempt(library, tasks):
    (task,), combined = compiled(library, tasks)

    class MissOnce(DeviceHandler):
        grips = 0

        def run(self, request: OpRequest) -> OpResult:
            outputs = {p.name: True for p in request.node.outputs if p.type == "bool"}
            if request.op == "wait_input" and request.args.get("value") is True and "/pick" in request.path:
                self.grips += 1
                outputs["ok"] = self.grips != 2  # the second pick (skill 4's first attempt) misses
            if request.op == "estimate_pose":
                outputs["pose"] = {"position": [0.4, 0.0, 0.02]}
            return OpResult(request.nominal_duration, outputs)

    run = execute(combined, "tree", devices=MissOnce())
    assert run.status.value == "completed" and run.outputs["ok"] is True, run.message
    (calls,) = [events for name, events, *_ in gantt_rows(run) if name == "calls"]
    picks = [e for e in calls if e.label == "4:pick"]
    assert len(picks) == 2 and picks[0].end <= picks[1].start  # two bars, one after the other


def test_an_if_inside_for_each_reads_the_output_of_this_iterations_skill(library, tasks):
    # part 1: skill 1 succeeds, so the if runs skill 2; part 2: skill 1 fails, the fallback runs
    # skill 3 and the if (reading this iteration's skill 1, not the first one's) skips skill 2
    body = {
        "sequence": [
            {"fallback": [{"skill": 1}, {"skill": 3}]},
            {"if": {"condition": {"output": {"order": 1, "output": "ok"}}, "then": {"skill": 2}}},
        ]
    }
    tree = {"for_each": {"parts": ["block/block_1|assembly", "block/block_2|assembly"], "do": body}}
    activity = compile_tree(parse_tree(tree, Findings("x"), {1, 2, 3}), tasks["skills"], library, "tree")
    guards = {e.guard for e in activity.edges if e.guard and e.guard.startswith("s1")}
    assert guards == {"s1_each1.ok == true", "s1_each2.ok == true"}
    run = execute(stand_ins(library, activity), "tree", devices=Attempts({1: [True, False]}))
    assert run.status.value == "completed", run.message
    assert [(order, ok) for order, ok in attempts_of(run)] == [(1, True), (2, True), (1, False), (3, True)]
    assert run.outputs["ok"] is True
