"""The CAD route end to end through the CLI: parts, annotations in both styles, recipe, dry run, picture.

The OpenCascade commands ran in one batch process (the ``demo`` fixture); the recipe checks that
need no OpenCascade (validate, dry run) run as their own processes."""

from __future__ import annotations

import json

import numpy as np
import pytest
import yaml
from cad_helpers import CAD, CELL, MODELS, SESSION, TASK, batch, cli, run_actgen

BLOCKS = ["block/block_1|assembly", "block/block_2|assembly", "block/block_3|assembly"]
PLATE = "plate/base_plate|assembly"


def _cell() -> dict:
    return yaml.safe_load(CELL.read_text())


@pytest.fixture(scope="module")
def parts_report(demo) -> dict:
    return demo["runs"]["parts"].json()


def test_cad_parts_as_a_user_runs_it_lists_the_shipped_assembly(parts_report):
    """The CAD family's one ``python -m actgen`` (a fresh interpreter, as a user starts it): the
    shipped STEP file lists the parts the demo batch lists for the file make_assembly.py writes."""
    done = run_actgen("cad", "parts", CAD / "assembly.step", "--json", timeout=300, fresh=True)
    assert done.returncode == 0, done.stderr
    assert json.loads(done.stdout)["parts"] == parts_report["parts"]


def test_parts_lists_every_instance_with_pose_box_and_faces(parts_report):
    parts = {p["id"]: p for p in parts_report["parts"]}
    assert sorted(parts) == sorted(BLOCKS + [PLATE])
    size = np.array(_cell()["parts"][0]["size"])
    for spec, part_id in zip(_cell()["parts"], BLOCKS):
        part = parts[part_id]
        target = np.array(spec["target"]["position"])
        assert np.allclose(part["pose"]["position"], target, atol=1e-9)
        assert np.allclose(part["bounding_box"]["min"], target - size / 2, atol=1e-9)
        assert np.allclose(part["bounding_box"]["max"], target + size / 2, atol=1e-9)
        assert len(part["faces"]) == 6 and part["vertices"] == 8
        top = [f for f in part["faces"] if np.allclose(f["normal"], [0, 0, 1])]
        assert len(top) == 1 and np.allclose(top[0]["centre"], target + [0, 0, size[2] / 2])
    plate = parts[PLATE]
    assert [f["kind"] for f in plate["faces"]].count("cylinder") == 2  # the two locating holes
    assert plate["part"] == "plate" and plate["instance"] == "base_plate" and plate["assembly"] == "assembly"


def test_the_cad_plate_is_the_cells_base_plate_in_size_and_placement(parts_report):
    """One truth: the STEP plate was 120x200 mm while the cell's base_plate was 100x180 mm."""
    plate = {p["id"]: p for p in parts_report["parts"]}[PLATE]
    spec = next(p for p in _cell()["parts"] if p["id"] == "base_plate")
    assert np.allclose(plate["pose"]["position"], spec["start"]["position"], atol=1e-9)
    assert np.allclose(np.abs(plate["pose"]["quaternion"]), np.abs(spec["start"]["quaternion"]), atol=1e-9)
    yaw = 2 * np.arctan2(spec["start"]["quaternion"][3], spec["start"]["quaternion"][0])
    half = np.abs(np.array([[np.cos(yaw), -np.sin(yaw)], [np.sin(yaw), np.cos(yaw)]])) @ np.array(spec["size"][:2]) / 2
    centre = np.array(spec["start"]["position"])
    assert np.allclose(plate["bounding_box"]["min"][:2], centre[:2] - half, atol=1e-9)
    assert np.allclose(plate["bounding_box"]["max"][:2], centre[:2] + half, atol=1e-9)
    assert np.isclose(plate["bounding_box"]["max"][2] - plate["bounding_box"]["min"][2], spec["size"][2])
    assert spec["size"][0] >= spec["size"][1]  # the localisation frame: x along the longest horizontal extent


def test_parts_text_output_names_each_id(demo):
    done = demo["runs"]["parts_text"]
    assert done.returncode == 0
    for part_id in BLOCKS + [PLATE]:
        assert part_id in done.stdout


def _expected_sequence() -> list[tuple[str, list[str]]]:
    targets = yaml.safe_load(SESSION.read_text())["targets"]
    task = yaml.safe_load(TASK.read_text())
    calls = {n["id"]: n["behavior"] for n in task["nodes"] if n["kind"] == "call"}
    return [(calls[node], targets[node]) for node in task["flow"] if node in calls]


def test_annotations_round_trip_in_each_style_with_part_links(demo):
    expected = _expected_sequence()
    cases = (("metadata", ["metadata"]), ("dimension", ["dimension"]), ("both", ["dimension", "metadata"]))
    for style, styles in cases:
        assert demo["runs"][f"annotate_{style}"].returncode == 0
        skills = demo["runs"][f"skills_{style}"].json()["skills"]
        assert [(s["type"], s["targets"]) for s in skills] == expected, style
        assert [s["order"] for s in skills] == list(range(1, len(expected) + 1))
        for skill in skills:
            assert skill["styles"] == styles
            # each annotation is linked to the parts of its targets (blocks share the prototype "block")
            assert skill["linked_parts"] == sorted({t.split("/")[0] for t in skill["targets"]})


