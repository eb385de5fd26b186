"""Geometry in SI units: one ``Pose`` type, robot-language pose formats, poses from vertices,
localisation features by PCA, rigid fits (Umeyama) and frame chains. numpy only.

The package's names are imported on first use (``actgen.lazy``): code generation reads the cell's
arm (``armspec``, plain data) and, for a 6-axis arm only, its kinematics, so ``actgen generate``
pays for numpy only where a target's configuration is solved, not before its workers fork."""

from __future__ import annotations

from actgen.lazy import lazy_exports

# name -> the module that defines it
_EXPORTS = {
    **dict.fromkeys(("FRAME_OPS", "chain", "path_in_frame", "pose_in_frame"), "frames"),
    **dict.fromkeys(("Face", "PartGeometry"), "part"),
    "Pose": "pose",
    **dict.fromkeys(("KrlFrame", "RapidPose", "UrPose"), "robot_formats"),
    "GeometryError": "rotation",
    **dict.fromkeys(("RigidFit", "pose_from_vertices", "umeyama"), "vertices"),
}
__all__ = sorted(_EXPORTS)


__getattr__ = lazy_exports(__name__, _EXPORTS, globals())
