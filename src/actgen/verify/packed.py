"""Markings packed into one integer (a fixed-width field per place) and the search tree over them.

Shared by the explicit and the stubborn-set searches: one subtraction and one addition fire a
transition, a few shifts give the mask of non-empty places that enabledness is tested against.

The field width is chosen per net, so a count is never carried into the next place's field: the
top bit of each field is a guard, set once a place holds more than the token bound. A marking
past the bound is checked like any other but not expanded (its successors could overflow), and the
search says it is incomplete. The bound is ``max_tokens`` or the largest arc weight of the net,
rounded up to the field: a reduced fork of 1,000 lanes that meet in a merge puts 1,000 tokens on
one place in one step, which must not stop the search of a net that is bounded by construction.
"""

from __future__ import annotations

import sys
from collections.abc import Iterable

from actgen.verify.net import Net

DEFAULT_MAX_TOKENS = 127
_NATIVE = {2: "H", 4: "I", 8: "Q"}  # field bytes -> memoryview item code


def field_bits(net: Net, max_tokens: int = DEFAULT_MAX_TOKENS) -> int:
    """The narrowest field whose bound (all bits below the guard) holds ``max_tokens`` and every
    arc weight and initial count of ``net``; wider bounds grow as 2^(bits-1)-1."""
    weights = [w for t in net.transitions for w in t.post.values()] + list(net.initial.values())
    need = max([max_tokens, *weights])
    bits = 8  # a power of two: the fold in ``nonempty`` halves the field at each shift
    while (1 << (bits - 1)) - 1 < need:
        bits *= 2
    return bits


def token_bound(net: Net, max_tokens: int = DEFAULT_MAX_TOKENS) -> int:
    """The count above which a search stops expanding a marking (see the module docstring)."""
    return (1 << (field_bits(net, max_tokens) - 1)) - 1


def bound_hint(bound: int) -> str:
    """Why a search stopped at a crowded place, and what raises its bound."""
    return f"more than {bound:,} tokens on one place (raise the bound with --max-tokens)"


def states_hint(max_states: int) -> str:
    """Why a search stopped at its state bound, and what raises it."""
    return f"more than {max_states:,} states (raise the bound with --max-states)"


def mask(places: Iterable[int], value: int = 1, bits: int = 8) -> int:
    """``value`` in the field of each (distinct) place. Built as bytes: summing shifted integers
    costs O(n^2) for a net of n places (seconds at 100,000 places)."""
    places = list(places)
    width = bits // 8
    if not places or bits % 8 or not 0 <= value < (1 << bits):
        return sum(value << (bits * p) for p in places)
    fields = bytearray((max(places) + 1) * width)
    if width == 1:  # the usual 8-bit field: one item store per place (a slice store costs 4-6x)
        for p in places:
            fields[p] = value
        return int.from_bytes(fields, "little")
    code = _NATIVE.get(width) if sys.byteorder == "little" else None
    if code:  # one store of a native unsigned item per place, as above
        with memoryview(fields) as raw, raw.cast(code) as items:
            for p in places:
                items[p] = value
        return int.from_bytes(fields, "little")
    chunk = value.to_bytes(width, "little")
    for p in places:
        fields[p * width : (p + 1) * width] = chunk
    return int.from_bytes(fields, "little")


def decode(marking: int, n_places: int, bits: int = 8) -> dict[int, int]:
    """Place -> count; linear in the marking (one bytes conversion, not a shift per place)."""
    width = bits // 8
    raw = marking.to_bytes(n_places * width, "little")
    if width == 1:
        return {p: c for p, c in enumerate(raw) if c}
    found = {}
    for p in range(n_places):
        c = int.from_bytes(raw[p * width : (p + 1) * width], "little")
        if c:
            found[p] = c
    return found


class Packed:
    """The per-net constants of a packed search."""

    def __init__(self, net: Net, max_tokens: int = DEFAULT_MAX_TOKENS):
        bits = self.bits = field_bits(net, max_tokens)
        self.tokens = (1 << (bits - 1)) - 1
        self.folds = tuple(bits >> k for k in range(1, bits.bit_length()))  # bits/2, ..., 1
        field = self.field = (1 << bits) - 1
        n = self.n = len(net.places)
        channels = net.channels
        ordinary = [p for p in range(n) if p not in channels and p != net.done]
        self.low = mask(range(n), 1, bits)
        self.many = mask(ordinary, field - 1, bits)  # some ordinary place holds two tokens or more
        self.ordinary_any = mask(ordinary, field, bits)
        self.channel_any = mask(channels, field, bits)
        self.bound = mask(range(n), 1 << (bits - 1), bits)
        self.done = mask([net.done], 1, bits)
        full = mask(range(n), field, bits)
        self.need = [mask(t.pre, 1, bits) for t in net.transitions]
        self.inhibit = [mask(t.inhibit, 1, bits) for t in net.transitions]
        self.sub = [sum(w << (bits * p) for p, w in t.pre.items()) for t in net.transitions]
        self.add = [sum(w << (bits * p) for p, w in t.post.items()) for t in net.transitions]
        self.keep = [full & ~mask(t.reset, field, bits) if t.reset else -1 for t in net.transitions]
        self.scope = [mask(t.reset, field, bits) if t.final else 0 for t in net.transitions]
        self.start = sum(c << (bits * p) for p, c in net.initial.items())
        for t in net.transitions:
            if any(w != 1 for w in t.pre.values()):
                raise ValueError(f"transition {t.label!r} takes more than one token from a place")

    def nonempty(self, m: int) -> int:
        x = m
        for shift in self.folds:
            x |= x >> shift
        return x & self.low

    def count(self, m: int, place: int) -> int:
        return (m >> (self.bits * place)) & self.field

    def decode(self, m: int) -> dict[int, int]:
        return decode(m, self.n, self.bits)

    def fire(self, m: int, t: int) -> int:
        m -= self.sub[t]
        if self.keep[t] >= 0:
            m &= self.keep[t]
        return m + self.add[t]


class SearchTree:
    """Markings in discovery order with the transition that first reached each."""

    def __init__(self, start: int):
        self.index = {start: 0}
        self.states = [start]
        self.parent = [-1]
        self.via = [-1]

    def add(self, marking: int, source: int, t: int) -> int:
        self.index[marking] = len(self.states)
        self.states.append(marking)
        self.parent.append(source)
        self.via.append(t)
        return len(self.states) - 1

    def trace(self, state: int) -> list[int]:
        steps: list[int] = []
        while self.parent[state] >= 0:
            steps.append(self.via[state])
            state = self.parent[state]
        return steps[::-1]
