"""The skill table: stable numeric ids and the wire layout of every robot-lane activity.

Ids are assigned by an explicit table checked in as ``generated/skill_table.json``: a name keeps
its id forever; new names get the next free id in sorted-name order; id 0 is the ping. The
layout says how many numbers each parameter and output takes in each robot language, and
``check_command`` is the robot-side validation every skill selector performs, in this order.
Numbers carry their valid range and poses their workspace box (``codegen.ranges`` decides
them), so the table alone tells every robot side what to refuse.
"""

from __future__ import annotations

import json
import zlib
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from enum import Enum

from actgen.errors import InputError
from actgen.wire.encodings import encoding
from actgen.wire.protocol import MAX_PATH_POSES, MAX_SEQ, PING_SKILL_ID, Message, MessageType, Status

TABLE_FORMAT = "actgen-skill-table/1"


class SlotKind(str, Enum):
    POSE = "pose"
    POSE_LIST = "pose_list"  # only as the last parameter: n = fixed + k * pose size, 1 <= k <= 32
    FLOAT = "float"
    INT = "int"
    BOOL = "bool"


@dataclass(frozen=True)
class Interval:
    """A closed range ``lo <= v <= hi`` of a number on the wire (SI units: m/s, s, fraction)."""

    lo: float
    hi: float

    def __contains__(self, value: float) -> bool:
        return self.lo <= value <= self.hi

    def intersect(self, other: Interval) -> Interval:
        return Interval(max(self.lo, other.lo), min(self.hi, other.hi))

    @property
    def empty(self) -> bool:
        return self.lo > self.hi

    def __str__(self) -> str:
        return f"[{self.lo:g}, {self.hi:g}]"


@dataclass(frozen=True)
class Box:
    """The workspace: an axis-aligned box of TCP positions in metres, robot base frame."""

    lo: tuple[float, float, float]
    hi: tuple[float, float, float]

    def contains(self, position: Sequence[float], scale: float = 1.0) -> bool:
        return all(lo * scale <= v <= hi * scale for lo, v, hi in zip(self.lo, position, self.hi))


@dataclass(frozen=True)
class Slot:
    name: str
    kind: SlotKind
    range: Interval | None = None  # float/int parameters: the values the robot accepts
    workspace: Box | None = None  # pose/pose_list parameters: where positions must lie

    def size(self, language: str) -> int:
        return encoding(language).size if self.kind is SlotKind.POSE else 1

    def to_json(self) -> dict:
        data: dict = {"name": self.name, "kind": self.kind.value}
        if self.range is not None:
            data["range"] = [self.range.lo, self.range.hi]
        if self.workspace is not None:
            data["workspace"] = {"min": list(self.workspace.lo), "max": list(self.workspace.hi)}
        return data

    @classmethod
    def from_json(cls, data: Mapping) -> Slot:
        bounds, box = data.get("range"), data.get("workspace")
        return cls(
            str(data["name"]),
            SlotKind(data["kind"]),
            Interval(float(bounds[0]), float(bounds[1])) if bounds is not None else None,
            Box(_triple(box["min"]), _triple(box["max"])) if box is not None else None,
        )


def _triple(values: Sequence) -> tuple[float, float, float]:
    x, y, z = (float(v) for v in values)
    return (x, y, z)


@dataclass(frozen=True)
class Signature:
    """One selector case: its id, the activity name and the parameters/outputs on the wire."""

    id: int
    name: str
    params: tuple[Slot, ...] = ()
    outputs: tuple[Slot, ...] = ()

    @property
    def path_slot(self) -> Slot | None:
        return self.params[-1] if self.params and self.params[-1].kind is SlotKind.POSE_LIST else None

    def fixed_size(self, language: str) -> int:
        return sum(s.size(language) for s in self.params if s.kind is not SlotKind.POSE_LIST)

    def count_ok(self, n: int, language: str) -> bool:
        fixed = self.fixed_size(language)
        if self.path_slot is None:
            return n == fixed
        rest, size = n - fixed, encoding(language).size
        return rest > 0 and rest % size == 0 and rest // size <= MAX_PATH_POSES

    def to_json(self) -> dict:
        return {
            "id": self.id,
            "name": self.name,
            "params": [s.to_json() for s in self.params],
            "outputs": [s.to_json() for s in self.outputs],
        }

    @classmethod
    def from_json(cls, data: Mapping) -> Signature:
        def slots(key: str) -> tuple[Slot, ...]:
            return tuple(Slot.from_json(s) for s in data.get(key, ()))

        return cls(int(data["id"]), str(data["name"]), slots("params"), slots("outputs"))


PING = Signature(PING_SKILL_ID, "ping")


def assign_ids(names: Iterable[str], previous: Mapping[str, int] | None = None) -> dict[str, int]:
    """Keep every previous id; give new names the next free ids in sorted order (never 0)."""
    previous = dict(previous or {})
    table = {name: previous[name] for name in sorted(set(names)) if name in previous}
    next_id = max([0, *previous.values()]) + 1
    for name in sorted(set(names)):
        if name not in table:
            table[name] = next_id
            next_id += 1
    if any(not 0 < i <= MAX_SEQ for i in table.values()):
        raise ValueError("skill ids must be in 1..2**24-1")
    return table


