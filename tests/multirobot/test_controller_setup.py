"""Each robot of a multi-robot cell gets its controller set up as in a one-robot cell: the arm for
KRL's Status and RAPID's ConfJ checks (and for the PC's RAPID pose configuration), KRL's taught
frames; one function (``actgen.languages.controller``) for both kinds of run."""

from __future__ import annotations

from multirobot_helpers import CELL, MODELS

from actgen.cell import load_cell
from actgen.codegen.generator import config_from_cell
from actgen.languages.controller import controller_options
from actgen.multicell import load_multi_cell


def test_the_kr6_of_the_two_robot_cell_is_checked_like_the_kr6_cell():
    view = load_multi_cell(CELL).robot_cell("kr6")
    alone = load_cell(MODELS / "cells" / "kr6_cell.yaml")
    for language in ("krl", "rapid"):
        shared, single = controller_options(view, language), controller_options(alone, language)
        assert shared["arm"] is not None and set(shared) == set(single)
        assert shared["arm"].limits == single["arm"].limits
    assert config_from_cell(view).arm is not None  # what the PC needs to send a RAPID pose's cf1/cf4/cf6/cfx


def test_a_urscript_controller_takes_no_configuration_options():
    assert controller_options(load_multi_cell(CELL).robot_cell("ur5e"), "urscript") == {}
