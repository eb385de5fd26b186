"""Model loaders, one module per format, registered here by file suffix (one place to touch)."""

from __future__ import annotations

import os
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


def _suffix(name: str) -> str:
    """``Path(name).suffix`` without making a Path (a library reads a thousand files)."""
    base = name.rpartition(os.sep)[2]
    dot = base.rfind(".")
    return base[dot:] if 0 < dot < len(base) - 1 else ""


def _read(name: str) -> tuple[Loader, bytes] | LoadResult:
    """The loader and bytes of a model file, or the diagnostic that says why there are none."""
    suffix = _suffix(name)
    loader = LOADERS.get(suffix.lower())
    if loader is None:
        return LoadResult(
            diagnostics=[
                Diagnostic(
                    "unknown-format",
                    f"no loader for suffix {suffix or '(none)'!r}; known: {', '.join(model_suffixes())}",
                    SourceLocation(name),
                )
            ]
        )
    try:
        return loader, read_limited(name)
    except OSError as exc:
        return LoadResult(
            diagnostics=[Diagnostic("unreadable", f"cannot read file: {exc.strerror}", SourceLocation(name))]
        )


def load_file(path: Path | str) -> LoadResult:
    """Load one model file by its suffix; unreadable or unknown files become diagnostics."""
    name = os.fspath(path)
    found = _read(name)
    if isinstance(found, LoadResult):
        return found
    loader, data = found
    return loader(name, data)


def load_checked(path: Path | str) -> Checked:
    """``load_file`` and the single-activity checks of each activity, from the cache when the
    file was loaded before (``actgen.loaders.cache``)."""
    name = os.fspath(path)
    found = _read(name)
    if isinstance(found, LoadResult):
        return found, []
    loader, data = found

    def build() -> Checked:
        result = loader(name, data)
        return result, [check_activity(a) for a in result.activities]

    if _suffix(name).lower() not in CACHEABLE:
        return build()
    return cached(name, data, build)


__all__ = ["LOADERS", "LoadResult", "Loader", "load_checked", "load_file", "model_suffixes"]
