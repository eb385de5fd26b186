"""Guards read as constraints: the models of issue 23, witnesses that the executor reproduces,
the fall-back to free choice, and validate's exhaustiveness warning."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

import forked_cli
from actgen.errors import InputError
from actgen.library import Library
from actgen.model.expr import evaluate, parse
from actgen.semantics import DeviceHandler, OpRequest, OpResult, execute
from actgen.verify import Verifier

HERE = Path(__file__).parent
GUARDS = HERE / "data_guards"
ROOT = HERE.parents[1]


@pytest.fixture(scope="module")
def library() -> Library:
    return Library.load([GUARDS, HERE / "data" / "no_branch.yaml"])


def _verify(library: Library, name: str, guards: str = "auto", method: str = "auto"):
    return Verifier(library, method, guards=guards).verify(name)


# --- the five models of the issue: two real failures found, three false alarms gone --------------


@pytest.mark.parametrize("method", ["auto", "explicit", "full"])
def test_uncovered_guards_are_a_no_branch_finding_with_witness(library, method):
    result = _verify(library, "no_branch_model", method=method)
    (finding,) = result.findings
    assert finding.kind == "no_branch" and finding.elements == ["dec"]
    x = finding.witness["inputs"]["x"]
    assert 0 <= x <= 1 and "x = 0" in finding.message
    assert finding.trace == ["start->dec", "dec:no_branch"]
    assert _verify(library, "no_branch_model", "free", method).sound  # what free choice claimed


@pytest.mark.parametrize("method", ["auto", "explicit", "full"])
def test_loop_on_a_value_the_body_never_changes_is_a_livelock(library, method):
    result = _verify(library, "constant_loop_model", method=method)
    (finding,) = result.findings
    assert finding.kind == "livelock" and finding.elements == ["again", "more", "work"]  # the cycle, not the way in
    assert finding.witness == {"inputs": {"x": 1}}
    assert _verify(library, "constant_loop_model", "free", method).sound


@pytest.mark.parametrize(
    "name, free_kinds",
    [
        ("same_value_model", {"deadlock"}),
        ("contradiction_model", {"lane_conflict"}),
        ("disabled_branch_model", {"dead_node"}),
    ],
)
@pytest.mark.parametrize("method", ["auto", "explicit", "full"])
def test_false_alarms_of_free_choice_are_gone(library, name, free_kinds, method):
    assert {f.kind for f in _verify(library, name, "free", method).findings} == free_kinds
    result = _verify(library, name, method=method)
    assert result.verdict == "sound" and result.findings == []
    assert "guards read as constraints" in result.note


def test_disabled_branches_are_named_in_the_note(library):
    assert "never taken (no input satisfies their guards): debug" in _verify(library, "disabled_branch_model").note
    assert "never taken (no input satisfies their guards): odd" in _verify(library, "contradiction_model").note


def test_counter_loop_with_a_declared_bound_stays_finite_and_sound(library):
    result = _verify(library, "counter_loop_model", "data")
    assert result.verdict == "sound" and result.states < 20


def test_uncovered_output_values_give_a_witness_per_reading(library):
    (finding,) = _verify(library, "force_check_model").findings
    assert finding.kind == "no_branch" and finding.elements == ["judge"]
    (reading,) = finding.witness["outputs"]
    assert reading["name"] == "force" and 20 <= reading["value"] <= 30 and "read_by" not in reading  # written once


def test_loop_on_an_output_written_once_before_it_is_a_livelock(library):
    (finding,) = _verify(library, "settled_loop_model").findings
    assert finding.kind == "livelock" and finding.elements == ["again", "more", "work"]
    assert finding.witness["outputs"] == [{"name": "ok", "node": "check", "value": True}]


def test_output_a_loop_tests_without_writing_it_again_falls_back(tmp_path):
    path = tmp_path / "inner.yaml"  # the outer loop checks again, the inner one tests ok without it
    path.write_text("""activity: inner_loop
layer: primitive
lanes: [robot]
nodes:
  - {id: start, kind: initial, lane: robot}
  - {id: outer, kind: merge, lane: robot}
  - {id: check, kind: action, lane: robot, op: vacuum_check, outputs: [{name: ok, type: bool}]}
  - {id: gate, kind: decision, lane: robot}
  - {id: inner, kind: merge, lane: robot}
  - {id: work, kind: action, lane: robot, op: noop}
  - {id: more, kind: decision, lane: robot}
  - {id: done, kind: final, lane: robot}
flow:
  - [start, outer, check, gate]
  - [inner, work, more]
edges:
  - {from: gate, to: inner, guard: "check.ok"}
  - {from: gate, to: done, guard: else}
  - {from: more, to: inner, guard: "check.ok"}
  - {from: more, to: outer, guard: else}