def test_ids_survive_annotation(demo, parts_report):
    before = [p["id"] for p in parts_report["parts"]]
    after = [p["id"] for p in demo["runs"]["parts_annotated"].json()["parts"]]
    assert before == after


def test_recipe_from_annotated_step_validates_and_runs_dry(demo):
    for style in ("metadata", "dimension"):
        assert demo["runs"][f"recipe_{style}"].returncode == 0, demo["runs"][f"recipe_{style}"].stderr
    recipe = demo["recipe_metadata"]
    assert run_actgen("recipe", "validate", recipe, "--library", MODELS).returncode == 0
    data = json.loads(recipe.read_text())
    assert [s["type"] for s in data["skills"]] == [t for t, _ in _expected_sequence()]
    assert [s["targets"] for s in data["skills"]] == [t for _, t in _expected_sequence()]
    run = run_actgen("run", recipe, "--cell", "dry", "--library", MODELS, "--json")
    assert run.returncode == 0, run.stderr
    report = json.loads(run.stdout)
    assert report["status"] == "succeeded" and [s["status"] for s in report["skills"]] == ["succeeded"] * 6
    # the paper's dimension workaround carries the same sequence: the same recipe, but for its doc line
    other = json.loads(demo["recipe_dimension"].read_text())
    assert {**other, "doc": ""} == {**data, "doc": ""}
    # the shipped recipe (what `make demo` runs) is the one the current cell and script give
    shipped = json.loads((MODELS / "cad" / "assembly.recipe.json").read_text())
    assert {**shipped, "doc": ""} == {**data, "doc": ""}


def test_derived_poses_are_the_hand_computed_ones(demo):
    """Grip: top-face centre in the block frame, tool z down, x along the block's long side; place:
    the top-face centre of the block where the assembly has it; approach 8 cm above (tool -z)."""
    skills = json.loads(demo["recipe_metadata"].read_text())["skills"]
    cell = _cell()
    height = cell["parts"][0]["size"][2]
    flipped = [0.0, 1.0, 0.0, 0.0]  # 180 degrees about x: x stays, z points down
    pick, place = skills[0]["parameters"], skills[1]["parameters"]
    assert np.allclose(pick["grip"]["position"], [0, 0, height / 2], atol=1e-9)
    assert np.allclose(np.abs(pick["grip"]["quaternion"]), flipped, atol=1e-9)
    assert np.allclose(pick["approach"]["position"], [0, 0, height / 2 + 0.08], atol=1e-9)
    target = np.array(cell["parts"][0]["target"]["position"])
    assert np.allclose(place["place"]["position"], target + [0, 0, height / 2], atol=1e-9)
    assert np.allclose(place["depart"]["position"], target + [0, 0, height / 2 + 0.10], atol=1e-9)
    features = pick["features"]
    assert features["part"] == BLOCKS[0] and len(features["features"]) == 3
    assert np.allclose(features["nominal_pose"]["position"], cell["parts"][0]["start"]["position"])
    top = features["features"][0]
    assert np.allclose(top["principal_point"], [0, 0, height / 2], atol=1e-9)
    assert abs(top["length"] - 2 * (0.06 + 0.04)) < 1e-9


def test_view_draws_assembly_selections_and_features(demo):
    from matplotlib.image import imread

    assert demo["runs"]["view"].returncode == 0, demo["runs"]["view"].stderr
    pixels = imread(demo["picture"])[:, :, :3]
    assert pixels.shape[0] > 300 and pixels.shape[1] > 600

    def has(colour: str) -> bool:
        rgb = np.array([int(colour[i : i + 2], 16) for i in (1, 3, 5)]) / 255
        return bool((np.abs(pixels - rgb).max(axis=2) < 0.08).sum() > 20)

    assert has("#1f3fff"), "selected vertices (blue) are missing"
    assert has("#ff7f0e"), "sampled feature points (orange) are missing"
    assert has("#d62728"), "pose frames (red x axes) are missing"


def test_a_cad_session_states_part_tolerances_for_the_derived_recipe(tmp_path):
    text = SESSION.read_text()
    for key in ("task: ../tasks/assembly.yaml", "cell: ../cells/iiwa_cell.yaml", "step: assembly.annotated.step"):
        name, _, value = key.partition(": ")
        text = text.replace(key, f"{name}: {(SESSION.parent / value).resolve()}")
    good = tmp_path / "good.session.yaml"
    good.write_text(text + "\ntolerances:\n  block/block_3|assembly: {orientation_deg: 5}\n")
    bad = tmp_path / "bad.session.yaml"
    bad.write_text(text + "\ntolerances:\n  plate/base_plate|assembly: {position_mm: 1}\n")
    step = SESSION.parent / "assembly.annotated.step"
    made, refused = batch(  # one fork of the OpenCascade process for both commands
        [
            cli("recipe", "make", "--step", step, "--session", good, "--out", tmp_path / "good.json"),
            cli("recipe", "make", "--step", step, "--session", bad, "--out", tmp_path / "bad.json"),
        ]
    )
    assert made.returncode == 0, made.stderr
    assert json.loads((tmp_path / "good.json").read_text())["tolerances"] == {
        "block/block_3|assembly": {"orientation_deg": 5.0}
    }
    assert refused.returncode == 2 and not (tmp_path / "bad.json").exists()
    assert "no skill of the recipe places" in refused.stderr
