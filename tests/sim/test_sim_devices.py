"""The simulator's device operations, one scenario process per test."""

from __future__ import annotations

import pytest

pytestmark = pytest.mark.sim

SETUP = """
from actgen.cell import load_cell
from actgen.model.elements import Node, NodeKind
from actgen.semantics.devices import DeviceError, OpRequest
from actgen.sim.devices import SimDevices
from actgen.sim.scene import build_scene
cell = load_cell(CELL)
scene = build_scene(cell, seed=SEED)
dev = SimDevices(scene)
NODE = Node(id="n", kind=NodeKind.ACTION)
def op(name, nominal=0.2, **args):
    return dev.run(OpRequest(name, args, "robot", "test/" + name, NODE, nominal, dev.clock))
DOWN = [0.0, 1.0, 0.0, 0.0]
def pose(x, y, z):
    return {"position": [x, y, z], "quaternion": DOWN}
"""


def test_joint_move_reaches_target_by_forward_kinematics(isolated):
    result = isolated(
        SETUP.replace("SEED", "0")
        + """
target = pose(0.5, -0.1, 0.2)
op("move_ptp", target=target, speed=0.6)
tcp = scene.arm.tcp()
commanded = scene.arm.forward(scene.arm.commanded)
emit({"error_mm": float(np.linalg.norm(tcp.translation - np.array(target["position"]))) * 1000,
      "fk_mm": float(np.linalg.norm(commanded.translation - np.array(target["position"]))) * 1000,
      "clock": dev.clock,
      "within_limits": bool(np.all(scene.arm.commanded <= scene.arm.upper)
                            and np.all(scene.arm.commanded >= scene.arm.lower))})
"""
    )
    assert result["fk_mm"] <= 0.01  # the IK solution itself, checked by forward kinematics
    assert result["error_mm"] < 0.1  # the physical arm after settling
    assert result["within_limits"]
    assert result["clock"] > 0.5  # a real motion took simulated time


def test_unreachable_target_is_refused_before_any_motion(isolated):
    result = isolated(
        SETUP.replace("SEED", "0")
        + """
before = scene.arm.joints().tolist()
clock = dev.clock
try:
    op("move_ptp", target=pose(1.6, 0.0, 0.2))
    refused = None
except DeviceError as exc:
    refused = str(exc)
try:
    op("move_lin", target=pose(0.4, 0.0, -0.5))
    lin = None
except DeviceError as exc:
    lin = str(exc)
emit({"refused": refused, "lin": lin, "moved": float(np.max(np.abs(scene.arm.joints() - before))),
      "steps": dev.clock - clock})
"""
    )
    assert result["refused"] and "unreachable" in result["refused"] and "before any motion" in result["refused"]
    assert result["lin"] and "before any motion" in result["lin"]
    assert result["steps"] == 0.0
    assert result["moved"] == 0.0


def test_vacuum_grips_only_on_contact_and_the_switch_tells_the_truth(isolated):
    result = isolated(
        SETUP.replace("SEED", "4")
        + """
block = scene.part_pose("block_2")
top = block.translation + np.array([0.0, 0.0, 0.015])
op("move_ptp", target=pose(top[0], top[1], top[2] + 0.02), speed=0.6)
op("vacuum_on")
in_air = op("wait_input", input="vacuum_ok", value=True, timeout=0.3).outputs["ok"]
op("vacuum_off")
op("move_lin", target=pose(top[0], top[1], top[2]), speed=0.05)
op("vacuum_on")
sealed = op("wait_input", input="vacuum_ok", value=True, timeout=0.3).outputs["ok"]
op("move_lin", target=pose(top[0], top[1], top[2] + 0.1), speed=0.1)
lifted = float(scene.part_pose("block_2").translation[2] - block.translation[2])
others = float(scene.part_pose("block_1").translation[2] - scene.starts["block_1"].translation[2])
op("vacuum_off")
released = op("wait_input", input="vacuum_ok", value=False, timeout=0.3).outputs["ok"]
op("dwell", seconds=1.0)
try:
    op("wait_input", input="no_such_input")
    unknown = None
except DeviceError as exc:
    unknown = str(exc)
emit({"in_air": in_air, "sealed": sealed, "lifted": lifted, "others": others, "released": released,
      "fell_to": float(scene.part_pose("block_2").translation[2]), "unknown": unknown})
"""
    )
    assert result["in_air"] is False  # 20 mm above the part: no seal, the switch says so
    assert result["sealed"] is True
    assert result["lifted"] == pytest.approx(0.1, abs=0.002)
    assert abs(result["others"]) < 1e-3  # the neighbours stay where they are
    assert result["released"] is True
    assert result["fell_to"] == pytest.approx(0.015, abs=0.001)  # back on the table after release
    assert "vacuum_ok" in result["unknown"]