""")
    result = Verifier(Library.load(path)).verify("inner_loop")
    assert (
        "free choice at decisions: decision more reads check.ok, which a loop through it does not write again"
        in result.note
    )


# --- every witness is reproduced by the executor -------------------------------------------------


class _Scripted(DeviceHandler):
    """Device outputs from a witness: each reading's value, in the order the trace reads them."""

    def __init__(self, outputs: list[dict]):
        self.outputs = list(outputs)

    def run(self, request: OpRequest) -> OpResult:
        pins = {p.name for p in request.node.outputs}
        values = {}
        for reading in list(self.outputs):
            if reading.get("node", request.node.id) != request.node.id:
                continue
            if reading["name"] in pins and reading["name"] not in values:
                values[reading["name"]] = reading["value"]
                self.outputs.remove(reading)
        return OpResult(0.0, values)


def _corpus() -> list[tuple[Library, str]]:
    found = []
    for path in sorted(list(GUARDS.glob("*.yaml")) + list((HERE / "data").glob("*.yaml"))):
        lib = Library.load(path)
        found += [(lib, name) for name in sorted(lib.activities)]
    return found


EXPECTED = {
    "no_branch": "deadlock",
    "deadlock": "deadlock",
    "livelock": "failed",
    "improper_completion": "improper_completion",
}


def test_every_witness_is_reproduced_by_simulation():
    checked = 0
    for lib, name in _corpus():
        for finding in Verifier(lib).verify(name).findings:
            if finding.witness is None:
                continue
            inputs = finding.witness["inputs"]
            _guards_hold(lib, name, finding.trace, inputs)
            if finding.kind not in EXPECTED:
                continue
            run = execute(
                lib, name, inputs=inputs, devices=_Scripted(finding.witness.get("outputs", [])), max_steps=20_000
            )
            assert run.status == EXPECTED[finding.kind], (name, finding.kind, run.message)
            if finding.kind == "no_branch":
                assert "no branch guard holds" in run.message and finding.elements[0] in run.message
            if finding.kind == "livelock":
                assert "max_steps" in run.message
            checked += 1
    assert checked >= 3  # no_branch (inputs and outputs) and livelock at least


def _guards_hold(lib: Library, name: str, trace: list[str], inputs: dict) -> None:
    """Each decision branch of the trace is one the witness inputs select (parameters only)."""
    activity = lib.get(name)
    for label in trace:
        source, arrow, target = label.partition("->")
        if not arrow or source not in activity.node_map or activity.node(source).kind.value != "decision":
            continue
        edges = activity.outgoing(source)
        if any(set(_names(e.guard)) - set(inputs) for e in edges if e.guard and not e.is_else):
            continue  # reads outputs: checked by the simulation
        held = [e.target for e in edges if e.guard and not e.is_else and evaluate(parse(e.guard), inputs)]
        assert target in held or (not held and any(e.is_else and e.target == target for e in edges)), (
            name,
            label,
            inputs,
        )


def _names(guard: str) -> set[str]:
    from actgen.model.expr import free_names

    return free_names(parse(guard))


# --- free choice, auto's fall-back, the CLI ------------------------------------------------------


def test_auto_falls_back_to_free_choice_and_says_why(library):
    result = _verify(library, "untyped_guard_model")
    assert result.sound and "free choice at decisions" in result.note and "'mode'" in result.note
    with pytest.raises(InputError, match="no declared domain"):
        _verify(library, "untyped_guard_model", "data")


def test_models_without_data_guards_are_unchanged():
    data = Library.load(HERE / "data")
    for name in sorted(data.activities):
        if name == "no_branch_model":
            continue
        free, auto = Verifier(data, guards="free").verify(name), Verifier(data).verify(name)
        assert (free.verdict, [(f.kind, f.elements, f.trace) for f in free.findings]) == (
            auto.verdict,
            [(f.kind, f.elements, f.trace) for f in auto.findings],
        ), name


def test_data_reading_of_constant_guards_keeps_every_finding_but_disabled_branches():
    data = Library.load(HERE / "data")
    for name in sorted(data.activities):
        free, forced = Verifier(data, guards="free").verify(name), Verifier(data, guards="data").verify(name)
        kinds = {f.kind for f in free.findings} - ({"dead_node"} if name == "dead_node_model" else set())
        if name == "no_branch_model":
            kinds = {"no_branch"}
        assert {f.kind for f in forced.findings} == kinds and forced.states > 0, name
    assert (
        "never taken (no input satisfies their guards): recover"
        in Verifier(data, guards="data").verify("dead_node_model").note
    )


def _cli(*args: str, fresh: bool = False) -> subprocess.CompletedProcess:
    """The command with a bare environment: forked from this process (tests/forked_cli.py), or with
    ``fresh`` as ``python -m actgen`` (the verify family's one such run)."""
    env = {"PYTHONPATH": str(ROOT / "src"), "PATH": "/usr/bin:/bin"}
    if not fresh:
        return forked_cli.run(args, cwd=ROOT, env=env, timeout=120)
    return subprocess.run(
        [sys.executable, "-m", "actgen", *args], capture_output=True, text=True, env=env, cwd=ROOT, timeout=120
    )


