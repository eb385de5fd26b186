"""Model loaders, one module per format, registered here by file suffix (one place to touch)."""

from __future__ import annotations

from pathlib import Path

from actgen.errors import Diagnostic, SourceLocation
from actgen.loaders.base import Loader, LoadResult
from actgen.loaders.cache import Checked, cached
from actgen.loaders.limited import read_limited
from actgen.model.wellformed import check_activity


def _load_yaml(path: str, data: bytes) -> LoadResult:
    from actgen.loaders.yaml_loader import load_yaml  # PyYAML only when a file is parsed, not on a cache hit

    return load_yaml(path, data)


def _load_xmi(path: str, data: bytes) -> LoadResult:
    from actgen.loaders.xmi import load_xmi  # lxml only when an XMI file is met

    return load_xmi(path, data)


LOADERS: dict[str, Loader] = {
    ".yaml": _load_yaml,
    ".yml": _load_yaml,
    ".uml": _load_xmi,
    ".xmi": _load_xmi,
    ".mdxml": _load_xmi,
}


def model_suffixes() -> list[str]:
    return sorted(LOADERS)


# Loaders whose result depends on the file's bytes alone (XMI may read the modules it uses).
CACHEABLE = frozenset({".yaml", ".yml"})


def _read(path: Path) -> tuple[Loader, bytes] | LoadResult:
    """The loader and bytes of a model file, or the diagnostic that says why there are none."""
    name = str(path)
    loader = LOADERS.get(path.suffix.lower())
    if loader is None:
        return LoadResult(
            diagnostics=[
                Diagnostic(
                    "unknown-format",
                    f"no loader for suffix {path.suffix or '(none)'!r}; known: {', '.join(model_suffixes())}",
                    SourceLocation(name),
                )
            ]
        )
    try:
        return loader, read_limited(path)
    except OSError as exc:
        return LoadResult(
            diagnostics=[Diagnostic("unreadable", f"cannot read file: {exc.strerror}", SourceLocation(name))]
        )


def load_file(path: Path | str) -> LoadResult:
    """Load one model file by its suffix; unreadable or unknown files become diagnostics."""
    path = Path(path)
    found = _read(path)
    if isinstance(found, LoadResult):
        return found
    loader, data = found
    return loader(str(path), data)


def load_checked(path: Path | str) -> Checked:
    """``load_file`` and the single-activity checks of each activity, from the cache when the
    file was loaded before (``actgen.loaders.cache``)."""
    path = Path(path)
    found = _read(path)
    if isinstance(found, LoadResult):
        return found, []
    loader, data = found
    name = str(path)

    def build() -> Checked:
        result = loader(name, data)
        return result, [check_activity(a) for a in result.activities]

    if path.suffix.lower() not in CACHEABLE:
        return build()
    return cached(name, data, build)


__all__ = ["LOADERS", "LoadResult", "Loader", "load_checked", "load_file", "model_suffixes"]
