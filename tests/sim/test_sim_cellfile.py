"""Cell files: validated with file, line and field in every message; bad ones never start a run."""

from __future__ import annotations

import pytest
from sim_helpers import CELL, MODELS, ROOT

import forked_cli
from actgen.cell import load_cell
from actgen.errors import InputError, ModelError


def test_shipped_cells_load_with_their_simulator_sections():
    iiwa = load_cell(CELL)
    assert iiwa.part("block_2").target.position == (0.6, 0.30, 0.045)
    assert iiwa.part("base_plate").fixed and iiwa.sim.start_jitter_m == 0.02
    assert iiwa.lane("robot").controller.value == "krl"
    ur = load_cell(MODELS / "cells" / "ur5e_cell.yaml")
    assert ur.robot.urdf.startswith("package://") and ur.lane("robot").controller.value == "urscript"
    with pytest.raises(InputError, match="no part 'gear_1'.*block_1"):
        iiwa.part("gear_1")


def test_every_bad_field_is_reported_with_its_line(tmp_path):
    bad = tmp_path / "bad_cell.yaml"
    bad.write_text(
        "cell: broken\n"
        "camera:\n"
        "  width: -3\n"
        "parts:\n"
        "  - {id: p, size: [0.1, 0.1], mass: 0.2, start: {position: [0, 0, 0]}}\n"
        "sim: {seed: 1, wobble: 2}\n"
    )
    with pytest.raises(ModelError) as caught:
        load_cell(bad)
    found = {(d.location.line, d.element) for d in caught.value.diagnostics}
    assert (3, "camera.width") in found
    assert (5, "parts.0.size.2") in found  # the missing third number
    assert (6, "sim.wobble") in found


def test_actgen_run_refuses_a_bad_cell_before_anything_runs(tmp_path):
    bad = tmp_path / "cells" / "bad.yaml"
    bad.parent.mkdir()
    bad.write_text(CELL.read_text().replace("urdf: kuka_iiwa/model.urdf", "urdf: no_such_robot/model.urdf"))
    record = tmp_path / "rec"
    argv = ["run", str(MODELS / "recipes" / "assembly.json"), "--cell", str(bad), "--record", str(record)]
    done = forked_cli.run(argv, cwd=ROOT, timeout=120)  # forked: test_sim_outcome's tcp:// test runs python -m actgen
    assert done.returncode == 2
    assert "cannot read robot URDF" in done.stderr and "Traceback" not in done.stderr
    assert not record.exists()  # no partial output
