"""The plan cache (``semantics.plan``, ``cli.simulate_plan``): a repeated ``simulate`` runs the
compiled activity from the cache without loading the library, with the same output."""

from __future__ import annotations

import json
import textwrap
from dataclasses import fields

import pytest
from semantics_support import SHIPPED

from actgen.catalogue.samples import sample_inputs
from actgen.cli import main
from actgen.library import Library
from actgen.loaders import cache
from actgen.semantics import DefaultDevices, execute
from actgen.semantics.compiled import CEdge, CNode, compile_activity, compiled, remember
from actgen.semantics.executor import run_compiled
from actgen.semantics.inputs import bind_inputs
from actgen.semantics.plan import PlanActivity, decode, encode, planned, signature

# Every kind of node and edge a plan keeps: guards, else, a decision input, pins, arguments,
# weights, an expression duration, a merge, a join, an object flow to the activity's output.
RICH = """
activity: rich
layer: primitive
lanes: [robot, {name: cam, concurrent: true}]
outputs: [{name: ok, type: bool}]
nodes:
  - {id: start, kind: initial, lane: robot}
  - {id: split, kind: fork, lane: robot}
  - {id: grab, kind: action, op: noop, duration: 0.5, lane: robot, name: Grab it}
  - {id: look, kind: action, op: value, args: {value: 3}, outputs: [{name: result, type: int}], lane: cam}
  - {id: pick, kind: decision, lane: robot, decision_input: look.result}
  - {id: big, kind: action, op: noop, duration: "1.5 * 2", lane: robot}
  - {id: small, kind: action, op: noop, duration: 0.25, lane: cam}
  - {id: again, kind: merge, lane: robot}
  - {id: both, kind: join, lane: robot}
  - {id: flag, kind: action, op: value, args: {value: true}, outputs: [{name: result, type: bool}], lane: robot}
  - {id: done, kind: final, lane: robot}
edges:
  - {from: start, to: split}
  - {from: split, to: grab}
  - {from: split, to: look}
  - {from: look.result, to: pick}
  - {from: look, to: pick}
  - {from: pick, to: big, guard: "value > 2"}
  - {from: pick, to: small, guard: else}
  - {from: big, to: again}
  - {from: small, to: again}
  - {from: again, to: both}
  - {from: grab, to: both}
  - {from: both, to: flag}
  - {from: flag.result, to: $ok}
  - {from: flag, to: done}
"""

DEADLOCK = """
activity: stuck
layer: primitive
lanes: [robot]
nodes:
  - {id: start, kind: initial, lane: robot}
  - {id: a, kind: action, op: noop, duration: 1, lane: robot}
  - {id: b, kind: action, op: noop, duration: 1, lane: robot}
  - {id: both, kind: join, lane: robot}
  - {id: done, kind: final, lane: robot}
flow: [[start, a, both, done], [b, both]]
edges: [{from: both, to: b}]
"""


CALLS = """
activities:
  - activity: grip
    layer: primitive
    parameters: [{name: force, type: float, default: 2.0}]
    outputs: [{name: ok, type: bool}]
    lanes: [robot]
    nodes:
      - {id: start, kind: initial, lane: robot}
      - {id: close, kind: action, op: noop, duration: "force * 0.5", lane: robot, outputs: [{name: ok, type: bool}]}
      - {id: done, kind: final, lane: robot}
    edges:
      - {from: start, to: close}
      - {from: close, to: done}
      - {from: close.ok, to: $ok}
  - activity: take
    layer: skill
    outputs: [{name: ok, type: bool}]
    lanes: [robot]
    nodes:
      - {id: start, kind: initial, lane: robot}
      - {id: g, kind: call, behavior: grip, args: {force: 3.0}, lane: robot}
      - {id: done, kind: final, lane: robot}
    edges:
      - {from: start, to: g}
      - {from: g, to: done}
      - {from: g.ok, to: $ok}
  - activity: job
    layer: task
    outputs: [{name: ok, type: bool}]
    lanes: [robot]
    nodes:
      - {id: start, kind: initial, lane: robot}
      - {id: t1, kind: call, behavior: take, lane: robot}
      - {id: t2, kind: call, behavior: take, lane: robot}
      - {id: done, kind: final, lane: robot}
    edges:
      - {from: start, to: t1}
      - {from: t1, to: t2}
      - {from: t2, to: done}
      - {from: t2.ok, to: $ok}
"""


