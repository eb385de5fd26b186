"""The one-pass event builder gives the values PyYAML's SafeLoader gives and the lines of the node
graph it no longer builds, and refuses what model files never hold at the event that brings it."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml

from actgen.loaders.yaml_events import parse_tree
from actgen.loaders.yaml_tree import YamlTreeError, YList, YMap, load_tree

ROOT = Path(__file__).resolve().parents[2]
FILES = sorted(p for folder in ("activity_models", "tests/data") for p in (ROOT / folder).rglob("*.yaml"))


def _reference(node: yaml.Node):
    """(value, line, lines of keys or items) from PyYAML's composed node graph."""
    if isinstance(node, yaml.MappingNode):
        return (
            {k.value: _reference(v) for k, v in node.value},
            node.start_mark.line + 1,
            {k.value: k.start_mark.line + 1 for k, _ in node.value},
        )
    if isinstance(node, yaml.SequenceNode):
        return (
            [_reference(v) for v in node.value],
            node.start_mark.line + 1,
            [v.start_mark.line + 1 for v in node.value],
        )
    return None


def _same_lines(tree, node: yaml.Node, where: str) -> None:
    if isinstance(node, yaml.MappingNode):
        assert isinstance(tree, YMap) and tree.line == node.start_mark.line + 1, where
        for key, value in node.value:
            assert tree.line_of(str(key.value)) == key.start_mark.line + 1, f"{where}.{key.value}"
            _same_lines(tree[str(key.value)], value, f"{where}.{key.value}")
    elif isinstance(node, yaml.SequenceNode):
        assert isinstance(tree, YList) and tree.line == node.start_mark.line + 1, where
        assert tree.item_lines == [v.start_mark.line + 1 for v in node.value], where
        for index, value in enumerate(node.value):
            _same_lines(tree[index], value, f"{where}[{index}]")


def _loadable(path: Path) -> bool:
    try:
        load_tree(str(path), path.read_text(encoding="utf-8"))
    except (YamlTreeError, UnicodeDecodeError):
        return False
    return True


@pytest.mark.parametrize("path", [p for p in FILES if _loadable(p)], ids=lambda p: str(p.relative_to(ROOT)))
def test_values_and_lines_match_pyyaml(path):
    text = path.read_text(encoding="utf-8")
    tree = load_tree(str(path), text)
    expected = yaml.load(text, Loader=yaml.CSafeLoader)
    assert _plain(tree) == _plain_keys(expected)
    _same_lines(tree, yaml.compose(text, Loader=yaml.CSafeLoader), path.name)


def _plain(value):
    if isinstance(value, dict):
        return {k: _plain(v) for k, v in value.items()}
    if isinstance(value, list):
        return [_plain(v) for v in value]
    return value


def _plain_keys(value):
    """SafeLoader's values, keys as the model reads them (text as written for on/off/yes/no, str otherwise)."""
    if isinstance(value, dict):
        return {
            (k if isinstance(k, str) else str(k) if not isinstance(k, bool) else k): _plain_keys(v)
            for k, v in value.items()
        }
    if isinstance(value, list):
        return [_plain_keys(v) for v in value]
    return value


def test_scalars_are_typed_as_yaml_1_1_types_them():
    text = "a: [1, -2, 0x1f, 1_000, 1.5, .5, 1e3, 2.5e-3, .inf, -.inf, ~, "
    text += "null, true, yes, off, 'yes', \"1\", 12:30, x1, -x]\n"
    tree = load_tree("t.yaml", text)
    assert tree["a"][:11] == yaml.safe_load(text)["a"][:11]
    assert tree["a"][11:] == [None, True, True, False, "yes", "1", 750, "x1", "-x"]


def test_yes_no_keys_keep_their_text():
    assert list(load_tree("t.yaml", "on: 1\nno: 2\n3: x\n")) == ["on", "no", "3"]


@pytest.mark.parametrize(
    ("text", "code", "line", "words"),
    [
        ("a: 1\nb: &x 2\nc: *x\n", "yaml-alias", 2, "anchors and aliases"),
        ("a: 1\nb:\n  - *x\n", "yaml-alias", 3, "anchors and aliases"),  # an alias to nothing: the same refusal
        ("a: {x: 1}\nb:\n  <<: {y: 2}\n", "yaml-alias", 3, "merge keys"),
        ("a: !!python/object:os.system x\n", "yaml-syntax", 1, "unsupported YAML value"),
        ("a: !!set {x, y}\n", "yaml-syntax", 1, "unsupported YAML tag"),
        ("a: 1\na: 2\n", "duplicate-key", 2, "appears twice"),
        ("? [a, b]\n: 1\n", "yaml-syntax", 1, "mapping keys must be plain scalars"),
        ("a: 1\n---\nb: 2\n", "yaml-syntax", 2, "but found another document"),
        ("a: [1, 2\n", "yaml-syntax", 2, "malformed YAML"),
        ("activities: " + "[" * 300 + "]" * 300 + "\n", "yaml-syntax", 1, "nesting is too deep"),
        ("activities: " + "[" * 20_000 + "]" * 20_000 + "\n", "yaml-syntax", 1, "nesting depth"),  # libyaml stops first
    ],
)
def test_what_models_never_hold_is_refused_with_its_line(text, code, line, words):
    with pytest.raises(YamlTreeError) as refused:
        load_tree("bad.yaml", text)
    diagnostic = refused.value.diagnostic
    assert (diagnostic.code, diagnostic.location.line) == (code, line) and words in diagnostic.message, diagnostic


