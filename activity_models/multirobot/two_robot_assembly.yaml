# Written by actgen.multirobot.shipped (python activity_models/multirobot/make_tasks.py); the test
# suite checks this file is what the writer produces. Poses: each robot's base frame, metres,
# quaternions (w, x, y, z). docs/multirobot.md explains the structure.
activity: two_robot_assembly
layer: task
doc: 'Six parts onto the base plate by two robots: the KR 6 hands the bar over to the UR5e; request/grant/release interlocks keep the robots out of each other''s
  zones.'
parameters:
- name: bar_grip_approach
  type: Pose
  unit: m
  default:
    position:
    - 0.4
    - 0.43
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
    - 0.4
    - 0.43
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
    - 0.4
    - 0.43
    - 0.08
    quaternion:
    - 0.0
    - 1.0
    - 0.0
    - 0.0
- name: bar_give_approach
  type: Pose
  unit: m
  default:
    position:
    - 0.64
    - 0.05
    - 0.265
    quaternion:
    - 0.0
    - 1.0
    - 0.0
    - 0.0
- name: bar_give_hold
  type: Pose
  unit: m
  default:
    position:
    - 0.64
    - 0.05
    - 0.215
    quaternion:
    - 0.0
    - 1.0
    - 0.0
    - 0.0
- name: bar_give_depart
  type: PoseList
  unit: m
  default:
  - position:
    - 0.64
    - 0.05
    - 0.31
    quaternion:
    - 0.0
    - 1.0
    - 0.0
    - 0.0
  - position:
    - 0.52
    - 0.05
    - 0.31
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
    - 0.48
    - 0.25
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
    - 0.48
    - 0.25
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
    - 0.48
    - 0.25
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
    - 0.49
    - -0.2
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
    - 0.55
    - -0.2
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
    - 0.45
    - -0.2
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
    - 0.58
    - 0.25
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
    - 0.58
    - 0.25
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
    - 0.58
    - 0.25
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
    - 0.49
    - -0.31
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
    - 0.55
    - -0.31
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
    - 0.45
    - -0.31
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
    - 0.53
    - 0.35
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
    - 0.53
    - 0.35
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
    - 0.53
    - 0.35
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
    - 0.64
    - -0.31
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
    - 0.7
    - -0.31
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
    - 0.6
    - -0.31
    - 0.19
    quaternion:
    - 0.0
    - 1.0
    - 0.0
    - 0.0
- name: bar_take_approach
  type: Pose
  unit: m
  default:
    position:
    - 0.44
    - -0.05
    - 0.267
    quaternion:
    - 0.0
    - 1.0
    - 0.0
    - 0.0
- name: bar_take_grip
  type: Pose
  unit: m
  default:
    position:
    - 0.44
    - -0.05
    - 0.217
    quaternion:
    - 0.0
    - 1.0
    - 0.0
    - 0.0
- name: bar_take_depart
  type: PoseList
  unit: m
  default:
  - position:
    - 0.44
    - -0.05
    - 0.312
    quaternion:
    - 0.0
    - 1.0
    - 0.0
    - 0.0
  - position:
    - 0.32
    - -0.05
    - 0.312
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
    - 0.38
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
    - 0.44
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
    - 0.34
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
lanes:
- task_controller
- kr6
- ur5e
nodes:
- id: start
  kind: initial
  lane: task_controller
- id: split
  kind: fork
  lane: task_controller
- id: pick_bar
  kind: call
  lane: kr6
  behavior: pick
  args:
    approach: $bar_grip_approach
    grip: $bar_grip_grip
    depart: $bar_grip_depart
- id: give_bar
  kind: call
  lane: kr6
  behavior: give_part
  args:
    approach: $bar_give_approach
    hold: $bar_give_hold
    depart: $bar_give_depart
- id: pick_block_3
  kind: call
  lane: kr6
  behavior: pick
  args:
    approach: $block_3_grip_approach
    grip: $block_3_grip_grip
    depart: $block_3_grip_depart
