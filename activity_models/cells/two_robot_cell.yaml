# Two robots of two vendors on one table: a Universal Robots UR5e (URScript) on the west end and a
# KUKA KR 6 R900 sixx (KRL) on the east end, facing each other. They share the assembly fixture
# (a base plate with six slots in three columns) and hand the bar over above the middle of the
# table; one zone covers where their arms can meet. Both have the
# suction cup of the one-robot cells. Poses: metres, quaternions (w, x, y, z), world (cell) frame;
# each robot's primitives take poses in its own base frame.
cell: two_robot_cell
doc: UR5e and KR 6 R900 sharing an assembly fixture and a handover zone; six parts, one depth camera.
robots:
  - name: ur5e
    lane: ur5e                          # the task lane bound to this robot
    controller: urscript
    port: 54611
    zone_margin_m: 0.005                # added to every link capsule's radius (tracking error, cables)
    robot:
      urdf: package://airo_models/arms/ur5e/ur5e.urdf
      base: {position: [-0.5, 0.0, 0.0]}
      flange_link: tool0
      home_joints: [-0.66, -2.15, 2.34, -1.76, -1.57, -2.24]   # tool down above the west half of the table
      max_joint_speed: 1.5
    tool: {kind: suction, tcp: {position: [0.0, 0.0, 0.045]}, mass: 0.3, cup_radius: 0.012, length: 0.045, grip_distance: 0.004}
    io: {outputs: {vacuum: 1}, inputs: {vacuum_ok: 1}}
    limits: {ptp_speed: 1.0, tcp_speed: 0.5, dwell_s: 60, timeout_s: 60, workspace_min: [-0.9, -0.9, -0.02], workspace_max: [0.9, 0.9, 1.0]}
  - name: kr6
    lane: kr6
    controller: krl
    port: 54612
    zone_margin_m: 0.005
    robot:
      urdf: package://actgen/robots/kr6_r900.urdf
      base: {position: [0.7, 0.0, 0.0], quaternion: [0.0, 0.0, 0.0, 1.0]}   # turned 180 degrees: faces west
      flange_link: tool0
      home_joints: [0.0, -1.57, 1.57, 0.0, 1.57, 0.0]
      max_joint_speed: 1.5
    tool: {kind: suction, tcp: {position: [0.0, 0.0, 0.09], quaternion: [0.0, 0.0, 0.0, 1.0]}, mass: 0.3, cup_radius: 0.012, length: 0.045, grip_distance: 0.004}
    io: {outputs: {vacuum: 1}, inputs: {vacuum_ok: 1}}
    limits: {ptp_speed: 1.0, tcp_speed: 0.5, dwell_s: 60, timeout_s: 60, workspace_min: [-0.9, -0.9, -0.02], workspace_max: [0.9, 0.9, 1.3]}
zones:
  # Drawn where the arms can meet (docs/multirobot.md, "Zone occupation"): a step occupies a zone
  # when any link's capsule, along its whole joint path, enters the box; verify's zone_gap check
  # proves that every place where the two robots' links can come together lies in a zone both enter.
  - name: handover
    doc: between the two halves of the handover, where the KR 6 holds the bar out and the UR5e takes it; both are inside at once only as the handover pair
    min: [-0.04, -0.08, 0.22]
    max: [0.02, -0.01, 0.35]
    together: [[give_part, take_part]]
  - name: middle_column
    doc: above the middle column of slots, where the UR5e puts the bar down and the KR 6 brings block 5 on top of it
    min: [-0.04, 0.28, 0.17]
    max: [-0.01, 0.34, 0.25]
table:
  size: [0.8, 1.0, 0.05]
  top: [0.0, 0.0, 0.0]
camera:
  width: 640
  height: 480
  fov_deg: 45
  near: 0.3
  far: 2.0
  pose: {position: [0.0, 0.0, 1.3], quaternion: [0.0, 1.0, 0.0, 0.0]}
frames:
  camera: {position: [0.0, 0.0, 1.3], quaternion: [0.0, 1.0, 0.0, 0.0]}
sim:
  seed: 0
  time_step: 0.004166666666666667
  start_jitter_m: 0.0                   # the parts lie where the task's poses expect them (no camera in the loop)
  start_jitter_deg: 0.0
parts:
  - {id: base_plate, size: [0.44, 0.2, 0.03], mass: 1.0, fixed: true, start: {position: [0.0, 0.25, 0.015]}, color: [0.3, 0.4, 0.7, 1.0]}
  - {id: block_1, size: [0.06, 0.04, 0.03], mass: 0.2, start: {position: [-0.26, -0.13, 0.015]}, target: {position: [-0.15, 0.2, 0.045]}}
  - {id: block_2, size: [0.06, 0.04, 0.03], mass: 0.2, start: {position: [-0.16, -0.13, 0.015]}, target: {position: [-0.15, 0.31, 0.045]}}
  - {id: block_3, size: [0.06, 0.04, 0.03], mass: 0.2, start: {position: [0.22, -0.25, 0.015]}, target: {position: [0.15, 0.2, 0.045]}}
  - {id: block_4, size: [0.06, 0.04, 0.03], mass: 0.2, start: {position: [0.12, -0.25, 0.015]}, target: {position: [0.15, 0.31, 0.045]}}
  - {id: block_5, size: [0.06, 0.04, 0.03], mass: 0.2, start: {position: [0.17, -0.35, 0.015]}, target: {position: [0.0, 0.31, 0.075]}}   # on the bar
  - {id: bar, size: [0.16, 0.03, 0.03], mass: 0.3, start: {position: [0.24, -0.43, 0.015]}, target: {position: [0.0, 0.31, 0.045]}, color: [0.2, 0.6, 0.3, 1.0]}
