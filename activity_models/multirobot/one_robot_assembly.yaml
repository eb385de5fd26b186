# Written by actgen.multirobot.shipped (python activity_models/multirobot/make_tasks.py); the test
# suite checks this file is what the writer produces. Poses: each robot's base frame, metres,
# quaternions (w, x, y, z). docs/multirobot.md explains the structure.
activity: one_robot_assembly
layer: task
doc: The same six parts by the UR5e alone (the baseline of the two-robot task's makespan).
parameters:
- name: bar_grip_approach
  type: Pose
  unit: m
  default:
    position:
    - 0.74
    - -0.43
    - 0.08
    quaternion:
    - 0.0
    - 1.0
    - 0.0
    - 0.0
- name: bar_grip_grip
  type: Pose
  unit: m
  default:
    position:
    - 0.74
    - -0.43
    - 0.03
    quaternion:
    - 0.0
    - 1.0
    - 0.0
    - 0.0
- name: bar_grip_depart
  type: Pose
  unit: m
  default:
    position:
    - 0.74
    - -0.43
    - 0.08
    quaternion:
    - 0.0
    - 1.0
    - 0.0
    - 0.0
- name: bar_place_approach
  type: Pose
  unit: m
  default:
    position:
    - 0.44
    - 0.31
    - 0.11
    quaternion:
    - 0.0
    - 1.0
    - 0.0
    - 0.0
- name: bar_place_place
  type: Pose
  unit: m
  default:
    position:
    - 0.5
    - 0.31
    - 0.06
    quaternion:
    - 0.0
    - 1.0
    - 0.0
    - 0.0
- name: bar_place_depart
  type: Pose
  unit: m
  default:
    position:
    - 0.4
    - 0.31
    - 0.16
    quaternion:
    - 0.0
    - 1.0
    - 0.0
    - 0.0
- name: block_1_grip_approach
  type: Pose
  unit: m
  default:
    position:
    - 0.24
    - -0.13
    - 0.08
    quaternion:
    - 0.0
    - 1.0
    - 0.0
    - 0.0
- name: block_1_grip_grip
  type: Pose
  unit: m
  default:
    position:
    - 0.24
    - -0.13
    - 0.03
    quaternion:
    - 0.0
    - 1.0
    - 0.0
    - 0.0
- name: block_1_grip_depart
  type: Pose
  unit: m
  default:
    position:
    - 0.24
    - -0.13
    - 0.08
    quaternion:
    - 0.0
    - 1.0
    - 0.0
    - 0.0
- name: block_1_place_approach
  type: Pose
  unit: m
  default:
    position:
    - 0.29
    - 0.2
    - 0.11
    quaternion:
    - 0.0
    - 1.0
    - 0.0
    - 0.0
- name: block_1_place_place
  type: Pose
  unit: m
  default:
    position:
    - 0.35
    - 0.2
    - 0.06
    quaternion:
    - 0.0
    - 1.0
    - 0.0
    - 0.0
- name: block_1_place_depart
  type: Pose
  unit: m
  default:
    position:
    - 0.25
    - 0.2
    - 0.16
    quaternion:
    - 0.0
    - 1.0
    - 0.0
    - 0.0
- name: block_5_grip_approach
  type: Pose
  unit: m
  default:
    position:
    - 0.67
    - -0.35
    - 0.08
    quaternion:
    - 0.0
    - 1.0
    - 0.0
    - 0.0
- name: block_5_grip_grip
  type: Pose
  unit: m
  default:
    position:
    - 0.67
    - -0.35
    - 0.03
    quaternion:
    - 0.0
    - 1.0
    - 0.0
    - 0.0
- name: block_5_grip_depart
  type: Pose
  unit: m
  default:
    position:
    - 0.67
    - -0.35
    - 0.08
    quaternion:
    - 0.0
    - 1.0
    - 0.0
    - 0.0
- name: block_5_place_approach
  type: Pose
  unit: m
  default:
    position:
    - 0.44
    - 0.31
    - 0.14
    quaternion:
    - 0.0
    - 1.0
    - 0.0
    - 0.0
- name: block_5_place_place
  type: Pose
  unit: m
  default:
    position:
    - 0.5
    - 0.31
    - 0.09
    quaternion:
    - 0.0
    - 1.0
    - 0.0
    - 0.0
- name: block_5_place_depart
  type: Pose
  unit: m
  default:
    position:
    - 0.4
    - 0.31
    - 0.19
    quaternion:
    - 0.0
    - 1.0
    - 0.0
    - 0.0
- name: block_2_grip_approach
  type: Pose
  unit: m
  default:
    position:
    - 0.34
    - -0.13
    - 0.08
    quaternion:
    - 0.0
    - 1.0
    - 0.0
    - 0.0
- name: block_2_grip_grip
  type: Pose
  unit: m
  default:
    position:
    - 0.34
    - -0.13
    - 0.03
    quaternion:
    - 0.0
    - 1.0
    - 0.0
    - 0.0
- name: block_2_grip_depart
  type: Pose
  unit: m
  default:
    position:
    - 0.34
    - -0.13
    - 0.08
    quaternion:
    - 0.0
    - 1.0
    - 0.0
    - 0.0
- name: block_2_place_approach
  type: Pose
  unit: m
  default:
    position:
    - 0.29
    - 0.31
    - 0.11
    quaternion:
    - 0.0
    - 1.0
    - 0.0
    - 0.0
- name: block_2_place_place
  type: Pose
  unit: m
  default:
    position:
    - 0.35
    - 0.31
    - 0.06
    quaternion:
    - 0.0
    - 1.0
    - 0.0
    - 0.0
- name: block_2_place_depart
  type: Pose
  unit: m
  default:
    position:
    - 0.25
    - 0.31
    - 0.16
    quaternion:
    - 0.0
    - 1.0
    - 0.0
    - 0.0
- name: block_3_grip_approach
  type: Pose
  unit: m
  default:
    position:
    - 0.72
    - -0.25
    - 0.08
    quaternion:
    - 0.0
    - 1.0
    - 0.0
    - 0.0
- name: block_3_grip_grip
  type: Pose
  unit: m
  default:
    position:
    - 0.72
    - -0.25
    - 0.03
    quaternion:
    - 0.0
    - 1.0
    - 0.0
    - 0.0
- name: block_3_grip_depart
  type: Pose
  unit: m
  default:
    position:
    - 0.72
    - -0.25
    - 0.08
    quaternion:
    - 0.0
    - 1.0
    - 0.0
    - 0.0
- name: block_3_place_approach
  type: Pose
  unit: m
  default:
    position:
    - 0.59
    - 0.2
    - 0.11
    quaternion:
    - 0.0
    - 1.0
    - 0.0
    - 0.0
- name: block_3_place_place
  type: Pose
  unit: m
  default:
    position:
    - 0.65
    - 0.2
    - 0.06
    quaternion:
    - 0.0
    - 1.0
    - 0.0
    - 0.0
- name: block_3_place_depart
  type: Pose
  unit: m
  default:
    position:
    - 0.55
    - 0.2
    - 0.16
    quaternion:
    - 0.0
    - 1.0
    - 0.0
    - 0.0
- name: block_4_grip_approach
  type: Pose
  unit: m
  default:
    position:
    - 0.62
    - -0.25
    - 0.08
    quaternion:
    - 0.0
    - 1.0
    - 0.0
    - 0.0
- name: block_4_grip_grip
  type: Pose
  unit: m
  default:
    position:
    - 0.62
    - -0.25
    - 0.03
    quaternion:
    - 0.0
    - 1.0
    - 0.0
    - 0.0
- name: block_4_grip_depart
  type: Pose
  unit: m
  default:
    position:
    - 0.62
    - -0.25
    - 0.08
    quaternion:
    - 0.0
    - 1.0
    - 0.0
    - 0.0
- name: block_4_place_approach
  type: Pose
  unit: m
  default:
    position:
    - 0.59
    - 0.31
    - 0.11
    quaternion:
    - 0.0
    - 1.0
    - 0.0
    - 0.0
- name: block_4_place_place
  type: Pose
  unit: m
  default:
    position:
    - 0.65
    - 0.31
    - 0.06
    quaternion:
    - 0.0
    - 1.0
    - 0.0
    - 0.0
- name: block_4_place_depart
  type: Pose
  unit: m
  default:
    position:
    - 0.55
    - 0.31
    - 0.16
    quaternion:
    - 0.0
    - 1.0
    - 0.0
    - 0.0
lanes:
- task_controller
- ur5e
nodes:
- id: start
  kind: initial
  lane: task_controller
- id: pick_bar
  kind: call
  lane: ur5e
  behavior: pick
  args:
    approach: $bar_grip_approach
    grip: $bar_grip_grip
    depart: $bar_grip_depart
- id: place_bar
  kind: call
  lane: ur5e
  behavior: place
  args:
    approach: $bar_place_approach
    place: $bar_place_place
    depart: $bar_place_depart
- id: pick_block_1
  kind: call
  lane: ur5e
  behavior: pick
  args:
    approach: $block_1_grip_approach
    grip: $block_1_grip_grip
    depart: $block_1_grip_depart
- id: place_block_1
  kind: call
  lane: ur5e
  behavior: place
  args:
    approach: $block_1_place_approach
    place: $block_1_place_place
    depart: $block_1_place_depart
- id: pick_block_5
  kind: call
  lane: ur5e
  behavior: pick
  args:
    approach: $block_5_grip_approach
    grip: $block_5_grip_grip
    depart: $block_5_grip_depart
- id: place_block_5
  kind: call
  lane: ur5e
  behavior: place
  args:
    approach: $block_5_place_approach
    place: $block_5_place_place
    depart: $block_5_place_depart
- id: pick_block_2
  kind: call
  lane: ur5e
  behavior: pick
  args:
    approach: $block_2_grip_approach
    grip: $block_2_grip_grip
    depart: $block_2_grip_depart
- id: place_block_2
  kind: call
  lane: ur5e
  behavior: place
  args:
    approach: $block_2_place_approach
    place: $block_2_place_place
    depart: $block_2_place_depart
- id: pick_block_3
  kind: call
  lane: ur5e
  behavior: pick
  args:
    approach: $block_3_grip_approach
    grip: $block_3_grip_grip
    depart: $block_3_grip_depart
- id: place_block_3
  kind: call
  lane: ur5e
  behavior: place
  args:
    approach: $block_3_place_approach
    place: $block_3_place_place
    depart: $block_3_place_depart
- id: pick_block_4
  kind: call
  lane: ur5e
  behavior: pick
  args:
    approach: $block_4_grip_approach
    grip: $block_4_grip_grip
    depart: $block_4_grip_depart
- id: place_block_4
  kind: call
  lane: ur5e
  behavior: place
  args:
    approach: $block_4_place_approach
    place: $block_4_place_place
    depart: $block_4_place_depart
- id: done
  kind: final
  lane: task_controller
flow:
- - start
  - pick_bar
  - place_bar
  - pick_block_1
  - place_block_1
  - pick_block_5
  - place_block_5
  - pick_block_2
  - place_block_2
  - pick_block_3
  - place_block_3
  - pick_block_4
  - place_block_4
  - done
