"""The PNML export means the same net: read it back, play its token game, compare with verify."""

from __future__ import annotations

import xml.etree.ElementTree as ET
from collections import deque

from actgen.verify import verify_activity
from actgen.verify.pnml import PNML_NS, export_pnml

NS = {"p": PNML_NS}


def _read(path):
    page = ET.parse(path).getroot().find("p:net/p:page", NS)
    places = {p.get("id"): p.findtext("p:name/p:text", namespaces=NS) for p in page.findall("p:place", NS)}
    marking = {
        p.get("id"): int(p.findtext("p:initialMarking/p:text", default="0", namespaces=NS))
        for p in page.findall("p:place", NS)
    }
    pre = {t.get("id"): {} for t in page.findall("p:transition", NS)}
    post = {t: {} for t in pre}
    for arc in page.findall("p:arc", NS):
        weight = int(arc.findtext("p:inscription/p:text", default="1", namespaces=NS))
        source, target = arc.get("source"), arc.get("target")
        (pre[target] if target in pre else post[source])[source if target in pre else target] = weight
    return places, marking, pre, post


def _pnml_deadlocks(path, limit=20_000) -> bool:
    """A reachable dead marking, not at the sink "o", with a token outside the signal places."""
    places, marking, pre, post = _read(path)
    order = sorted(places)
    start = tuple(marking[p] for p in order)
    seen, queue = {start}, deque([start])
    while queue and len(seen) < limit:
        state = dict(zip(order, queue.popleft()))
        enabled = [t for t in pre if all(state[p] >= w for p, w in pre[t].items())]
        if not enabled:
            if not state.get("o") and any(c and not places[p].startswith("signal ") for p, c in state.items()):
                return True
            continue
        for t in enabled:
            nxt = dict(state)
            for p, w in pre[t].items():
                nxt[p] -= w
            for p, w in post[t].items():
                nxt[p] += w
            key = tuple(nxt[p] for p in order)
            if key not in seen:
                seen.add(key)
                queue.append(key)
    return False


def test_pnml_deadlocks_match_verify_on_random_models(random_libraries, brute_force, tmp_path):
    compared = deadlocked = 0
    for number, library in enumerate(random_libraries[:300]):
        if "callee" in library.activities:
            continue
        with brute_force.behind_the_verifier():  # the reference search, shared with test_verify_random.py
            result = verify_activity(library, "main", "full", 20_000, guards="free")  # the P/T net is free choice
        kinds = {f.kind for f in result.findings}
        if result.verdict == "inconclusive" or "improper_completion" in kinds or "unsafe" in kinds:
            continue  # the P/T net has no reset arc for an early activity final
        out = export_pnml(library, "main", tmp_path / f"m{number}.pnml")
        assert _pnml_deadlocks(out) == ("deadlock" in kinds), f"model {number}"
        compared += 1
        deadlocked += "deadlock" in kinds
    assert compared >= 150 and deadlocked >= 5
