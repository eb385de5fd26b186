"""Recipe authoring from session files: known geometry and cell give known recipe poses."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
import yaml
from tests.cad.cad_helpers import batch
from tests.cad.cad_helpers import cli as cad_cli

from actgen.cell import load_cell
from actgen.cli import main
from actgen.errors import ModelError
from actgen.geometry import Pose
from actgen.recipe.session import make_recipe

MODELS = Path(__file__).resolve().parents[2] / "activity_models"

SESSIONS = MODELS / "sessions"
CELL = load_cell(MODELS / "cells" / "iiwa_cell.yaml")
PARTS = {p.id: p for p in CELL.parts}


def spec_pose(spec) -> Pose:
    return Pose(spec.position, spec.quaternion)


def test_pick_poses_are_in_the_parts_frame_tool_down(assembly):
    pick = assembly["skills"][0]["parameters"]
    grip, approach = Pose.coerce(pick["grip"]), Pose.coerce(pick["approach"])
    half_height = PARTS["block_1"].size[2] / 2
    assert np.allclose(grip.position, [0, 0, half_height])
    assert np.allclose(grip.rotation[:, 2], [0, 0, -1])  # tool z into the part
    assert np.allclose(approach.translation - grip.translation, [0, 0, 0.08])
    assert np.allclose(approach.rotation, grip.rotation)


def test_place_and_nominal_poses_come_from_the_cell(assembly):
    for index, name in enumerate(["block_1", "block_2", "block_3"]):
        pick, place = assembly["skills"][2 * index], assembly["skills"][2 * index + 1]
        assert pick["part"] == place["part"] == f"block/{name}|assembly"
        nominal = Pose.coerce(pick["parameters"]["features"]["nominal_pose"])
        assert nominal.is_close(spec_pose(PARTS[name].start), 1e-9, 1e-9)
        target = spec_pose(PARTS[name].target)
        expected = target * Pose.coerce(pick["parameters"]["grip"])  # the grip point, carried to the target
        assert Pose.coerce(place["parameters"]["place"]).is_close(expected, 1e-9, 1e-9)
        assert place["targets"][1] == "plate/base_plate|assembly"


def test_features_are_three_rims_in_the_part_frame(assembly):
    features = assembly["skills"][0]["parameters"]["features"]["features"]
    assert [f["id"] for f in features] == ["top_rim", "front_rim", "right_rim"]
    size = PARTS["block_1"].size
    centres = {f["id"]: f["principal_point"] for f in features}
    assert np.allclose(centres["top_rim"], [0, 0, size[2] / 2])
    assert np.allclose(centres["front_rim"], [0, -size[1] / 2, 0])
    assert np.allclose(centres["right_rim"], [size[0] / 2, 0, 0])
    assert features[0]["length"] == pytest.approx(2 * (size[0] + size[1]))


def _session_with_cell(tmp_path: Path, session: str, cell_text: str) -> Path:
    (tmp_path / "cell.yaml").write_text(cell_text)
    text = (SESSIONS / session).read_text().replace("cell: ../cells/iiwa_cell.yaml", f"cell: {tmp_path / 'cell.yaml'}")
    path = tmp_path / session
    path.write_text(text)
    return path


def test_the_cell_is_read_when_the_recipe_is_made(tmp_path, library):
    cell = CELL.model_dump(mode="json")
    for part in cell["parts"]:
        if part["id"] == "block_2":
            part["start"] = {"position": [0.123, 0.321, 0.015], "quaternion": [0.9238795325, 0, 0, 0.3826834324]}
    path = _session_with_cell(tmp_path, "assembly.yaml", yaml.safe_dump(cell))
    recipe = make_recipe(path, library).raise_for_errors().to_json()
    nominal = Pose.coerce(recipe["skills"][2]["parameters"]["features"]["nominal_pose"])
    assert np.allclose(nominal.position, [0.123, 0.321, 0.015])
    assert nominal.to_krl().A == pytest.approx(45.0, abs=1e-6)
    # the grip stays in the part frame: the same whatever the placement
    assert recipe["skills"][2]["parameters"]["grip"] == recipe["skills"][0]["parameters"]["grip"]


@pytest.mark.parametrize("name", ["assembly", "scan_tracked"])
def test_shipped_recipes_are_up_to_date_with_their_sessions(library, name):
    made = make_recipe(SESSIONS / f"{name}.yaml", library).raise_for_errors().to_json()
    shipped = json.loads((MODELS / "recipes" / f"{name}.json").read_text())
    assert made == shipped, (
        f"regenerate: actgen recipe make activity_models/sessions/{name}.yaml --out activity_models/recipes/{name}.json"
    )


def _tracked_session(tmp_path: Path, noise: float, truth: Pose, seed: int = 4) -> tuple[Path, np.ndarray]:
    """A scan session with synthetic tracker measurements of a known loop on block_2's top."""
    rng = np.random.default_rng(seed)
    block = spec_pose(PARTS["block_2"].start)
    loop = np.array([[-0.025, -0.015, 0.015], [0.025, -0.015, 0.015], [0.025, 0.015, 0.015], [-0.025, 0.015, 0.015]])
    robot = rng.uniform([0.3, -0.4, 0.05], [0.8, 0.4, 0.7], size=(8, 3))
    tracker = truth.inverse().apply(robot) + rng.normal(0, noise, robot.shape)
    taught = truth.inverse().apply(block.apply(loop)) + rng.normal(0, noise, loop.shape)
    camera = spec_pose(CELL.camera.pose)
    in_camera = camera.inverse() * block
    text = (SESSIONS / "scan_tracked.yaml").read_text()
    head, _, _ = text.partition("      path:\n")
    body = {
        "tracked_path": taught.tolist(),
        "calibration": {"robot": robot.tolist(), "tracker": tracker.tolist(), "max_rms": 0.001},
        "object": {"in_camera": in_camera.to_json()},
        "tool_x": [1, 0, 0],
    }
    text = (
        head
        + "      path: "
        + json.dumps(body)
        + "\n      approach: {relative_to: path, offset: {translate: [0, 0, -0.05]}}\n"
        "      depart: {relative_to: path, index: -1, offset: {translate: [0, 0, -0.05]}}\n"
    )
    path = tmp_path / "scan.yaml"
    path.write_text(text.replace("cell: ../cells/iiwa_cell.yaml", f"cell: {MODELS / 'cells' / 'iiwa_cell.yaml'}"))
    return path, loop


