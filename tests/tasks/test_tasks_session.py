"""Sessions write task control: ``retry`` and ``fallback`` on a skill entry give a version-2
recipe; a session without them still writes the version-1 recipe."""

from __future__ import annotations

import pytest
from tasks_paths import MODELS

from actgen.errors import ModelError
from actgen.recipe.session import make_recipe

SESSION = MODELS / "sessions" / "assembly.yaml"


def session_with(tmp_path, replace: dict[str, str]):
    text = SESSION.read_text()
    for old, new in replace.items():
        assert old in text
        text = text.replace(old, new)
    path = tmp_path / "sessions" / "assembly.yaml"
    path.parent.mkdir()
    path.write_text(text.replace("../cells/", str(MODELS / "cells") + "/"))
    return path


PICK2 = "  - {type: pick_localized, part: block/block_2|assembly}\n"
PICK3 = "  - {type: pick_localized, part: block/block_3|assembly}\n"


def test_retry_and_fallback_in_a_session_make_a_tree(library, tmp_path):
    path = session_with(
        tmp_path,
        {
            PICK2: PICK2.replace("}", ", retry: 3}"),
            PICK3: "  - {type: pick_localized, part: block/block_3|assembly,\n"
            "     fallback: {type: pick_localized, retry: 2, parameters: {wait_pose: {position: [0.35, 0.45, 0.55], "
            "quaternion: [0.0, 1.0, 0.0, 0.0]}}}}\n",
        },
    )
    recipe = make_recipe(path, library).raise_for_errors().to_json()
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
    alternative = next(s for s in recipe["skills"] if s["order"] == 7)
    assert alternative["part"] == "block/block_3|assembly" and alternative["type"] == "pick_localized"
    assert alternative["parameters"]["wait_pose"]["position"] == [0.35, 0.45, 0.55]
    assert alternative["parameters"]["features"]["part"] == "block/block_3|assembly"


def test_a_session_without_control_still_writes_version_1(library):
    recipe = make_recipe(SESSION, library).raise_for_errors().to_json()
    assert recipe["format"] == "actgen-recipe/1" and "tree" not in recipe


def test_a_bad_retry_in_a_session_names_its_line(library, tmp_path):
    path = session_with(tmp_path, {PICK3: "  - {type: pick_localized, part: block/block_3|assembly, retry: 0}\n"})
    with pytest.raises(ModelError) as caught:
        make_recipe(path, library)
    diagnostic = caught.value.diagnostics[0]
    assert "retry is the largest number of attempts" in diagnostic.message and diagnostic.location.line is not None