def test_camera_cloud_and_pose_estimate_match_the_scene(isolated):
    result = isolated(
        SETUP.replace("SEED", "2")
        + """
from actgen.sim.report import pose_error
cloud = op("capture_point_cloud", 0.6).outputs["cloud"]
table = cloud.points[cloud.labels == -1]
table = table[(np.abs(table[:, 2]) < 0.01) & (table[:, 0] > 0.3)]  # away from the robot base
errors = {}
for part in ("block_1", "block_2", "block_3"):
    out = op("estimate_pose", 0.9, cloud=cloud, features={"part": f"block/{part}|assembly"}).outputs
    assert out["found"]
    from actgen.geometry import Pose
    errors[part] = pose_error(Pose.coerce(out["pose"]), scene.part_pose(part))
missing = op("estimate_pose", 0.9, cloud=cloud, features={"part": "base_plate"}).outputs
emit({"table_z_mm": float(np.max(np.abs(table[:, 2]))) * 1000, "errors": errors, "plate_found": missing["found"],
      "points": len(cloud)})
"""
    )
    assert result["points"] > 100_000
    assert result["table_z_mm"] < 0.5  # back-projected table points lie on the table plane
    for position_mm, angle_deg in result["errors"].values():
        assert position_mm < 0.5
        assert angle_deg < 1.5
    assert result["plate_found"] is True  # any part with a mask can be localised


def test_estimate_reports_not_found_for_a_part_outside_the_cloud(isolated):
    result = isolated("""
from actgen.cell import load_cell
from actgen.model.elements import Node, NodeKind
from actgen.semantics.devices import DeviceError, OpRequest
from actgen.sim.devices import SimDevices
from actgen.sim.scene import build_scene
scene = build_scene(load_cell(CELL), omit=frozenset({"block_3"}))
dev = SimDevices(scene)
node = Node(id="n", kind=NodeKind.ACTION)
cloud = dev.run(OpRequest("capture_point_cloud", {}, "vision", "p", node, 0.6, 0.0)).outputs["cloud"]
out = dev.run(OpRequest("estimate_pose", {"cloud": cloud, "features": {"part": "block/block_3|assembly"}},
                        "vision", "p", node, 0.9, 0.0))
try:
    dev.run(OpRequest("estimate_pose", {"cloud": cloud, "features": {"part": "gear/gear_9|assembly"}},
                      "vision", "p", node, 0.9, 0.0))
    bad = None
except DeviceError as exc:
    bad = str(exc)
emit({"found": out.outputs["found"], "pose": out.outputs["pose"], "duration": out.duration, "bad": bad})
""")
    assert result["found"] is False and result["pose"] is None
    assert result["duration"] == pytest.approx(0.9)
    assert "gear/gear_9|assembly" in result["bad"] and "block_1" in result["bad"]


def test_robot_contact_with_the_table_is_detected(isolated):
    result = isolated(
        SETUP.replace("SEED", "0")
        + """
op("move_ptp", target=pose(0.6, -0.05, 0.05), speed=0.6)
clean = len(dev.table_contacts)
op("move_lin", target=pose(0.6, -0.05, -0.004), speed=0.05)  # press the cup 4 mm into the bare table
emit({"clean": clean, "touched": len(dev.table_contacts)})
"""
    )
    assert result["clean"] == 0
    assert result["touched"] > 0


def test_a_descent_near_the_wrist_singularity_is_solved_to_tolerance(isolated):
    """A tool-down descent low and close to the KR 6 has axis 5 a degree from 0, where pybullet's
    damped IK stalls a few hundredths of a millimetre off: the demo's first pick at seed 1 (these
    poses) was refused with "closest IK solution 0.02 mm off". The cell finishes such a solve."""
    result = isolated(
        """
import math
from actgen.cell import load_cell
from actgen.model.elements import Node, NodeKind
from actgen.semantics.devices import OpRequest
from actgen.sim.devices import SimDevices
from actgen.sim.scene import build_scene
cell = load_cell(MODELS + "/cells/kr6_cell.yaml")
scene = build_scene(cell, seed=1)
dev = SimDevices(scene)
NODE = Node(id="n", kind=NodeKind.ACTION)
def op(name, **args):
    return dev.run(OpRequest(name, args, "robot", "test/" + name, NODE, 0.2, dev.clock))
turn = [0.0019063478432762107, 0.9882396609699422, -0.15290058241663976, -0.00038758298034390065]
grip = [0.4005504643917084, -0.23191078108549118, 0.039973585397005074]
op("move_ptp", target={"position": [grip[0], grip[1], grip[2] + 0.08], "quaternion": turn}, speed=0.5)
op("move_lin", target={"position": grip, "quaternion": turn}, speed=0.05)
q = scene.arm.commanded
emit({"fk_mm": float(np.linalg.norm(scene.arm.forward(q).translation - np.array(grip))) * 1000,
      "a5_deg": abs(math.degrees(q[4]))})
"""
    )
    assert result["fk_mm"] <= 0.01
    assert result["a5_deg"] < 3.0  # the descent does end next to the singularity, as meant
