"""Property: a model ``validate`` passes without errors, ``generate --target all`` generates.

Variants of the shipped library (lanes, operations, argument values, defaults, names and calls
mutated at random) are checked as ``validate`` checks them: the catalogue's rules, then the
generator's own refusals (found by generating without writing). What the catalogue passes, only
the generator's identifier and structure checks may refuse; what validate passes generates with
every grammar check. Every error names a file, a line and an element; ``<unknown>`` appears in
no message.
"""

from __future__ import annotations

import math
import os
import shutil
from pathlib import Path

from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st

from actgen.catalogue.constraints import check as check_constraints
from actgen.catalogue.operations import OPERATIONS
from actgen.cell import load_cell
from actgen.cli import main
from actgen.codegen.generator import config_from_cell, deployment
from actgen.errors import Severity, has_errors
from actgen.languages import generate, preflight, targets
from actgen.library import Library
from actgen.model.elements import Activity, NodeKind

ROOT = Path(__file__).resolve().parents[2]
CELL = load_cell(ROOT / "activity_models" / "cells" / "iiwa_cell.yaml")
CELLS = [CELL, load_cell(ROOT / "activity_models" / "cells" / "ur5e_cell.yaml")]
SHIPPED = Library.load(ROOT / "activity_models")
NAMES = sorted(SHIPPED.activities)
LANES = ["robot", "vision", "task_controller"]
VALUES = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True, width=32),
    st.integers(-10_000, 10_000),
    st.booleans(),
    st.sampled_from(["vacuum_ok", "vacuum", "fast", "", "camera", "vacum_ok"]),
    st.builds(
        lambda x, z: {"position": [x, 0.0, z], "quaternion": [0.0, 1.0, 0.0, 0.0]}, st.floats(-3, 3), st.floats(-1, 3)
    ),
    st.none(),
)
BACKSTOP = {"codegen", "codegen-structure"}  # docs/model-format.md, "The catalogue"
IDENTS = st.sampled_from(
    ["pick2", "p" * 30, "END", "def", "move-ptp", "pick up", "Pick", "x" * 70, "vacuum_on", "MoveJ", "if"]
)


def rebuild(model, **updates):
    return type(model)(**{name: getattr(model, name) for name in type(model).model_fields} | updates)


def _mutate_node(activity: Activity, data, field: str) -> Activity:
    nodes = list(activity.nodes)
    index = data.draw(st.integers(0, len(nodes) - 1))
    node = nodes[index]
    if field == "lane":
        lane = data.draw(st.sampled_from(LANES))
        lanes = (
            activity.lanes if lane in activity.lane_map else activity.lanes + (rebuild(activity.lanes[0], name=lane),)
        )
        nodes[index] = rebuild(node, lane=lane)
        return rebuild(activity, nodes=tuple(nodes), lanes=lanes)
    if field == "op" and node.kind is NodeKind.ACTION:
        nodes[index] = rebuild(node, op=data.draw(st.sampled_from([*OPERATIONS, "move_pt", "noop", "teleport"])))
    elif field == "arg" and node.args:
        name = data.draw(st.sampled_from(sorted(node.args)))
        nodes[index] = rebuild(node, args={**node.args, name: data.draw(VALUES)})
    elif field == "behavior" and node.kind is NodeKind.CALL:
        nodes[index] = rebuild(node, behavior=data.draw(st.sampled_from(NAMES)))
    elif field == "id":
        nodes[index] = rebuild(node, id=data.draw(IDENTS))
    return rebuild(activity, nodes=tuple(nodes))


def _insert_call(activity: Activity, data) -> Activity:
    """A new call node spliced into a control edge: any activity, in any lane (the issue's case:
    wait_input called from the robot lane of a three-lane skill)."""
    # (an edge whose source an earlier "id" mutation renamed names no node: nothing to copy)
    controls = [
        e for e in activity.edges if e.kind.value == "control" and not e.guard and e.source in activity.node_map
    ]
    if not controls:
        return activity
    edge = data.draw(st.sampled_from(controls))
    callee = SHIPPED.activities[data.draw(st.sampled_from(NAMES))]
    lane = data.draw(st.sampled_from([lane.name for lane in activity.lanes]))
    args = {p.name: data.draw(VALUES) for p in callee.parameters if not p.has_default}
    node = rebuild(
        activity.node(edge.source),
        id="inserted",
        kind=NodeKind.CALL,
        lane=lane,
        behavior=callee.name,
        args=args,
        op=None,
        outputs=(),
        duration=None,
        signal=None,
        decision_input=None,
    )
    edges = [e for e in activity.edges if e is not edge] + [
        rebuild(edge, target="inserted"),
        rebuild(edge, source="inserted"),
    ]
    return rebuild(activity, nodes=activity.nodes + (node,), edges=tuple(edges))


def _mutate_parameter(activity: Activity, data) -> Activity:
    if not activity.parameters:
        return activity
    params = list(activity.parameters)
    index = data.draw(st.integers(0, len(params) - 1))
    if data.draw(st.booleans()):
        params[index] = rebuild(params[index], default=data.draw(VALUES), has_default=True)
    else:
        params[index] = rebuild(
            params[index], type=data.draw(st.sampled_from(["float", "int", "bool", "str", "Pose", "any"]))
        )
    return rebuild(activity, parameters=tuple(params))