def test_an_empty_document_holds_nothing():
    for text in ("# only a comment\n", "---\n...\n"):
        with pytest.raises(YamlTreeError) as refused:
            load_tree("e.yaml", text)
        assert refused.value.diagnostic.code == "empty-file"


def test_a_scalar_document_is_its_value():
    assert load_tree("s.yaml", "just text\n") == "just text"
    assert load_tree("s.yaml", "--- 42\n") == 42


# --- the one-line read gives what the full way gives -------------------------------------------

TRICKY = [
    "nodes:\n  - {id: a, kind: action, op: w}\n  - {id: b, kind: final}\n",
    "flow:\n  - [start, a, b, done]\n  - [x, y]\n",
    # the same lines inside a block scalar
    "doc: |\n  - {id: a, kind: b}\n  - [x, y]\nnodes:\n  - {id: a, kind: initial}\n",
    "doc: >\n  - {id: a, kind: b}\nn:\n  - {id: a}\n",
    'doc: "text\n  - {id: a}\n  more"\nn:\n  - {id: a}\n',  # inside a quoted scalar
    "doc: plain text\n  - {id: a, kind: b}\nn:\n  - {id: z}\n",  # a plain scalar going on
    "n:\n  - {id: a, id: b}\n",  # a duplicate key: refused by the full way
    "n:\n  - {null: a}\n",  # a key that is not a name
    "n:\n  - {on: 1, yes: y, off: 0x1f, n: ~}\n",
    "n:\n  - {a: 1, b: -2, c: 1.5, d: .5, e: 1e3, f: .inf, g: -.inf, h: true, i: No}\n",
    "n:\n  - {j: 2001-12-14, k: 1_000, l: 0o17, m: 0b11, o: 190:20:30}\n",
    "n:\n  - {a: $x, b: x.y, c: -x, d: +1, e: a-b}\n",
    "n:\n  - {a: 1} # a comment\n  - {a: 2}\n",
    "n:\n\t- {a: 1}\n",  # a tab: a syntax error either way
    "n:\n  - {a: 1}\r\n  - {a: 2}\r\n",
    "n:\n  - {a: 1}\nm: &x 3\n",  # an anchor after fast lines
    "n:\n  - {a: 1}\n  - {a: 1, b: [x]}\n  - [1, 2]\n  - {a: }\n",
    "x: [\n- {a: 1}\n]\n",
    "- {a: 1}\n- {a: 2}\n",
    "n:\n- {a: 1}\n- [a, b]\n-  {a: 1}\n - {a: 1}\n",
    "n:\n  - {a: \ue0000}\n",
    "n:\n  - {a: 1}\n---\n  - {a: 2}\n",
    # the bulk read of runs (yaml_lines): what its wider line pattern must still refuse or type
    "a: 1\rn:\n  - {id: x}\n  - {id: y}\n",  # a lone CR is a YAML line break: lines as libyaml counts them
    "a: 1\u2028n:\n  - {id: x}\n",
    "n:\n  - {a: b,c}\n  - {a: b:c}\n",
    "n:\n  - {a:  b}\n  - {a: b,  c: d}\n  - {a:b}\n",
    "n:\n  - [a: b]\n  - [a,b]\n",
    "n:\n  - {a: b, }\n  - [a, , b]\n  - {, a: b}\n",
    "n:\n  - {a: -}\n  - [--x, +]\n  - {a: -.inf, b: +.5}\n",
    "n:\n  - {1a: b}\n  - {a.b: c}\n",
    "n:\n  - [a, b]\n  - [0.5, yes, No, 0x1f, 2001-12-14]\n  - [null, Null, x]\n",
    "n:\n  - {a: 1}\n  # a comment\n  - {a: 2}\n  - [x]\n    - {b: 3}\n  - {c: 4}\n\n  - {d: 5}\n",
    "n:\n  - {a: 1}\r\n  - {a: 2}\r\nm:\r\n  - [x, y]\r\n",
    "n:\n  - {id: a, kind: action, op: w, lane: l, duration: 0.5}\n  - {id: b, kind: fork, lane: l}\n",
    "d: |\n  - {a: 1}\n  - {a: 2}\nn:\n  - {a: 3}\n",
]


def _both(text: str):
    outcomes = []
    for fast in (True, False):
        try:
            tree = parse_tree("t.yaml", text, one_line_items=fast)
            outcomes.append(("ok", _plain(tree), _lines(tree)))
        except YamlTreeError as exc:
            outcomes.append(("refused", exc.diagnostic))
        except yaml.YAMLError as exc:
            outcomes.append(("malformed", str(exc)))
    return outcomes


def _lines(tree):
    if isinstance(tree, YMap):
        return (tree.line, {k: tree.line_of(k) for k in tree}, {k: _lines(v) for k, v in tree.items()})
    if isinstance(tree, YList):
        return (tree.line, list(tree.item_lines), [_lines(v) for v in tree])
    return None


@pytest.mark.parametrize("text", TRICKY)
def test_tricky_texts_read_the_same_both_ways(text):
    fast, full = _both(text)
    assert fast == full


@pytest.mark.parametrize("path", FILES, ids=lambda p: str(p.relative_to(ROOT)))
def test_every_shipped_and_test_file_reads_the_same_both_ways(path):
    fast, full = _both(path.read_text(encoding="utf-8", errors="replace"))
    assert fast == full


def test_generated_big_models_read_the_same_both_ways():
    import sys

    sys.path.insert(0, str(ROOT / "benchmarks"))
    from bench_load import flow_yaml, library_activity, sequential

    for document in (sequential(300), library_activity(7, 46)):
        fast, full = _both(flow_yaml(document))
        assert fast == full and fast[0] == "ok"
