"""One session schema (actgen-session/2): the older spellings are read through one upgrade and
give the shipped recipes byte for byte; the loader names file and line for every bad shape."""

from __future__ import annotations

from pathlib import Path

import pytest

from actgen.cad.session import load_session
from actgen.cli import main
from actgen.errors import ModelError
from actgen.loaders.yaml_tree import plain
from actgen.recipe.session import make_recipe
from actgen.recipe.session_file import CAD_V1, FORMAT, V1, read_session

ROOT = Path(__file__).resolve().parents[2]
MODELS = ROOT / "activity_models"
OLD = Path(__file__).resolve().parent / "old_sessions"
CELL = MODELS / "cells" / "iiwa_cell.yaml"


@pytest.mark.parametrize("name", ["assembly", "scan_tracked"])
def test_the_old_spelling_gives_the_shipped_recipe_byte_for_byte(tmp_path, capsys, name):
    out = tmp_path / f"{name}.json"
    assert main(["recipe", "make", str(OLD / f"{name}.v1.yaml"), "--out", str(out), "--library", str(MODELS)]) == 0
    assert out.read_bytes() == (MODELS / "recipes" / f"{name}.json").read_bytes()
    assert f"written as '{V1}'; it is read as '{FORMAT}'" in capsys.readouterr().err
    shipped = tmp_path / f"{name}.new.json"
    assert main(["recipe", "make", str(MODELS / "sessions" / f"{name}.yaml"), "--out", str(shipped)]) == 0
    assert "written as" not in capsys.readouterr().err  # the shipped sessions are in the new spelling
    assert shipped.read_bytes() == out.read_bytes()


def test_a_version_1_template_is_written_into_each_entry():
    old = read_session(OLD / "assembly.v1.yaml")
    assert old.spelling == V1 and "templates" not in old.tree and "parts" in old.geometry
    first = old.tree["skills"][0]
    assert first["type"] == "pick_localized" and "template" not in first
    assert list(first["parameters"]) == ["wait_pose", "features", "grip", "approach", "depart"]
    assert first.line == first.line_of("part") == old.tree["skills"].line_of(0)  # where the user wrote the entry
    assert first.line_of("type") < first.line  # and where its template (above the skills) said the type


def test_the_old_cad_spelling_reads_as_the_shipped_cad_session():
    old, new = load_session(OLD / "assembly.cad1.session.yaml"), load_session(MODELS / "cad" / "assembly.session.yaml")
    assert old.file.spelling == CAD_V1 and new.file.spelling == FORMAT
    assert old.file.annotated and new.file.annotated
    assert old.data.targets == new.data.targets and old.rules == new.rules
    assert old.resolve(old.data.task) == new.resolve(new.data.task)
    assert old.resolve(old.data.step) == new.resolve(new.data.step) == (MODELS / "cad" / "assembly.annotated.step")


def _cad(tmp_path: Path, skills: str) -> Path:
    text = (MODELS / "cad" / "assembly.session.yaml").read_text()
    text = text.replace("task: ../", f"task: {MODELS}/").replace("cell: ../", f"cell: {MODELS}/")
    path = tmp_path / "c.session.yaml"
    path.write_text(text + skills)
    return path


def _line(path: Path, needle: str) -> int:
    return next(n for n, line in enumerate(path.read_text().splitlines(), 1) if needle in line)


@pytest.mark.parametrize("bad", ["0", "-2", "2.5", "true", "'3'", "1001"])
def test_a_bad_retry_in_a_cad_session_is_refused_with_file_and_line(tmp_path, bad):
    path = _cad(tmp_path, f"skills:\n  - {{order: 3, retry: {bad}}}   # here\n")
    with pytest.raises(ModelError) as caught:
        load_session(path)
    (diagnostic,) = caught.value.diagnostics
    assert "retry is the largest number of attempts, an integer 1..1000" in diagnostic.message
    assert diagnostic.location.file == str(path) and diagnostic.location.line == _line(path, "# here")


def test_a_bad_retry_in_a_cad_fallback_is_refused_with_its_line(tmp_path):
    path = _cad(tmp_path, "skills:\n  - order: 5\n    fallback:\n      retry: 0   # here\n")
    with pytest.raises(ModelError) as caught:
        load_session(path)
    assert caught.value.diagnostics[0].location.line == _line(path, "# here")


