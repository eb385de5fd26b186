"""The CAD route writes task control: skill entries of an annotated-STEP session with ``retry`` and
``fallback`` give a version-2 recipe tree that ``recipe validate`` accepts; the old
``cad_session: 1`` spelling still gives the shipped recipe byte for byte."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from cad_helpers import CAD, MODELS, ROOT, SESSION, batch, cli, code

OLD = ROOT / "tests" / "recipe" / "old_sessions" / "assembly.cad1.session.yaml"
CONTROL = """
skills:
  - {order: 3, retry: 3}        # the second pick: at most three attempts
  - order: 5                    # the third pick: re-localise from another viewing pose when it fails
    fallback:
      retry: 2
      parameters:
        wait_pose: {position: [0.35, 0.45, 0.55], quaternion: [0.0, 1.0, 0.0, 0.0]}
"""


def _session(directory: Path, name: str, extra: str) -> Path:
    text = SESSION.read_text().replace("task: ../", f"task: {MODELS}/").replace("cell: ../", f"cell: {MODELS}/")
    path = directory / name
    path.write_text(text.replace("{step: assembly.", f"{{step: {CAD}/assembly.") + extra)
    return path


@pytest.fixture(scope="module")
def runs(tmp_path_factory) -> dict:
    out = tmp_path_factory.mktemp("cad_control")
    control = _session(out, "control.session.yaml", CONTROL)
    stray = _session(out, "stray.session.yaml", "skills:\n  - {order: 9, retry: 2}\n")
    no_step = _session(out, "no_step.session.yaml", "")
    no_step.write_text(no_step.read_text().replace(f"step: {CAD}/assembly.annotated.step, ", ""))
    api = f"""
        import json
        import actgen.cad.recipe  # registers the annotated-STEP route of actgen.recipe sessions
        from actgen.library import Library
        from actgen.recipe.session import make_recipe
        check = make_recipe({str(control)!r}, Library.load({str(MODELS)!r}))
        emit(check.raise_for_errors().to_json())
    """
    jobs = {
        "control": cli("recipe", "make", control, "--out", out / "control.json"),
        "validate": cli("recipe", "validate", out / "control.json", "--library", MODELS),
        "old": cli("recipe", "make", OLD, "--out", out / "old.json"),
        "stray": cli("recipe", "make", stray, "--out", out / "stray.json"),
        "no_step": cli("recipe", "make", no_step, "--out", out / "no_step.json"),
        "api": code("make_recipe through the registered route", api),
    }
    return {"out": out, "stray_session": stray, **dict(zip(jobs, batch(list(jobs.values()))))}


def test_retry_and_fallback_in_a_cad_session_make_a_recipe_tree(runs):
    assert runs["control"].returncode == 0, runs["control"].stderr
    recipe = json.loads((runs["out"] / "control.json").read_text())
    assert recipe["format"] == "actgen-recipe/2"
    assert recipe["tree"] == {
        "sequence": [
            {"skill": 1},
            {"skill": 2},
            {"retry": {"times": 3, "do": {"skill": 3}}},
            {"skill": 4},
            {"fallback": [{"skill": 5}, {"retry": {"times": 2, "do": {"skill": 7}}}]},
            {"skill": 6},
        ]
    }
    third, alternative = recipe["skills"][4], recipe["skills"][6]
    assert alternative["order"] == 7 and alternative["type"] == third["type"] == "pick_localized"
    assert alternative["targets"] == third["targets"] == ["block/block_3|assembly"]
    assert alternative["parameters"]["wait_pose"]["position"] == [0.35, 0.45, 0.55]
    assert {k: v for k, v in alternative["parameters"].items() if k != "wait_pose"} == {
        k: v for k, v in third["parameters"].items() if k != "wait_pose"
    }  # the rest derives from the same rules on the same part
    assert runs["validate"].returncode == 0, runs["validate"].stderr + runs["validate"].stdout
    assert "valid recipe for task 'assembly'" in runs["validate"].stdout and "7 skill(s)" in runs["validate"].stdout


def test_the_old_cad_spelling_gives_the_shipped_recipe_byte_for_byte(runs):
    assert runs["old"].returncode == 0, runs["old"].stderr
    assert (runs["out"] / "old.json").read_bytes() == (CAD / "assembly.recipe.json").read_bytes()
    assert "written as 'cad_session: 1'; it is read as 'actgen-session/2'" in runs["old"].stderr


def test_an_entry_for_a_skill_the_file_does_not_annotate_names_its_line(runs):
    assert runs["stray"].returncode == 2 and not (runs["out"] / "stray.json").exists()
    line = len(runs["stray_session"].read_text().splitlines())
    assert f"{runs['stray_session']}:{line}: no annotated skill of order 9" in runs["stray"].stderr
    assert "Traceback" not in runs["stray"].stderr


def test_one_make_recipe_for_every_geometry_source(runs):
    """The Python API takes an annotated-STEP session too (the route actgen.cad registers) and gives
    what the CLI writes."""
    assert runs["api"].result() == json.loads((runs["out"] / "control.json").read_text())


def test_an_annotated_session_without_a_step_file_says_where_to_give_one(runs):
    assert runs["no_step"].returncode == 2 and not (runs["out"] / "no_step.json").exists()
    assert "give --step FILE.step or 'geometry: {step: FILE.step}'" in runs["no_step"].stderr
