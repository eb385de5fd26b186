# Two lanes branch on the same x > 1 / else: both take the same side, so the joins always match.
# With free choice the mixed pairing (x > 1 in one lane, not in the other) deadlocks.
activity: same_value_model
layer: primitive
parameters:
  - {name: x, type: float}
lanes: [robot, vision]
nodes:
  - {id: start, kind: initial, lane: robot}
  - {id: split, kind: fork, lane: robot}
  - {id: robot_choice, kind: decision, lane: robot}
  - {id: vision_choice, kind: decision, lane: vision}
  - {id: robot_fast, kind: action, lane: robot, op: noop}
  - {id: robot_slow, kind: action, lane: robot, op: noop}
  - {id: vision_fast, kind: action, lane: vision, op: noop}
  - {id: vision_slow, kind: action, lane: vision, op: noop}
  - {id: fast_done, kind: join, lane: robot}
  - {id: slow_done, kind: join, lane: robot}
  - {id: meet, kind: merge, lane: robot}
  - {id: done, kind: final, lane: robot}
flow:
  - [start, split]
  - [split, robot_choice]
  - [split, vision_choice]
  - [robot_fast, fast_done, meet, done]
  - [vision_fast, fast_done]
  - [robot_slow, slow_done, meet]
  - [vision_slow, slow_done]
edges:
  - {from: robot_choice, to: robot_fast, guard: "x > 1"}
  - {from: robot_choice, to: robot_slow, guard: else}
  - {from: vision_choice, to: vision_fast, guard: "x > 1"}
  - {from: vision_choice, to: vision_slow, guard: else}
