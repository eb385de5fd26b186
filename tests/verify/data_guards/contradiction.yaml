# The branch guarded x > 1 and x < 1 can never be taken. With free choice its robot action is
# reported to run at the same time as the other robot action (a lane conflict no input reaches).
activity: contradiction_model
layer: primitive
parameters:
  - {name: x, type: float}
lanes: [robot, vision]
nodes:
  - {id: start, kind: initial, lane: robot}
  - {id: split, kind: fork, lane: robot}
  - {id: dec, kind: decision, lane: vision}
  - {id: odd, kind: action, lane: robot, op: noop}
  - {id: normal, kind: action, lane: vision, op: noop}
  - {id: side, kind: action, lane: robot, op: noop}
  - {id: meet, kind: merge, lane: vision}
  - {id: both, kind: join, lane: robot}
  - {id: done, kind: final, lane: robot}
flow:
  - [start, split, dec]
  - [split, side, both, done]
  - [odd, meet, both]
  - [normal, meet]
edges:
  - {from: dec, to: odd, guard: "x > 1 and x < 1"}
  - {from: dec, to: normal, guard: else}
