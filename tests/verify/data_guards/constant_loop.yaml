# The loop's guard reads x, which the loop body never changes: for x > 0 it never ends.
activity: constant_loop_model
layer: primitive
parameters:
  - {name: x, type: int}
lanes: [robot]
nodes:
  - {id: start, kind: initial, lane: robot}
  - {id: again, kind: merge, lane: robot}
  - {id: work, kind: action, lane: robot, op: noop}
  - {id: more, kind: decision, lane: robot}
  - {id: done, kind: final, lane: robot}
flow:
  - [start, again, work, more]
edges:
  - {from: more, to: again, guard: "x > 0"}
  - {from: more, to: done, guard: else}
