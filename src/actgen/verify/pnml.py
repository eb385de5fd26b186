"""PNML export (ISO/IEC 15909-2 place/transition nets) of one activity, for other Petri-net tools.

The net is the verifier's own, with every call as one transition: one place per edge, a start
place per initial node, a channel place per signal, one transition per action, call, fork, join
and final, and a decision (or merge) as its incoming place with one transition per branch. An
activity final leads to the sink place ``o`` (the workflow net's output place), so tools such as
Woflan or pm4py can check workflow soundness; its cancelling of other tokens (a reset arc) has no
P/T-net form and is left out.
"""

from __future__ import annotations

import io
import xml.etree.ElementTree as ET
from pathlib import Path

from actgen.atomic import write_file
from actgen.library import Library
from actgen.verify.build import build_net
from actgen.verify.net import Net

PTNET = "http://www.pnml.org/version-2009/grammar/ptnet"
PNML_NS = "http://www.pnml.org/version-2009/grammar/pnml"


def _named(parent: ET.Element, tag: str, element_id: str, name: str) -> ET.Element:
    element = ET.SubElement(parent, tag, id=element_id)
    ET.SubElement(ET.SubElement(element, "name"), "text").text = name
    return element


def _arc(page: ET.Element, number: int, source: str, target: str, weight: int) -> None:
    arc = ET.SubElement(page, "arc", id=f"a{number}", source=source, target=target)
    if weight != 1:
        ET.SubElement(ET.SubElement(arc, "inscription"), "text").text = str(weight)


def net_to_pnml(net: Net) -> ET.ElementTree:
    root = ET.Element("pnml", xmlns=PNML_NS)
    net_element = ET.SubElement(root, "net", id="net", type=PTNET)
    ET.SubElement(ET.SubElement(net_element, "name"), "text").text = net.activity
    page = ET.SubElement(net_element, "page", id="page")
    used = {p for t in net.transitions for p in (*t.pre, *t.post)} | set(net.initial)
    ids: dict[int, str] = {}
    for index, place in enumerate(net.places):
        if index not in used:
            continue
        ids[index] = "o" if index == net.done else f"p{index}"
        element = _named(page, "place", ids[index], place.element)
        if net.initial.get(index):
            ET.SubElement(ET.SubElement(element, "initialMarking"), "text").text = str(net.initial[index])
    arcs = 0
    for index, t in enumerate(net.transitions):
        tid = f"t{index}"
        _named(page, "transition", tid, t.label)
        for place, weight in t.pre.items():
            arcs += 1
            _arc(page, arcs, ids[place], tid, weight)
        for place, weight in t.post.items():
            arcs += 1
            _arc(page, arcs, tid, ids[place], weight)
    ET.indent(root)
    return ET.ElementTree(root)


def export_pnml(library: Library, activity_name: str, out: Path | str) -> Path:
    """Write the PNML of ``activity_name`` to ``out`` whole or not at all (:mod:`actgen.atomic`)."""
    net = build_net(library, library.get(activity_name), summarise=lambda _callee: True)
    tree = net_to_pnml(net)
    out = Path(out)
    data = io.BytesIO()
    tree.write(data, encoding="utf-8", xml_declaration=True)
    write_file(out, data.getvalue())
    return out


EXPORTERS = {"pnml": export_pnml}