- id: place_block_3
  kind: call
  lane: kr6
  behavior: place
  args:
    approach: $block_3_place_approach
    place: $block_3_place_place
    depart: $block_3_place_depart
- id: pick_block_4
  kind: call
  lane: kr6
  behavior: pick
  args:
    approach: $block_4_grip_approach
    grip: $block_4_grip_grip
    depart: $block_4_grip_depart
- id: place_block_4
  kind: call
  lane: kr6
  behavior: place
  args:
    approach: $block_4_place_approach
    place: $block_4_place_place
    depart: $block_4_place_depart
- id: pick_block_5
  kind: call
  lane: kr6
  behavior: pick
  args:
    approach: $block_5_grip_approach
    grip: $block_5_grip_grip
    depart: $block_5_grip_depart
- id: kr6_request_middle_column_1
  kind: send
  lane: kr6
  signal: middle_column_request_kr6
- id: kr6_granted_middle_column_1
  kind: accept
  lane: kr6
  signal: middle_column_grant_kr6
- id: place_block_5
  kind: call
  lane: kr6
  behavior: place
  args:
    approach: $block_5_place_approach
    place: $block_5_place_place
    depart: $block_5_place_depart
- id: kr6_release_middle_column_1
  kind: send
  lane: kr6
  signal: middle_column_release_kr6
- id: take_bar
  kind: call
  lane: ur5e
  behavior: take_part
  args:
    approach: $bar_take_approach
    grip: $bar_take_grip
    depart: $bar_take_depart
- id: ur5e_request_middle_column_1
  kind: send
  lane: ur5e
  signal: middle_column_request_ur5e
- id: ur5e_granted_middle_column_1
  kind: accept
  lane: ur5e
  signal: middle_column_grant_ur5e
- id: place_bar
  kind: call
  lane: ur5e
  behavior: place
  args:
    approach: $bar_place_approach
    place: $bar_place_place
    depart: $bar_place_depart
- id: ur5e_release_middle_column_1
  kind: send
  lane: ur5e
  signal: middle_column_release_ur5e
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
- id: middle_column_hears_ur5e_1
  kind: accept
  lane: task_controller
  signal: middle_column_request_ur5e
- id: middle_column_grants_ur5e_1
  kind: send
  lane: task_controller
  signal: middle_column_grant_ur5e
- id: middle_column_freed_ur5e_1
  kind: accept
  lane: task_controller
  signal: middle_column_release_ur5e
- id: middle_column_hears_kr6_1
  kind: accept
  lane: task_controller
  signal: middle_column_request_kr6
- id: middle_column_grants_kr6_1
  kind: send
  lane: task_controller
  signal: middle_column_grant_kr6
- id: middle_column_freed_kr6_1
  kind: accept
  lane: task_controller
  signal: middle_column_release_kr6
- id: meet
  kind: join
  lane: task_controller
- id: done
  kind: final
  lane: task_controller
flow:
- - start
  - split
- - split
  - pick_bar
  - give_bar
  - pick_block_3
  - place_block_3
  - pick_block_4
  - place_block_4
  - pick_block_5
  - kr6_request_middle_column_1
  - kr6_granted_middle_column_1
  - place_block_5
  - kr6_release_middle_column_1
  - meet
- - split
  - take_bar
  - ur5e_request_middle_column_1
  - ur5e_granted_middle_column_1
  - place_bar
  - ur5e_release_middle_column_1
  - pick_block_1
  - place_block_1
  - pick_block_2
  - place_block_2
  - meet
- - split
  - middle_column_hears_ur5e_1
  - middle_column_grants_ur5e_1
  - middle_column_freed_ur5e_1
  - middle_column_hears_kr6_1
  - middle_column_grants_kr6_1
  - middle_column_freed_kr6_1
  - meet
- - meet
  - done
