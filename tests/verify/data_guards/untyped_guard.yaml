# The guard reads a parameter with no declared type: no domain, so auto falls back to free choice.
activity: untyped_guard_model
layer: primitive
parameters:
  - {name: mode}
lanes: [robot]
nodes:
  - {id: start, kind: initial, lane: robot}
  - {id: pick, kind: decision, lane: robot}
  - {id: a, kind: action, lane: robot, op: noop}
  - {id: b, kind: action, lane: robot, op: noop}
  - {id: meet, kind: merge, lane: robot}
  - {id: done, kind: final, lane: robot}
flow:
  - [start, pick]
  - [a, meet, done]
  - [b, meet]
edges:
  - {from: pick, to: a, guard: "mode == 1"}
  - {from: pick, to: b, guard: "mode == 2"}
