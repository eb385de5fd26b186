"""Each robot language on its own vendor's robot: the KUKA KR 6 R900 (KRL), the UR5e (URScript)
and the ABB IRB 1200-5/0.9 (RAPID). The URDFs are written from published kinematic data: their
reach and joint limits are the data sheets', and the assembly runs on each."""

from __future__ import annotations

import math
from pathlib import Path

import pytest
from lxml import etree

from actgen.cell import load_cell
from actgen.runtime.backends.robotprogram import OWN_ROBOT_CELLS, own_robot_cells

ROOT = Path(__file__).resolve().parents[2]
CELLS = ROOT / "activity_models" / "cells"
ROBOTS = ROOT / "src" / "actgen" / "robots"
# data sheet: joint limits in degrees, reach (axis 2 to the wrist centre) in metres
DATA_SHEETS = {
    "kr6_r900.urdf": ([(-170, 170), (-190, 45), (-120, 156), (-185, 185), (-120, 120), (-350, 350)], 0.901),
    "irb1200_5_90.urdf": ([(-170, 170), (-100, 130), (-200, 70), (-270, 270), (-130, 130), (-400, 400)], 0.901),
}


def _joints(path: Path) -> list[tuple[tuple[float, ...], float, float]]:
    root = etree.parse(str(path), etree.XMLParser(resolve_entities=False, no_network=True)).getroot()
    out = []
    for joint in root.iter("joint"):
        if joint.get("type") != "revolute":
            continue
        xyz = tuple(float(v) for v in joint.find("origin").get("xyz").split())
        limit = joint.find("limit")
        out.append((xyz, math.degrees(float(limit.get("lower"))), math.degrees(float(limit.get("upper")))))
    return out


@pytest.mark.parametrize("urdf", sorted(DATA_SHEETS))
def test_the_urdf_has_the_data_sheets_joint_limits_and_reach(urdf):
    limits, reach = DATA_SHEETS[urdf]
    joints = _joints(ROBOTS / urdf)
    assert [(round(lo), round(hi)) for _, lo, hi in joints] == limits
    offsets = [xyz for xyz, _, _ in joints]
    upper_arm = math.dist((0, 0, 0), offsets[2])  # axis 2 to axis 3
    forearm = math.dist((0, 0, 0), tuple(a + b for a, b in zip(offsets[3], offsets[4])))  # axis 3 to the wrist centre
    assert upper_arm + forearm + abs(offsets[1][0]) == pytest.approx(reach, abs=0.002)


def test_every_language_has_its_own_vendors_robot_cell_with_the_same_tool():
    cells = own_robot_cells(CELLS / "iiwa_cell.yaml")
    assert sorted(cells) == sorted(OWN_ROBOT_CELLS)
    reference = load_cell(CELLS / "iiwa_cell.yaml")
    for language, path in cells.items():
        cell = load_cell(path)
        assert cell.lane("robot").controller.value == language
        assert (cell.tool.kind, cell.tool.mass, cell.tool.length, cell.tool.cup_radius) == (
            reference.tool.kind,
            reference.tool.mass,
            reference.tool.length,
            reference.tool.cup_radius,
        )
        assert [p.id for p in cell.parts] == [p.id for p in reference.parts]


@pytest.mark.sim
@pytest.mark.parametrize("cell", ["kr6_cell.yaml", "irb1200_cell.yaml"])
def test_the_assembly_runs_on_the_vendor_robot(cell, vendor_run):
    """Through the vendor's own language (KRL on the KR 6, RAPID on the IRB 1200) in the
    interpreter: the run the configuration tests check too, read here for its placements."""
    code, report, stderr = vendor_run(cell)
    assert code == 0, (report.get("failure"), stderr[-2000:])
    assert [s["status"] for s in report["skills"]] == ["succeeded"] * 6
    assert all(p["position_error_mm"] <= 1.0 and p["orientation_error_deg"] <= 1.0 for p in report["parts"])
    assert report["table_contacts"] == 0
