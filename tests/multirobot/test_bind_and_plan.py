"""Lane binding (two robots are two lifelines), each branch's steps, and zone occupation from poses."""

from __future__ import annotations

import pytest
from multirobot_helpers import MODELS

from actgen.errors import InputError
from actgen.library import Library
from actgen.multirobot.bind import bind_task
from actgen.multirobot.occupancy import occupations
from actgen.multirobot.plan import read_plan
from actgen.multirobot.shipped import TWO_ROBOT_TASK
from actgen.verify import verify_activity
from actgen.verify.findings import LANE_CONFLICT


def test_binding_gives_each_robot_its_own_copy_of_the_skills(library, cell):
    bound = bind_task(library, TWO_ROBOT_TASK, cell.lanes)
    pick = bound.get("pick@kr6")
    assert {n.lane for n in pick.nodes} == {"kr6"}
    assert {n.behavior for n in pick.calls()} >= {"move_ptp@kr6", "vacuum_on@kr6"}
    give = bound.get("give_part@kr6")  # the composite's signals stay with the task controller
    assert {n.lane for n in give.nodes if n.kind.value in ("send", "accept")} == {"task_controller"}
    task = bound.get(TWO_ROBOT_TASK)
    assert {n.behavior for n in task.calls() if n.lane == "ur5e"} == {"take_part@ur5e", "pick@ur5e", "place@ur5e"}


def test_unbound_the_two_robots_are_one_lifeline_and_the_verifier_says_so(library, cell):
    """Why binding exists: without it both robots' skills run on the one lane 'robot'."""
    unbound = verify_activity(library, TWO_ROBOT_TASK)
    assert any(f.kind == LANE_CONFLICT and f.lane == "robot" for f in unbound.findings)
    assert verify_activity(bind_task(library, TWO_ROBOT_TASK, cell.lanes), TWO_ROBOT_TASK).sound


def test_a_task_that_calls_robot_skills_from_an_unbound_lane_is_refused(library):
    with pytest.raises(InputError, match="not bound to a robot of the cell"):
        bind_task(library, TWO_ROBOT_TASK, ["ur5e"])


def test_a_task_node_on_the_role_lane_is_refused(tmp_path):
    path = tmp_path / "bad.yaml"
    path.write_text(
        (MODELS / "tasks" / "assembly.yaml")
        .read_text(encoding="utf-8")
        .replace("activity: assembly", "activity: bad")
        .replace("lanes: [task_controller, robot, vision]", "lanes: [task_controller, robot, vision, ur5e]")
        .replace(
            "  - {id: start, kind: initial, lane: task_controller}", "  - {id: start, kind: initial, lane: robot}"
        ),
        encoding="utf-8",
    )
    library = Library.load([MODELS, path])
    with pytest.raises(InputError, match="puts start on the lane 'robot'"):
        bind_task(library, "bad", ["ur5e"])


def test_the_plan_opens_the_handover_halves_into_their_steps(library):
    plan = read_plan(library, TWO_ROBOT_TASK)
    kr6 = next(b for b in plan.branches if b.lane == "kr6")
    labels = [s.label for s in kr6.steps]
    assert labels[:5] == ["pick_bar", "give_bar/present", "give_bar/offer", "give_bar/wait_taken", "give_bar/let_go"]
    assert next(s for s in kr6.steps if s.label == "give_bar/present").group == "give_part"
    assert {b.lane for b in plan.branches} == {"ur5e", "kr6", "task_controller"}


def test_zones_are_derived_from_the_links_swept_volume(library, cell):
    found = occupations(library, read_plan(library, TWO_ROBOT_TASK), cell)
    zones = {"/".join(path): o for path, o in found.items()}
    assert zones["place_block_5"].why == {"handover": "swept", "middle_column": "swept"}
    assert zones["place_bar"].zones == {"middle_column"}
    assert zones["give_bar/present"].zones == {"handover"} and zones["give_bar/present"].rests == {"handover"}
    assert zones["pick_bar"].zones == frozenset() and zones["place_block_3"].zones == frozenset()
    # the UR5e's place of the bar: its TCP never enters the middle-column box (the zone the old,
    # TCP-only derivation would have left free), its links do
    middle = cell.zone("middle_column")
    tcp = zones["place_bar"].poses
    assert not any(middle.contains(p) for p in tcp)
    assert not any(_segment_hits(a, b, middle.min, middle.max) for a, b in zip(tcp, tcp[1:]))


def _segment_hits(a, b, low, high) -> bool:
    """Slab test of the straight TCP path a-b against a box (what occupation used to test)."""
    t0, t1 = 0.0, 1.0
    for start, end, lo, hi in zip(a, b, low, high):
        d = end - start
        if abs(d) < 1e-15:
            if not lo <= start <= hi:
                return False
            continue
        u, v = (lo - start) / d, (hi - start) / d
        t0, t1 = max(t0, min(u, v)), min(t1, max(u, v))
        if t0 > t1:
            return False
    return True