def test_tracked_points_reach_the_object_frame_through_the_calibration(tmp_path, library):
    truth = Pose.from_euler_deg([-30, 15, 80], [1.2, 0.7, 1.1])
    noise = 1e-4
    path, loop = _tracked_session(tmp_path, noise, truth)
    recipe = make_recipe(path, library).raise_for_errors().to_json()
    poses = [Pose.coerce(p) for p in recipe["skills"][0]["parameters"]["path"]]
    assert np.allclose([p.position for p in poses], loop, atol=10 * noise)
    assert all(np.dot(p.rotation[:, 2], [0, 0, -1]) > 0.999999 for p in poses)
    assert all(np.allclose(p.rotation[:, 0], [1, 0, 0], atol=1e-9) for p in poses)  # tool_x: one orientation


def test_bad_calibration_is_refused(tmp_path, library):
    path, _ = _tracked_session(tmp_path, 0.005, Pose((1, 0, 1)))  # 5 mm noise: residual above 1 mm
    with pytest.raises(ModelError, match="calibration residual"):
        make_recipe(path, library)


@pytest.mark.parametrize(
    "old,new,message",
    [
        ("grip: {face: top, frame: part,", "grip: {face: lid, frame: part,", "no face 'lid'"),
        ("grip: {face: top, frame: part,", "grip: {face: top, frame: tool,", "frame: part|start|target"),
        (
            "relative_to: grip, offset: {translate: [0, 0, -0.08]}",
            "relative_to: approach, offset: {translate: [0, 0, -0.08]}",
            "cycle",
        ),
        ("- [ 0.03,  0.02,  0.015] # 6", "- [ 0.03,  0.02,  0.025] # 6", "measures"),
        (
            "{type: pick_localized, part: block/block_2|assembly}",
            "{type: pick_localized, prat: block/block_2|assembly}",
            "unknown key 'prat' in a skill entry; did you mean 'part'?",
        ),
        ("cell_part: block_3}", "cell_part: block_9}", "no part 'block_9'"),
        (
            "- {id: right_rim, kind: closed_curve, face: right}",
            "- {id: right_rim, kind: closed_curve, chain: [1, 2, 7]}",
            "no edge joins",
        ),
        ("session: actgen-session/2", "session: actgen-session/0", "'session' must be"),
        ("  parts:\n", "  prts:\n", "unknown key 'prts' in 'geometry'; did you mean 'parts'?"),
    ],
)
def test_bad_sessions_name_line_and_element(tmp_path, library, old, new, message):
    text = (SESSIONS / "assembly.yaml").read_text()
    assert old in text
    path = tmp_path / "assembly.yaml"
    path.write_text(
        text.replace(old, new, 1).replace(
            "cell: ../cells/iiwa_cell.yaml", f"cell: {MODELS / 'cells' / 'iiwa_cell.yaml'}"
        )
    )
    with pytest.raises(ModelError) as caught:
        make_recipe(path, library)
    diagnostics = caught.value.diagnostics
    assert any(message in d.message for d in diagnostics), [d.format() for d in diagnostics]
    assert all(d.location.file == str(path) and d.location.line for d in diagnostics)


