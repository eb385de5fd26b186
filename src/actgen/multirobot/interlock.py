"""Request / grant / release interlocks for the zones several robots enter.

For a zone, an *entry* is a run of consecutive task nodes of one robot lane that occupy it (as
``occupancy`` derives it; the handover halves a zone lets in together do not count). Each entry
gets, in its lane, ``send <zone>_request_<lane>`` and ``accept <zone>_grant_<lane>`` before it and
``send <zone>_release_<lane>`` after it; the zone's arbiter branch accepts the request, sends the
grant and accepts the release of each entry in turn, in the order of the entries' estimated start
(each lane's nominal skill durations added up), so that the robots rarely wait on each other.
Zones a lane holds at overlapping times share one interlock (``_grouped``: no hold-and-wait).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import yaml

from actgen.errors import ModelError
from actgen.library import Library
from actgen.loaders.yaml_loader import load_yaml
from actgen.model.elements import Activity, NodeKind
from actgen.multicell import MultiCell
from actgen.multirobot.occupancy import occupations
from actgen.multirobot.plan import read_plan

CONTROLLER_LANE = "task_controller"


@dataclass(frozen=True)
class Entry:
    zone: str
    lane: str
    first: int  # index of the first task node of the run in its lane's chain
    last: int
    start: float  # estimated start (s)


def task_activity(mapping: dict, path: str = "<built task>") -> Activity:
    """The activity a task mapping describes, read by the YAML loader (as its file would be)."""
    result = load_yaml(path, yaml.safe_dump(mapping, sort_keys=False).encode("utf-8"))
    errors = [d for d in result.diagnostics if d.severity.value == "error"]
    if errors or len(result.activities) != 1:
        raise ModelError(errors)
    return result.activities[0]


def nominal_seconds(library: Library, name: str, depth: int = 0) -> float:
    """A skill's nominal duration: its actions' declared durations along its calls (an estimate)."""
    activity = library.activities.get(name)
    if activity is None or depth > 50:
        return 0.0
    total = 0.0
    for node in activity.nodes:
        if node.kind is NodeKind.ACTION and isinstance(node.duration, (int, float)):
            total += float(node.duration)
        elif node.kind is NodeKind.ACTION:
            total += 0.5
        elif node.kind is NodeKind.CALL and node.behavior:
            total += nominal_seconds(library, node.behavior, depth + 1)
    return total


def _entries(cell: MultiCell, library: Library, draft: dict, branches: Mapping[str, list[dict]]) -> list[Entry]:
    """The zone entries of each lane: from the first node that occupies the zone to the node
    after which the robot is out of it again (no link of its last posture in the box)."""
    activity = task_activity(draft)
    merged = Library.from_activities([*library.activities.values(), activity])
    found = occupations(merged, read_plan(merged, activity.name), cell)
    zones_of: dict[str, set[str]] = {}
    rests_of: dict[str, frozenset[str]] = {}
    for occupation in found.values():  # in each lane's order
        node = occupation.step.path[0]
        zones_of.setdefault(node, set()).update(
            z for z in occupation.zones if not _together(cell, z, occupation.step.group)
        )
        rests_of[node] = frozenset(z for z in occupation.rests if not _together(cell, z, occupation.step.group))
    users = {
        z.name: {lane for lane, chain in branches.items() for n in chain if z.name in zones_of.get(n["id"], ())}
        for z in cell.zones
    }
    entries = []
    for lane, chain in branches.items():
        clock, open_at = 0.0, {}
        for index, node in enumerate(chain):
            for zone in sorted(z for z in zones_of.get(node["id"], ()) if len(users[z]) > 1 and z not in open_at):
                open_at[zone] = (index, clock)
            still = {z for z in open_at if z in rests_of.get(node["id"], frozenset(open_at))}
            for zone in sorted(set(open_at) - still):
                first, start = open_at.pop(zone)
                entries.append(Entry(zone, lane, first, index, start))
            clock += nominal_seconds(merged, node.get("behavior", ""))
        entries += [Entry(zone, lane, first, len(chain) - 1, start) for zone, (first, start) in sorted(open_at.items())]
    return entries


def _together(cell: MultiCell, zone: str, group: str) -> bool:
    return bool(group) and any(group in pair for pair in cell.zone(zone).together)


def _grouped(entries: list[Entry]) -> list[Entry]:
    """Zones one lane holds at overlapping times become one interlock (named by its zones, joined
    by ``_and_``): a lane then never holds one interlock while it waits for another, so two lanes
    cannot each hold what the other waits for (the arbiters' fixed orders could not deadlock)."""
    parent: dict[str, str] = {e.zone: e.zone for e in entries}

    def root(zone: str) -> str:
        while parent[zone] != zone:
            zone = parent[zone]
        return zone

    for a in entries:
        for b in entries:
            if a.lane == b.lane and a.zone != b.zone and a.first <= b.last and b.first <= a.last:
                parent[root(a.zone)] = root(b.zone)
    names = {z: "_and_".join(sorted(m for m in parent if root(m) == root(z))) for z in parent}
    merged: list[Entry] = []
    for entry in sorted(entries, key=lambda e: (e.lane, names[e.zone], e.first)):
        last = merged[-1] if merged else None
        if last and last.lane == entry.lane and last.zone == names[entry.zone] and entry.first <= last.last:
            merged[-1] = Entry(
                last.zone, last.lane, last.first, max(last.last, entry.last), min(last.start, entry.start)
            )
        else:
            merged.append(Entry(names[entry.zone], entry.lane, entry.first, entry.last, entry.start))
    return merged


def add_interlocks(
    cell: MultiCell, library: Library, draft: dict, branches: dict[str, list[dict]]
) -> dict[str, list[dict]]:
    """Insert the interlock nodes into ``branches`` (in place); return each zone's arbiter chain."""
    entries = _grouped(_entries(cell, library, draft, branches))
    before: dict[tuple[str, int], list[dict]] = {}
    after: dict[tuple[str, int], list[dict]] = {}
    arbiters: dict[str, list[dict]] = {}
    counts: dict[tuple[str, str], int] = {}
    for entry in sorted(entries, key=lambda e: (e.start, e.lane, e.zone)):
        n = counts[(entry.zone, entry.lane)] = counts.get((entry.zone, entry.lane), 0) + 1
        z, lane = entry.zone, entry.lane
        before.setdefault((lane, entry.first), []).extend(
            [
                {"id": f"{lane}_request_{z}_{n}", "kind": "send", "lane": lane, "signal": f"{z}_request_{lane}"},
                {"id": f"{lane}_granted_{z}_{n}", "kind": "accept", "lane": lane, "signal": f"{z}_grant_{lane}"},
            ]
        )
        after.setdefault((lane, entry.last), []).append(
            {"id": f"{lane}_release_{z}_{n}", "kind": "send", "lane": lane, "signal": f"{z}_release_{lane}"}
        )
        arbiters.setdefault(z, []).extend(
            [
                {
                    "id": f"{z}_hears_{lane}_{n}",
                    "kind": "accept",
                    "lane": CONTROLLER_LANE,
                    "signal": f"{z}_request_{lane}",
                },
                {
                    "id": f"{z}_grants_{lane}_{n}",
                    "kind": "send",
                    "lane": CONTROLLER_LANE,
                    "signal": f"{z}_grant_{lane}",
                },
                {
                    "id": f"{z}_freed_{lane}_{n}",
                    "kind": "accept",
                    "lane": CONTROLLER_LANE,
                    "signal": f"{z}_release_{lane}",
                },
            ]
        )
    for lane, chain in branches.items():
        rebuilt: list[dict] = []
        for index, node in enumerate(chain):
            rebuilt.extend(before.get((lane, index), []))
            rebuilt.append(node)
            rebuilt.extend(after.get((lane, index), []))
        chain[:] = rebuilt
    return {zone: arbiters[zone] for zone in sorted(arbiters)}
