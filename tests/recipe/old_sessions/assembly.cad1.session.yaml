# CAD session for the shipped assembly task: what a user clicks in the paper's CAD GUI, written
# down next to the STEP file. `targets` gives each step of the task its target parts (the
# annotations `actgen cad annotate` writes into the STEP file); `rules` say, per skill type, how
# the parameters come from the targets' geometry (faces selected by their normal in the part's
# frame; see docs/cad.md). Poses are TCP poses, metres, quaternions w-first.
#   .venv/bin/python activity_models/cad/make_assembly.py
#   actgen cad annotate activity_models/cad/assembly.step --task activity_models/tasks/assembly.yaml \
#       --session activity_models/cad/assembly.session.yaml --out activity_models/cad/assembly.annotated.step
#   actgen recipe make --step activity_models/cad/assembly.annotated.step \
#       --session activity_models/cad/assembly.session.yaml --out activity_models/cad/assembly.recipe.json
cad_session: 1
task: ../../../activity_models/tasks/assembly.yaml
cell: ../../../activity_models/cells/iiwa_cell.yaml
step: ../../../activity_models/cad/assembly.annotated.step
doc: Pick three localised 60x40x30 mm blocks and place each on the base plate, as the assembly shows.

targets:                       # task node -> target part ids (a place also names what it is placed on)
  pick_block1: [block/block_1|assembly]
  place_block1: [block/block_1|assembly, plate/base_plate|assembly]
  pick_block2: [block/block_2|assembly]
  place_block2: [block/block_2|assembly, plate/base_plate|assembly]
  pick_block3: [block/block_3|assembly]
  place_block3: [block/block_3|assembly, plate/base_plate|assembly]

rules:
  pick_localized:              # poses in the picked part's frame; the part is localised first
    wait_pose: {position: [0.0, 0.55, 0.5], quaternion: [0.0, 1.0, 0.0, 0.0]}   # clear of the camera's view
    features:                  # three rims sampled every 5 mm: enough for a full pose estimate
      spacing: 0.005
      features:
        - {id: top_rim, kind: closed_curve, select: {face_normal: [0, 0, 1]}}
        - {id: front_rim, kind: closed_curve, select: {face_normal: [0, -1, 0]}}
        - {id: right_rim, kind: closed_curve, select: {face_normal: [1, 0, 0]}}
    grip: {select: {face_normal: [0, 0, 1]}, frame: part, offset: {rotate_deg: [180, 0, 0]}}   # top-face centre, tool z down
    approach: {relative_to: grip, offset: {translate: [0, 0, -0.08]}}   # 8 cm above (tool -z is up)
    depart: {relative_to: grip, offset: {translate: [0, 0, -0.10]}}
  place:                       # world poses: where the block's top face is in the assembly
    place: {select: {face_normal: [0, 0, 1]}, target: 1, frame: world, offset: {rotate_deg: [180, 0, 0]}}
    approach: {relative_to: place, offset: {translate: [0, 0, -0.08]}}
    depart: {relative_to: place, offset: {translate: [0, 0, -0.10]}}
