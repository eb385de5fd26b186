"""Safe YAML reading that keeps line numbers and refuses what model files never need.

The tree is built in one pass over libyaml's events (``yaml_events``): plain dicts and lists that
remember the line of every key and item, so that each later error can name file and line. Anchors
and aliases are refused (the alias-bomb defence), as are tags that construct Python objects. Here:
the size limit and the decoding of the bytes, and PyYAML's errors turned into diagnostics.
"""

from __future__ import annotations

from typing import Any

import yaml

from actgen.errors import Diagnostic, SourceLocation
from actgen.loaders.limited import LIMIT_HINT, human_size, max_model_bytes
from actgen.loaders.yaml_events import YamlTreeError, YList, YMap, parse_tree

__all__ = ["YList", "YMap", "YamlTreeError", "load_tree", "located", "plain", "read_text", "single_name"]


def plain(value: Any) -> Any:
    """Strip line bookkeeping so values are ordinary dicts and lists."""
    if isinstance(value, dict):
        return {str(k): plain(v) for k, v in value.items()}
    if isinstance(value, list):
        return [plain(v) for v in value]
    return value


def read_text(path: str, data: bytes) -> str:
    """Decode a model file as UTF-8, or fail naming the line of the first bad byte."""
    limit = max_model_bytes()
    if len(data) > limit:
        raise YamlTreeError(
            Diagnostic(
                "file-too-large",
                f"model file is {human_size(len(data))}; YAML model files are limited to {human_size(limit)}",
                SourceLocation(path),
                hint=f"{LIMIT_HINT}, or split the library into several files",
            )
        )
    try:
        text = data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        line = data[: exc.start].count(b"\n") + 1
        raise YamlTreeError(
            Diagnostic(
                "encoding",
                f"not UTF-8 text: byte 0x{data[exc.start]:02x} cannot be decoded",
                SourceLocation(path, line),
            )
        ) from None
    if not text.strip():
        raise YamlTreeError(Diagnostic("empty-file", "the file is empty", SourceLocation(path, 1)))
    return text


def load_tree(path: str, text: str, plain_items: bool = False) -> Any:
    """Parse YAML text into YMap/YList/scalars with line numbers (one pass, see yaml_events;
    ``plain_items`` as ``parse_tree`` takes it)."""
    try:
        root = parse_tree(path, text, plain_items=plain_items)
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        line = mark.line + 1 if mark else None
        problem = exc.problem or exc.context or "malformed YAML"
        if exc.context and exc.context_mark and exc.problem_mark and exc.context_mark.line != exc.problem_mark.line:
            problem += f" ({exc.context} that starts at line {exc.context_mark.line + 1})"
        raise YamlTreeError(
            Diagnostic("yaml-syntax", f"malformed YAML: {problem}", SourceLocation(path, line))
        ) from None
    except yaml.YAMLError as exc:
        raise YamlTreeError(Diagnostic("yaml-syntax", f"malformed YAML: {exc}", SourceLocation(path))) from None
    if root is None:
        raise YamlTreeError(Diagnostic("empty-file", "the file holds no YAML document", SourceLocation(path, 1)))
    return root


def located(entry: dict, line: int) -> YMap:
    """A one-line mapping as the event pass makes it: the mapping and each key at ``line``."""
    located = YMap(entry)
    located.line = line
    located.key_lines = dict.fromkeys(entry, line)
    return located


def single_name(name: str, line: int) -> YMap:
    """``- x`` where a mapping with a name is expected (a lane, a parameter): ``{name: x}`` at its line."""
    entry = YMap(name=name)
    entry.line = line
    entry.key_lines = {"name": line}
    return entry
