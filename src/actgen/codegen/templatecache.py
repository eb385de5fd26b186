"""Compiled jinja2 templates kept for the process and in the user cache: ``actgen generate``
compiled its seven templates in every run (0.2-0.3 s of CPU, in the parent and in each forked
worker), although they change only when actgen does.

An entry is the template's compiled code (``marshal``), keyed by the template's name and file
(jinja's bucket key) under a folder named for this format, the Python bytecode magic and the
jinja2 version, and it carries the SHA-1 of the template source it was compiled from: an edited
template, another Python or another jinja2 misses and is compiled again. The environment options
that shape the compiled code are fixed in ``backends.base.environment`` and named in ``FORMAT``.

Unlike the JSON caches (``loaders.cache``, ``wire.lark_tables``) an entry here is code, as a
``.pyc`` in ``__pycache__`` is: it is read only from a regular file the user owns that no one
else may write, in the private cache folder (0700), and jinja's own bucket format (which
unpickles its checksum) is not used. A damaged or foreign entry is ignored and rewritten. Off
with ``ACTGEN_CACHE=off`` or ``--no-cache`` (then the process keeps its compiled templates in
memory only).
"""

from __future__ import annotations

import importlib.util
import marshal
import os
import stat
import types
from pathlib import Path

import jinja2
import jinja2.bccache

from actgen.codestamp import blake2b
from actgen.loaders.cache import cache_dir

FORMAT = "1 trim_blocks lstrip_blocks keep_trailing_newline StrictUndefined"  # bump when environment() changes
FOLDER = "templates"
_HEADER = b"actgen-template\n"


def _folder() -> Path | None:
    base = cache_dir()
    if base is None:
        return None
    tag = blake2b(f"{FORMAT}\0{jinja2.__version__}\0".encode() + importlib.util.MAGIC_NUMBER, digest_size=8).hexdigest()
    return base / FOLDER / tag


class TemplateCache(jinja2.BytecodeCache):
    """Compiled templates in memory for the process, and on disk for the next one."""

    def __init__(self) -> None:
        self.code: dict[str, tuple[str, types.CodeType]] = {}  # bucket key -> (source checksum, code)

    def load_bytecode(self, bucket: jinja2.bccache.Bucket) -> None:
        found = self.code.get(bucket.key)
        if found is None:
            found = _read(bucket.key)
            if found is not None:
                self.code[bucket.key] = found
        if found is not None and found[0] == bucket.checksum:
            bucket.code = found[1]

    def dump_bytecode(self, bucket: jinja2.bccache.Bucket) -> None:
        if bucket.code is None:
            return
        self.code[bucket.key] = (bucket.checksum, bucket.code)
        _write(bucket.key, bucket.checksum, bucket.code)


def _entry(key: str) -> Path | None:
    folder = _folder()
    return None if folder is None else folder / f"{key}.code"


def _read(key: str) -> tuple[str, types.CodeType] | None:
    """(source checksum, code) of the entry, or None: missing, damaged, or not the user's own."""
    entry = _entry(key)
    if entry is None:
        return None
    try:
        fd = os.open(entry, os.O_RDONLY | getattr(os, "O_NOFOLLOW", 0))
    except OSError:
        return None
    try:
        info = os.fstat(fd)
        if not stat.S_ISREG(info.st_mode) or info.st_mode & 0o022 or info.st_uid != os.getuid():
            return None  # only a file the user wrote and no one else can change is run
        with os.fdopen(fd, "rb", closefd=False) as handle:
            data = handle.read()
    except OSError:
        return None
    finally:
        os.close(fd)
    header, _, rest = data.partition(b"\0")
    if not header.startswith(_HEADER):
        return None
    checksum = header[len(_HEADER) :].decode("ascii", "replace")
    try:
        code = marshal.loads(rest)
    except (EOFError, ValueError, TypeError):
        return None
    return (checksum, code) if isinstance(code, types.CodeType) else None


def _write(key: str, checksum: str, code: types.CodeType) -> None:
    """The entry written whole (a private temporary file renamed into place); a full disk or a
    read-only home only costs the next run its compile."""
    entry = _entry(key)
    if entry is None:
        return
    import tempfile

    try:
        entry.parent.mkdir(parents=True, exist_ok=True, mode=0o700)
        fd, temp = tempfile.mkstemp(dir=entry.parent, prefix=".", suffix=".tmp")  # 0600
        try:
            with os.fdopen(fd, "wb") as handle:
                handle.write(_HEADER + checksum.encode("ascii") + b"\0" + marshal.dumps(code))
            os.replace(temp, entry)
        except BaseException:
            os.unlink(temp)
            raise
    except (OSError, ValueError):
        pass


COMPILED = TemplateCache()
