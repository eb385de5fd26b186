"""``validate``'s checks of a library that loaded, kept in the user cache beside the loaded files.

The checks after loading (uncovered guards, the catalogue's rules, the generator's own checks by
rendering every target without writing) import the verifier, pydantic, numpy and jinja2 and
compile every template: nine tenths of ``actgen validate`` of one small file (issue 21). Their
result depends only on the models' bytes and on the code that checks them, so it is kept under a
key of exactly those: every model file's path and content, actgen's version and the size and time
of every file of the package (templates and grammars included), the Python version, the folders
on ``sys.path`` and the time of its site folders (installing, removing or updating a library or a
language plug-in changes it). Any change misses and checks afresh. Never cached: ``--cell`` (a cell names a robot
description file outside the models) and XMI files (they may read the modules they use). Only a
process that has not imported the checking code yet uses an entry (a command line, not a program
that may have registered a language or patched a rule).

Entries are JSON diagnostics in the loader cache's folder (``ACTGEN_CACHE_DIR``, off with
``--no-cache``); a damaged entry is ignored. ``generate`` never reads them: it always checks.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

from actgen import __version__
from actgen.codestamp import blake2b
from actgen.errors import Diagnostic
from actgen.library import Library
from actgen.loaders import CACHEABLE, cache
from actgen.loaders.cache_codec import Codec

FORMAT = 1
# the checking code: a process that has already imported it may have changed it (a registered
# language, a test's patch), which no file shows; such a process always checks afresh
CHECKERS = ("actgen.verify", "actgen.catalogue", "actgen.cell", "actgen.wire", "actgen.codegen", "actgen.languages")
PACKAGE = Path(__file__).resolve().parents[1]  # src/actgen
_code: str | None = None


def code_fingerprint(root: Path = PACKAGE) -> str:
    """Path, size and time of every file under ``root`` (following the templates link), and the
    Python and installed libraries the checks run on."""
    digest = blake2b(digest_size=16)
    digest.update(f"{__version__}\0{FORMAT}\0{sys.version}\0".encode())
    _walk(digest, str(root), "")
    for entry in sys.path:  # where imports come from; installs (and language plug-ins) land in site folders
        digest.update(f"{entry}\0{_installed(entry)}\n".encode())
    return digest.hexdigest()


def _walk(digest, folder: str, relative: str) -> None:
    """Every file below ``folder`` (links followed, ``__pycache__`` skipped) in name order, as
    relative path, size and time; scandir and plain strings keep this a few milliseconds."""
    with os.scandir(folder) as found:
        entries = sorted(found, key=lambda entry: entry.name)
    for entry in entries:
        name = relative + entry.name
        if entry.is_dir():
            if entry.name != "__pycache__":
                _walk(digest, entry.path, name + "/")
            continue
        info = entry.stat()
        digest.update(f"{name}\0{info.st_size}\0{info.st_mtime_ns}\n".encode())


def _installed(entry: str) -> int | None:
    """The time of a site folder (it changes when a distribution is installed or removed there);
    None for other folders, such as the working directory, whose time every new file changes."""
    if os.path.basename(entry) not in ("site-packages", "dist-packages"):
        return None
    try:
        return os.stat(entry).st_mtime_ns
    except OSError:
        return None


def key(library: Library) -> str | None:
    """The entry key of ``library``'s checks; None when the cache is off, a file is not YAML (an XMI
    file may read the modules it uses) or cannot be read, or the checking code is already here."""
    global _code
    if cache.cache_dir() is None or any(name in sys.modules for name in CHECKERS):
        return None
    if not all(Path(path).suffix.lower() in CACHEABLE for path in library.files):
        return None
    if _code is None:
        _code = code_fingerprint()
    digest = blake2b(_code.encode(), digest_size=20)
    try:
        for path in library.files:
            data = Path(path).read_bytes()
            digest.update(f"\0{path}\0{len(data)}\0".encode())
            digest.update(data)
    except OSError:
        return None
    return digest.hexdigest()


def read(entry_key: str) -> list[Diagnostic] | None:
    """The stored diagnostics, or None (no entry, or one that does not decode exactly)."""
    codec = Codec("")
    return cache.read_entry(
        "validate", entry_key, FORMAT, "diagnostics", lambda body: [codec.diagnostic(d) for d in body]
    )


def write(entry_key: str, diagnostics: list[Diagnostic]) -> None:
    """Store ``diagnostics`` whole (a temporary file renamed into place); a failure only costs time."""
    codec = Codec("")
    cache.write_entry("validate", entry_key, FORMAT, "diagnostics", [codec.diagnostic_data(d) for d in diagnostics])
