"""Unbounded retries: a loop that tries again after a failed outcome with no counter bounding it
is a finding (``unbounded_retry``); the bounded loop ``recipe compile`` writes is not, and neither
is a livelock."""

from __future__ import annotations

import json
from pathlib import Path

from actgen.library import Library
from actgen.recipe import check_recipe
from actgen.recipe.tree_compile import library_with_task, recipe_activities
from actgen.verify import verify_activity

ROOT = Path(__file__).resolve().parents[2]
UNTIL_GRIPPED = """
activity: grab_until_gripped
layer: primitive
lanes: [robot]
nodes:
  - {id: start, kind: initial, lane: robot}
  - {id: again, kind: merge, lane: robot}
  - {id: grab, kind: action, lane: robot, op: vacuum_check, outputs: [{name: ok, type: bool}]}
  - {id: gripped, kind: decision, lane: robot}
  - {id: done, kind: final, lane: robot}
flow:
  - [start, again, grab, gripped]
edges:
  - {from: gripped, to: done, guard: "GUARD"}
  - {from: gripped, to: again, guard: "BACK"}
"""


def _verify_text(tmp_path, text: str):
    path = tmp_path / "loop.yaml"
    path.write_text(text)
    return verify_activity(Library.load(path), "grab_until_gripped")


def test_a_retry_loop_without_a_counter_is_an_unbounded_retry(tmp_path):
    for success, back in (("grab.ok == true", "else"), ("grab.ok", "not grab.ok"), ("else", "grab.ok == false")):
        text = UNTIL_GRIPPED.replace('"GUARD"', f'"{success}"' if success != "else" else "else")
        result = _verify_text(tmp_path, text.replace('"BACK"', f'"{back}"' if back != "else" else "else"))
        assert result.verdict == "unsound", (success, back)
        (finding,) = result.findings  # the outcome is fresh at every attempt: no livelock, yet no bound
        assert finding.kind == "unbounded_retry" and finding.elements == ["again", "grab", "gripped"]
        assert "tries again when grab.ok fails" in finding.message and finding.line is not None


def test_a_loop_that_goes_round_on_success_is_no_retry(tmp_path):
    text = UNTIL_GRIPPED.replace('"GUARD"', "else").replace('"BACK"', '"grab.ok"')
    assert _verify_text(tmp_path, text).verdict == "sound"


def _compiled(library: Library):
    data = json.loads((ROOT / "activity_models" / "recipes" / "assembly_tasks.json").read_text())
    (task,) = recipe_activities(check_recipe(data, library).raise_for_errors(), library, "tree")
    return task


def test_the_compiled_retry_is_bounded_and_without_its_bound_it_is_not(shipped_library):
    task = _compiled(shipped_library)
    assert verify_activity(library_with_task(shipped_library, [task]), "tree").verdict == "sound"
    edges = tuple(
        e.model_copy(update={"guard": e.guard.split(" and value <")[0]}) if e.guard and "and value <" in e.guard else e
        for e in task.edges
    )
    unbounded = task.model_copy(update={"edges": edges})
    result = verify_activity(library_with_task(shipped_library, [unbounded]), "tree")
    kinds = sorted(f.kind for f in result.findings)
    assert kinds == ["unbounded_retry", "unbounded_retry"], [f.message for f in result.findings]
    assert any("retry_3_attempts" in f.elements and "s1" in f.elements for f in result.findings)


def test_an_unbounded_retry_that_can_never_succeed_is_also_a_livelock(tmp_path):
    # the outcome is read once, before the loop: when it failed, every attempt fails the same way
    text = (
        UNTIL_GRIPPED.replace("  - [start, again, grab, gripped]", "  - [start, grab, again, work, gripped]")
        .replace(
            "  - {id: gripped,",
            "  - {id: work, kind: action, lane: robot, op: noop}\n  - {id: gripped,",
        )
        .replace('"GUARD"', '"grab.ok == true"')
        .replace('"BACK"', "else")
    )
    result = _verify_text(tmp_path, text)
    by_kind = {f.kind: f for f in result.findings}
    assert sorted(by_kind) == ["livelock", "unbounded_retry"]
    assert by_kind["livelock"].witness["outputs"] == [{"name": "ok", "node": "grab", "value": False}]
