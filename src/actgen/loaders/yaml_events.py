"""YAML text to YMap/YList/scalars in one pass over the parser's events, lines taken from them.

PyYAML's ``compose`` builds a node graph first (for 100,000 model nodes: 500 MiB and a third of
the load), which a second pass then turned into our tree. Here libyaml's events are consumed as
they come: each mapping, sequence, key and item takes its line from the event's start mark, and
what model files never need is refused at the event that brings it: anchors and aliases (the
alias-bomb defence), merge keys, tags that construct Python objects, nesting deeper than
``MAX_DEPTH``. Plain scalars are typed as PyYAML's SafeLoader types them (YAML 1.1 resolvers).
"""

from __future__ import annotations

from functools import lru_cache
from typing import Any

import yaml
from yaml.composer import ComposerError
from yaml.constructor import ConstructorError, SafeConstructor

from actgen.errors import ActgenError, ControlSignal, Diagnostic, SourceLocation
from actgen.loaders.yaml_lines import MARK, Run, find_runs
from actgen.loaders.yaml_rows import Columned
from actgen.loaders.yaml_simple import simple_root

try:  # the C parser is 5-10 times faster on big files
    from yaml import CSafeLoader as _Loader
except ImportError:  # pragma: no cover - PyYAML without libyaml
    from yaml import SafeLoader as _Loader  # type: ignore[assignment]

STR_TAG = "tag:yaml.org,2002:str"
MAP_TAG = "tag:yaml.org,2002:map"
SEQ_TAG = "tag:yaml.org,2002:seq"
MERGE_TAG = "tag:yaml.org,2002:merge"
MAX_DEPTH = 200  # models nest about 6 deep; 20,000 brackets must not exhaust the stack later
# Plain scalars that start with none of these can only be strings (YAML 1.1 core resolvers).
_MAYBE_TYPED = frozenset("0123456789+-.~<=nNtTfFyYoO")
_RESOLVERS = yaml.resolver.Resolver.yaml_implicit_resolvers
_SCALARS: dict[tuple[str, str], Any] = {}
_CONSTRUCTOR = SafeConstructor()


class YMap(dict):
    """A mapping that remembers its own line and the line of each key (1-based). Slots, not an
    instance dict: 200 bytes instead of 550 a mapping; unset, ``line`` is 0 and no key has one."""

    __slots__ = ("line", "key_lines")
    line: int
    key_lines: dict[str, int]

    def __getattr__(self, name: str) -> Any:  # only reached for a slot never set
        if name == "line":
            return 0
        if name == "key_lines":
            return {}
        raise AttributeError(name)

    def line_of(self, key: str) -> int:
        return self.key_lines.get(key, self.line)


class YList(list):
    """A sequence that remembers its own line and each item's line (1-based); slots as YMap."""

    __slots__ = ("line", "item_lines")
    line: int
    item_lines: list[int]

    def __getattr__(self, name: str) -> Any:  # only reached for a slot never set
        if name == "line":
            return 0
        if name == "item_lines":
            return []
        raise AttributeError(name)

    def line_of(self, index: int) -> int:
        return self.item_lines[index] if index < len(self.item_lines) else self.line


class Rows(YList):
    """An activity's ``nodes`` or ``edges`` read in bulk as one big run, kept as columns (``run``,
    ``yaml_rows.Columned``): it holds no items until ``as_list`` makes them. Only the model loader
    meets one (``parse_tree(plain_items=True)``), and reads its columns or asks for the list."""

    __slots__ = ("run",)
    run: Columned

    def as_list(self) -> YList:
        """The plain dicts, as the dict way decodes them, in a YList at the same lines."""
        items = YList(self.run.dicts())
        items.line, items.item_lines = self.line, self.item_lines
        return items


def placed(items: list | Columned, lines: list[int], line: int, key: Any) -> YList:
    """A run's items as the list under ``key`` (at ``line``): columns only for nodes and edges."""
    if items.__class__ is Columned and key in _ROW_KEYS:
        found: YList = Rows()
        found.run = items
    else:
        found = YList(items.dicts() if items.__class__ is Columned else items)
    found.line, found.item_lines = line, list(lines)
    return found


_ROW_KEYS = frozenset({"nodes", "edges"})


class YamlTreeError(ActgenError):
    def __init__(self, diagnostic: Diagnostic):
        self.diagnostic = diagnostic
        super().__init__(diagnostic.format())


@lru_cache(maxsize=4096)
def _plain_tag(value: str) -> str:
    """The YAML 1.1 tag of a plain scalar, as PyYAML's SafeLoader would resolve it."""
    for tag, regexp in _RESOLVERS.get(value[0] if value else "", ()):
        if regexp.match(value):
            return tag
    return STR_TAG


