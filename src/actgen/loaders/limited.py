"""Reading an input file with a size limit that holds *before* the bytes are in memory.

``Path.read_bytes`` reads everything first: a symlink to /dev/zero or a 20 GB sparse file ended in
``MemoryError``, and a FIFO blocked forever. Here the file is opened without blocking, must be a
regular file, and is read at most ``limit + 1`` bytes. Problems are ``OSError`` with a readable
``strerror``, so every caller's existing ``except OSError`` reports them with the path.

The limits protect against mistakes, not against the user: a model file may hold 8 MiB unless
``--max-bytes`` or ``ACTGEN_MAX_BYTES`` says more, and every refusal says how to raise it.
"""

from __future__ import annotations

import errno
import os
import stat
from pathlib import Path

from actgen.errors import ActgenError, InputError

MAX_INPUT_BYTES = 64 * 1024 * 1024  # models, recipes, cells, sessions: far beyond any real one
MAX_MODEL_BYTES = 8 * 1024 * 1024  # one model file; a protection against mistakes, raised by the user
ENV_MAX_BYTES = "ACTGEN_MAX_BYTES"
LIMIT_HINT = f"raise the limit with --max-bytes SIZE or {ENV_MAX_BYTES}=SIZE (for example 32M)"
_SMALL = 1 << 16
_UNITS = {"": 1, "K": 1024, "M": 1024**2, "G": 1024**3}
_override: int | None = None


class InputLimitError(ActgenError, OSError):
    """An input that is not a regular file or is larger than its limit."""


class LimitSettingError(InputError):
    """A size limit that is not a size (``--max-bytes lots``)."""


def parse_size(text: str) -> int:
    """``16M``, ``16MB``, ``16MiB``, ``1.5G``, ``500k`` or a plain number of bytes, as bytes."""
    value = str(text).strip().upper().removesuffix("IB").removesuffix("B")
    unit = value[-1:] if value[-1:] in "KMG" else ""
    try:
        number = float(value[: len(value) - len(unit)])
    except ValueError:
        raise LimitSettingError(f"{text!r} is not a size (write bytes, or a number with K, M or G)") from None
    if not number > 0 or number != number or number == float("inf"):
        raise LimitSettingError(f"{text!r} is not a positive size")
    return int(number * _UNITS[unit])


def set_max_model_bytes(limit: int | None) -> None:
    """The limit ``--max-bytes`` gives for this process (None: back to the environment/default)."""
    global _override
    _override = limit


def max_model_bytes() -> int:
    """The largest model file accepted: ``--max-bytes``, else ``ACTGEN_MAX_BYTES``, else 8 MiB."""
    if _override is not None:
        return _override
    setting = os.environ.get(ENV_MAX_BYTES, "").strip()
    if not setting:
        return MAX_MODEL_BYTES
    try:
        return parse_size(setting)
    except LimitSettingError as exc:
        raise LimitSettingError(f"{ENV_MAX_BYTES}: {exc}") from None


def max_read_bytes() -> int:
    """What an input file may hold before it is even read: the fixed ceiling or a raised model limit."""
    return max(MAX_INPUT_BYTES, max_model_bytes())


def human_size(size: int) -> str:
    """``12.2 MiB``, ``1.0 KiB``, ``512 bytes``: the units ``--max-bytes`` reads."""
    for unit, factor in (("GiB", 1024**3), ("MiB", 1024**2), ("KiB", 1024)):
        if size >= factor:
            return f"{size / factor:.1f} {unit}"
    return f"{size} bytes"


def read_limited(path: str | Path, limit: int | None = None) -> bytes:
    """The bytes of a regular file no larger than ``limit`` (default: ``max_read_bytes()``, which
    the user can raise); ``InputLimitError`` otherwise."""
    name = str(path)
    hint = f"; {LIMIT_HINT}" if limit is None else ""
    limit = max_read_bytes() if limit is None else limit
    flags = os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_CLOEXEC", 0)
    fd = os.open(name, flags)  # O_NONBLOCK: opening a FIFO with no writer returns at once
    try:
        info = os.fstat(fd)
        if stat.S_ISDIR(info.st_mode):
            raise InputLimitError(errno.EISDIR, "is a directory, not a file", name)
        if not stat.S_ISREG(info.st_mode):
            raise InputLimitError(errno.EINVAL, "not a regular file (a FIFO, device or socket is never read)", name)
        if info.st_size > limit:
            raise InputLimitError(
                errno.EFBIG, f"file is {human_size(info.st_size)}; the limit is {human_size(limit)}{hint}", name
            )
        os.set_blocking(fd, True)
        chunks: list[bytes] = []
        total = 0
        while total <= limit:
            # ``os.read(fd, n)`` allocates n bytes first: ask for what the size says is left and one
            # byte more (a file that grew shows it), at least _SMALL (the read that finds the end),
            # not a megabyte for each of a library's thousand small files
            want = max(info.st_size + 1 - total, _SMALL)
            chunk = os.read(fd, min(want, limit + 1 - total))
            if not chunk:
                break
            chunks.append(chunk)
            total += len(chunk)
        if total > limit:  # grew while we read it
            raise InputLimitError(errno.EFBIG, f"file is larger than the limit of {human_size(limit)}{hint}", name)
        return b"".join(chunks)
    finally:
        os.close(fd)


def read_limited_text(path: str | Path, limit: int | None = None) -> str:
    """``read_limited`` decoded as UTF-8 (a BOM is dropped); ``UnicodeDecodeError`` as usual."""
    return read_limited(path, limit).decode("utf-8-sig")
