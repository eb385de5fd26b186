"""The standard OPC UA address space kept as a shelf in the user cache: a server starts in ~0.2 s of CPU, not ~2 s.

asyncua builds its ~6000 standard nodes from generated code at every ``Server.init()`` (about 2 s of
CPU, for each ``actgen serve`` and each test server). Given a shelf (``init(shelf_file)``) it reads
only the nodes a server touches, lazily. asyncua writes the shelf itself on a start that has none;
here that start writes it into a fresh private folder that is renamed into place whole, so two
servers starting at once never see a half-written shelf (the loser of the rename drops its copy).

A digest of the shelf's files is checked before every use: a damaged shelf (truncated, garbled, a
file missing) is moved aside and the server builds its nodes the normal way and writes a new shelf.
The folder is keyed by asyncua's and Python's versions (a shelf holds pickled asyncua objects).

Pickle: this is the one actgen cache that is not JSON, because the shelf is asyncua's own format. The
folder is the user's private cache (0700), trusted like the rest of the home (docs/loading.md); a
digest guards against damage, not against someone who can write there. ``ACTGEN_CACHE=off`` (or
``ACTGEN_CACHE_DIR`` elsewhere) keeps every start on the normal init.
"""

from __future__ import annotations

import asyncio
import importlib
import json
import logging
import os
import shutil
import sys
import tempfile
from collections import Counter
from collections.abc import Callable
from importlib.metadata import version
from pathlib import Path

from asyncua import Server

from actgen.codestamp import blake2b
from actgen.loaders.cache import cache_dir

FORMAT = 1
NAME = "nodes"  # asyncua's shelf path in the folder: dbm adds its suffixes (.dat/.dir/.bak for dbm.dumb)
DIGEST = "digest.json"
STATS: Counter[str] = Counter()  # hit, miss, damaged, stored, unstorable: what the tests check
log = logging.getLogger("actgen.opcua")


def shelf_folder() -> Path | None:
    """Where this asyncua's shelf lives, or None when the cache is off."""
    base = cache_dir()
    if base is None:
        return None
    python = f"{sys.version_info[0]}.{sys.version_info[1]}"
    backend = _dbm_backend()  # the shelf's file format: one Python build's shelf another cannot open
    return base / "opcua" / f"address-space-asyncua{version('asyncua')}-py{python}-{backend}-{FORMAT}"


def _dbm_backend() -> str:
    """The module ``dbm`` writes a new shelf with: the first of its documented order importable here."""
    for name in ("dbm.gnu", "dbm.ndbm", "dbm.dumb"):
        try:
            importlib.import_module(name)
        except ImportError:
            continue
        return name.removeprefix("dbm.")
    return "none"


async def initialised(make: Callable[[], Server]) -> Server:
    """``make()``'s server with the standard address space: from a sound shelf, else built the
    normal way (and shelved for the next start)."""
    folder = shelf_folder()
    if folder is None:
        STATS["miss"] += 1
        return await _built(make)
    if folder.is_dir():
        if not _private(folder):  # not the user's own: never unpickled, never replaced
            STATS["unusable"] += 1
            return await _built(make)
        if _sound(folder):
            server = make()
            try:
                await server.init(folder / NAME)
            except Exception as exc:  # noqa: BLE001  (sound bytes asyncua cannot read, or its own setup failed)
                log.warning("OPC UA node shelf %s not usable (%s): building the nodes", folder, exc)
                STATS["unusable"] += 1
                return await _built(make)  # the folder is left alone: running servers read it
            STATS["hit"] += 1
            return server
        _discard(folder)
    STATS["miss"] += 1
    return await _built_and_shelved(make, folder)


async def _built(make: Callable[[], Server]) -> Server:
    """``make()``'s server with the standard nodes built from asyncua's code (about 2 s of CPU)."""
    server = make()
    await server.init()
    return server


