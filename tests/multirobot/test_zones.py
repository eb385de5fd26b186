"""verify/zones.py: zones as mutual exclusion, zone_conflict with a shortest trace, deadlocks."""

from __future__ import annotations

import yaml
from multirobot_helpers import MODELS, TASKS

from actgen.library import Library
from actgen.multicell import MultiCell
from actgen.multirobot.build import Job, assembly_task
from actgen.multirobot.interlock import task_activity
from actgen.multirobot.shipped import NO_INTERLOCK_TASK, ONE_ROBOT_TASK, TWO_ROBOT_JOBS, TWO_ROBOT_TASK
from actgen.verify.findings import DEADLOCK, KINDS, ZONE_CONFLICT, ZONE_GAP, ZONE_KINDS
from actgen.verify.zones import check_zones, verify_task_zones


def test_zone_conflict_is_a_registered_finding_kind_of_the_zone_check_only():
    assert ZONE_CONFLICT in ZONE_KINDS and ZONE_CONFLICT not in KINDS  # one activity alone has no zones
    assert ZONE_GAP in ZONE_KINDS and ZONE_GAP not in KINDS


def test_the_two_robot_assembly_is_sound(library, cell):
    result = verify_task_zones(library, TWO_ROBOT_TASK, cell)
    assert result.sound and result.findings == [] and result.synchronisation.sound
    assert result.states > 10


def test_without_its_interlocks_the_task_has_a_zone_conflict_with_a_trace(library, cell):
    result = verify_task_zones(library, NO_INTERLOCK_TASK, cell)
    assert result.verdict == "unsound"
    conflict = next(f for f in result.findings if f.kind == ZONE_CONFLICT and "middle_column" in f.message)
    assert set(conflict.elements) == {"place_bar", "place_block_5"}
    assert conflict.file.endswith("two_robot_assembly_no_interlock.yaml") and conflict.line
    # the trace is a run: each robot's steps in its own order, the last step entering the zone
    assert "starts (place; in " in conflict.trace[-1] and "middle_column" in conflict.trace[-1]
    kr6 = [t for t in conflict.trace if t.startswith("kr6:")]
    assert kr6[0] == "kr6: pick_bar starts (pick)" and any("place_block_5 starts" in t for t in kr6)
    assert not any(line.startswith("kr6: place_block_5 ends") for line in conflict.trace)  # still inside at the end


def _built(library, cell, interlock: bool) -> Library:
    task = task_activity(assembly_task(cell, library, TWO_ROBOT_JOBS, "built", interlock=interlock))
    return Library.from_activities([*library.activities.values(), task])


def test_the_shipped_order_needs_the_interlock_its_swept_zones_demand(library, cell):
    """The KR 6 placing block 5 last (the 1.59x order): without the interlock the swept volumes
    call for, some interleaving has it bring block 5 while the UR5e puts the bar down."""
    without = check_zones(_built(library, cell, False), "built", cell)
    found = {f.message.split(":")[0]: f for f in without.findings if f.kind == ZONE_CONFLICT}
    assert set(found) == {"zone middle_column", "zone handover"}  # bar going down; the UR5e still at the handover
    assert set(found["zone middle_column"].elements) == {"place_bar", "place_block_5"}
    assert found["zone middle_column"].trace[-1] == "ur5e: place_bar starts (place; in middle_column)"
    assert check_zones(_built(library, cell, True), "built", cell).sound


def test_zones_that_miss_where_the_arms_meet_are_a_zone_gap(library, cell):
    """The fixture columns (boxes up to 15 cm above the plate, where the TCPs go) leave out the air
    where the KR 6's wrist meets the UR5e's: the zone check alone would pass what collides."""
    columns = [
        {"name": f"fixture_{side}", "min": (lo, 0.13, 0.0), "max": (hi, 0.37, 0.15)}
        for side, lo, hi in (("west", -0.24, -0.075), ("middle", -0.075, 0.075), ("east", 0.075, 0.24))
    ]
    old = MultiCell.model_validate(cell.model_dump() | {"zones": columns})
    result = check_zones(library, NO_INTERLOCK_TASK, old)
    gaps = [f for f in result.findings if f.kind == ZONE_GAP]
    assert gaps and any(set(f.elements) == {"place_block_5", "take_bar/grip"} for f in gaps)
    assert "can touch near [" in gaps[0].message and gaps[0].file and gaps[0].line
    assert not [f for f in check_zones(library, TWO_ROBOT_TASK, cell).findings if f.kind == ZONE_GAP]


def test_one_robot_cannot_conflict_with_itself(library, cell):
    assert check_zones(library, ONE_ROBOT_TASK, cell).sound


def test_the_handover_pair_may_share_its_zone_but_nothing_else_may(library, cell):
    assert check_zones(library, TWO_ROBOT_TASK, cell).sound
    strict = MultiCell.model_validate(
        cell.model_dump() | {"zones": [z.model_dump() | {"together": ()} for z in cell.zones]}
    )
    result = check_zones(library, TWO_ROBOT_TASK, strict)
    found = [f for f in result.findings if f.kind == ZONE_CONFLICT]
    assert found and "zone handover" in found[0].message


