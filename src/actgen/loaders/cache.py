"""Load each model file once: its activities and single-activity checks kept in a user cache.

Parsing and checking a file is most of what ``validate``, ``simulate`` and every sweep sample pay
again and again for files that did not change. An entry is keyed by a hash of the file's bytes,
its path (locations name it), actgen's version and a fingerprint of the loader and model code, so
an edited file or an updated actgen misses; checks across activities (calls, layers, cycles)
always run again.

Where: ``$ACTGEN_CACHE_DIR``, else ``$XDG_CACHE_HOME/actgen``, else ``~/.cache/actgen`` (made
private, 0700). Off with ``ACTGEN_CACHE=off`` or ``--no-cache``.

Entries are JSON, never pickle: a damaged or planted entry can at worst describe a model, never
run code; an entry that does not decode into exactly the records expected, or whose key does not
match, is ignored and rebuilt. The folder is trusted like the rest of the user's home: whoever
can write there could also edit the models themselves.
"""

from __future__ import annotations

import json
import os
from collections import Counter
from collections.abc import Callable
from pathlib import Path

from actgen import __version__
from actgen.codestamp import blake2b, code_stamp
from actgen.errors import Diagnostic
from actgen.loaders.base import LoadResult
from actgen.loaders.cache_codec import Codec
from actgen.loaders.limited import max_model_bytes

TYPE_CHECKING = False  # (typing.TYPE_CHECKING without importing typing: start-up time)
if TYPE_CHECKING:
    from typing import Any

FORMAT = 1
ENV_DIR = "ACTGEN_CACHE_DIR"
ENV_SWITCH = "ACTGEN_CACHE"
STATS: Counter[str] = Counter()  # hit, miss, corrupt, stored, unstorable: what --debug reports
_disabled = False  # --no-cache for this process
_fingerprint: str | None = None

Checked = tuple[LoadResult, list[list[Diagnostic]]]  # the file's result, and each activity's checks


def set_enabled(enabled: bool) -> None:
    global _disabled
    _disabled = not enabled


def cache_dir() -> Path | None:
    """The cache folder, or None when caching is off."""
    if _disabled or os.environ.get(ENV_SWITCH, "").strip().lower() in ("0", "off", "no", "false"):
        return None
    if os.environ.get(ENV_DIR):
        return Path(os.environ[ENV_DIR])
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return Path(base) / "actgen"


def _code_fingerprint() -> str:
    """actgen's version and the size and time of every loader and model module: a developer's
    edit to the code that builds an entry misses, even at the same version."""
    global _fingerprint
    if _fingerprint is None:
        package = Path(__file__).resolve().parents[1]
        modules = [*package.glob("loaders/*.py"), *package.glob("model/*.py")]
        _fingerprint = code_stamp([__version__, str(FORMAT)], modules, package)
    return _fingerprint


def entry_key(path: str, data: bytes) -> str:
    digest = blake2b(digest_size=20)
    digest.update(f"{_code_fingerprint()}\0{path}\0".encode())
    digest.update(data)
    return digest.hexdigest()


def cached(path: str, data: bytes, build: Callable[[], Checked]) -> Checked:
    """The checked result of ``path`` from the cache, else ``build()`` stored for next time."""
    folder = cache_dir()
    if folder is None or len(data) > max_model_bytes():  # over today's limit: the loader refuses it
        return build()
    key = entry_key(path, data)
    entry = folder / key[:2] / f"{key}.json"
    found = _read(entry, key, Codec(path))
    if found is not None:
        STATS["hit"] += 1
        return found
    STATS["miss"] += 1
    result = build()
    if not any(d.code == "file-too-large" for d in result[0].diagnostics):  # a raised limit would read it
        _write(entry, key, result, Codec(path))
    return result


