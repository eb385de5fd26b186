"""A sweep refuses, before any worker starts, what its cell would refuse: the same check and
messages as ``actgen run`` and ``actgen recipe validate --cell`` (one truth, docs/sweep.md)."""

from __future__ import annotations

import json
from pathlib import Path

from actgen.cli import main
from actgen.sweep import Sweep

ROOT = Path(__file__).resolve().parents[2]
MODELS = ROOT / "activity_models"
KR6 = MODELS / "cells" / "kr6_cell.yaml"


def out_of_reach(tmp_path: Path) -> Path:
    """The shipped assembly recipe for the KR 6 cell with its first place moved out to x = 1.2 m."""
    document = json.loads((MODELS / "recipes" / "assembly.json").read_text())
    document["cell"] = "kr6_suction_cell"
    for key in ("approach", "place", "depart"):
        document["skills"][1]["parameters"][key]["position"][0] = 1.2
    path = tmp_path / "far.json"
    path.write_text(json.dumps(document, indent=2))
    return path


def test_a_sweep_of_a_recipe_its_cell_refuses_exits_2_before_any_sample(tmp_path, capsys, monkeypatch):
    def no_samples(*_args, **_kwargs):
        raise AssertionError("a sample ran")

    monkeypatch.setattr(Sweep, "run", no_samples)
    recipe, out = out_of_reach(tmp_path), tmp_path / "sweep"
    argv = ["sweep", str(recipe), "--cell", str(KR6), "--samples", "4", "--library", str(MODELS), "--out", str(out)]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert f"{recipe}:" in err and 'element "$.skills[1].parameters.place": move_lin of skill 2 (place' in err
    assert "leaves the reach of the arm of cell 'kr6_suction_cell'" in err
    assert "Traceback" not in err and not out.exists()  # no report written