def test_step_geometry_needs_the_step_option(tmp_path, library):
    text = (
        (SESSIONS / "assembly.yaml")
        .read_text()
        .replace("{geometry: block, cell_part: block_1}", "{step: true, cell_part: block_1}")
    )
    path = tmp_path / "assembly.yaml"
    path.write_text(text.replace("cell: ../cells/iiwa_cell.yaml", f"cell: {MODELS / 'cells' / 'iiwa_cell.yaml'}"))
    with pytest.raises(ModelError, match="--step"):
        make_recipe(path, library)


def test_cli_make_writes_the_recipe_or_nothing(tmp_path, capsys):
    out = tmp_path / "out" / "assembly.json"
    assert main(["recipe", "make", str(SESSIONS / "assembly.yaml"), "--out", str(out)]) == 0
    assert json.loads(out.read_text())["task"] == "assembly"
    broken = tmp_path / "broken.yaml"
    text = (SESSIONS / "assembly.yaml").read_text().replace("face: top, frame: part", "face: lid, frame: part")
    broken.write_text(text.replace("cell: ../cells/iiwa_cell.yaml", f"cell: {MODELS / 'cells' / 'iiwa_cell.yaml'}"))
    missing = tmp_path / "never.json"
    assert main(["recipe", "make", str(broken), "--out", str(missing), "--library", str(MODELS)]) == 2
    assert not missing.exists() and list(tmp_path.glob("*.tmp")) == []
    captured = capsys.readouterr()
    assert "broken.yaml:" in captured.err and "Traceback" not in captured.err  # file:line: element ...
    (tmp_path / "nocell.yaml").write_text(text)
    assert main(["recipe", "make", str(tmp_path / "nocell.yaml"), "--out", str(missing), "--library", str(MODELS)]) == 2
    error = capsys.readouterr()
    assert "nocell.yaml" in error.out + error.err and "cannot read cell file" in error.out + error.err


STEP_SESSION = """\
session: actgen-session/2
task: step_pick
cell: {cell}
instances:
  block/block_1|assembly: {{step: true, cell_part: block_1}}
skills:
  - type: pick
    part: block/block_1|assembly
    parameters:
      grip: {{vertices: [1, 5, 7, 3], frame: start, offset: {{rotate_deg: [180, 0, 0]}}}}
      approach: {{relative_to: grip, offset: {{translate: [0, 0, -0.08]}}}}
      depart: {{relative_to: grip, offset: {{translate: [0, 0, -0.1]}}}}
  - type: place
    part: block/block_1|assembly
    targets: "block/block_1|assembly;plate/base_plate|assembly"
    parameters:
      place: {{vertices: [1, 5, 7, 3], frame: target, offset: {{rotate_deg: [180, 0, 0]}}}}
      approach: {{relative_to: place, offset: {{translate: [0, 0, -0.08]}}}}
      depart: {{relative_to: place, offset: {{translate: [0, 0, -0.1]}}}}
"""


