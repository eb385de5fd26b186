"""Control recipes: the pydantic model and JSON Schema, validation against a library, and
authoring from session files (``actgen recipe make``)."""

from __future__ import annotations

from pathlib import Path

from actgen.errors import InputError
from actgen.lazy import lazy_exports
from actgen.library import Library

# name -> the module that defines it, imported on first use: code generation reads the skills'
# roles (recipe.conditions) and never pays for the recipe model (pydantic, geometry, numpy)
_EXPORTS = {
    **dict.fromkeys(("FORMAT", "FeatureSet", "PoseValue", "Recipe", "RecipeSkill", "recipe_json_schema"), "model"),
    **dict.fromkeys(("RecipeCheck", "check_recipe", "load_recipe"), "validate"),
}
SHIPPED_MODELS = "activity_models"


def default_library_path(document: str | Path) -> Path:
    """The model tree a recipe or session belongs to: the parent of its ``recipes``/``sessions``
    directory when it lives in one, else ``./activity_models``."""
    parent = Path(document).resolve().parent
    if parent.name in ("recipes", "sessions") and (parent.parent / "skills").is_dir():
        return parent.parent
    return Path(SHIPPED_MODELS)


def load_library(explicit: str | None, document: str) -> Library:
    """The library named by --library, or the document's own model tree; errors stop here."""
    path = Path(explicit) if explicit else default_library_path(document)
    if not explicit and not path.exists():  # say why this folder was looked for, not only that it is missing
        raise InputError(
            f"{document}: no model library: the file is not in a model tree's recipes/ or sessions/ folder "
            f"and the default {path} does not exist; name one with --library DIR"
        )
    library = Library.load(path)
    library.raise_for_errors()
    return library


__all__ = [
    "load_library",
    "FORMAT",
    "FeatureSet",
    "PoseValue",
    "Recipe",
    "RecipeCheck",
    "RecipeSkill",
    "check_recipe",
    "default_library_path",
    "load_recipe",
    "recipe_json_schema",
]


__getattr__ = lazy_exports(__name__, _EXPORTS, globals())
