"""The cache keys' hash, without hashlib: importing hashlib loads OpenSSL for its other algorithms
(a twentieth of a small ``validate``), while ``hashlib.blake2b`` is ``_blake2.blake2b`` itself."""

from __future__ import annotations

try:
    from _blake2 import blake2b
except ImportError:  # pragma: no cover - a Python built without its own blake2
    from hashlib import blake2b

__all__ = ["blake2b"]