def test_cli_prints_the_witness_and_simulate_reproduces_it():
    done = _cli("verify", str(HERE / "data" / "no_branch.yaml"), "--json", "--activity", "no_branch_model", fresh=True)
    assert done.returncode == 1
    (finding,) = json.loads(done.stdout)["findings"]
    assert finding["kind"] == "no_branch" and finding["witness"] == {"inputs": {"x": 0}}
    text = _cli("verify", str(HERE / "data" / "no_branch.yaml"))
    assert "witness: x = 0 (simulate --input x=0)" in text.stdout
    run = _cli("simulate", str(HERE / "data" / "no_branch.yaml"), "--input", "x=0")
    assert run.returncode == 1 and "no branch guard holds" in run.stdout
    free = _cli("verify", str(HERE / "data" / "no_branch.yaml"), "--guards", "free")
    assert free.returncode == 0
    bad = _cli("verify", str(GUARDS / "untyped_guard.yaml"), "--guards", "data")
    assert bad.returncode == 2 and "no declared domain" in bad.stderr and "Traceback" not in bad.stderr


def test_validate_warns_when_guards_do_not_cover_the_domain():
    done = _cli("validate", str(HERE / "data" / "no_branch.yaml"), str(GUARDS / "force_check.yaml"))
    assert done.returncode == 0
    assert 'no_branch.yaml:9: warning: element "dec": decision dec: no guard holds for x = 0' in done.stdout
    assert 'element "judge": decision judge: no guard holds for force = 20' in done.stdout
    covered = _cli("validate", str(GUARDS / "same_value.yaml"))  # guards with else cover everything
    assert "no guard holds" not in covered.stdout
    assert "unknown device operation 'read_force'" in done.stdout  # a PC-lane op the catalogue lacks: a warning
    assert "3 warning(s)" in done.stdout


def test_range_must_be_two_ordered_numbers(tmp_path):
    path = tmp_path / "bad.yaml"
    path.write_text((GUARDS / "disabled_branch.yaml").read_text().replace("range: [0.0, 1.0]", "range: [2, 1]"))
    library = Library.load(path)
    assert not library.ok and any(
        "'range' must be [low, high]" in d.message and d.location.line == 5 and d.element == "speed"
        for d in library.diagnostics
    )


def test_simulate_refuses_inputs_outside_the_declared_range(library):
    with pytest.raises(InputError, match=r"outside its declared range \[0.0, 1.0\]"):
        execute(library, "disabled_branch_model", inputs={"speed": 3.0})
    assert execute(library, "disabled_branch_model", inputs={"speed": 1.0}).status == "completed"


def test_integer_guards_are_decided_over_the_integers(tmp_path):
    text = (HERE / "data" / "no_branch.yaml").read_text().replace('"x > 1"', '"x >= 1"').replace('"x < 0"', '"x <= 0"')
    for type_name, verdict in (("int", "sound"), ("float", "unsound")):  # 0 < x < 1 holds no integer
        path = tmp_path / f"{type_name}.yaml"
        path.write_text(text.replace("type: float", f"type: {type_name}"))
        result = Verifier(Library.load(path)).verify("no_branch_model")
        assert result.verdict == verdict, type_name
        if verdict == "unsound":
            assert 0 < result.findings[0].witness["inputs"]["x"] < 1


def test_a_declared_range_can_close_the_gap(tmp_path):
    path = tmp_path / "ranged.yaml"
    path.write_text(
        (HERE / "data" / "no_branch.yaml").read_text().replace("type: float}", "type: float, range: [2, 5]}")
    )
    assert Verifier(Library.load(path)).verify("no_branch_model").sound


def test_the_witness_gives_every_input_simulate_needs(tmp_path):
    path = tmp_path / "more.yaml"
    path.write_text(
        (HERE / "data" / "no_branch.yaml")
        .read_text()
        .replace("  - {name: x, type: float}", "  - {name: x, type: float}\n  - {name: n, type: int, range: [3, 9]}")
    )
    library = Library.load(path)
    (finding,) = Verifier(library).verify("no_branch_model").findings
    assert finding.witness["inputs"]["n"] == 3  # read by no guard, still needed to run
    assert execute(library, "no_branch_model", inputs=finding.witness["inputs"]).status == "deadlock"


def test_random_models_witnesses_reproduce_deadlocks_and_livelocks(random_libraries):
    """The generator's guards read its int parameter c: every deadlock and livelock found with a
    witness happens when the model runs with it (an improper completion also needs the one
    interleaving the trace shows, which the executor's policy may not pick: not asserted)."""
    checked = 0
    for number, lib in enumerate(random_libraries[:250]):
        for finding in Verifier(lib, max_states=20_000).verify("main").findings:
            if finding.witness is None or finding.kind not in ("deadlock", "no_branch", "livelock"):
                continue
            run = execute(lib, "main", inputs=finding.witness["inputs"], max_steps=20_000)
            assert run.status == EXPECTED[finding.kind], (number, finding.kind, finding.witness, run.message)
            checked += 1
    assert checked >= 40
