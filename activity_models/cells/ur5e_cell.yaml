# The same work cell with a 6-axis arm: a Universal Robots UR5e (URDF and meshes from the
# airo-models package, MIT) with the suction cup on its tool flange, programmed in URScript.
# Table, parts, camera and frames are those of iiwa_cell.yaml, so the assembly recipe runs here too.
cell: ur5e_suction_cell
doc: Universal Robots UR5e with a suction gripper, three 60x40x30 mm blocks and a base plate, fixed depth camera.
deployment:
  task_controller: {controller: python}
  vision: {controller: python}
  robot: {controller: urscript, host: 127.0.0.1, port: 54601}
robot:
  urdf: package://airo_models/arms/ur5e/ur5e.urdf
  base: {position: [0.0, 0.0, 0.0]}
  flange_link: tool0                    # z out of the flange
  home_joints: [1.0, -1.9, 1.9, -1.57, -1.57, 0.0]
  max_joint_speed: 1.5                  # rad/s at speed 1.0 (the UR5e allows 3.14)
tool:
  kind: suction
  tcp: {position: [0.0, 0.0, 0.045]}
  mass: 0.3                             # kg as mounted: the robot's load data (payload = this + the part)
  cup_radius: 0.012
  length: 0.045
  grip_distance: 0.004
limits:                                 # what the robot side accepts in a command (docs/codegen.md)
  ptp_speed: 1.0
  tcp_speed: 0.5                        # m/s; the UR5e's own limit is higher, a collaborative cell's is not
  dwell_s: 60
  timeout_s: 60
  workspace_min: [-0.9, -0.9, -0.02]    # the UR5e reaches 850 mm from its base
  workspace_max: [0.9, 0.9, 1.0]
io:
  outputs: {vacuum: 1}
  inputs: {vacuum_ok: 1}
table:
  size: [0.8, 1.2, 0.05]
  top: [0.6, 0.0, 0.0]
camera:
  width: 640
  height: 480
  fov_deg: 35
  near: 0.3
  far: 2.0
  pose: {position: [0.55, 0.05, 1.2], quaternion: [0.0, 1.0, 0.0, 0.0]}
frames:
  robot_base: {position: [0.0, 0.0, 0.0]}
  camera: {position: [0.55, 0.05, 1.2], quaternion: [0.0, 1.0, 0.0, 0.0]}
  tracker: {position: [1.2, 0.0, 0.8], quaternion: [0.0, 0.0, 0.0, 1.0]}
sim:
  seed: 0
  time_step: 0.004166666666666667
  start_jitter_m: 0.02
  start_jitter_deg: 25
# How far a placed part may end from its target (actgen run fails beyond it; a recipe may set
# its own per part under "tolerances").
tolerance: {position_mm: 2.0, orientation_deg: 2.0}
# Part frames follow the localisation convention (docs/cell.md): x along the longest horizontal
# extent, z up out of the top face; the plate's 180 mm side runs along world y, so it is turned.
parts:
  - {id: block_1, size: [0.06, 0.04, 0.03], mass: 0.2, start: {position: [0.62, -0.03, 0.015]}, target: {position: [0.6, 0.25, 0.045]}}
  - {id: block_2, size: [0.06, 0.04, 0.03], mass: 0.2, start: {position: [0.62, -0.14, 0.015]}, target: {position: [0.6, 0.30, 0.045]}}
  - {id: block_3, size: [0.06, 0.04, 0.03], mass: 0.2, start: {position: [0.62, -0.25, 0.015]}, target: {position: [0.6, 0.35, 0.045]}}
  - {id: base_plate, size: [0.18, 0.10, 0.03], mass: 1.0, fixed: true, start: {position: [0.6, 0.30, 0.015], quaternion: [0.7071067811865476, 0.0, 0.0, 0.7071067811865476]}, color: [0.3, 0.4, 0.7, 1.0]}