@pytest.mark.parametrize(
    "skills,message,needle",
    [
        (
            "  - {order: 3, retyr: 2}   # here\n",
            "unknown key 'retyr' in a skill entry (annotations: true); did you mean 'retry'",
            "# here",
        ),
        ("  - {retry: 2}   # here\n", "names the annotated skill's 'order'", "# here"),
        ("  - {order: 3, type: pick}   # here\n", "unknown key 'type'", "# here"),
        ("  - {order: 3, fallback: {fallback: {}}}   # here\n", "a fallback has no fallback of its own", "# here"),
        ("  - {order: 3, fallback: 4}   # here\n", "fallback is a skill entry", "# here"),
        ("  - {order: 3}\n  - {order: 3}   # here\n", "one entry each", "# here"),
        (
            "  - order: 3\n    parameters:\n      grip: {select: {face: 1, face_normal: [0, 0, 1]}}   # here\n",
            "exactly one of face, face_normal",
            "# here",
        ),
    ],
)
def test_cad_skill_entries_are_checked_where_they_are_written(tmp_path, skills, message, needle):
    path = _cad(tmp_path, "skills:\n" + skills)
    with pytest.raises(ModelError) as caught:
        load_session(path)
    assert any(message in d.message for d in caught.value.diagnostics), caught.value.diagnostics
    assert all(d.location.file == str(path) for d in caught.value.diagnostics)
    assert {d.location.line for d in caught.value.diagnostics} == {_line(path, needle)}


def _inline(tmp_path: Path, old: str, new: str) -> Path:
    text = (MODELS / "sessions" / "assembly.yaml").read_text().replace("cell: ../cells/iiwa_cell.yaml", f"cell: {CELL}")
    assert old in text
    path = tmp_path / "sessions" / "assembly.yaml"
    path.parent.mkdir(exist_ok=True)
    path.write_text(text.replace(old, new, 1))
    return path


@pytest.mark.parametrize(
    "old,new,message",
    [
        ("skills:\n", "skils:\n", "unknown key 'skils' in a session; did you mean 'skills'?"),
        ("session: actgen-session/2\n", "", "a session file starts with 'session: actgen-session/2'"),
        ("instances:\n", "targets: {pick_block1: [a/b|c]}\ninstances:\n", "'targets' (task node -> part ids) is for"),
        ("  parts:\n", "  annotations: true\n  step: a.step\n  parts:\n", "'instances' goes with listed skills"),
        (
            "  - {type: pick_localized, part: block/block_3|assembly}",
            "  - {type: pick_localized, part: block/block_3|assembly, retry: -1}",
            "an integer 1..1000 (got -1)",
        ),
    ],
)
def test_inline_session_shapes_are_checked_with_file_and_line(tmp_path, library, old, new, message):
    path = _inline(tmp_path, old, new)
    with pytest.raises(ModelError) as caught:
        make_recipe(path, library)
    assert any(message in d.message for d in caught.value.diagnostics), caught.value.diagnostics
    assert all(d.location.file == str(path) and d.location.line for d in caught.value.diagnostics)


def test_an_inline_fallback_defaults_to_the_entrys_targets(tmp_path, library):
    place3 = (
        '  - {type: place, part: block/block_3|assembly, targets: "block/block_3|assembly;plate/base_plate|assembly"}'
    )
    path = _inline(tmp_path, place3, place3[:-1] + ", fallback: {type: place, retry: 2}}")
    recipe = make_recipe(path, library).raise_for_errors().to_json()
    assert recipe["tree"]["sequence"][-1] == {"fallback": [{"skill": 6}, {"retry": {"times": 2, "do": {"skill": 7}}}]}
    fallback = recipe["skills"][-1]
    assert (
        fallback["targets"] == recipe["skills"][5]["targets"] == ["block/block_3|assembly", "plate/base_plate|assembly"]
    )
    assert plain(fallback["parameters"]) == recipe["skills"][5]["parameters"]


def _schema_errors(document: dict) -> list[str]:
    import jsonschema

    from actgen.recipe.session_schema import session_json_schema

    schema = session_json_schema()
    jsonschema.Draft202012Validator.check_schema(schema)
    return [e.message for e in jsonschema.Draft202012Validator(schema).iter_errors(document)]


@pytest.mark.parametrize("path", ["sessions/assembly.yaml", "sessions/scan_tracked.yaml", "cad/assembly.session.yaml"])
def test_the_shipped_sessions_match_the_session_json_schema(path):
    session = read_session(MODELS / path)
    assert _schema_errors(plain(session.tree)) == []
    assert _schema_errors(plain(read_session(OLD / "assembly.v1.yaml").tree)) == []  # the upgrade's output too