def _rename(activities: dict[str, Activity], old: str, new: str) -> dict[str, Activity]:
    out = {}
    for name, activity in activities.items():
        nodes = tuple(rebuild(n, behavior=new) if n.behavior == old else n for n in activity.nodes)
        activity = rebuild(activity, nodes=nodes, name=new if name == old else name)
        out[activity.name] = activity
    return out


@st.composite
def variants(draw) -> Library:
    activities = dict(SHIPPED.activities)
    for _ in range(draw(st.integers(1, 3))):
        name = draw(st.sampled_from(sorted(activities)))
        kind = draw(
            st.sampled_from(["lane", "op", "arg", "arg", "behavior", "id", "parameter", "rename", "call", "call"])
        )
        if kind == "call":
            activities[name] = _insert_call(activities[name], _Draw(draw))
        elif kind == "rename":
            activities = _rename(activities, name, draw(IDENTS))
        elif kind == "parameter":
            activities[name] = _mutate_parameter(activities[name], _Draw(draw))
        else:
            activities[name] = _mutate_node(activities[name], _Draw(draw), kind)
    return Library.from_activities(activities.values())


class _Draw:
    """``data.draw`` for the helpers, inside a composite strategy."""

    def __init__(self, draw):
        self.draw = draw


def _assert_located(diagnostics) -> None:
    for d in diagnostics:
        text = d.format()
        assert "<unknown>" not in text
        if d.severity is Severity.ERROR:
            assert d.location.file and d.location.line is not None and d.element, text


def _generates(library: Library, cell=CELL) -> None:
    generate(library, targets(), config_from_cell(cell))  # with the grammar checks, as the CLI runs it


@settings(
    max_examples=int(os.environ.get("ACTGEN_PROPERTY_EXAMPLES", "80")),
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
)
@given(variants(), st.sampled_from(CELLS))
def test_what_validate_passes_generates(library, cell):
    config = config_from_cell(cell)
    found = [*library.diagnostics, *preflight(library, config)]
    _assert_located(found)
    rules = check_constraints(library, deployment(config))
    _assert_located(rules)
    if has_errors(library.diagnostics) or has_errors(rules):
        event("refused at load" if has_errors(library.diagnostics) else "refused by the catalogue")
        return
    event("generated")
    # what only the generator itself finds: identifiers per language, control-flow structure
    assert {d.code for d in found if d.severity is Severity.ERROR} <= BACKSTOP, "\n".join(d.format() for d in found)
    if has_errors(found):
        event("refused by the generator's own checks")
        return
    _generates(library, cell)


def test_the_shipped_library_validates_and_generates():
    config = config_from_cell(CELL)
    assert not has_errors(preflight(SHIPPED, config))
    _generates(SHIPPED)


def test_the_reported_case_is_caught_by_validate_with_its_location(tmp_path, capsys):
    """wait_input called straight from the robot lane of a three-lane skill (issue 13): validate
    passed it, generate stopped with ``<unknown>: literal 'vacuum_ok' cannot appear ...``."""
    shutil.copytree(ROOT / "activity_models", tmp_path / "models")
    skill = tmp_path / "models" / "skills" / "pick_localized.yaml"
    text = skill.read_text()
    text = text.replace(
        "  - {id: pick, kind: call, lane: robot, behavior: pick}\n",
        "  - {id: pick, kind: call, lane: robot, behavior: pick}\n"
        "  - {id: chk, kind: call, lane: robot, behavior: wait_input, args: {input: vacuum_ok}}\n",
    )
    skill.write_text(text.replace("depart_world, pick, done]", "depart_world, pick, chk, done]"))
    cell = str(ROOT / "activity_models" / "cells" / "iiwa_cell.yaml")
    assert main(["validate", str(tmp_path / "models"), "--cell", cell]) == 2
    out = capsys.readouterr().out
    line = next(n for n, t in enumerate(skill.read_text().splitlines(), 1) if "id: chk" in t)
    assert (
        f"pick_localized.yaml:{line}: element \"chk\": 'wait_input' runs only on the robot but cannot be a "
        "skill-selector case" in out
    )
    assert "hint: call 'wait_input' from a skill whose nodes are all in lane 'robot' (as 'pick' does)" in out
    assert (
        main(["generate", str(tmp_path / "models"), "--target", "all", "--out", str(tmp_path / "gen"), "--cell", cell])
        == 2
    )
    err = capsys.readouterr().err
    assert f'pick_localized.yaml:{line}: element "chk"' in err and "<unknown>" not in err
    assert not (tmp_path / "gen").exists()


def test_a_non_finite_literal_is_refused_before_generation():
    pick = SHIPPED.activities["pick"]
    nodes = tuple(rebuild(n, args={**n.args, "speed": math.inf}) if n.id == "to_grip" else n for n in pick.nodes)
    library = Library.from_activities(
        [*(a for a in SHIPPED.activities.values() if a.name != "pick"), rebuild(pick, nodes=nodes)]
    )
    codes = {d.code for d in [*library.diagnostics, *check_constraints(library)] if d.severity is Severity.ERROR}
    assert codes & {"argument-type", "argument-value"}