def _write(tmp_path, text, name="m.yaml"):
    path = tmp_path / name
    path.write_text(textwrap.dedent(text))
    return str(path)


def _same(left, right, skip=("fire", "finish")) -> None:
    for field in fields(left):
        if field.name not in skip:
            assert getattr(left, field.name) == getattr(right, field.name), (left, field.name)


def _round_trip(activity):
    form = compile_activity(activity)
    data = encode(form, activity)
    if data is None:
        return form, None
    decoded = decode(json.loads(json.dumps(data)), PlanActivity(activity.name, lambda: activity))
    return form, decoded


@pytest.mark.parametrize("text", [RICH, DEADLOCK])
def test_a_decoded_plan_is_the_compiled_form_field_by_field(model, text):
    activity = next(iter(model(text).activities.values()))
    form, decoded = _round_trip(activity)
    assert decoded is not None
    assert len(decoded.nodes) == len(form.nodes) and len(decoded.edges) == len(form.edges)
    for mine, theirs in zip(decoded.nodes, form.nodes):
        assert isinstance(mine, CNode)
        _same(mine, theirs)
    for mine, theirs in zip(decoded.edges, form.edges):
        assert isinstance(mine, CEdge)
        _same(mine, theirs, skip=("test",))
        assert (mine.test is None) == (theirs.test is None)
    assert (decoded.param_edges, decoded.roots, decoded.root_accepts, decoded.single_action) == (
        form.param_edges, form.roots, form.root_accepts, form.single_action)  # fmt: skip


def _from_plans(library, name):
    """The activities a plan of ``name`` holds, decoded from JSON, their forms remembered."""
    activities = {}
    for callee in library.call_closure(name):
        model = library.get(callee)
        data = json.loads(json.dumps({**signature(model), "form": encode(compile_activity(model), model)}))
        activities[callee] = planned(callee, data, lambda model=model: model)
        remember(decode(data["form"], activities[callee]))
    return activities


def test_every_shipped_activity_runs_the_same_from_its_plan():
    library = Library.load(SHIPPED)
    calls = 0
    for activity in library.activities.values():
        activities = _from_plans(library, activity.name)
        calls += len(activities) > 1
        inputs = sample_inputs(library, activity.name, {})  # any values: both runs get the same
        for policy in ("ordered", "random"):
            expected = execute(library, activity.name, inputs, devices=DefaultDevices(), policy=policy, seed=3)
            form = compiled(activities[activity.name])
            assert form.activity is activities[activity.name]  # the decoded form, not a compile
            got = run_compiled(form, activities, bind_inputs(activity, inputs), DefaultDevices(), 3, policy)
            assert got.to_json() == expected.to_json(), activity.name
    assert calls >= 5


def _simulate(capsys, *argv):
    cache.STATS.clear()
    code = main(["simulate", *argv, "--json"])
    return code, capsys.readouterr().out, dict(cache.STATS)


def test_a_second_run_comes_from_the_plan_with_the_same_bytes(tmp_path, capsys, monkeypatch):
    path = _write(tmp_path, RICH)
    first = _simulate(capsys, path)
    assert first[2].get("stored", 0) >= 2  # the file's entry and the plan
    second = _simulate(capsys, path)
    assert second[2] == {"hit": 1}  # the plan alone: no file was loaded
    assert second[:2] == first[:2] and json.loads(first[1])["outputs"] == {"ok": True}
    monkeypatch.setenv("ACTGEN_CACHE", "off")
    assert _simulate(capsys, path)[:2] == first[:2]


def test_a_task_and_what_it_calls_run_from_the_plan(tmp_path, capsys):
    path = _write(tmp_path, CALLS)
    first = _simulate(capsys, path)
    second = _simulate(capsys, path)
    assert second[2] == {"hit": 1} and second[:2] == first[:2]
    data = json.loads(first[1])
    assert data["makespan"] == 3.0 and data["executions"]["job/take#2/grip/close"] == 1  # force 3.0 from the call
    assert data["failed_skill"] == {"path": "job/take", "skill": "take", "ok": None}  # the skills came with the plan