def test_the_session_json_schema_and_the_loader_agree_on_the_shape(tmp_path):
    from actgen.recipe.session_file import GEOMETRY_KEYS, TOP_KEYS
    from actgen.recipe.session_schema import session_json_schema

    schema = session_json_schema()
    assert tuple(schema["properties"]) == TOP_KEYS
    assert tuple(schema["properties"]["geometry"]["properties"]) == GEOMETRY_KEYS
    cad = plain(read_session(MODELS / "cad" / "assembly.session.yaml").tree)
    for skills in ([{"order": 3, "retry": 0}], [{"order": 3, "retyr": 2}], [{"retry": 2}], [{"order": 3, "type": "x"}]):
        assert _schema_errors({**cad, "skills": skills}), skills  # each also refused by the loader (tests above)
    assert _schema_errors({**cad, "skills": [{"order": 3, "retry": 2, "fallback": {"retry": 1}}]}) == []


def test_recipe_schema_session_prints_the_session_schema(tmp_path, capsys):
    import json

    out = tmp_path / "session.schema.json"
    assert main(["recipe", "schema", "--session", "--out", str(out)]) == 0
    assert json.loads(out.read_text())["properties"]["session"] == {"const": FORMAT}


def test_a_version_1_fallback_naming_a_template_gives_the_same_recipe_as_version_2(tmp_path, library):
    wait = "parameters: {wait_pose: {position: [0.35, 0.45, 0.55], quaternion: [0.0, 1.0, 0.0, 0.0]}}"
    v1_entry = "  - {template: pick_block, part: block/block_3|assembly}\n"
    v2_entry = "  - {type: pick_localized, part: block/block_3|assembly}\n"
    old_text = (OLD / "assembly.v1.yaml").read_text().replace("../../../activity_models/cells/", f"{CELL.parent}/")
    old = tmp_path / "old.yaml"
    old.write_text(
        old_text.replace(v1_entry, v1_entry[:-2] + f", fallback: {{template: pick_block, retry: 2, {wait}}}}}\n")
    )
    new = _inline(tmp_path, v2_entry, v2_entry[:-2] + f", fallback: {{retry: 2, {wait}}}}}\n")
    made = [make_recipe(path, library).raise_for_errors().to_json() for path in (old, new)]
    assert made[0] == made[1] and made[0]["format"] == "actgen-recipe/2"
    assert made[0]["skills"][-1]["parameters"]["wait_pose"]["position"] == [0.35, 0.45, 0.55]


def test_every_bad_skill_entry_is_reported_at_once(tmp_path):
    path = _cad(tmp_path, "skills:\n  - {order: 2, retry: 0}   # one\n  - {order: 4, retyr: 1}   # two\n")
    with pytest.raises(ModelError) as caught:
        load_session(path)
    assert [d.location.line for d in caught.value.diagnostics] == [_line(path, "# one"), _line(path, "# two")]


def test_recipe_upgrade_writes_the_new_spelling_that_gives_the_same_recipe(tmp_path, capsys):
    old = tmp_path / "assembly.yaml"
    old.write_text((OLD / "assembly.v1.yaml").read_text().replace("../../../activity_models/cells/", f"{CELL.parent}/"))
    new = tmp_path / "assembly.v2.yaml"
    assert main(["recipe", "upgrade", str(old), "--out", str(new)]) == 0
    assert read_session(new).spelling == FORMAT
    out = tmp_path / "assembly.json"
    assert main(["recipe", "make", str(new), "--out", str(out), "--library", str(MODELS)]) == 0
    assert out.read_bytes() == (MODELS / "recipes" / "assembly.json").read_bytes()
    cad_old = tmp_path / "cad.session.yaml"
    cad_old.write_text(
        (OLD / "assembly.cad1.session.yaml").read_text().replace("../../../activity_models/", f"{MODELS}/")
    )
    cad_new = tmp_path / "cad.v2.session.yaml"
    assert main(["recipe", "upgrade", str(cad_old), "--out", str(cad_new)]) == 0
    upgraded, original = load_session(cad_new), load_session(cad_old)
    assert upgraded.file.spelling == FORMAT and original.file.spelling == CAD_V1
    assert upgraded.rules == original.rules and upgraded.data == original.data
    capsys.readouterr()
    elsewhere = main(["recipe", "upgrade", str(old), "--out", str(tmp_path / "sub" / "x.yaml")])
    assert elsewhere == 2 and "beside" in capsys.readouterr().err and not (tmp_path / "sub").exists()
