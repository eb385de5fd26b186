# A measured force (declared 0..50 N) judged by two guards that leave 20..30 N uncovered.
activity: force_check_model
layer: primitive
lanes: [robot]
nodes:
  - {id: start, kind: initial, lane: robot}
  - {id: measure, kind: action, lane: robot, op: read_force, outputs: [{name: force, type: float, range: [0, 50]}]}
  - {id: judge, kind: decision, lane: robot}
  - {id: keep, kind: action, lane: robot, op: noop}
  - {id: reject, kind: action, lane: robot, op: noop}
  - {id: meet, kind: merge, lane: robot}
  - {id: done, kind: final, lane: robot}
flow:
  - [start, measure, judge]
  - [keep, meet, done]
  - [reject, meet]
edges:
  - {from: judge, to: keep, guard: "force < 20"}
  - {from: judge, to: reject, guard: "force > 30"}
