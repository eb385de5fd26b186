"""The UML activity diagram of one activity, with its swimlanes as columns.

UML shapes: initial (filled dot), activity final (bull's eye), flow final (circled X), fork and
join (black bars spanning the nodes they connect), decision and merge (diamonds), actions
(rounded boxes with op and duration), calls (rounded boxes with the rake symbol and the callee),
send (pentagon) and accept (notched box). Control flows are solid, object flows dashed with their
pins; guards are written ``[guard]`` next to the edge's start.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Callable

from matplotlib.axes import Axes
from matplotlib.figure import Figure
from matplotlib.patches import Circle, FancyArrowPatch, FancyBboxPatch, Polygon, Rectangle

from actgen.diagrams.layout import HEADER, MARGIN, Layout, Place, layout
from actgen.diagrams.output import new_figure, save_figure
from actgen.errors import InputError
from actgen.model.elements import Activity, Edge, Node, NodeKind, is_boundary_ref

MAX_DIAGRAM_NODES = 2000

BOX_W, BOX_H = 2.1, 0.62
PARAM_W, PARAM_H = 1.5, 0.34
DIAMOND = 0.26
DOT = 0.13
BAR_H = 0.08
FILL = {"action": "#fdf6e3", "call": "#eaf1fb", "param": "#ffffff"}


def _fmt_duration(node: Node) -> str:
    if node.duration is None:
        return ""
    if isinstance(node.duration, (int, float)):
        return f" · {node.duration:g} s"
    return f" · {node.duration} s"


class _Painter:
    """Draws one layout; ``anchors`` remembers each shape's top and bottom for the edges."""

    def __init__(self, axes: Axes, plan: Layout):
        self.axes = axes
        self.plan = plan
        self.half_width: dict[str, float] = {}
        self.half_height: dict[str, float] = {}
        self.bar_span: dict[str, tuple[float, float]] = {}

    def text(self, x: float, y: float, text: str, **style) -> None:
        # parse_math off: model text is shown as written ("$" never starts matplotlib mathtext)
        self.axes.text(x, y, text, **{"ha": "center", "va": "center", "zorder": 5, "fontsize": 8, "parse_math": False, **style})

    def box(self, node: Node, place: Place, kind: str, subtitle: str) -> None:
        self.axes.add_patch(
            FancyBboxPatch((place.x - BOX_W / 2, place.y - BOX_H / 2), BOX_W, BOX_H, boxstyle="round,pad=0,rounding_size=0.12",
                           facecolor=FILL[kind], edgecolor="#333333", linewidth=0.9, zorder=3)
        )
        self.text(place.x, place.y + 0.11, node.label, fontweight="bold")
        self.text(place.x, place.y - 0.13, subtitle, fontsize=7, color="#444444")
        self.half_width[node.id], self.half_height[node.id] = BOX_W / 2, BOX_H / 2

    def action(self, node: Node, place: Place) -> None:
        self.box(node, place, "action", f"{node.op or ''}{_fmt_duration(node)}")

    def call(self, node: Node, place: Place) -> None:
        self.box(node, place, "call", f"{node.behavior or ''}")
        x, y = place.x + BOX_W / 2 - 0.2, place.y - BOX_H / 2 + 0.1  # the rake: a call behaviour action
        line = dict(color="#333333", linewidth=0.8, zorder=4)
        self.axes.plot([x, x], [y, y + 0.12], **line)
        self.axes.plot([x - 0.06, x + 0.06], [y + 0.06, y + 0.06], **line)
        for dx in (-0.06, 0.06):
            self.axes.plot([x + dx, x + dx], [y, y + 0.06], **line)

    def signal(self, node: Node, place: Place, points: list[tuple[float, float]]) -> None:
        self.axes.add_patch(Polygon([(place.x + dx, place.y + dy) for dx, dy in points], closed=True,
                                    facecolor="#f2f2f2", edgecolor="#333333", linewidth=0.9, zorder=3))
        self.text(place.x, place.y + 0.09, node.label, fontweight="bold")
        self.text(place.x, place.y - 0.14, f"signal {node.signal}", fontsize=7, color="#444444")
        self.half_width[node.id], self.half_height[node.id] = BOX_W / 2, BOX_H / 2

    def send(self, node: Node, place: Place) -> None:
        w, h = BOX_W / 2, BOX_H / 2
        self.signal(node, place, [(-w, -h), (w - 0.25, -h), (w, 0), (w - 0.25, h), (-w, h)])

    def accept(self, node: Node, place: Place) -> None:
        w, h = BOX_W / 2, BOX_H / 2
        self.signal(node, place, [(-w, -h), (w, -h), (w, h), (-w, h), (-w + 0.25, 0)])

    def initial(self, node: Node, place: Place) -> None:
        self.axes.add_patch(Circle((place.x, place.y), DOT, facecolor="black", zorder=3))
        self._small(node, DOT, DOT)

    def final(self, node: Node, place: Place) -> None:
        self.axes.add_patch(Circle((place.x, place.y), DOT + 0.05, facecolor="white", edgecolor="black", linewidth=1.0, zorder=3))
        self.axes.add_patch(Circle((place.x, place.y), DOT - 0.03, facecolor="black", zorder=4))
        self._small(node, DOT + 0.05, DOT + 0.05)
        self.text(place.x + 0.45, place.y, node.label, fontsize=7, color="#555555")

    def flow_final(self, node: Node, place: Place) -> None:
        r = DOT + 0.03
        self.axes.add_patch(Circle((place.x, place.y), r, facecolor="white", edgecolor="black", linewidth=1.0, zorder=3))
        d = r * 0.7
        for sign in (1, -1):
            self.axes.plot([place.x - d, place.x + d], [place.y - sign * d, place.y + sign * d], color="black", linewidth=1.0, zorder=4)
        self._small(node, r, r)

    def diamond(self, node: Node, place: Place) -> None:
        x, y, d = place.x, place.y, DIAMOND
        self.axes.add_patch(Polygon([(x, y + d), (x + d * 1.3, y), (x, y - d), (x - d * 1.3, y)], closed=True,
                                    facecolor="white", edgecolor="black", linewidth=1.0, zorder=3))
        self._small(node, d * 1.3, d)
        self.text(x + d * 1.3 + 0.1, y + 0.12, node.label, fontsize=7, color="#555555", ha="left")

    def bar(self, node: Node, place: Place) -> None:
        neighbours = [e.target for e in self.plan.activity.outgoing(node.id)] + [e.source for e in self.plan.activity.incoming(node.id)]
        xs = [self.plan.places[n].x for n in neighbours if n in self.plan.places] + [place.x]
        lo, hi = min(xs) - 0.35, max(xs) + 0.35
        self.axes.add_patch(Rectangle((lo, place.y - BAR_H / 2), hi - lo, BAR_H, facecolor="black", zorder=3))
        self.half_width[node.id], self.half_height[node.id] = (hi - lo) / 2, BAR_H / 2
        self.bar_span[node.id] = (lo, hi)
        self.text(hi + 0.1, place.y + 0.12, node.label, fontsize=7, color="#555555", ha="left")

    def param(self, place: Place) -> None:
        self.axes.add_patch(Rectangle((place.x - PARAM_W / 2, place.y - PARAM_H / 2), PARAM_W, PARAM_H,
                                      facecolor=FILL["param"], edgecolor="#333333", linewidth=0.8, zorder=3))
        self.text(place.x, place.y, place.key[1:], fontsize=7, fontstyle="italic")
        self.half_width[place.key], self.half_height[place.key] = PARAM_W / 2, PARAM_H / 2

    def _small(self, node: Node, half_w: float, half_h: float) -> None:
        self.half_width[node.id], self.half_height[node.id] = half_w, half_h


