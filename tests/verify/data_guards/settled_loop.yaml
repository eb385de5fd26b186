# check reports ok once, before the loop; the loop tests ok but never checks again: when ok is
# true it never ends. (Read as fresh at every test, the loop would look like it can always exit.)
activity: settled_loop_model
layer: primitive
lanes: [robot]
nodes:
  - {id: start, kind: initial, lane: robot}
  - {id: check, kind: action, lane: robot, op: vacuum_check, outputs: [{name: ok, type: bool}]}
  - {id: again, kind: merge, lane: robot}
  - {id: work, kind: action, lane: robot, op: noop}
  - {id: more, kind: decision, lane: robot}
  - {id: done, kind: final, lane: robot}
flow:
  - [start, check, again, work, more]
edges:
  - {from: more, to: again, guard: "check.ok"}
  - {from: more, to: done, guard: else}