class _Tree:
    """The state of one pass: a stack of open containers, each with the key waiting for its value."""

    def __init__(self, path: str, runs: list[Run] | None = None):
        self.path = path
        self.runs = runs  # the runs of one-line items read beforehand, by placeholder number
        self.taken = 0
        # frames: [container, pending key (maps), pending key line]
        self.stack: list[list[Any]] = []
        self.root: Any = None

    def take(self, placeholder: str) -> Run:
        """The run a placeholder stands for; a placeholder met twice or anywhere but as an item
        of a list means the text was not what the bulk read assumed."""
        try:
            index = int(placeholder[1:])
            run = self.runs[index]
        except (ValueError, IndexError):
            raise _NotPlain() from None
        if self.stack and self.stack[-1][0].__class__ is Rows:
            self.stack[-1][0] = self.stack[-1][0].as_list()  # a second run in the same list
        if run is None or not self.stack or self.stack[-1][0].__class__ is not YList:
            raise _NotPlain()
        self.runs[index] = None
        self.taken += 1
        return run

    def fail(self, code: str, message: str, mark: Any) -> YamlTreeError:
        return YamlTreeError(
            Diagnostic(code, message, SourceLocation(self.path, mark.line + 1 if mark is not None else None))
        )

    def scalar(self, event: Any) -> Any:
        tag, value = event.tag, event.value
        if tag is None or tag == "!":
            if not event.implicit[0]:
                return value
            tag = _plain_tag(value) if not value or value[0] in _MAYBE_TYPED else STR_TAG
        if tag == STR_TAG:
            return value
        if tag == MERGE_TAG and self.stack and self.stack[-1][1] is _NO_KEY and self.stack[-1][0].__class__ is YMap:
            raise self.fail("yaml-alias", "YAML merge keys ('<<') are not allowed in model files", event.start_mark)
        key = (tag, value)
        try:
            return _SCALARS[key]
        except KeyError:
            pass
        try:
            result = _CONSTRUCTOR.construct_object(
                yaml.ScalarNode(tag, value, event.start_mark, event.end_mark, event.style)
            )
        except ConstructorError as exc:
            raise self.fail("yaml-syntax", f"unsupported YAML value: {exc.problem}", event.start_mark) from None
        if result.__class__ in (int, float, bool, type(None)) and len(_SCALARS) < 65536:
            _SCALARS[key] = result  # immutable and repeated a lot in models: built once
        return result

    def add(self, value: Any, event: Any, line: int) -> None:
        """Place a finished value: the root, the next item of a list, or a key or value of a map."""
        if not self.stack:
            self.root = value
            return
        frame = self.stack[-1]
        container = frame[0]
        if container.__class__ is Rows:  # an item after a run: the list is made of items after all
            container = frame[0] = container.as_list()
        if container.__class__ is YList:
            container.append(value)
            container.item_lines.append(line)
        elif frame[1] is _NO_KEY:
            self.key(frame, value, event, line)
        else:
            container[frame[1]] = value
            container.key_lines[frame[1]] = frame[2]
            frame[1] = _NO_KEY

    def key(self, frame: list[Any], value: Any, event: Any, line: int) -> None:
        is_scalar = event.__class__ is yaml.ScalarEvent
        if not is_scalar or not isinstance(value, (str, int, float, bool)):
            raise self.fail("yaml-syntax", "mapping keys must be plain scalars", event.start_mark)
        # a key is a name: YAML 1.1 reads `on:`, `off:`, `yes:`, `no:` as booleans, so keep the text as written
        key = value if value.__class__ is str else event.value if isinstance(value, bool) else str(value)
        if key in frame[0]:
            raise self.fail("duplicate-key", f"key {key!r} appears twice in one mapping", event.start_mark)
        frame[1], frame[2] = key, line

    def open(self, container: Any, event: Any, default_tag: str) -> None:
        if event.tag is not None and event.tag != "!" and event.tag != default_tag:
            raise self.fail("yaml-syntax", f"unsupported YAML tag {event.tag!r}", event.start_mark)
        if len(self.stack) >= MAX_DEPTH:
            raise self.fail("yaml-syntax", f"YAML nesting is too deep (more than {MAX_DEPTH} levels)", event.start_mark)
        container.line = event.start_mark.line + 1
        self.stack.append([container, _NO_KEY, 0, event])


_NO_KEY = object()


class _NotPlain(ControlSignal):
    """The one-line read does not hold for this text: read it the full way."""


class _Typing:
    """How the bulk read (``yaml_lines``) types what it found, as the event pass would."""

    @staticmethod
    def is_name(key: str) -> bool:
        """Whether a key reads as a name; remembered, since keys repeat on every line."""
        if key in _NAME_KEYS:
            return True
        if _plain_tag(key) not in _KEY_TAGS:
            return False
        if len(_NAME_KEYS) < 4096:
            _NAME_KEYS.add(key)
        return True

    @staticmethod
    def values(values: set[str]) -> dict[str, Any]:
        """The values among ``values`` that YAML 1.1 reads as something other than text."""
        retyped = {}
        for value in values:
            if value[0] in _MAYBE_TYPED:
                typed = _plain_value(value)
                if typed.__class__ is not str:
                    retyped[value] = typed
        return retyped