async def _built_and_shelved(make: Callable[[], Server], folder: Path) -> Server:
    """``_built``, with the shelf asyncua writes meanwhile published at ``folder``; a shelf that
    cannot be written (a full disk, a quota, a dbm error) only costs the next start time."""
    try:
        staging = Path(_staging_folder(folder))
    except OSError:
        STATS["unstorable"] += 1
        return await _built(make)
    server = make()
    try:
        await server.init(staging / NAME)  # asyncua builds the nodes and, with no shelf there, writes one
    except Exception as exc:  # noqa: BLE001
        log.warning("OPC UA node shelf not stored (%s): building the nodes", exc)
        STATS["unstorable"] += 1
        shutil.rmtree(staging, ignore_errors=True)
        return await _built(make)
    await asyncio.to_thread(_publish, staging, folder)
    return server


def _private(folder: Path) -> bool:
    """The shelf folder and the folders above it up to the cache's are the user's own and writable by
    no one else: a shelf is pickle, so one anybody else could have planted is never opened."""
    base = cache_dir()
    try:
        for path in (folder, folder.parent, *([base] if base else [])):
            info = path.stat()
            if info.st_uid != os.getuid() or info.st_mode & 0o022:
                log.warning("OPC UA node shelf %s ignored: %s is not the user's own private folder", folder, path)
                return False
    except OSError:
        return False
    return True


def _staging_folder(folder: Path) -> str:
    folder.parent.mkdir(parents=True, exist_ok=True, mode=0o700)
    folder.parent.parent.chmod(0o700)
    return tempfile.mkdtemp(dir=folder.parent, prefix=".staging-")  # private, 0700


def _files(folder: Path) -> list[Path]:
    """The shelf's files, whatever suffixes this machine's dbm gave them."""
    return sorted(path for path in folder.iterdir() if path.name == NAME or path.name.startswith(NAME + "."))


def _digest(files: list[Path]) -> dict[str, str]:
    return {path.name: blake2b(path.read_bytes(), digest_size=20).hexdigest() for path in files}


def _sound(folder: Path) -> bool:
    """The shelf's files are all there and are the bytes that were written."""
    try:
        recorded = json.loads((folder / DIGEST).read_text(encoding="utf-8"))
        files = [path for path in _files(folder) if path.name in recorded["files"]]
        sound = (
            recorded["format"] == FORMAT
            and _digest(files) == recorded["files"]
            and bool({NAME, f"{NAME}.db"} & set(recorded["files"]))
        )
    except (OSError, ValueError, KeyError, TypeError):
        sound = False
    if not sound:
        STATS["damaged"] += 1
        log.warning("OPC UA node shelf %s damaged: building the nodes and a new shelf", folder)
    return sound


def _publish(staging: Path, folder: Path) -> None:
    """Seal the shelf asyncua wrote in ``staging`` and rename the folder into place; another start
    that got there first wins and ours is dropped. A failure only costs the next start time."""
    try:
        if not (staging / NAME).exists() and not (staging / f"{NAME}.db").exists():
            (staging / NAME).touch()  # dbm.dumb's files are nodes.dat/.dir: asyncua looks for the path itself
        files = _files(staging)  # the marker included: a start without it would rewrite the shelf in place
        digest = {"format": FORMAT, "files": _digest(files)}
        (staging / DIGEST).write_text(json.dumps(digest), encoding="utf-8")
        os.rename(staging, folder)  # atomic; fails when the folder exists (another start won)
        STATS["stored"] += 1
    except OSError:
        STATS["unstorable"] += 1
        shutil.rmtree(staging, ignore_errors=True)


def _discard(folder: Path) -> None:
    """Move a damaged shelf out of the way first (one rename), so no start reads it half-deleted."""
    aside = folder.with_name(f".damaged-{os.getpid()}-{folder.name}")
    try:
        os.rename(folder, aside)
    except OSError:
        return  # another start moved or replaced it
    shutil.rmtree(aside, ignore_errors=True)
