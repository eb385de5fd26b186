# A loop over a counter the body produces (an output with a declared range): it stays finite and
# sound, since each round reads a new value of step.n.
activity: counter_loop_model
layer: primitive
lanes: [robot]
nodes:
  - {id: start, kind: initial, lane: robot}
  - {id: again, kind: merge, lane: robot}
  - {id: step, kind: action, lane: robot, op: noop, outputs: [{name: n, type: int, range: [0, 10]}]}
  - {id: more, kind: decision, lane: robot}
  - {id: done, kind: final, lane: robot}
flow:
  - [start, again, step, more]
edges:
  - {from: more, to: again, guard: "step.n < 10"}
  - {from: more, to: done, guard: else}
