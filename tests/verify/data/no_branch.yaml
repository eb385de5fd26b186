# Guards x > 1 and x < 0, no else: for 0 <= x <= 1 no branch holds and the run deadlocks there.
activity: no_branch_model
layer: primitive
parameters:
  - {name: x, type: float}
lanes: [robot]
nodes:
  - {id: start, kind: initial, lane: robot}
  - {id: dec, kind: decision, lane: robot}
  - {id: high, kind: action, lane: robot, op: noop}
  - {id: low, kind: action, lane: robot, op: noop}
  - {id: meet, kind: merge, lane: robot}
  - {id: done, kind: final, lane: robot}
flow:
  - [start, dec]
  - [high, meet, done]
  - [low, meet]
edges:
  - {from: dec, to: high, guard: "x > 1"}
  - {from: dec, to: low, guard: "x < 0"}
