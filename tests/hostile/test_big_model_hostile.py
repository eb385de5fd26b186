"""A very large sequential activity is verified in seconds: the reducer's chains and the packed
masks are linear (they were quadratic: 174 s for 110,000 nodes)."""

from __future__ import annotations

import random
from collections import deque

from hostile_helpers import actgen

from actgen.verify.packed import mask
from actgen.verify.reduce import _joined_lanes


def sequential_model(path, actions: int) -> None:
    """initial -> a0 -> ... -> a(n-1) -> final, every action in one sequential lane."""
    lines = [
        "activities:",
        "- activity: seq",
        "  layer: primitive",
        "  lanes: [l]",
        "  nodes:",
        "  - {id: start, kind: initial, lane: l}",
    ]
    lines += [f"  - {{id: a{i}, kind: action, op: w, lane: l}}" for i in range(actions)]
    lines += ["  - {id: done, kind: final, lane: l}", "  edges:"]
    ids = ["start", *[f"a{i}" for i in range(actions)], "done"]
    lines += [f"  - {{from: {a}, to: {b}}}" for a, b in zip(ids, ids[1:])]
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")


def test_a_20000_node_sequential_activity_is_verified_quickly(tmp_path):
    model = tmp_path / "seq.yaml"
    sequential_model(model, 20_000)
    # a process of its own that must end within 60 s (~6 s on a shared 2-core machine, loading
    # included; the quadratic reducer took 174 s): a generous bound on a hang, not a speed goal
    done = actgen("verify", model, timeout=60)
    assert done.returncode == 0, done.stdout + done.stderr
    assert "seq: sound" in done.stdout


def test_byte_built_masks_equal_the_sum_of_shifted_fields():
    rng = random.Random(7)
    for bits in (8, 16, 32):  # the field widths a net can need
        field = (1 << bits) - 1
        for _ in range(200):
            places = rng.sample(range(3000), rng.randint(0, 50))
            value = rng.choice([1, field - 1, field, 1 << (bits - 1), 0])
            assert mask(places, value, bits) == sum(value << (bits * p) for p in places)
        assert mask(range(5), field + 45, bits) == sum(
            (field + 45) << (bits * p) for p in range(5)
        )  # wider: the plain sum


def test_joined_lanes_keep_the_order_whichever_side_is_longer():
    a, b = (("l", 1), ("l", 2)), (("l", 3),)
    assert tuple(_joined_lanes(a, b)) == a + b
    longer = deque([("l", 0), ("l", 1), ("l", 2)])
    assert tuple(_joined_lanes((("l", -1),), longer)) == (("l", -1), ("l", 0), ("l", 1), ("l", 2))
    assert tuple(_joined_lanes(deque([("l", 9)]), (("l", 10), ("l", 11)))) == (("l", 9), ("l", 10), ("l", 11))