@pytest.mark.cad
def test_step_geometry_gives_the_same_poses_as_the_inline_geometry(tmp_path, assembly):

    session = tmp_path / "step.yaml"
    session.write_text(STEP_SESSION.format(cell=MODELS / "cells" / "iiwa_cell.yaml"))
    out = tmp_path / "step.json"
    command = [
        "recipe",
        "make",
        str(session),
        "--out",
        str(out),
        "--library",
        str(MODELS),
        "--step",
        str(MODELS / "cad" / "assembly.step"),
    ]
    (done,) = batch([cad_cli(*command)], timeout=300)  # a fork of the session's OpenCascade process
    assert done.returncode == 0, done.stderr
    pick, place = json.loads(out.read_text())["skills"]
    start = spec_pose(PARTS["block_1"].start)
    inline_grip = start * Pose.coerce(assembly["skills"][0]["parameters"]["grip"])
    assert Pose.coerce(pick["parameters"]["grip"]).is_close(inline_grip, 1e-9, 1e-9)
    assert Pose.coerce(place["parameters"]["place"]).is_close(
        Pose.coerce(assembly["skills"][1]["parameters"]["place"]), 1e-9, 1e-9
    )


def test_a_localised_pose_feeds_a_plain_pick(tmp_path, library):
    text = (SESSIONS / "assembly.yaml").read_text()
    head = text[: text.index("rules:")].replace("task: assembly", "task: localize_and_pick")
    head = head.replace("cell: ../cells/iiwa_cell.yaml", f"cell: {MODELS / 'cells' / 'iiwa_cell.yaml'}")
    skills = """
skills:
  - type: localize_object
    part: block/block_1|assembly
    parameters:
      features: {features: [{kind: closed_curve, face: top}, {kind: closed_curve, face: front},
                            {kind: closed_curve, face: right}]}
  - type: pick
    part: block/block_1|assembly
    parameters:
      grip: {output_of: {order: 1, output: pose}, local: {face: top, frame: part, offset: {rotate_deg: [180, 0, 0]}}}
      approach: {output_of: {order: 1, output: pose}, local: {position: [0, 0, 0.095], quaternion: [0, 1, 0, 0]}}
      depart: {output_of: {order: 1, output: pose}, local: {position: [0, 0, 0.115], quaternion: [0, 1, 0, 0]}}
"""
    path = tmp_path / "localize.yaml"
    path.write_text(head + skills)
    recipe = make_recipe(path, library).raise_for_errors().to_json()
    grip = recipe["skills"][1]["parameters"]["grip"]
    assert grip["output_of"] == {"order": 1, "output": "pose"}
    assert Pose.coerce(grip["local"]) == Pose((0, 0, 0.015), (0, 1, 0, 0))


@pytest.mark.cad
def test_the_annotated_step_route_and_the_authoring_session_agree(tmp_path, assembly):
    """Two independent derivations of the demo recipe (actgen.cad's rules on the annotated STEP
    file, this package's session on inline geometry) must give the same poses."""

    step, session = MODELS / "cad" / "assembly.annotated.step", MODELS / "cad" / "assembly.session.yaml"
    if not (step.exists() and session.exists()):
        pytest.fail("the shipped CAD files are missing")
    out = tmp_path / "cad.json"
    command = ["recipe", "make", str(session), "--step", str(step), "--out", str(out)]
    (done,) = batch([cad_cli(*command)], timeout=300)  # a fork of the session's OpenCascade process
    assert done.returncode == 0, done.stderr
    derived = json.loads(out.read_text())["skills"]
    assert [s["type"] for s in derived] == [s["type"] for s in assembly["skills"]]
    for mine, theirs in zip(assembly["skills"], derived):
        for name, value in mine["parameters"].items():
            if name == "features":
                assert theirs["parameters"][name]["nominal_pose"] == value["nominal_pose"]
            else:
                assert Pose.coerce(theirs["parameters"][name]).is_close(Pose.coerce(value), 1e-9, 1e-9), (
                    mine["order"],
                    name,
                )


def test_the_on_key_names_the_part_and_is_not_read_as_a_boolean(tmp_path, library):
    """YAML 1.1 reads a bare ``on:`` as True; the session's ``on: PART_ID`` must still work."""
    text = (SESSIONS / "assembly.yaml").read_text()
    grip = "grip: {face: top, frame: part, offset: {rotate_deg: [180, 0, 0]}}"
    assert grip in text
    session = tmp_path / "on.yaml"
    session.write_text(
        text.replace("cell: ../cells/iiwa_cell.yaml", f"cell: {MODELS / 'cells' / 'iiwa_cell.yaml'}").replace(
            grip, "grip: {face: top, frame: start, on: block/block_2|assembly, offset: {rotate_deg: [180, 0, 0]}}"
        )
    )
    recipe = make_recipe(session, library).raise_for_errors().to_json()
    grips = [Pose.coerce(s["parameters"]["grip"]) for s in recipe["skills"] if s["type"] == "pick_localized"]
    top_of_block_2 = PARTS["block_2"].start.position[2] + 0.015
    assert len(grips) == 3 and all(g == grips[0] for g in grips)  # every pick grips block_2, as `on:` says
    assert grips[0].position[2] == pytest.approx(top_of_block_2, abs=1e-6)