SHAPES: dict[NodeKind, Callable[[_Painter, Node, Place], None]] = {
    NodeKind.ACTION: _Painter.action,
    NodeKind.CALL: _Painter.call,
    NodeKind.SEND: _Painter.send,
    NodeKind.ACCEPT: _Painter.accept,
    NodeKind.INITIAL: _Painter.initial,
    NodeKind.FINAL: _Painter.final,
    NodeKind.FLOW_FINAL: _Painter.flow_final,
    NodeKind.DECISION: _Painter.diamond,
    NodeKind.MERGE: _Painter.diamond,
    NodeKind.FORK: _Painter.bar,
    NodeKind.JOIN: _Painter.bar,
}


def _endpoint_x(painter: _Painter, key: str, other_x: float, spread: float) -> float:
    place = painter.plan.places[key]
    if key in painter.bar_span:
        lo, hi = painter.bar_span[key]
        return min(max(other_x, lo + 0.1), hi - 0.1)
    return place.x + spread * painter.half_width.get(key, 0.0) * 0.6


def _spread(index: int, count: int) -> float:
    return 0.0 if count <= 1 else -1.0 + 2.0 * index / (count - 1)


def _draw_edges(painter: _Painter) -> None:
    activity, places, axes = painter.plan.activity, painter.plan.places, painter.axes
    out_index: dict[str, list[int]] = {}
    in_index: dict[str, list[int]] = {}
    for index, edge in enumerate(activity.edges):
        out_index.setdefault(edge.source, []).append(index)
        in_index.setdefault(edge.target, []).append(index)
    for index, edge in enumerate(activity.edges):
        if edge.source not in places or edge.target not in places:
            continue
        source, target = places[edge.source], places[edge.target]
        s_spread = _spread(out_index[edge.source].index(index), len(out_index[edge.source]))
        t_spread = _spread(in_index[edge.target].index(index), len(in_index[edge.target]))
        dashed = edge.source_pin is not None or edge.target_pin is not None or is_boundary_ref(edge.source) or is_boundary_ref(edge.target)
        style = dict(arrowstyle="-|>", mutation_scale=9, color="#1f3864" if dashed else "#222222",
                     linewidth=0.8, linestyle=(0, (4, 2)) if dashed else "-", zorder=2, shrinkA=0, shrinkB=0)
        if index in painter.plan.back_edges:
            points = _loop_route(painter, edge, source, target)
        else:
            sx = _endpoint_x(painter, edge.source, target.x, s_spread)
            tx = _endpoint_x(painter, edge.target, source.x, t_spread)
            sy = source.y - painter.half_height.get(edge.source, 0.0)
            ty = target.y + painter.half_height.get(edge.target, 0.0)
            points = [(sx, sy), (tx, ty)]
        for a, b in zip(points[:-2], points[1:-1]):
            axes.plot([a[0], b[0]], [a[1], b[1]], color=style["color"], linewidth=0.8, linestyle=style["linestyle"], zorder=2)
        axes.add_patch(FancyArrowPatch(points[-2], points[-1], **style))
        _edge_labels(painter, edge, points, dashed)