def test_a_message_that_needs_the_model_is_the_same_from_the_plan(tmp_path, capsys):
    path = _write(tmp_path, DEADLOCK)
    first = _simulate(capsys, path)
    second = _simulate(capsys, path)
    assert first[0] == 1 and json.loads(first[1])["stuck"][0]["edge"] == "a -> both"
    assert second[:2] == first[:2] and second[2]["hit"] >= 1


def test_an_edited_file_misses(tmp_path, capsys):
    path = _write(tmp_path, DEADLOCK)
    _simulate(capsys, path)
    _write(tmp_path, DEADLOCK.replace("duration: 1, lane: robot}\n  - {id: b", "duration: 4, lane: robot}\n  - {id: b"))
    code, out, stats = _simulate(capsys, path)
    assert stats.get("miss", 0) >= 1 and json.loads(out)["makespan"] == 4.0  # was 1.0


def _form_with(entry, column, value):
    """``entry`` with ``column`` of its plan's form replaced by ``value``."""
    entry["plan"]["forms"]["stuck"]["form"][column] = value
    return json.dumps(entry)


def _plan_with(entry, field, value):
    entry["plan"][field] = value
    return json.dumps(entry)


@pytest.mark.parametrize(
    "damage",
    [
        lambda entry: "not json",
        lambda entry: _plan_with(entry, "activity", 3),
        lambda entry: _plan_with(entry, "activity", "other"),
        lambda entry: _plan_with(entry, "skills", [1]),
        lambda entry: _form_with(entry, "into", [99] * 5),
        lambda entry: _form_with(entry, "kind", ["x"] * 5),
        lambda entry: _form_with(entry, "source", [1]),
        lambda entry: _form_with(entry, "outgoing", [[-2]] * 5),
        lambda entry: _form_with(entry, "extra", {"guard": {"0": "("}}),
        lambda entry: _form_with(entry, "extra", {"edge": {"1": [None, None, False, 0, None, None]}}),
    ],
)
def test_a_damaged_plan_is_ignored_and_rebuilt(tmp_path, capsys, monkeypatch, damage):
    monkeypatch.setenv("ACTGEN_CACHE_DIR", str(tmp_path / "cache"))
    path = _write(tmp_path, DEADLOCK)
    first = _simulate(capsys, path)
    (entry,) = (cache.cache_dir() / "plan").glob("*.json")
    entry.write_text(damage(json.loads(entry.read_text())))
    code, out, stats = _simulate(capsys, path)
    assert (code, out) == first[:2] and stats["corrupt"] == 1


def test_commands_that_read_the_model_or_inputs_load_it(tmp_path, capsys, monkeypatch):
    path, inputs = _write(tmp_path, RICH), _write(tmp_path, "{}", "in.yaml")
    loads: list[object] = []
    load = Library.load.__func__
    monkeypatch.setattr(Library, "load", classmethod(lambda cls, paths: loads.append(paths) or load(cls, paths)))
    for argv in (["simulate", path], ["simulate", path], ["simulate", path, "--devices", "nominal"],
                 ["simulate", path, "--inputs", inputs], ["--no-cache", "simulate", path],
                 ["simulate", path, "--gantt", str(tmp_path / "g.svg")]):  # fmt: skip
        before = len(loads)
        assert main(argv) == 0
        capsys.readouterr()
        assert len(loads) - before == (0 if argv == ["simulate", path] and before else 1), argv


def test_a_lower_size_limit_still_refuses_a_file_the_caches_hold(tmp_path, capsys):
    """Neither the plan nor the file's own entry (which took it under the old limit) lets it in."""
    path = _write(tmp_path, RICH)
    assert main(["simulate", path, "--json", "--max-bytes", "1M"]) == 0
    assert main(["simulate", path, "--json", "--max-bytes", "1M"]) == 0  # from the plan
    capsys.readouterr()
    assert main(["simulate", path, "--json", "--max-bytes", "100"]) == 2
    captured = capsys.readouterr()
    assert "--max-bytes" in captured.err and captured.out == ""
