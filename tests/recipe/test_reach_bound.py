"""The wrist check's reach bounds (recipe/wrist_check.py): a pose they refuse skips the IK search
that cannot converge (seconds per pose), so they must never refuse a pose some posture reaches."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from actgen.cell import load_cell
from actgen.geometry.pose import Pose
from actgen.geometry.rotation import GeometryError
from actgen.recipe.wrist_check import _WristCheck, cell_configurator

MODELS = Path(__file__).resolve().parents[2] / "activity_models"


def _check(name: str) -> _WristCheck:
    cell = load_cell(MODELS / "cells" / f"{name}.yaml")
    configurator = cell_configurator(cell)
    assert configurator is not None
    return _WristCheck(configurator, cell)


def _tcp_pose(check: _WristCheck, q: np.ndarray) -> Pose:
    """The TCP pose (robot base frame) of posture ``q``: reachable by construction."""
    flange = check.arm.chain.flange_pose(q)
    tcp = flange @ np.linalg.inv(check.flange_of_tcp)
    return Pose.from_matrix(tcp)


@pytest.mark.parametrize("name", ["kr6_cell", "irb1200_cell", "ur5e_cell"])
def test_no_pose_a_posture_within_the_limits_reaches_is_refused(name):
    check = _check(name)
    rng = np.random.default_rng(7)
    low, high = np.array(check.arm.limits).T
    postures = [rng.uniform(low, high) for _ in range(400)]
    stretched = [np.array([a, b, 0.0, 0.0, 0.0, 0.0]) for a in (0.0, 1.0) for b in (-1.57, -1.2, 0.0)]
    for q in postures + stretched:  # the stretched arm: the bound's own edge
        q = np.clip(q, low, high)
        assert not check.beyond_reach(_tcp_pose(check, q)), (name, q)


def test_a_pose_within_the_flanges_reach_but_not_the_wrists_is_refused_without_a_search():
    check = _check("kr6_cell")
    assert check.wrist_reach < check.reach  # the KR 6's wrist is spherical: a bound of its own
    far_down = Pose((0.793, 0.43, 0.062), (0.0, 1.0, 0.0, 0.0))  # the far bar grip's first sample out of reach
    assert check.beyond_reach(far_down)
    with pytest.raises(GeometryError):  # and the full search agrees: no posture reaches it
        check.configurator.posture(far_down)
    check.wrist_reach = float("inf")
    assert not check.beyond_reach(far_down)  # the flange's bound alone would have let it through to the search