def _task_with(tmp_path, edit) -> Library:
    data = yaml.safe_load((TASKS / f"{TWO_ROBOT_TASK}.yaml").read_text(encoding="utf-8"))
    edit(data)
    path = tmp_path / "variant.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False), encoding="utf-8")
    library = Library.load([MODELS, TASKS / "handover.yaml", path])
    library.raise_for_errors()
    return library


def test_robots_each_waiting_for_the_other_is_a_deadlock(tmp_path, cell):
    """The UR5e asks for the middle column before it takes the bar; the arbiter grants the KR 6
    first, whose request comes after it has given the bar away: the UR5e waits for its grant,
    the arbiter for the KR 6, the KR 6 for the UR5e to take the bar."""

    def reorder(data):
        ur5e = next(chain for chain in data["flow"] if "take_bar" in chain)
        for name in ("ur5e_granted_middle_column_1", "ur5e_request_middle_column_1"):
            ur5e.insert(1, ur5e.pop(ur5e.index(name)))
        arbiter = next(chain for chain in data["flow"] if chain[1].startswith("middle_column_"))
        arbiter[1:-1] = arbiter[4:7] + arbiter[1:4]

    result = verify_task_zones(_task_with(tmp_path, reorder), TWO_ROBOT_TASK, cell)
    assert result.verdict == "unsound"
    deadlock = next(f for f in result.findings if f.kind == DEADLOCK)
    assert "ur5e waits at ur5e_granted_middle_column_1 for middle_column_grant_ur5e" in deadlock.message
    assert "kr6 waits at give_bar/wait_taken for part_taken" in deadlock.message
    assert deadlock.trace and deadlock.trace[0].startswith(("kr6:", "ur5e:"))


def test_a_declared_zone_occupies_whatever_the_poses(library, cell):
    declared = MultiCell.model_validate(
        cell.model_dump()
        | {
            "zones": [
                *(z.model_dump() for z in cell.zones),
                {"name": "camera_view", "min": (5, 5, 5), "max": (6, 6, 6), "skills": ("pick",)},
            ]
        }
    )
    result = check_zones(library, TWO_ROBOT_TASK, declared)
    conflict = next(f for f in result.findings if f.kind == ZONE_CONFLICT)
    assert "zone camera_view" in conflict.message
    rows = [r for r in result.occupations if r["skill"] == "pick"]
    assert rows and all(r["zones"]["camera_view"] == "declared" for r in rows)


def test_a_search_cut_short_is_inconclusive_never_sound(library, cell):
    result = check_zones(library, TWO_ROBOT_TASK, cell, max_states=20)
    assert result.verdict == "inconclusive" and "stopped after 20 states" in result.note


def test_zones_one_lane_holds_at_once_share_one_interlock():
    from actgen.multirobot.interlock import Entry, _grouped

    entries = [Entry("a", "ur5e", 0, 3, 0.0), Entry("b", "ur5e", 2, 5, 1.0), Entry("b", "kr6", 7, 8, 9.0)]
    assert _grouped(entries) == [Entry("a_and_b", "kr6", 7, 8, 9.0), Entry("a_and_b", "ur5e", 0, 5, 0.0)]
    apart = [Entry("a", "ur5e", 0, 1, 0.0), Entry("b", "ur5e", 2, 3, 1.0)]
    assert [e.zone for e in _grouped(apart)] == ["a", "b"]


def test_interlocks_on_overlapping_zones_do_not_deadlock(library, cell):
    """Twelve blocks and zones splitting the cell into west, middle and east: each robot sweeps its
    own side and the middle at once; per-zone arbiters with their own orders let each robot hold one
    zone and wait for the other's (a deadlock). One interlock for zones held together cannot."""
    block = next(p for p in cell.parts if p.id == "block_1").model_dump()
    parts, jobs = [p.model_dump() for p in cell.parts if p.fixed], {}
    for robot, sign, column in (("ur5e", -1.0, -0.15), ("kr6", 1.0, 0.15)):
        for k in range(6):
            start = (sign * (0.12 + 0.1 * (k % 2)), -0.13 - 0.08 * (k // 2), 0.015)
            target = (column if k % 3 else 0.0, 0.16 + 0.06 * (k % 4), 0.045 + 0.03 * (k // 4))
            parts.append(block | {"id": f"{robot}_{k}", "start": {"position": start}, "target": {"position": target}})
        jobs[robot] = tuple(Job("move", f"{robot}_{k}") for k in range(6))
    zones = [
        {"name": name, "min": (lo, -1.0, -0.1), "max": (hi, 1.0, 1.5)}
        for name, lo, hi in (("west", -1.0, -0.05), ("middle", -0.05, 0.05), ("east", 0.05, 1.0))
    ]
    split = MultiCell.model_validate(cell.model_dump() | {"parts": parts, "zones": zones})
    task = task_activity(assembly_task(split, library, jobs, "split"))
    result = verify_task_zones(Library.from_activities([*library.activities.values(), task]), "split", split)
    assert not [f for f in result.findings if f.kind == DEADLOCK], [f.message for f in result.findings]
    assert any("_and_" in (n.signal or "") for n in task.nodes)