def _read(entry: Path, key: str, codec: Codec) -> Checked | None:
    try:
        raw = entry.read_bytes()
    except OSError:
        return None
    try:
        data = json.loads(raw)
        if data["key"] != key or data["format"] != FORMAT:
            raise ValueError("another entry")
        activities = [codec.activity(a) for a in data["activities"]]
        result = LoadResult(activities, [codec.diagnostic(d) for d in data["diagnostics"]])
        checks = [[codec.diagnostic(d) for d in group] for group in data["checks"]]
        if len(checks) != len(activities):
            raise ValueError("checks do not match the activities")
        return result, checks
    except (ValueError, KeyError, TypeError, AttributeError, IndexError, RecursionError):
        STATS["corrupt"] += 1  # damaged, truncated or foreign: ignored, and rebuilt by the caller
        return None


def _write(entry: Path, key: str, checked: Checked, codec: Codec) -> None:
    result, checks = checked
    try:
        text = json.dumps(
            {
                "key": key,
                "format": FORMAT,
                "activities": [codec.activity_data(a) for a in result.activities],
                "diagnostics": [codec.diagnostic_data(d) for d in result.diagnostics],
                "checks": [[codec.diagnostic_data(d) for d in group] for group in checks],
            },
            separators=(",", ":"),
            allow_nan=True,
        )
    except (TypeError, ValueError, RecursionError):  # a value JSON cannot hold (a YAML date): not cached
        STATS["unstorable"] += 1
        return
    store(entry, text)


def store(entry: Path, text: str) -> None:
    """Write one cache entry whole (a private temporary file renamed into place) in a private
    folder; a full disk or a read-only home only costs time: the cache is never an error."""
    import tempfile  # only a miss writes; a hit (the common case) never pays for this import

    try:
        entry.parent.mkdir(parents=True, exist_ok=True, mode=0o700)
        entry.parent.parent.chmod(0o700)
        fd, temp = tempfile.mkstemp(dir=entry.parent, prefix=".", suffix=".tmp")  # private, 0600
        try:
            with os.fdopen(fd, "w", encoding="utf-8") as handle:
                handle.write(text)
            os.replace(temp, entry)
        except BaseException:
            os.unlink(temp)
            raise
        STATS["stored"] += 1
    except OSError:
        STATS["unstorable"] += 1


CORRUPT = (ValueError, KeyError, TypeError, AttributeError, IndexError, RecursionError)  # a damaged entry


def read_entry(kind: str, key: str, form: int, field: str, decode: Callable[[Any], Any]) -> Any | None:
    """``decode(data[field])`` of the JSON entry ``kind/key`` written by ``write_entry`` in format ``form``;
    None (and counted) when there is none, or when it is another entry or does not decode exactly
    (``decode`` raises one of ``CORRUPT``): the caller computes afresh. The cache must be on."""
    folder = cache_dir()
    assert folder is not None  # the caller's key was made with the cache on
    try:
        data = json.loads((folder / kind / f"{key}.json").read_bytes())
        if data["key"] != key or data["format"] != form:
            raise ValueError("another entry")
        found = decode(data[field])
    except OSError:
        STATS["miss"] += 1
        return None
    except CORRUPT:
        STATS["corrupt"] += 1
        return None
    STATS["hit"] += 1
    return found


def write_entry(kind: str, key: str, form: int, field: str, body: Any) -> None:
    """Store ``body`` (JSON data) under ``field`` in the entry ``kind/key``, whole; a failure only costs time."""
    folder = cache_dir()
    assert folder is not None
    store(folder / kind / f"{key}.json", json.dumps({"key": key, "format": form, field: body}))


def describe() -> str:
    """One line for --debug: what the cache did in this command."""
    folder = cache_dir()
    if folder is None:
        return "actgen: cache: off"
    counts = (
        ", ".join(f"{STATS[k]} {k}" for k in ("hit", "miss", "corrupt", "stored", "unstorable") if STATS[k])
        or "not used"
    )
    return f"actgen: cache: {counts} ({folder})"
