"""The user caches' hash, and one stamp of the code a cache entry was made by.

The caches (loaded files, simulate plans) key their entries by the code that builds them as well
as by the input: a developer who edits a loader at the same version must not read entries the old
loader wrote. Size and modification time of each module stand in for its text (reading and hashing
the sources would cost more than the cache saves on a small file). The hash is ``_blake2``'s, not
``hashlib``'s: importing hashlib loads OpenSSL for its other algorithms (a twentieth of a small
``validate``), while ``hashlib.blake2b`` is ``_blake2.blake2b`` itself.
"""

from __future__ import annotations

from collections.abc import Iterable
from pathlib import Path

try:
    from _blake2 import blake2b
except ImportError:  # pragma: no cover - a Python built without its own blake2
    from hashlib import blake2b

__all__ = ["blake2b", "code_stamp"]


def code_stamp(parts: Iterable[str], modules: Iterable[Path], base: Path) -> str:
    """A digest of ``parts`` (version, entry format) and of each module's path under ``base``,
    size and modification time, in path order."""
    lines = list(parts)
    for path in sorted(modules):
        info = path.stat()
        lines.append(f"{path.relative_to(base).as_posix()}:{info.st_size}:{info.st_mtime_ns}")
    return blake2b("\n".join(lines).encode(), digest_size=16).hexdigest()
