"""Swept-volume zone occupation: capsules from the URDF, the joint path the cell's arm takes, the
distance tests, and that the sampled test over-approximates the continuous sweep."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.optimize import minimize

from actgen.errors import InputError
from actgen.geometry import Pose
from actgen.multicell import MultiCell
from actgen.multirobot.meeting import segment_closest
from actgen.multirobot.occupancy import _motions, body_of, occupations
from actgen.multirobot.plan import read_plan
from actgen.multirobot.shipped import TWO_ROBOT_TASK
from actgen.multirobot.swept import Motion, capsules_hit_box, joint_knots, segment_box_distance, sweep

RNG = np.random.default_rng(17)


def _box_distance_scipy(a, b, low, high) -> float:
    """min |a + t (b - a) - x| over t in [0, 1], x in the box (bounded least squares)."""

    def cost(v):
        return float(np.sum((a + v[0] * (b - a) - v[1:]) ** 2))

    start = np.concatenate([[0.5], (np.asarray(low) + np.asarray(high)) / 2])
    bounds = [(0.0, 1.0), *zip(low, high)]
    return math.sqrt(max(minimize(cost, start, bounds=bounds, method="L-BFGS-B", tol=1e-14).fun, 0.0))


def test_segment_box_distance_agrees_with_a_bounded_least_squares_solve():
    for _ in range(20):  # random segments against the reference solver
        a, b = RNG.uniform(-1, 1, 3), RNG.uniform(-1, 1, 3)
        low = RNG.uniform(-0.5, 0.2, 3)
        high = low + RNG.uniform(0.05, 0.5, 3)
        ours = float(segment_box_distance(a[None], b[None], low, high)[0])
        reference = _box_distance_scipy(a, b, low, high)
        assert ours == pytest.approx(reference, abs=2e-6)
        assert ours <= reference + 1e-9  # a lower bound: never misses a hit


def test_segment_closest_points_agree_with_a_bounded_least_squares_solve():
    for _ in range(20):  # random segments against the reference solver
        a1, b1, a2, b2 = (RNG.uniform(-1, 1, 3) for _ in range(4))
        c1, c2 = segment_closest(a1[None], b1[None], a2[None], b2[None])
        ours = float(np.linalg.norm(c1 - c2))
        done = minimize(
            lambda v, a1=a1, b1=b1, a2=a2, b2=b2: float(np.sum((a1 + v[0] * (b1 - a1) - a2 - v[1] * (b2 - a2)) ** 2)),
            [0.5, 0.5],
            bounds=[(0, 1), (0, 1)],
            method="L-BFGS-B",
            tol=1e-14,
        )
        assert ours == pytest.approx(math.sqrt(max(done.fun, 0.0)), abs=2e-6)


def test_capsules_meet_a_box_when_the_radius_reaches_it():
    a, b = np.array([[0.0, 0.0, 1.0]]), np.array([[1.0, 0.0, 1.0]])
    box = ((0.4, -0.1, 0.0), (0.6, 0.1, 0.5))  # 0.5 below the segment
    assert not capsules_hit_box(a, b, np.array([0.49]), *box)
    assert capsules_hit_box(a, b, np.array([0.51]), *box)
    assert capsules_hit_box(np.array([[0.5, 0.0, 0.2]]), np.array([[0.5, 0.0, 0.3]]), np.array([0.0]), *box)


def test_the_chain_frames_are_the_cells_link_frames(cell):
    """The capsules ride on the chain's frames; those are pybullet's link frames of the same URDF."""
    import pybullet as pb

    from actgen.geometry.kinematics import resolve_urdf

    client = pb.connect(pb.DIRECT)
    try:
        for robot in cell.robots:
            body = body_of(robot)
            pose = Pose.coerce(
                {"position": list(robot.robot.base.position), "quaternion": list(robot.robot.base.quaternion)}
            )
            w, x, y, z = pose.quaternion
            uid = pb.loadURDF(str(resolve_urdf(robot.robot.urdf)), pose.position, [x, y, z, w], physicsClientId=client)
            revolute = [
                i
                for i in range(pb.getNumJoints(uid, physicsClientId=client))
                if pb.getJointInfo(uid, i, physicsClientId=client)[2] == pb.JOINT_REVOLUTE
            ]
            for _ in range(5):
                q = [RNG.uniform(lo, hi) for lo, hi in body.limits]
                for index, angle in zip(revolute, q):
                    pb.resetJointState(uid, index, angle, physicsClientId=client)
                ours = [body.base @ f for f in body.chain.frames(q)[:-1]]
                for index, frame in zip(revolute, ours):
                    theirs = pb.getLinkState(uid, index, computeForwardKinematics=True, physicsClientId=client)[4]
                    assert np.allclose(frame[:3, 3], theirs, atol=1e-6), robot.name
    finally:
        pb.disconnect(client)


def test_the_joint_path_is_the_one_the_cells_arm_plans(cell, library):
    """Every PTP and LIN knot of the shipped task: the IK solution the pybullet cell's arm takes from
    the same joints (so the swept volume is the arm's, not another posture's)."""
    from actgen.sim.tworobot import build_world

    world = build_world(cell)
    try:
        plan = read_plan(library, TWO_ROBOT_TASK)
        for branch in plan.branches:
            robot = cell.robot_of_lane(branch.lane)
            if robot is None:
                continue
            body, arm = body_of(robot), world.scenes[robot.name].arm
            q = np.array(robot.robot.home_joints)
            for step in branch.steps:
                for motion in _motions(library, step, body) if step.kind == "call" else ():
                    if motion.kind != "ptp":
                        q = joint_knots(body, q, motion, cell.sim.lin_step_m, np.array(robot.robot.home_joints))[-1]
                        continue
                    target = Pose.from_matrix(body.base @ motion.targets[0])
                    theirs = arm.solve(target, q)
                    q = joint_knots(body, q, motion, cell.sim.lin_step_m, np.array(robot.robot.home_joints))[-1]
                    assert np.allclose(q, theirs, atol=2e-3), (robot.name, step.label)
    finally:
        world.close()


def _dense_zones(body, start, motions, zones, lin_step, home) -> set[str]:
    """The zones the bare capsules (no sampling allowance) touch at 4000 postures per knot gap."""
    knots = [np.asarray(start, dtype=float)]
    for motion in motions:
        knots += joint_knots(body, knots[-1], motion, lin_step, np.asarray(home))[1:]
    postures = np.concatenate([np.linspace(q0, q1, 400) for q0, q1 in zip(knots, knots[1:])])
    a, b = (v.reshape(-1, 3) for v in body.batch_segments(postures))
    radius = np.tile(body.radii(), len(postures))
    return {name for name, low, high in zones if capsules_hit_box(a, b, radius, low, high)}


def test_the_sampled_sweep_contains_the_dense_one_and_no_thin_wall_is_tunnelled(cell):
    robot = cell.robot("kr6")
    body, home = body_of(robot), np.array(robot.robot.home_joints)
    turn = home.copy()
    turn[0] += 1.2  # a wide swing of axis 1
    target = body.chain.flange_pose(turn) @ body.tcp
    motions = [Motion("ptp", (target,))]
    a, b = body.segments(home + (turn - home) * 0.5037)  # the arm's links half way through the swing
    walls = []
    for k in range(len(body.capsules)):
        point = (a[k] + b[k]) / 2
        walls.append((f"wall_{k}", point - [5e-4, 5e-4, 5e-4], point + [5e-4, 5e-4, 5e-4]))  # 1 mm cubes
    boxes = [*walls, *(((f"r{i}", low, low + 0.05) for i, low in enumerate(RNG.uniform(-0.6, 0.6, (30, 3)))))]
    swept = sweep(body, home, motions, boxes, cell.sim.lin_step_m, home, 0.01)
    assert {name for name, _, _ in walls} <= swept.zones
    assert _dense_zones(body, home, motions, boxes, cell.sim.lin_step_m, home) <= swept.zones


def test_a_larger_margin_never_frees_a_zone(library, cell):
    plan = read_plan(library, TWO_ROBOT_TASK)
    base = occupations(library, plan, cell)
    wide = MultiCell.model_validate(
        cell.model_dump() | {"robots": [r.model_dump() | {"zone_margin_m": 0.05} for r in cell.robots]}
    )
    grown = occupations(library, plan, wide)
    assert all(base[path].zones <= grown[path].zones for path in base)
    assert sum(len(o.zones) for o in grown.values()) > sum(len(o.zones) for o in base.values())


def test_an_unreachable_target_names_the_step(library, cell):
    far = {"bar_grip_approach": {"position": [3.0, 0.0, 0.5], "quaternion": [0.0, 1.0, 0.0, 0.0]}}
    with pytest.raises(InputError, match=r"two_robot_assembly\.yaml:\d+: pick_bar \(pick\) on kr6: .*out of the arm's"):
        occupations(library, read_plan(library, TWO_ROBOT_TASK, far), cell)
