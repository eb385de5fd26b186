# The KRL cell: a KUKA KR 6 R900 sixx (KR AGILUS, the seed paper's KRL robot; URDF written by actgen
# from its published kinematics) with the same suction cup, table, blocks, base plate and camera as
# iiwa_cell.yaml. Poses: metres, quaternions (w, x, y, z), world frame.
# The robot base is the world origin, so robot-base poses (what primitives take) equal world poses.
cell: kr6_suction_cell
doc: KUKA KR 6 R900 sixx with a suction gripper, three 60x40x30 mm blocks and a base plate, fixed depth camera.
deployment:
  task_controller: {controller: python}
  vision: {controller: python}
  robot: {controller: krl, host: 127.0.0.1, port: 54602}
robot:
  urdf: package://actgen/robots/kr6_r900.urdf
  base: {position: [0.0, 0.0, 0.0]}
  flange_link: tool0                    # z out of the flange
  home_joints: [0.0, -1.57, 1.57, 0.0, 1.57, 0.0]   # A2 -90, A3 +90, A5 +90 degrees: tool down
  max_joint_speed: 1.5                  # rad/s at speed 1.0 (the KR 6 R900's slowest axis, A2, allows 5.2)
tool:
  kind: suction
  # The TCP is turned 180 degrees about the flange axis, so the usual "tool down" orientation
  # [0, 1, 0, 0] has the last joint mid-range (its stops are at +-175 degrees).
  tcp: {position: [0.0, 0.0, 0.09], quaternion: [0.0, 0.0, 0.0, 1.0]}
  mass: 0.3                             # kg as mounted: the robot's load data (payload = this + the part)
  cup_radius: 0.012
  length: 0.045
  grip_distance: 0.004                  # vacuum grips only if the cup is this close to a part
io:
  outputs: {vacuum: 1}
  inputs: {vacuum_ok: 1}
table:
  size: [0.8, 1.2, 0.05]
  top: [0.6, 0.0, 0.0]                  # top face centre; the robot stands on its own pedestal
camera:
  width: 640
  height: 480
  fov_deg: 35
  near: 0.3
  far: 2.0
  pose: {position: [0.55, 0.05, 1.2], quaternion: [0.0, 1.0, 0.0, 0.0]}   # optical z looks down
frames:
  robot_base: {position: [0.0, 0.0, 0.0]}
  camera: {position: [0.55, 0.05, 1.2], quaternion: [0.0, 1.0, 0.0, 0.0]}
  tracker: {position: [1.2, 0.0, 0.8], quaternion: [0.0, 0.0, 0.0, 1.0]}
sim:
  seed: 0
  time_step: 0.004166666666666667       # 1/240 s
  start_jitter_m: 0.02                  # each block start shifted up to +-20 mm in x and y
  start_jitter_deg: 25                  # and turned up to +-25 degrees about z
parts:
  - {id: block_1, size: [0.06, 0.04, 0.03], mass: 0.2, start: {position: [0.62, -0.03, 0.015]}, target: {position: [0.6, 0.25, 0.045]}}
  - {id: block_2, size: [0.06, 0.04, 0.03], mass: 0.2, start: {position: [0.62, -0.14, 0.015]}, target: {position: [0.6, 0.30, 0.045]}}
  - {id: block_3, size: [0.06, 0.04, 0.03], mass: 0.2, start: {position: [0.62, -0.25, 0.015]}, target: {position: [0.6, 0.35, 0.045]}}
  - {id: base_plate, size: [0.10, 0.18, 0.03], mass: 1.0, fixed: true, start: {position: [0.6, 0.30, 0.015]}, color: [0.3, 0.4, 0.7, 1.0]}
# What the robot side accepts in a command (docs/codegen.md, "Value ranges"): larger speeds,
# longer waits and TCP positions outside this box (robot base frame, m) get BAD_VALUE, no motion.
limits:
  ptp_speed: 1.0                        # move_ptp speed fraction (at least 0.01)
  tcp_speed: 0.5                        # m/s, move_lin and follow_path (at least 0.001)
  dwell_s: 60
  timeout_s: 60                         # wait_input
  workspace_min: [-0.9, -0.9, -0.02]    # the KR 6 R900 reaches 901 mm from A1; the cup may press 20 mm down
  workspace_max: [0.9, 0.9, 1.3]
