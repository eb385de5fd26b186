"""``cad view`` explains its marks and keeps its axes readable: a legend names the selected
vertices, the sampled feature points and the frame axes; each axis has at most a few ticks; the
skill labels sit on a white box above their pose (never hidden inside a block)."""

from __future__ import annotations

import re

import pytest

pytestmark = pytest.mark.cad


def test_view_has_a_legend_few_ticks_and_labels_on_white(demo):
    done = demo["runs"]["view_svg"]  # the shipped annotated file with its session (the demo batch)
    assert done.returncode == 0, done.stderr
    svg = demo["svg"].read_text(encoding="utf-8")
    texts = [t.strip() for t in re.findall(r"<text[^>]*>([^<]*)</text>", svg)]
    for entry in ("selected vertex", "sampled feature point", "frame x axis", "frame y axis", "frame z axis"):
        assert entry in texts
    numbers = [t for t in texts if re.fullmatch(r"[−-]?\d+\.\d+", t)]
    assert 0 < len(numbers) <= 2 * 3 * 5  # two panels, three axes, at most five ticks each
    assert "2.place" in texts and svg.count('style="fill: #ffffff; opacity: 0.85') >= 1
