# Collaborative programming session (paper, section IV.B): a scan path taught on block_2 with a
# tracked pointer, for a "scan localized" skill. The tracker was calibrated to the robot base
# from six points touched with a pointer tool on the robot flange (robot and tracker coordinates,
# solved by Umeyama's least squares); the camera localised the block while the path was taught.
# The path points go robot <- tracker, then into the block's frame via robot <- camera <- block.
#   actgen recipe make activity_models/sessions/scan_tracked.yaml --out activity_models/recipes/scan_tracked.json
# The measurements below were produced for a tracker at [1.4, -0.6, 0.9] m, rotated by
# 10, -20, 150 degrees about its x, y, z axes, with 0.1 mm (calibration) and 0.2 mm (path) noise.
session: actgen-session/1
task: scan_inspection
cell: ../../../activity_models/cells/iiwa_cell.yaml
doc: Scan the top face of a localised block along a path taught with a tracked pointer.

parts:
  block:                       # as in assembly.yaml: origin at the box centre, z up, metres
    vertices:
      - [-0.03, -0.02, -0.015]
      - [ 0.03, -0.02, -0.015]
      - [ 0.03,  0.02, -0.015]
      - [-0.03,  0.02, -0.015]
      - [-0.03, -0.02,  0.015]
      - [ 0.03, -0.02,  0.015]
      - [ 0.03,  0.02,  0.015]
      - [-0.03,  0.02,  0.015]
    edges: [[0, 1], [1, 2], [2, 3], [3, 0], [4, 5], [5, 6], [6, 7], [7, 4], [0, 4], [1, 5], [2, 6], [3, 7]]
    faces: {bottom: [0, 3, 2, 1], top: [4, 5, 6, 7], front: [0, 1, 5, 4], right: [1, 2, 6, 5], back: [2, 3, 7, 6], left: [3, 0, 4, 7]}

instances:
  block/block_2|assembly: {geometry: block, cell_part: block_2}

skills:
  - type: scan_localized
    part: block/block_2|assembly
    parameters:
      wait_pose: {position: [0.0, 0.55, 0.5], quaternion: [0.0, 1.0, 0.0, 0.0]}
      features:                # generated earlier with the CAD route, as in the paper
        features:
          - {id: top_rim, kind: closed_curve, face: top}
          - {id: front_rim, kind: closed_curve, face: front}
          - {id: right_rim, kind: closed_curve, face: right}
      path:
        tracked_path:          # pointer tip in the tracker frame, m: a loop 5 mm inside the top rim
          - [1.07249, 0.41298, -0.56069]
          - [1.03165, 0.38923, -0.57755]
          - [1.04780, 0.36417, -0.58243]
          - [1.08864, 0.38825, -0.56533]
          - [1.07256, 0.41275, -0.56033]
        calibration:
          robot:               # pointer tool tip in the robot base frame, m
            - [0.40, -0.30, 0.20]
            - [0.70, -0.30, 0.25]
            - [0.70, 0.30, 0.30]
            - [0.40, 0.30, 0.50]
            - [0.55, 0.00, 0.70]
            - [0.50, -0.10, 0.10]
          tracker:             # the same six points measured by the tracker, m
            - [1.12047, 0.44623, -0.35498]
            - [0.86596, 0.28926, -0.41092]
            - [1.18210, -0.22054, -0.46267]
            - [1.38526, -0.14347, -0.17511]
            - [1.05892, -0.03074, 0.00767]
            - [1.16836, 0.26644, -0.51392]
          max_rms: 0.001
        object: {in_camera: {position: [0.0, 0.3, 1.185], quaternion: [0.0, 1.0, 0.0, 0.0]}}
        tool_z: [0, 0, -1]     # the pointer tool points down into the face
        tool_x: [1, 0, 0]      # one tool orientation all round the loop (no wrist turn at the corners)
        spacing: 0.01          # resample the taught polyline every centimetre
      approach: {relative_to: path, index: 0, offset: {translate: [0, 0, -0.05]}}
      depart: {relative_to: path, index: -1, offset: {translate: [0, 0, -0.05]}}
      speed: 0.05
