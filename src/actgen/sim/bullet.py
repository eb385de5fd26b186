"""The one module that touches pybullet: a small world interface the rest of ``actgen.sim`` uses.

pybullet is in maintenance mode, so everything above this file speaks numpy arrays and
``(w, x, y, z)`` quaternions; another simulator could replace this module alone. pybullet prints
from C code, which Python's ``redirect_stdout`` cannot catch, so every call that may print runs
with file descriptors 1 and 2 pointed at /dev/null. DIRECT mode only (GUI ends a headless process).
"""

from __future__ import annotations

import contextlib
import os
import sys
from collections.abc import Iterator, Sequence
from dataclasses import dataclass

import numpy as np


@contextlib.contextmanager
def silenced() -> Iterator[None]:
    """Point fds 1 and 2 at /dev/null for the block (C-level output included)."""
    sys.stdout.flush()
    sys.stderr.flush()
    saved = [os.dup(1), os.dup(2)]
    null = os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(null, 1)
        os.dup2(null, 2)
        yield
    finally:
        with contextlib.suppress(Exception):
            import ctypes

            ctypes.CDLL(None).fflush(None)
        os.dup2(saved[0], 1)
        os.dup2(saved[1], 2)
        for fd in (*saved, null):
            os.close(fd)


with silenced():
    import pybullet as _pb
    import pybullet_data as _pb_data

DATA_PATH = _pb_data.getDataPath()


def _xyzw(quaternion: Sequence[float]) -> list[float]:
    w, x, y, z = quaternion
    return [x, y, z, w]


def _wxyz(quaternion: Sequence[float]) -> np.ndarray:
    x, y, z, w = quaternion
    return np.array([w, x, y, z])


@dataclass(frozen=True)
class JointInfo:
    index: int
    name: str
    lower: float
    upper: float
    max_velocity: float
    max_force: float


@dataclass(frozen=True)
class CameraImage:
    rgb: np.ndarray  # (H, W, 3) uint8
    depth: np.ndarray  # (H, W) float32, OpenGL depth buffer in [0, 1]
    segmentation: np.ndarray  # (H, W) int32 body unique id per pixel, -1 for background
    view: np.ndarray  # 4x4 view matrix (row-major numpy)
    projection: np.ndarray  # 4x4 projection matrix (row-major numpy)


