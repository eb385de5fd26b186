"""A language grammar's LALR tables kept in the user cache, as JSON, so a command pays their
construction (0.1-0.3 s per grammar) once per grammar and lark version, not once per process.

lark's own ``cache=`` option pickles, and actgen's caches never unpickle: a planted entry could run
code. Here the tables lark would pickle (``Lark.memo_serialize``) are written as JSON, integer-keyed
tables tagged so they decode to the same dicts, and read back with lark's own loader
(``Lark._load_from_dict``, what lark's standalone parsers use). The entry's name and its ``key``
field are a hash of the grammar text, the lark and Python versions and this format, so an edited
grammar or an upgraded lark misses; an entry that does not decode, whose key does not match, or
that lark cannot load is ignored and rebuilt. Like the load cache (``loaders.cache``) the folder is
trusted as the rest of the user's home: an entry can at worst describe another grammar, which
whoever can write there could also do by editing the installed grammar files.

A miss builds the tables, stores them and then loads them exactly as a hit does, so both paths
give the same parser. Off with ``ACTGEN_CACHE=off`` or ``--no-cache``: built in every process.
"""

from __future__ import annotations

import hashlib
import json
import sys
from pathlib import Path
from typing import Any

from actgen.loaders.cache import cache_dir, store

FORMAT = 1
FOLDER = "grammars"
_INT_KEYS = "#int"  # a dict with integer keys (parse states, token numbers), written as [[key, value], ...]
_BASE = {"parser": "lalr", "maybe_placeholders": True}  # the options the tables depend on


def parser(path: Path, **load_options: Any) -> Any:
    """lark's LALR parser for the grammar at ``path``; ``load_options`` are those lark allows when
    loading tables (``propagate_positions``, ``transformer``, ``_plugins``)."""
    from lark import Lark

    text = path.read_text(encoding="utf-8")
    folder = cache_dir()
    if folder is None:
        return Lark(text, **_BASE, **load_options)
    key = _key(text)
    entry = folder / FOLDER / key[:2] / f"{key}.json"
    loaded = _read(entry, key, load_options)
    if loaded is not None:
        return loaded
    tables = _tables(Lark(text, **_BASE))
    store(entry, json.dumps({"key": key, "format": FORMAT, "tables": _encode(tables)}, separators=(",", ":")))
    return _load(tables, load_options)


def _key(text: str) -> str:
    import lark

    digest = hashlib.blake2b(digest_size=20)
    digest.update(f"{FORMAT}\0{lark.__version__}\0{sys.version_info[:2]}\0{sorted(_BASE.items())}\0".encode())
    digest.update(text.encode("utf-8"))
    return digest.hexdigest()


def _tables(built: Any) -> dict[str, Any]:
    from lark.grammar import Rule
    from lark.lexer import TerminalDef

    data, memo = built.memo_serialize([TerminalDef, Rule])
    return {"data": data, "memo": memo}


def _load(tables: dict[str, Any], load_options: dict[str, Any]) -> Any:
    from lark import Lark

    return Lark._load_from_dict(tables["data"], tables["memo"], **load_options)


def _read(entry: Path, key: str, load_options: dict[str, Any]) -> Any:
    """The parser from the entry, or None (missing, damaged, foreign or not loadable)."""
    from lark.exceptions import LarkError

    try:
        raw = entry.read_bytes()
    except OSError:
        return None
    try:
        found = json.loads(raw, object_hook=_decode)
        if found["key"] != key or found["format"] != FORMAT:
            raise ValueError("another entry")
        return _load(found["tables"], load_options)
    except (ValueError, KeyError, TypeError, AttributeError, IndexError, AssertionError, RecursionError, LarkError):
        return None


def _encode(value: Any) -> Any:
    """JSON for lark's serialised tables: dicts keyed by integers tagged, tuples as lists."""
    if isinstance(value, dict):
        if value and all(isinstance(k, int) for k in value):
            return {_INT_KEYS: [[k, _encode(v)] for k, v in value.items()]}
        if all(isinstance(k, str) for k in value):
            return {k: _encode(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_encode(v) for v in value]
    if value is None or isinstance(value, (str, int, float, bool)):
        return value
    raise TypeError(f"lark tables hold a {type(value).__name__}, which JSON cannot keep")


def _decode(obj: dict[str, Any]) -> Any:
    if len(obj) == 1 and _INT_KEYS in obj:
        return {int(k): v for k, v in obj[_INT_KEYS]}
    return obj