_KEY_TAGS = frozenset({STR_TAG, "tag:yaml.org,2002:bool"})
_NAME_KEYS: set[str] = set()  # keys seen to read as text (or as a boolean, whose text is kept)


def _plain_value(value: str) -> Any:
    tag = _plain_tag(value)
    if tag == STR_TAG:
        return value
    key = (tag, value)
    found = _SCALARS.get(key, _SCALARS)
    if found is _SCALARS:
        found = _CONSTRUCTOR.construct_object(yaml.ScalarNode(tag, value))  # a number, bool, null or date
        if found.__class__ in (int, float, bool, type(None)) and len(_SCALARS) < 65536:
            _SCALARS[key] = found
    return found


def _activity_list(stack: list[list[Any]]) -> bool:
    """Whether the open list is a key's value in the root mapping or in an item of its
    ``activities`` (where an activity's nodes and edges are: ``placed`` picks them by key)."""
    depth = len(stack)
    if depth < 2 or stack[-2][0].__class__ is not YMap:
        return False
    return depth == 2 or (depth == 4 and stack[0][1] == "activities" and stack[1][0].__class__ is YList)


def _content(tree: _Tree, get: Any) -> bool:
    """Consume the events of one document's content (after DocumentStart); True when that
    included the DocumentEnd (a document with no content)."""
    scalar_event, map_start, seq_start = yaml.ScalarEvent, yaml.MappingStartEvent, yaml.SequenceStartEvent
    map_end, seq_end = yaml.MappingEndEvent, yaml.SequenceEndEvent
    stack = tree.stack
    while True:
        event = get()
        kind = event.__class__
        if kind is scalar_event:
            if event.anchor is not None:
                raise tree.fail(
                    "yaml-alias", "YAML anchors and aliases are not allowed in model files", event.start_mark
                )
            value = event.value
            if value[:1] == MARK and tree.runs is not None and event.implicit[0] and event.tag is None:
                items, lines = tree.take(value)
                container = stack[-1][0]
                if items.__class__ is Columned:
                    if not container and _activity_list(stack):
                        stack[-1][0] = placed(items, lines, container.line, stack[-2][1])
                        continue
                    items = items.dicts()
                container.extend(items)
                container.item_lines.extend(lines)
            else:
                tree.add(tree.scalar(event), event, event.start_mark.line + 1)
        elif kind is map_start or kind is seq_start:
            if event.anchor is not None:
                raise tree.fail(
                    "yaml-alias", "YAML anchors and aliases are not allowed in model files", event.start_mark
                )
            if kind is map_start:
                container: Any = YMap()
                container.key_lines = {}
                tree.open(container, event, MAP_TAG)
            else:
                container = YList()
                container.item_lines = []
                tree.open(container, event, SEQ_TAG)
        elif kind is map_end or kind is seq_end:
            container, _key, _line, start = stack.pop()
            tree.add(container, start, container.line)
            if not stack:
                return False
        elif kind is yaml.AliasEvent:
            raise tree.fail("yaml-alias", "YAML anchors and aliases are not allowed in model files", event.start_mark)
        else:  # DocumentEnd of an empty document
            return True
        if not stack:  # a scalar document
            return False


def parse_tree(path: str, text: str, one_line_items: bool = True, plain_items: bool = False) -> Any:
    """The document of ``text`` as YMap/YList/scalars (None for an empty stream); PyYAML's
    ``MarkedYAMLError`` for malformed text, ``YamlTreeError`` for what models never hold.
    ``plain_items``: the one-line mappings read in bulk stay plain dicts (the C decoder makes them
    a third faster than through a hook), each at the line its list gives (``item_lines``), for a
    reader that takes them so (the model loader, ``yaml_loader``)."""
    found = find_runs(text) if one_line_items else None
    runs = found[1].decode(dict if plain_items else YMap, YList, _Typing) if found is not None else None
    if found is not None and runs is not None:
        root = simple_root(
            found[0], runs, YMap, YList, _plain_value, placed
        )  # a generated file's top lines, no libyaml
        if root is not None:
            return root
        try:
            tree = _Tree(path, runs)
            root = _parse(tree, found[0])
            if tree.taken == len(runs):
                return root
        except (_NotPlain, yaml.YAMLError, YamlTreeError):
            pass  # the full way below says what is wrong, with libyaml's own words
    return _parse(_Tree(path), text)


def _parse(tree: _Tree, text: str) -> Any:
    loader = _Loader(text)
    try:
        get = loader.get_event
        get()  # StreamStart
        start = get()
        if start.__class__ is yaml.StreamEndEvent:
            return None
        if not _content(tree, get):
            get()  # DocumentEnd: libyaml closes what it opened
        following = get()
        if following.__class__ is not yaml.StreamEndEvent:
            raise ComposerError(
                "expected a single document in the stream",
                start.start_mark,
                "but found another document",
                following.start_mark,
            )
        return tree.root
    finally:
        loader.dispose()
