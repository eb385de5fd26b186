"""The HELLO hash covers what the robot program carries from the cell: tool, payload, I/O map,
limits and robot model. A program generated for another cell is refused by the PC."""

from __future__ import annotations

import json

import pytest
from codegen_paths import CELL

from actgen.cell import load_cell
from actgen.codegen.generator import config_from_cell
from actgen.languages import generate
from actgen.wire.skilltable import table_hash


def _hash(shipped, tmp_path, edit: str = "", old: str = "") -> int:
    text = CELL.read_text(encoding="utf-8")
    if edit:
        assert old in text
        text = text.replace(old, edit, 1)
    path = tmp_path / "cell.yaml"
    path.write_text(text, encoding="utf-8")
    table = json.loads(generate(shipped, ["krl"], config_from_cell(load_cell(path))).files["skill_table.json"])
    assert table_hash(table) == table["library_hash"]  # the virtual controller recomputes it from the table alone
    return table["library_hash"]


@pytest.mark.parametrize(
    "old, new",
    [
        ("tcp: {position: [0.0, 0.0, 0.09]", "tcp: {position: [0.0, 0.0, 0.10]"),  # another tool
        ("outputs: {vacuum: 1}", "outputs: {vacuum: 2}"),  # another I/O map
        ("tcp_speed: 0.5 ", "tcp_speed: 0.4 "),  # other limits
        ("urdf: kuka_iiwa/model.urdf", "urdf: kuka_iiwa/model_free_base.urdf"),  # another robot
        (
            "mass: 0.2, start: {position: [0.62, -0.03",
            "mass: 0.9, start: {position: [0.62, -0.03",
        ),  # a heavier part: another payload
    ],
)
def test_every_cell_fact_in_the_program_changes_the_hash(shipped, tmp_path, old, new):
    assert _hash(shipped, tmp_path, new, old) != _hash(shipped, tmp_path)


def test_a_program_generated_without_a_cell_does_not_pass_as_the_cells(shipped, tmp_path):
    bare = json.loads(generate(shipped, ["krl"]).files["skill_table.json"])["library_hash"]
    assert bare != _hash(shipped, tmp_path)


def test_host_and_port_are_not_part_of_it(shipped, tmp_path):
    assert _hash(shipped, tmp_path, "host: 10.1.2.3, port: 6000", "host: 127.0.0.1, port: 54600") == _hash(
        shipped, tmp_path
    )
