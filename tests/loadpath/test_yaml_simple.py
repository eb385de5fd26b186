"""The top lines of a bulk-read file read without libyaml (``yaml_simple``): the same tree, with
the same lines, as the event way; anything outside its few forms goes the event way."""

from __future__ import annotations

import sys

import pytest
import yaml
from test_yaml_events import ROOT, _both

from actgen.loaders import yaml_events

RUN = "nodes:\n  - {id: a, kind: initial}\n  - {id: b, kind: final}\n"
TOP = [
    # taken by the simple reader
    "activity: a\nlayer: primitive\ndoc: generated activity 0\nlanes: [robot, vision]\n" + RUN,
    "activity: a\n" + RUN + "flow:\n- [a, b]\n- [b, c]\nedges:\nlanes: []\n",
    "n: 1\nf: 0.5\nt: true\nz: null\nd: 2001-12-14\nx: -x\nw: a -b c\ns: [1, no, $p, x.y]\n" + RUN,
    "\n\nactivity: a\n\n" + RUN + "\nempty:\n",
    # left to the event way, which must then read them as it always did
    "activity: a # a comment\n" + RUN,
    "activity: 'a'\n" + RUN,
    "activity: a\nactivity: b\n" + RUN,
    "yes: a\n" + RUN,
    "activity: a \n" + RUN,
    "activity:  a\n" + RUN,
    "activity: a: b\n" + RUN,
    "activity: - a\n" + RUN,
    "doc: text\n  going on\n" + RUN,
    "activity: a\n---\n" + RUN,
    "activities:\n  - activity: a\n    " + RUN.replace("\n  ", "\n      "),
    "nodes:\n  - {id: a}\n  - id: b\n    kind: final\n",
    "lanes: [a,b]\n" + RUN,
    "lanes: [a, [b]]\n" + RUN,
    "\tactivity: a\n" + RUN,
    "activity: a\n" + RUN + "  - {id: c, kind: final}\n  - [x]\n",
]


@pytest.mark.parametrize("text", TOP)
def test_top_lines_read_the_same_both_ways(text):
    fast, full = _both(text)
    assert fast == full


def _simple(text: str):
    taken = []
    real = yaml_events.simple_root

    def spy(*args):
        root = real(*args)
        taken.append(root is not None)
        return root

    yaml_events.simple_root = spy
    try:
        yaml_events.parse_tree("t.yaml", text, plain_items=True)
    except (yaml_events.YamlTreeError, yaml.YAMLError):
        pass  # refused or malformed the event way: the simple reader left it
    finally:
        yaml_events.simple_root = real
    return taken == [True]


def test_the_simple_forms_are_read_without_libyaml_and_the_others_are_not():
    assert [_simple(text) for text in TOP] == [True] * 4 + [False] * (len(TOP) - 4)


def test_a_generated_library_file_is_read_without_libyaml():
    sys.path.insert(0, str(ROOT / "benchmarks"))
    from bench_load import flow_yaml, library_activity

    text = flow_yaml(library_activity(3, 46))
    assert _simple(text)
    tree = yaml_events.parse_tree("t.yaml", text, plain_items=True)
    assert tree.line == 1 and tree.line_of("nodes") == 7 and tree["nodes"].line == 8
    assert tree["lanes"] == ["robot", "vision"] and tree["lanes"].item_lines == [6, 6]
    assert tree["flow"].item_lines == [59, 60] and len(tree["nodes"]) == 50
