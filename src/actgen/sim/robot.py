"""The simulated arm: IK with a forward-kinematics check, joint limits, planned joint trajectories.

Every motion is planned completely (every waypoint solved and checked) before the first physics
step, so an unreachable target is refused with the robot standing still. IK runs in a separate
gravity-free kinematic client, so solving never disturbs the physics world. A single pybullet IK
call is about 1.4 mm off; iterating with ``restPoses`` set to the last solution and checking by
forward kinematics reaches the tolerance (default 0.01 mm). Near the wrist singularity (axis 5 a
degree or two from 0, as for a tool pointing straight down) pybullet's damped solver gains only a few
per cent per call and stalls some hundredths of a millimetre off: Newton steps on the kinematic twin
(a finite-difference Jacobian, almost no damping) finish such a solve.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from actgen.errors import ActgenError
from actgen.geometry import Pose
from actgen.geometry.rotation import quaternion_multiply, quaternion_to_rotvec
from actgen.sim.bullet import JointInfo, World
from actgen.sim.transforms import pose_of, qangle, qslerp

IK_ROUNDS = 60  # pybullet IK calls per start posture; each call is bounded (100 iterations)
ORIENTATION_TOLERANCE = 1e-4  # rad
MAX_WAYPOINT_JUMP = 0.35  # rad between neighbouring Cartesian waypoints: more means a flip
NEWTON_STEPS = 12  # after pybullet's rounds; each converges quadratically from a stalled solve
NEWTON_REACH = 1e-3  # m: a stall farther off than this is a wrong basin, not a slow solver


class MotionError(ActgenError):
    """A motion the cell refuses (unreachable, joint limit, configuration flip); nothing moved."""


@dataclass(frozen=True)
class ArmBodies:
    world: World
    body: int
    kinematics: World
    kinematic_body: int
    joints: tuple[JointInfo, ...]
    tcp_link: int


class Arm:
    """One arm in the physics world plus its kinematic twin; poses here are world-frame."""

    def __init__(self, bodies: ArmBodies, home: Sequence[float], max_speed: float, tolerance: float):
        self.b = bodies
        self.indices = [j.index for j in bodies.joints]
        self.lower = np.array([j.lower for j in bodies.joints])
        self.upper = np.array([j.upper for j in bodies.joints])
        self.forces = [max(j.max_force, 1.0) for j in bodies.joints]
        self.home = np.asarray(home, dtype=float)
        self.max_speed = max_speed
        self.tolerance = tolerance
        self.commanded = self.home.copy()
        bodies.world.reset_joints(bodies.body, self.indices, self.home)
        bodies.world.drive_joints(bodies.body, self.indices, self.home, self.forces)

    # -- kinematics ---------------------------------------------------------------------------
    def forward(self, q: Sequence[float]) -> Pose:
        kin = self.b.kinematics
        kin.reset_joints(self.b.kinematic_body, self.indices, q)
        position, quaternion = kin.link_pose(self.b.kinematic_body, self.b.tcp_link)
        return pose_of(position, quaternion)

    def tcp(self) -> Pose:
        position, quaternion = self.b.world.link_pose(self.b.body, self.b.tcp_link)
        return pose_of(position, quaternion)

    def joints(self) -> np.ndarray:
        return self.b.world.joint_positions(self.b.body, self.indices)

    def solve(self, target: Pose, seed: np.ndarray) -> np.ndarray:
        """Joint angles reaching ``target`` within tolerance and limits, else ``MotionError``.

        Starts from ``seed`` (the current joints, so the nearest solution wins); when that ends in
        a local minimum it retries from the home posture, turned towards the target."""
        if not (np.all(np.isfinite(target.translation)) and np.all(np.isfinite(target.quaternion))):
            raise MotionError(f"target {_describe(target)} is not a finite pose")
        seed = np.asarray(seed, dtype=float)
        if not np.all(np.isfinite(seed)):
            raise MotionError("the arm's joint angles are not finite numbers; no motion is planned from them")
        best_error = math.inf
        for start in self._seeds(target, seed):
            solution, error = self._iterate(target, start)
            if solution is not None:
                return solution
            best_error = min(best_error, error)
        raise MotionError(
            f"target {_describe(target)} is unreachable (closest IK solution {best_error * 1000:.2f} mm off)"
        )

    def _seeds(self, target: Pose, seed: np.ndarray) -> list[np.ndarray]:
        base_position = self.forward(np.zeros(len(self.indices))).translation  # on the first axis
        towards = self.home.copy()
        towards[0] = math.atan2(target.translation[1] - base_position[1], target.translation[0] - base_position[0])
        towards[0] = min(max(towards[0], self.lower[0]), self.upper[0])
        return [seed, towards, self.home]

    def _iterate(self, target: Pose, seed: np.ndarray) -> tuple[np.ndarray | None, float]:
        kin, body = self.b.kinematics, self.b.kinematic_body
        rest = seed
        best_error, best_q = math.inf, None
        for _ in range(IK_ROUNDS):
            kin.reset_joints(body, self.indices, rest)
            q = kin.inverse_kinematics(
                body, self.b.tcp_link, target.translation, target.quaternion, self.lower, self.upper, rest
            )
            q = q[: len(self.indices)]
            if not np.all(np.isfinite(q)):
                return None, best_error  # the solver diverged; another start may still work
            reached = self.forward(q)
            error = float(np.linalg.norm(reached.translation - target.translation))
            turn = qangle(reached.quaternion, target.quaternion)
            if error < best_error:
                best_error, best_q = error, q
            if error <= self.tolerance and turn <= ORIENTATION_TOLERANCE:
                return self._within_limits(q), error
            rest = q
        if best_q is not None and best_error <= NEWTON_REACH:
            return self._newton(target, best_q), best_error
        return None, best_error

    def _within_limits(self, q: np.ndarray) -> np.ndarray | None:
        """``q``, or None when it is beyond a joint stop (which is no solution)."""
        return None if np.any(q < self.lower - 1e-9) or np.any(q > self.upper + 1e-9) else q

    def _newton(self, target: Pose, q: np.ndarray) -> np.ndarray | None:
        """Finish a solve pybullet's IK left close to the target: Gauss-Newton on the pose error
        (position, and rotation as axis times angle) with a forward-difference Jacobian."""
        q = q.copy()
        for _ in range(NEWTON_STEPS):
            error = self._pose_error(target, q)
            if np.linalg.norm(error[:3]) <= self.tolerance and np.linalg.norm(error[3:]) <= ORIENTATION_TOLERANCE:
                return self._within_limits(q)
            jacobian = np.empty((6, len(q)))
            for i in range(len(q)):
                nudged = q.copy()
                nudged[i] += 1e-7
                jacobian[:, i] = (error - self._pose_error(target, nudged)) / 1e-7
            q = q + jacobian.T @ np.linalg.solve(jacobian @ jacobian.T + 1e-12 * np.eye(6), error)
        return None

    def _pose_error(self, target: Pose, q: np.ndarray) -> np.ndarray:
        reached = self.forward(q)
        conjugate = np.asarray(reached.quaternion) * [1.0, -1.0, -1.0, -1.0]
        turn = quaternion_to_rotvec(quaternion_multiply(target.quaternion, conjugate))
        return np.concatenate([np.asarray(target.translation) - reached.translation, turn])

    # -- planning -----------------------------------------------------------------------------
    def plan_ptp(self, target: Pose, speed: float, dt: float) -> np.ndarray:
        """Joint-interpolated motion, synchronised axes, smooth (cosine) velocity profile."""
        start = self.commanded
        goal = self.solve(target, start)
        return _interpolate(start, goal, self._duration(start, goal, speed), dt)

    def plan_linear(self, targets: Sequence[Pose], speed: float, step: float, dt: float) -> np.ndarray:
        """Straight Cartesian segments through ``targets`` at constant tool speed."""
        if speed <= 0 or not math.isfinite(speed):
            raise MotionError(f"linear speed must be positive, got {speed}")
        pieces = []
        q = self.commanded
        here = self.forward(q)
        for target in targets:
            length = float(np.linalg.norm(target.translation - here.translation))
            turn = qangle(here.quaternion, target.quaternion)
            count = max(1, math.ceil(max(length / step, turn / 0.05)))
            seconds = max(length / speed, turn / 1.0, dt)
            for i in range(1, count + 1):
                t = i / count
                waypoint = pose_of(
                    here.translation + t * (target.translation - here.translation),
                    qslerp(here.quaternion, target.quaternion, t),
                )
                next_q = self.solve(waypoint, q)
                if np.max(np.abs(next_q - q)) > MAX_WAYPOINT_JUMP:
                    raise MotionError(f"linear motion to {_describe(target)} passes a singularity or flips the arm")
                pieces.append(_interpolate(q, next_q, seconds / count, dt, smooth=False))
                q = next_q
            here = target
        return np.concatenate(pieces) if pieces else np.empty((0, len(self.indices)))

    def _duration(self, start: np.ndarray, goal: np.ndarray, speed: float) -> float:
        if not 0 < speed <= 1.0:
            raise MotionError(f"joint speed is a fraction of the maximum in (0, 1], got {speed}")
        # the cosine profile peaks at pi/2 times the mean velocity
        return max(0.1, float(np.max(np.abs(goal - start))) * math.pi / 2 / (speed * self.max_speed))

    # -- execution ----------------------------------------------------------------------------
    def execute(self, trajectory: np.ndarray, step: Callable[[], None]) -> int:
        """Drive the motors along the trajectory, one physics step per row; returns the steps."""
        world = self.b.world
        for row in trajectory:
            world.drive_joints(self.b.body, self.indices, row, self.forces)
            try:
                step()
            except BaseException:  # an interrupted motion (Backend.set_interrupt): the motors hold this row
                self.commanded = row.copy()
                raise
        if len(trajectory):
            self.commanded = trajectory[-1].copy()
        return len(trajectory)


def _interpolate(start: np.ndarray, goal: np.ndarray, seconds: float, dt: float, smooth: bool = True) -> np.ndarray:
    count = max(1, math.ceil(seconds / dt))
    t = np.arange(1, count + 1) / count
    s = (1 - np.cos(np.pi * t)) / 2 if smooth else t
    return start + s[:, None] * (goal - start)


def _describe(frame: Pose) -> str:
    x, y, z = (round(float(v), 4) for v in frame.position)
    return f"[{x}, {y}, {z}]"