def _loop_route(painter: _Painter, edge: Edge, source: Place, target: Place) -> list[tuple[float, float]]:
    """A loop-back edge leaves to the right of its lane, climbs, and enters its target from the right."""
    right = painter.plan.lane_x[source.lane][1] - 0.12
    sx = source.x + painter.half_width.get(edge.source, 0.0)
    tx = target.x + painter.half_width.get(edge.target, 0.0)
    return [(sx, source.y), (right, source.y), (right, target.y), (tx, target.y)]


def _edge_labels(painter: _Painter, edge: Edge, points: list[tuple[float, float]], dashed: bool) -> None:
    (x0, y0), (x1, y1) = points[0], points[1]
    if edge.guard is not None:
        painter.text(x0 + (x1 - x0) * 0.3 + 0.05, y0 + (y1 - y0) * 0.3, f"[{edge.guard}]", fontsize=7,
                     color="#7f3f00", ha="left", backgroundcolor="white")
    if dashed and (edge.source_pin or edge.target_pin):
        (xa, ya), (xb, yb) = points[-2], points[-1]
        text = f"{edge.source_pin or ''} → {edge.target_pin or ''}".strip(" →") if edge.target_pin != edge.source_pin else edge.source_pin
        painter.text(xa + (xb - xa) * 0.62, ya + (yb - ya) * 0.62, text, fontsize=6.5, color="#1f3864", fontstyle="italic",
                     backgroundcolor="white")


def draw_activity(activity: Activity) -> Figure:
    if len(activity.nodes) > MAX_DIAGRAM_NODES:  # 110,000 nodes took over 240 s and gave an unreadable picture
        raise InputError(f"{activity.loc}: activity {activity.name!r} has {len(activity.nodes)} nodes; a diagram draws at most "
                         f"{MAX_DIAGRAM_NODES} (split it into called activities and draw those)")
    plan = layout(activity)
    figure = new_figure(plan.width, plan.height)
    axes = figure.add_axes((0, 0, 1, 1))
    axes.set_xlim(0, plan.width)
    axes.set_ylim(0, plan.height)
    axes.set_aspect("equal")
    axes.axis("off")
    top = plan.height - MARGIN
    axes.add_patch(FancyBboxPatch((MARGIN / 2, MARGIN / 2), plan.width - MARGIN, plan.height - MARGIN,
                                  boxstyle="round,pad=0,rounding_size=0.2", facecolor="none", edgecolor="#333333", linewidth=1.0))
    axes.text(MARGIN, plan.height - MARGIN / 2 - 0.05, f"act {activity.name}  «{activity.layer.value}»", fontsize=9, parse_math=False,
              fontweight="bold", va="top", ha="left")
    for lane in plan.lanes:
        left, right = plan.lane_x[lane]
        axes.add_patch(Rectangle((left, MARGIN), right - left, top - MARGIN - 0.25, facecolor="none", edgecolor="#999999", linewidth=0.8))
        axes.add_patch(Rectangle((left, top - 0.25 - HEADER + 0.1), right - left, HEADER - 0.1, facecolor="#f0f0f0", edgecolor="#999999", linewidth=0.8))
        axes.text((left + right) / 2, top - 0.25 - HEADER / 2 + 0.05, lane or "(no lane)", fontsize=9, ha="center", va="center", parse_math=False)
    painter = _Painter(axes, plan)
    nodes = {n.id: n for n in activity.nodes}
    ordered = sorted(plan.places.values(), key=lambda p: p.key in nodes and nodes[p.key].kind not in (NodeKind.FORK, NodeKind.JOIN))
    for place in ordered:  # fork/join bars first: their width depends only on the layout
        if place.key in nodes:
            SHAPES[nodes[place.key].kind](painter, nodes[place.key], place)
        else:
            painter.param(place)
    _draw_edges(painter)
    return figure


def write_activity_diagram(activity: Activity, path: str | os.PathLike) -> Path:
    """Draw ``activity`` and write it to ``path`` (.svg or .png)."""
    return save_figure(draw_activity(activity), path)
