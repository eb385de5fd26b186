# Recipe authoring session for the shipped assembly task (the headless stand-in for the paper's
# CAD GUI): the task's skills in order, their target parts, and the vertices selected on the
# part geometry from which the skill poses and the localisation features are derived.
#   actgen recipe make activity_models/sessions/assembly.yaml --out activity_models/recipes/assembly.json
# Part placements (start and target) are read from the cell file at generation time.
session: actgen-session/1
task: assembly
cell: ../../../activity_models/cells/iiwa_cell.yaml
doc: Pick three localised 60x40x30 mm blocks and place each in its slot on the base plate.

parts:
  block:                       # in the part's own frame: origin at the box centre, z up, metres
    vertices:
      - [-0.03, -0.02, -0.015]   # 0
      - [ 0.03, -0.02, -0.015]   # 1
      - [ 0.03,  0.02, -0.015]   # 2
      - [-0.03,  0.02, -0.015]   # 3
      - [-0.03, -0.02,  0.015]   # 4
      - [ 0.03, -0.02,  0.015]   # 5
      - [ 0.03,  0.02,  0.015]   # 6
      - [-0.03,  0.02,  0.015]   # 7
    edges: [[0, 1], [1, 2], [2, 3], [3, 0], [4, 5], [5, 6], [6, 7], [7, 4], [0, 4], [1, 5], [2, 6], [3, 7]]
    faces:                     # counter-clockwise seen from outside: the normal points out
      bottom: [0, 3, 2, 1]
      top: [4, 5, 6, 7]
      front: [0, 1, 5, 4]
      right: [1, 2, 6, 5]
      back: [2, 3, 7, 6]
      left: [3, 0, 4, 7]

instances:
  block/block_1|assembly: {geometry: block, cell_part: block_1}
  block/block_2|assembly: {geometry: block, cell_part: block_2}
  block/block_3|assembly: {geometry: block, cell_part: block_3}

templates:
  pick_block:
    type: pick_localized
    parameters:
      wait_pose: {position: [0.0, 0.55, 0.5], quaternion: [0.0, 1.0, 0.0, 0.0]}   # clear of the camera's view
      features:                # three rims: enough for a full pose estimate
        spacing: 0.005
        features:
          - {id: top_rim, kind: closed_curve, face: top}
          - {id: front_rim, kind: closed_curve, face: front}
          - {id: right_rim, kind: closed_curve, face: right}
      grip: {face: top, frame: part, offset: {rotate_deg: [180, 0, 0]}}   # top-face centre, tool z down
      approach: {relative_to: grip, offset: {translate: [0, 0, -0.08]}}     # 8 cm above (tool -z is up)
      depart: {relative_to: grip, offset: {translate: [0, 0, -0.10]}}
  place_block:
    type: place
    parameters:
      place: {face: top, frame: target, offset: {rotate_deg: [180, 0, 0]}}  # the held grip point at the target
      approach: {relative_to: place, offset: {translate: [0, 0, -0.08]}}
      depart: {relative_to: place, offset: {translate: [0, 0, -0.10]}}

skills:
  - {template: pick_block, part: block/block_1|assembly}
  - {template: place_block, part: block/block_1|assembly, targets: "block/block_1|assembly;plate/base_plate|assembly"}
  - {template: pick_block, part: block/block_2|assembly}
  - {template: place_block, part: block/block_2|assembly, targets: "block/block_2|assembly;plate/base_plate|assembly"}
  - {template: pick_block, part: block/block_3|assembly}
  - {template: place_block, part: block/block_3|assembly, targets: "block/block_3|assembly;plate/base_plate|assembly"}
