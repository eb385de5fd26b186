"""Paths the code-generation tests share (a uniquely named module: every test folder has a conftest)."""

from pathlib import Path

from actgen.cell import load_cell
from actgen.codegen.generator import config_from_cell
from actgen.wire.units import pack

ROOT = Path(__file__).resolve().parents[2]
MODELS = ROOT / "activity_models"
CELL = MODELS / "cells" / "iiwa_cell.yaml"


def pc_pack(signature, params, language: str, cell: Path = CELL) -> list[float]:
    """Command values as the generated PC side packs them: with the cell's arm choosing each
    RAPID pose's configuration (the iiwa, not a 6-axis arm, sends [0, 0, 0, 0])."""
    arm = config_from_cell(load_cell(cell)).arm
    return pack(signature, params, language, arm.configurator().confdata)
