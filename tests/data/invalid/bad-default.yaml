# expect: bad-default 5
activity: slow_move
layer: primitive
parameters:
  - {name: speed, type: float, default: fast}
lanes: [robot]
nodes:
  - {id: start, kind: initial, lane: robot}
  - {id: wait, kind: action, lane: robot, op: dwell, args: {seconds: $speed}, duration: 0.5}
  - {id: done, kind: final, lane: robot}
flow: [start, wait, done]
