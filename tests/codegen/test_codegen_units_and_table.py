"""Pose units per language against scipy, parameter packing, skill ids and the robot-side checks."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from actgen.wire import protocol as p
from actgen.wire.skilltable import PING, Signature, Slot, SlotKind, assign_ids, check_command, library_hash
from actgen.wire.units import from_krl, from_rapid, from_urscript, pack, to_krl, to_rapid, to_urscript, unpack

quaternions = st.lists(st.floats(-1, 1, allow_nan=False), min_size=4, max_size=4).filter(
    lambda q: np.linalg.norm(q) > 0.1
)
positions = st.lists(st.floats(-2, 2, allow_nan=False), min_size=3, max_size=3)


def pose(position, q):
    q = np.asarray(q, float) / np.linalg.norm(q)
    return {"position": list(position), "quaternion": list(q)}


def same_rotation(q1, q2) -> bool:
    return abs(abs(float(np.dot(q1, q2))) - 1.0) < 1e-6


@settings(max_examples=80, deadline=None)
@given(positions, quaternions)
def test_krl_is_mm_and_intrinsic_zyx_degrees(position, q):
    value = pose(position, q)
    x, y, z, a, b, c = to_krl(value)
    assert np.allclose([x, y, z], np.asarray(position) * 1000.0)
    w, qx, qy, qz = value["quaternion"]
    expected = Rotation.from_quat([qx, qy, qz, w])
    assert np.allclose(Rotation.from_euler("ZYX", [a, b, c], degrees=True).as_matrix(), expected.as_matrix(), atol=1e-6)
    assert same_rotation(from_krl([x, y, z, a, b, c])["quaternion"], value["quaternion"])


@settings(max_examples=80, deadline=None)
@given(positions, quaternions)
def test_urscript_is_metres_and_rotation_vector(position, q):
    value = pose(position, q)
    values = to_urscript(value)
    assert np.allclose(values[:3], position)
    w, qx, qy, qz = value["quaternion"]
    assert np.allclose(
        Rotation.from_rotvec(values[3:]).as_matrix(), Rotation.from_quat([qx, qy, qz, w]).as_matrix(), atol=1e-6
    )
    assert np.linalg.norm(values[3:]) <= math.pi + 1e-9
    assert same_rotation(from_urscript(values)["quaternion"], value["quaternion"])


@settings(max_examples=80, deadline=None)
@given(positions, quaternions)
def test_rapid_is_mm_and_unit_quaternion_w_first(position, q):
    value = pose(position, q)
    values = to_rapid(value)
    assert np.allclose(values[:3], np.asarray(position) * 1000.0)
    assert abs(np.linalg.norm(values[3:]) - 1.0) < 1e-9 and same_rotation(values[3:], value["quaternion"])
    assert same_rotation(from_rapid(values)["quaternion"], value["quaternion"])


def test_a_pose_turned_180_degrees_about_x_in_each_language():
    down = {"position": [0.4, 0.0, 0.3], "quaternion": [0.0, 1.0, 0.0, 0.0]}
    assert np.allclose(to_krl(down), [400, 0, 300, 0, 0, 180]) or np.allclose(to_krl(down), [400, 0, 300, 0, 0, -180])
    assert np.allclose(np.abs(to_urscript(down)), [0.4, 0, 0.3, math.pi, 0, 0])
    assert np.allclose(to_rapid(down), [400, 0, 300, 0, 1, 0, 0])


PICK = Signature(
    5,
    "pick",
    (Slot("approach", SlotKind.POSE), Slot("speed", SlotKind.FLOAT), Slot("fast", SlotKind.BOOL)),
    (Slot("ok", SlotKind.BOOL),),
)
SCAN = Signature(7, "scan", (Slot("speed", SlotKind.FLOAT), Slot("path", SlotKind.POSE_LIST)))
TABLE = {5: PICK, 7: SCAN}
DOWN = {"position": [0.4, 0.0, 0.3], "quaternion": [0.0, 1.0, 0.0, 0.0]}


def _conf(pose):  # a stand-in for the PC's arm: a configuration that depends on the pose
    return (-1 if pose.position[1] < 0 else 0, 0, 1, 2)


@pytest.mark.parametrize("language,size", [("krl", 6), ("urscript", 6), ("rapid", 11)])
def test_pack_and_unpack_round_trip(language, size):
    values = pack(PICK, {"approach": DOWN, "speed": 0.25, "fast": True}, language, _conf)
    assert len(values) == size + 2 and values[-1] == 1.0
    back = unpack(PICK.params, values, language)
    assert (
        np.allclose(back["approach"]["position"], DOWN["position"]) and back["fast"] is True and back["speed"] == 0.25
    )
    path = pack(SCAN, {"speed": 0.1, "path": [DOWN, DOWN, DOWN]}, language, _conf)
    assert len(path) == 1 + 3 * size and len(unpack(SCAN.params, path, language)["path"]) == 3


def test_rapid_poses_carry_the_configuration_the_pc_chose_for_each():
    beside = {"position": [0.4, -0.2, 0.3], "quaternion": [0.0, 1.0, 0.0, 0.0]}
    values = pack(SCAN, {"speed": 0.1, "path": [DOWN, beside]}, "rapid", _conf)
    assert values[8:12] == [0.0, 0.0, 1.0, 2.0] and values[19:23] == [-1.0, 0.0, 1.0, 2.0]
    assert pack(SCAN, {"speed": 0.1, "path": [DOWN]}, "krl") == pack(SCAN, {"speed": 0.1, "path": [DOWN]}, "krl", _conf)
    with pytest.raises(ValueError, match="carry the arm configuration"):
        pack(SCAN, {"speed": 0.1, "path": [DOWN]}, "rapid")  # no arm: never a made-up configuration


@pytest.mark.parametrize(
    "conf, status",
    [
        ((0, 0, 0, 0), p.Status.OK),
        ((-1, 3, -5, 7), p.Status.OK),
        ((0.5, 0, 0, 0), p.Status.BAD_VALUE),  # not an integer
        ((0, 0, 0, 8), p.Status.BAD_VALUE),  # cfx has three bits
        ((0, 0, 0, -1), p.Status.BAD_VALUE),
        ((0, 9, 0, 0), p.Status.BAD_VALUE),  # axis 4 beyond two turns
    ],
)
def test_a_rapid_configuration_must_be_integers_in_range(conf, status):
    message = p.command(1, 5, [400, 0, 300, 0, 1, 0, 0, *conf, 0.5, 0])
    assert check_command(message, TABLE, "rapid", 0) is status


@pytest.mark.parametrize(
    "message,expected",
    [
        (p.command(1, 5, [400, 0, 300, 0, 0, 180, 0.5, 1]), p.Status.OK),
        (p.command(1, 0, []), p.Status.OK),
        (p.command(1, 99, []), p.Status.UNKNOWN_SKILL),
        (p.command(1, 5, [400, 0, 300, 0, 0, 180, 0.5]), p.Status.BAD_COUNT),
        (p.command(1, 0, [1]), p.Status.BAD_COUNT),
        (p.command(1, 5, [400, 0, 300, 0, 0, 180, 0.5, 2]), p.Status.BAD_VALUE),
        (p.command(1, 5, [400, 0, 300, 0, 95, 180, 0.5, 1]), p.Status.BAD_VALUE),
        (p.command(1, 7, [0.1, 400, 0, 300, 0, 0, 180, 400, 0, 300, 0, 0, 181]), p.Status.BAD_VALUE),
        (p.command(1, 7, [0.1] + [0] * 6 * 33), p.Status.BAD_COUNT),
        (p.command(1, 7, [0.1]), p.Status.BAD_COUNT),
        (p.command(4, 5, [400, 0, 300, 0, 0, 180, 0.5, 1]), p.Status.BAD_SEQUENCE),
        (p.command(0, 5, [400, 0, 300, 0, 0, 180, 0.5, 1]), p.Status.BAD_SEQUENCE),
        (p.reply(1, p.Status.OK), p.Status.MALFORMED),
    ],
)
def test_robot_side_checks_in_protocol_order(message, expected):
    assert check_command(message, TABLE, "krl", previous_seq=4) is expected


def test_rapid_quaternion_must_be_unit_and_urscript_rotation_vector_at_most_pi():
    conf = [0, 0, 0, 0]
    assert check_command(p.command(1, 5, [400, 0, 300, 0, 1, 0, 0, *conf, 0.5, 0]), TABLE, "rapid", 0) is p.Status.OK
    bad = p.command(1, 5, [400, 0, 300, 0, 1.1, 0, 0, *conf, 0.5, 0])
    assert check_command(bad, TABLE, "rapid", 0) is p.Status.BAD_VALUE
    assert check_command(p.command(1, 5, [0.4, 0, 0.3, 3.2, 0, 0, 0.5, 0]), TABLE, "urscript", 0) is p.Status.BAD_VALUE


def test_ids_are_stable_and_never_reused():
    first = assign_ids(["pick", "place", "move"])
    assert first == {"move": 1, "pick": 2, "place": 3}
    second = assign_ids(["aaa", "pick", "place", "move"], first)
    assert {k: second[k] for k in first} == first and second["aaa"] == 4
    third = assign_ids(["pick", "zzz"], {**second})
    assert third == {"pick": 2, "zzz": 5}


def test_library_hash_fits_a_32_bit_float_and_changes_with_the_table():
    h = library_hash([PICK, SCAN])
    assert 0 <= h < 2**24 and float(np.float32(h)) == h
    assert library_hash([PICK]) != h and library_hash([SCAN, PICK]) == h
    assert PING.id == p.PING_SKILL_ID


def test_krl_precision_loss_is_reported_for_far_positions():
    from actgen.wire.units import krl_precision_warnings

    far = {"position": [300.123457, 0.0, 0.3], "quaternion": [1, 0, 0, 0]}
    values = pack(PICK, {"approach": far, "speed": 0.1, "fast": False}, "krl")
    (warning,) = krl_precision_warnings(PICK, values)
    assert warning.startswith("pick.approach: KRL REAL stores X 300123.4570 mm")
    assert krl_precision_warnings(PICK, pack(PICK, {"approach": DOWN, "speed": 0.1, "fast": False}, "krl")) == []


def test_float32_loss_rounds_as_numpy_float32_does():
    from actgen.wire.units import float32_loss

    values = [0.1, 1.0 / 3.0, 1234.5678, -987.654321, 1e-7, 16777217.0, 3.4e38, 0.0, -0.0]
    values += [k * 0.001 + 1e-9 * k for k in range(-2000, 2000, 7)]
    for value in values:
        assert float32_loss(value) == abs(float(np.float32(value)) - value), value
    assert float32_loss(1e39) == float("inf")  # beyond float32: the REAL overflows