@pytest.mark.cad
def test_recipe_make_takes_either_session_kind_first_and_the_old_spelling_with_a_note(tmp_path):
    """One interface: SESSION.yaml first; the file says whether it is a CAD or an authoring
    session; a CAD session's own 'step:' is the default STEP file; '--session' still works."""
    cad_session, step = MODELS / "cad" / "assembly.session.yaml", MODELS / "cad" / "assembly.annotated.step"
    outs = [tmp_path / f"{name}.json" for name in ("default_step", "explicit_step", "old")]
    x_json = tmp_path / "x.json"
    default, explicit, old, twice, none = batch(  # one interpreter: OpenCascade starts once, not five times
        [
            cad_cli("recipe", "make", cad_session, "--out", outs[0]),
            cad_cli("recipe", "make", cad_session, "--step", step, "--out", outs[1]),
            cad_cli("recipe", "make", "--step", step, "--session", cad_session, "--out", outs[2]),
            cad_cli(
                "recipe", "make", SESSIONS / "assembly.yaml", "--session", cad_session, "--out", tmp_path / "x.json"
            ),
            cad_cli("recipe", "make", "--out", x_json),
        ]
    )
    for done in (default, explicit):
        assert done.returncode == 0 and "deprecated" not in done.stderr, done.stderr + done.error
    assert old.returncode == 0 and "'recipe make --session FILE' is deprecated" in old.stderr
    assert outs[0].read_bytes() == outs[1].read_bytes() == outs[2].read_bytes()
    assert twice.returncode == 2 and "give the session file once" in twice.stderr
    assert none.returncode == 2 and "needs a session file" in none.stderr
    assert not x_json.exists()


def _session_with(tmp_path: Path, extra: str) -> Path:
    """The shipped assembly session with ``extra`` top-level YAML, its cell path made absolute."""
    text = (
        (SESSIONS / "assembly.yaml")
        .read_text()
        .replace("cell: ../cells/iiwa_cell.yaml", f"cell: {MODELS / 'cells' / 'iiwa_cell.yaml'}")
    )
    path = tmp_path / "sessions" / "assembly.yaml"
    path.parent.mkdir(exist_ok=True)
    path.write_text(text + "\n" + extra)
    return path


def test_a_session_states_part_tolerances_for_the_recipe(tmp_path, library):
    session = _session_with(tmp_path, "tolerances:\n  block/block_2|assembly: {position_mm: 1.5, orientation_deg: 4}\n")
    recipe = make_recipe(session, library).raise_for_errors()
    assert recipe.to_json()["tolerances"] == {"block/block_2|assembly": {"position_mm": 1.5, "orientation_deg": 4.0}}


def test_a_session_tolerance_for_a_part_no_skill_places_is_refused(tmp_path, library):
    session = _session_with(tmp_path, "tolerances:\n  plate/base_plate|assembly: {position_mm: 1}\n")
    check = make_recipe(session, library)
    assert not check.ok
    assert any(
        d.element == '$.tolerances["plate/base_plate|assembly"]' and "no skill of the recipe places" in d.message
        for d in check.diagnostics
    )


def test_localised_session_geometry_must_have_its_origin_at_the_centre(tmp_path, library):
    text = (SESSIONS / "assembly.yaml").read_text()
    shifted = text.replace("[-0.03, ", "[0.0, ").replace("[ 0.03, ", "[ 0.06, ")  # the origin on a side face
    assert shifted != text
    path = _session_with(tmp_path, "")
    path.write_text(shifted.replace("cell: ../cells/iiwa_cell.yaml", f"cell: {MODELS / 'cells' / 'iiwa_cell.yaml'}"))
    with pytest.raises(ModelError) as caught:
        make_recipe(path, library)
    assert "[-30.0, 0.0, 0.0] mm from the centre of its bounding box" in str(caught.value)