class World:
    """One DIRECT physics client. ``kinematic=True`` makes a gravity-free client for IK/FK only."""

    def __init__(self, time_step: float = 1.0 / 240.0, gravity: float = -9.81, solver_iterations: int = 50):
        with silenced():
            self._id = _pb.connect(_pb.DIRECT)
        if self._id < 0:
            raise RuntimeError("pybullet: cannot open a DIRECT physics client")
        self.time_step = time_step
        _pb.setAdditionalSearchPath(DATA_PATH, physicsClientId=self._id)
        _pb.setGravity(0, 0, gravity, physicsClientId=self._id)
        _pb.setPhysicsEngineParameter(
            fixedTimeStep=time_step,
            numSolverIterations=solver_iterations,
            deterministicOverlappingPairs=1,
            physicsClientId=self._id,
        )

    def close(self) -> None:
        if self._id >= 0:
            with silenced():
                _pb.disconnect(physicsClientId=self._id)
            self._id = -1

    # -- bodies -----------------------------------------------------------------------------
    def load_urdf(self, path: str, position: Sequence[float], quaternion: Sequence[float], fixed: bool = True) -> int:
        with silenced():
            body = _pb.loadURDF(
                path,
                list(position),
                _xyzw(quaternion),
                useFixedBase=fixed,
                flags=_pb.URDF_USE_IMPLICIT_CYLINDER,
                physicsClientId=self._id,
            )
        if body < 0:
            raise RuntimeError(f"pybullet: cannot load {path}")
        return body

    def add_box(
        self,
        size: Sequence[float],
        mass: float,
        position: Sequence[float],
        quaternion: Sequence[float],
        color: Sequence[float],
        friction: float = 0.8,
    ) -> int:
        half = [s / 2 for s in size]
        shape = _pb.createCollisionShape(_pb.GEOM_BOX, halfExtents=half, physicsClientId=self._id)
        visual = _pb.createVisualShape(_pb.GEOM_BOX, halfExtents=half, rgbaColor=list(color), physicsClientId=self._id)
        return self._body(shape, visual, mass, position, quaternion, friction)

    def _body(
        self,
        shape: int,
        visual: int,
        mass: float,
        position: Sequence[float],
        quaternion: Sequence[float],
        friction: float,
    ) -> int:
        """One rigid body of a collision and a visual shape, placed and with its friction set."""
        body = _pb.createMultiBody(
            baseMass=mass,
            baseCollisionShapeIndex=shape,
            baseVisualShapeIndex=visual,
            basePosition=list(position),
            baseOrientation=_xyzw(quaternion),
            physicsClientId=self._id,
        )
        self.set_friction(body, -1, friction)
        return body

    def add_cylinder(
        self,
        radius: float,
        height: float,
        mass: float,
        position: Sequence[float],
        quaternion: Sequence[float],
        color: Sequence[float],
        friction: float = 0.8,
    ) -> int:
        """An upright cylinder: its axis along the body's z, centred on ``position``."""
        shape = _pb.createCollisionShape(_pb.GEOM_CYLINDER, radius=radius, height=height, physicsClientId=self._id)
        visual = _pb.createVisualShape(
            _pb.GEOM_CYLINDER, radius=radius, length=height, rgbaColor=list(color), physicsClientId=self._id
        )
        return self._body(shape, visual, mass, position, quaternion, friction)

    def remove_body(self, body: int) -> None:
        _pb.removeBody(body, physicsClientId=self._id)

    def set_friction(self, body: int, link: int, friction: float) -> None:
        _pb.changeDynamics(
            body, link, lateralFriction=friction, spinningFriction=0.001, restitution=0.0, physicsClientId=self._id
        )

    def body_pose(self, body: int) -> tuple[np.ndarray, np.ndarray]:
        position, orientation = _pb.getBasePositionAndOrientation(body, physicsClientId=self._id)
        return np.array(position), _wxyz(orientation)

    # -- joints -----------------------------------------------------------------------------
    def revolute_joints(self, body: int) -> list[JointInfo]:
        joints = []
        for index in range(_pb.getNumJoints(body, physicsClientId=self._id)):
            info = _pb.getJointInfo(body, index, physicsClientId=self._id)
            if info[2] == _pb.JOINT_REVOLUTE:
                joints.append(JointInfo(index, info[1].decode(), info[8], info[9], info[11], info[10]))
        return joints

    def link_index(self, body: int, name: str) -> int:
        for index in range(_pb.getNumJoints(body, physicsClientId=self._id)):
            if _pb.getJointInfo(body, index, physicsClientId=self._id)[12].decode() == name:
                return index
        raise KeyError(name)

    def reset_joints(self, body: int, joints: Sequence[int], positions: Sequence[float]) -> None:
        for joint, position in zip(joints, positions):
            _pb.resetJointState(body, joint, float(position), 0.0, physicsClientId=self._id)

    def joint_positions(self, body: int, joints: Sequence[int]) -> np.ndarray:
        states = _pb.getJointStates(body, list(joints), physicsClientId=self._id)
        return np.array([s[0] for s in states])

    def drive_joints(self, body: int, joints: Sequence[int], targets: Sequence[float], forces: Sequence[float]) -> None:
        _pb.setJointMotorControlArray(
            body,
            list(joints),
            _pb.POSITION_CONTROL,
            targetPositions=list(map(float, targets)),
            forces=list(forces),
            physicsClientId=self._id,
        )

    def link_pose(self, body: int, link: int) -> tuple[np.ndarray, np.ndarray]:
        """The link frame (not its centre of mass) in the world."""
        state = _pb.getLinkState(body, link, computeForwardKinematics=True, physicsClientId=self._id)
        return np.array(state[4]), _wxyz(state[5])

    def inverse_kinematics(
        self,
        body: int,
        link: int,
        position: Sequence[float],
        quaternion: Sequence[float],
        lower: Sequence[float],
        upper: Sequence[float],
        rest: Sequence[float],
    ) -> np.ndarray:
        numbers = np.concatenate(
            [np.asarray(v, dtype=float).ravel() for v in (position, quaternion, lower, upper, rest)]
        )
        if not np.all(np.isfinite(numbers)):
            # pybullet's IK loops forever in C on NaN input, where not even Ctrl-C reaches it
            raise ValueError("inverse kinematics refused: a target, limit or start joint is not a finite number")
        ranges = [u - lo for lo, u in zip(lower, upper)]
        solution = _pb.calculateInverseKinematics(
            body,
            link,
            list(position),
            _xyzw(quaternion),
            lowerLimits=list(lower),
            upperLimits=list(upper),
            jointRanges=ranges,
            restPoses=list(map(float, rest)),
            maxNumIterations=100,
            residualThreshold=1e-7,
            physicsClientId=self._id,
        )
        return np.array(solution)

    # -- dynamics ---------------------------------------------------------------------------
    def step(self) -> None:
        _pb.stepSimulation(physicsClientId=self._id)

    def touching(self, body_a: int, body_b: int, link_a: int | None = None) -> bool:
        kwargs = {} if link_a is None else {"linkIndexA": link_a}
        return bool(_pb.getContactPoints(bodyA=body_a, bodyB=body_b, physicsClientId=self._id, **kwargs))

    def contacts_of(self, body: int) -> set[int]:
        """The other bodies touching ``body`` after the last step: one query for all of them (a
        ``touching`` call per pair cost the two-robot world 15 queries a step, more than its physics)."""
        points = _pb.getContactPoints(bodyA=body, physicsClientId=self._id)
        return {b if a == body else a for _, a, b, *_ in points} - {body}

    def distance(self, body_a: int, link_a: int, body_b: int, limit: float) -> float | None:
        """Closest distance between a link and a body, or None when farther than ``limit``."""
        points = _pb.getClosestPoints(body_a, body_b, limit, linkIndexA=link_a, physicsClientId=self._id)
        return min((p[8] for p in points), default=None)

    def fix(self, parent: int, parent_link: int, child: int) -> int:
        """Weld ``child`` to a link where it is now (frames relative to the centres of mass)."""
        com_pos, com_orn = _pb.getLinkState(parent, parent_link, physicsClientId=self._id)[:2]
        child_pos, child_orn = _pb.getBasePositionAndOrientation(child, physicsClientId=self._id)
        inv_pos, inv_orn = _pb.invertTransform(com_pos, com_orn)
        rel_pos, rel_orn = _pb.multiplyTransforms(inv_pos, inv_orn, child_pos, child_orn)
        constraint = _pb.createConstraint(
            parent,
            parent_link,
            child,
            -1,
            _pb.JOINT_FIXED,
            [0, 0, 0],
            rel_pos,
            [0, 0, 0],
            parentFrameOrientation=rel_orn,
            childFrameOrientation=[0, 0, 0, 1],
            physicsClientId=self._id,
        )
        _pb.changeConstraint(constraint, maxForce=200, physicsClientId=self._id)
        return constraint

    def unfix(self, constraint: int) -> None:
        _pb.removeConstraint(constraint, physicsClientId=self._id)

    # -- camera -----------------------------------------------------------------------------
    def camera_image(
        self,
        eye: Sequence[float],
        target: Sequence[float],
        up: Sequence[float],
        width: int,
        height: int,
        fov_deg: float,
        near: float,
        far: float,
    ) -> CameraImage:
        view = _pb.computeViewMatrix(list(eye), list(target), list(up), physicsClientId=self._id)
        projection = _pb.computeProjectionMatrixFOV(fov_deg, width / height, near, far, physicsClientId=self._id)
        with silenced():
            _, _, rgba, depth, seg = _pb.getCameraImage(
                width, height, view, projection, renderer=_pb.ER_TINY_RENDERER, physicsClientId=self._id
            )
        rgb = np.asarray(rgba, dtype=np.uint8).reshape(height, width, 4)[:, :, :3]
        depth_array = np.asarray(depth, dtype=np.float32).reshape(height, width)
        seg_array = np.asarray(seg, dtype=np.int32).reshape(height, width)
        # pybullet matrices are column-major; store them as ordinary row-major numpy matrices.
        view_m = np.asarray(view, dtype=float).reshape(4, 4, order="F")
        proj_m = np.asarray(projection, dtype=float).reshape(4, 4, order="F")
        return CameraImage(rgb, depth_array, seg_array, view_m, proj_m)
