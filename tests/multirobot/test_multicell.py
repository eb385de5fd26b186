"""The multi-robot cell file: robots, lanes, zones, each problem with its line; one robot's view."""

from __future__ import annotations

import math
from pathlib import Path

import pytest
from multirobot_helpers import CELL, MODELS

from actgen.codegen.generator import config_from_cell
from actgen.errors import InputError, ModelError
from actgen.multicell import is_multi_cell, load_multi_cell


def _variant(tmp_path, old: str, new: str):
    text = CELL.read_text(encoding="utf-8")
    assert old in text, old
    path = tmp_path / "cell.yaml"
    path.write_text(text.replace(old, new, 1), encoding="utf-8")
    return path


def test_the_shipped_cell_has_two_robots_of_two_vendors_and_its_zones(cell):
    assert [(r.name, r.lane, r.controller.value) for r in cell.robots] == [
        ("ur5e", "ur5e", "urscript"),
        ("kr6", "kr6", "krl"),
    ]
    assert {z.name for z in cell.zones} == {"handover", "middle_column"}
    assert cell.zone("handover").together == (("give_part", "take_part"),)
    assert is_multi_cell(CELL) and not is_multi_cell(MODELS / "cells" / "kr6_cell.yaml")


def test_one_robots_view_is_an_ordinary_cell_that_code_generation_takes(cell):
    view = cell.robot_cell("kr6")
    config = config_from_cell(view)
    assert config.robot_lane == "robot" and config.robot_language == "krl" and config.port == 54612
    assert view.robot.base.position == (0.7, 0.0, 0.0) and view.parts == cell.parts


@pytest.mark.parametrize(
    "old, new, message",
    [
        ("  - name: kr6\n    lane: kr6", "  - name: ur5e\n    lane: kr6", "robot name(s) 'ur5e' appear more than once"),
        ("  - name: kr6\n    lane: kr6", "  - name: kr6\n    lane: ur5e", "robot lane(s) 'ur5e' appear more than once"),
        ("    port: 54612", "    port: 54611", "must differ"),
        ("    controller: krl", "    controller: python", "controller must be a robot language"),
        (
            "    min: [-0.04, 0.28, 0.17]",
            "    min: [0.04, 0.28, 0.17]",
            "min must be below max on every axis (not on x)",
        ),
        ("    min: [-0.04, 0.28, 0.17]", "    min: [-0.04, .nan, 0.17]", "finite number"),
        ("  - name: middle_column", "  - name: handover", "zone name(s) 'handover' appear more than once"),
        ("    zone_margin_m: 0.005  ", "    zone_margin_m: -0.01  ", "greater than or equal to 0"),
        ("    lane: ur5e", "    lane: task_controller", "bound to a robot and listed as PC lanes"),
    ],
)
def test_a_bad_cell_is_refused_naming_the_line(tmp_path, old, new, message):
    path = _variant(tmp_path, old, new)
    with pytest.raises(ModelError) as caught:
        load_multi_cell(path)
    text = str(caught.value)
    assert message in text and f"{path}:" in text


def test_a_one_robot_cell_is_not_read_as_a_multi_robot_cell():
    with pytest.raises(InputError, match="not a multi-robot cell"):
        load_multi_cell(MODELS / "cells" / "ur5e_cell.yaml")


def test_zone_boxes_contain_their_points(cell):
    zone = cell.zone("middle_column")
    assert zone.contains((-0.02, 0.31, 0.2)) and not zone.contains((-0.02, 0.31, 0.26))
    assert all(math.isfinite(v) for v in zone.min + zone.max)


def test_a_one_robot_command_given_the_two_robot_cell_names_the_multirobot_command():
    """`actgen run --cell two_robot_cell.yaml` used to end in pydantic's unknown-key error."""
    from actgen.cell import load_cell

    path = Path(CELL)
    with pytest.raises(ModelError) as caught:
        load_cell(path)
    (diagnostic,) = caught.value.diagnostics
    assert diagnostic.code == "multi-robot-cell"
    assert diagnostic.location.line == next(
        n for n, line in enumerate(path.read_text().splitlines(), 1) if line.startswith("robots:")
    )
    assert "actgen multirobot" in diagnostic.hint
