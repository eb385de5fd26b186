# A measured force (declared 0..50 N, on a sensor lane: read_force is a PC-side device, not a catalogue op) judged by two guards that leave 20..30 N uncovered.
activity: force_check_model
layer: primitive
lanes: [sensor]
nodes:
  - {id: start, kind: initial, lane: sensor}
  - {id: measure, kind: action, lane: sensor, op: read_force, outputs: [{name: force, type: float, range: [0, 50]}]}
  - {id: judge, kind: decision, lane: sensor}
  - {id: keep, kind: action, lane: sensor, op: noop}
  - {id: reject, kind: action, lane: sensor, op: noop}
  - {id: meet, kind: merge, lane: sensor}
  - {id: done, kind: final, lane: sensor}
flow:
  - [start, measure, judge]
  - [keep, meet, done]
  - [reject, meet]
edges:
  - {from: judge, to: keep, guard: "force < 20"}
  - {from: judge, to: reject, guard: "force > 30"}
