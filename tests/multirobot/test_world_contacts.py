"""The shared two-robot world asks pybullet once per robot for what touches it (``contacts_of``)
instead of once per pair: the answer must be the pairwise one, for robots, the table and parts."""

from __future__ import annotations

import pytest

from actgen.sim.tworobot import build_world

pytestmark = pytest.mark.sim


def test_one_query_per_body_finds_exactly_the_pairs_that_touch(cell):
    world = build_world(cell, 0)
    try:
        for _ in range(60):  # the parts settle on the table
            world.world.step()
        bodies = [scene.robot_body for scene in world.scenes.values()] + [world.table, *world.parts.values()]
        touching = 0
        for a in bodies:
            near = world.world.contacts_of(a)
            assert a not in near
            for b in bodies:
                if b != a:
                    assert (b in near) == world.world.touching(a, b), (a, b)
                    touching += b in near
        assert touching >= 2  # parts rest on the table (each pair is counted both ways round)
    finally:
        world.close()
