"""The STEP geometry source of ``actgen.recipe`` sessions: importing this registers it.

Kept apart from ``actgen.cad.geometry`` so that reading an assembly (``actgen cad parts``) does not
import the recipe package (about half a second) only to fill a registry it never reads.
"""

from __future__ import annotations

from actgen.cad.geometry import part_geometries
from actgen.recipe.session_parts import register_geometry_reader

register_geometry_reader("step", part_geometries)