def library_hash(signatures: Sequence[Signature], deployment: Mapping | None = None) -> int:
    """A 24-bit fingerprint of the table (exact in a 32-bit float), sent in HELLO. ``deployment``
    (the cell facts compiled into the robot program: robot model, tool, payload, I/O map) is part
    of it, so a program generated for another tool or cell is refused at HELLO."""
    skills = [s.to_json() for s in sorted(signatures, key=lambda s: s.id)]
    text = json.dumps(skills if deployment is None else {"skills": skills, "deployment": deployment}, sort_keys=True)
    # below protocol.VALUE_LIMIT (1e6), or HELLO itself would break the wire's number limit
    return (zlib.crc32(text.encode("utf-8")) & 0xFFFFFF) % 1_000_000


def table_json(
    signatures: Sequence[Signature], retired: Mapping[str, int] | None = None, deployment: Mapping | None = None
) -> dict:
    """The checked-in table; ``retired`` keeps ids of removed activities so they are never reused;
    ``deployment`` the cell facts the hash covers."""
    ordered = sorted(signatures, key=lambda s: s.id)
    table = {
        "format": TABLE_FORMAT,
        "library_hash": library_hash(ordered, deployment),
        "skills": [s.to_json() for s in ordered],
        "retired": dict(sorted((retired or {}).items())),
    }
    if deployment is not None:
        table["deployment"] = dict(deployment)
    return table


def table_hash(data: Mapping) -> int:
    """The hash a checked-in table's robot program says in HELLO (skills and deployment facts)."""
    return library_hash(load_table(data), data.get("deployment"))


def load_table(data: Mapping) -> list[Signature]:
    if data.get("format") != TABLE_FORMAT:
        raise ValueError(f"not a skill table (format {data.get('format')!r}, expected {TABLE_FORMAT!r})")
    return [Signature.from_json(s) for s in data["skills"]]


def previous_ids(data: Mapping | None) -> dict[str, int]:
    """Name -> id of a checked-in table, retired names included."""
    if not data:
        return {}
    skills, retired = data.get("skills", ()), data.get("retired", {})
    if not isinstance(skills, list) or not isinstance(retired, dict) or not all(isinstance(s, dict) for s in skills):
        raise InputError(
            "the existing skill table is not a table ('skills' a list of objects, 'retired' an object): fix or delete "
            "it"
        )
    pairs = [(s.get("name"), s.get("id")) for s in skills] + list(retired.items())
    bad = [
        f"{name!r}: {number!r}"
        for name, number in pairs
        if not isinstance(name, str)
        or isinstance(number, bool)
        or not isinstance(number, int)
        or not 0 < number <= MAX_SEQ
    ]
    if bad:  # ids are kept forever, so a damaged table must be repaired by hand, never guessed
        raise InputError(
            f"the existing skill table has ids that are not integers in 1..{MAX_SEQ}: {', '.join(bad)[:200]}"
        )
    return dict(pairs)


# --- the robot side's checks -------------------------------------------------------------------


def check_command(message: Message, table: Mapping[int, Signature], language: str, previous_seq: int) -> Status:
    """What a skill selector answers before moving: OK means run the case. Order matters."""
    if message.type is not MessageType.COMMAND:
        return Status.MALFORMED
    if not 0 < message.seq <= MAX_SEQ or message.seq == previous_seq:
        return Status.BAD_SEQUENCE
    signature = PING if message.code == PING_SKILL_ID else table.get(message.code)
    if signature is None:
        return Status.UNKNOWN_SKILL
    if not signature.count_ok(len(message.values), language):
        return Status.BAD_COUNT
    return Status.OK if values_ok(signature, message.values, language) else Status.BAD_VALUE


def values_ok(signature: Signature, values: Sequence[float], language: str) -> bool:
    return not value_errors(signature, values, language)


def value_errors(signature: Signature, values: Sequence[float], language: str) -> list[str]:
    """Why each out-of-range parameter is refused (empty: all fine); ``values`` fit the layout."""
    errors: list[str] = []
    offset, size = 0, encoding(language).size
    for slot in signature.params:
        if slot.kind is SlotKind.POSE_LIST:
            for k, i in enumerate(range(offset, len(values), size)):
                errors.extend(_pose_errors(f"{slot.name}[{k}]", slot, values[i : i + size], language))
            break
        part = values[offset : offset + slot.size(language)]
        offset += slot.size(language)
        if slot.kind is SlotKind.POSE:
            errors.extend(_pose_errors(slot.name, slot, part, language))
            continue
        value = part[0]
        if slot.kind is SlotKind.BOOL and value not in (0.0, 1.0):
            errors.append(f"{slot.name} = {value:g} is not 0 or 1")
        if slot.kind is SlotKind.INT and value != int(value):
            errors.append(f"{slot.name} = {value:g} is not an integer")
        if slot.range is not None and value not in slot.range:
            errors.append(f"{slot.name} = {value:g} is outside {slot.range}")
    return errors


def _pose_errors(name: str, slot: Slot, values: Sequence[float], language: str) -> list[str]:
    wire = encoding(language)
    errors = [] if wire.rotation_ok(values) else [f"{name}: orientation out of range for {language}"]
    if slot.workspace is not None and not slot.workspace.contains(values[:3], wire.position_scale):
        errors.append(f"{name}: position {[round(v, 4) for v in values[:3]]} is outside the workspace")
    if wire.configuration is not None:
        errors.extend(wire.configuration.errors(name, values[wire.pose_size :]))
    return errors
