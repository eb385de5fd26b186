# A branch guarded 1 == 2 is switched off by its author: its node is never run, by design.
activity: disabled_branch_model
layer: primitive
parameters:
  - {name: speed, type: float, range: [0.0, 1.0]}
lanes: [robot]
nodes:
  - {id: start, kind: initial, lane: robot}
  - {id: mode, kind: decision, lane: robot}
  - {id: fast, kind: action, lane: robot, op: noop}
  - {id: slow, kind: action, lane: robot, op: noop}
  - {id: debug, kind: action, lane: robot, op: noop}
  - {id: meet, kind: merge, lane: robot}
  - {id: done, kind: final, lane: robot}
flow:
  - [start, mode]
  - [fast, meet, done]
  - [slow, meet]
  - [debug, meet]
edges:
  - {from: mode, to: fast, guard: "speed > 0.5"}
  - {from: mode, to: slow, guard: else}
  - {from: mode, to: debug, guard: "1 == 2"}
