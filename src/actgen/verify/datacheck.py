"""Verification with guards read as constraints: one search per world, findings with witnesses.

Each world (``actgen.verify.guards``) is an ordinary net, searched with the chosen method. A
finding is kept once (the first world that shows it), with the witness its trace needs; a dead
node must be dead in every world, and a node no world's net can reach at all sits behind guards
no input satisfies: the note names it instead of a ``dead_node`` finding (the author disabled it).
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from fractions import Fraction
from typing import TYPE_CHECKING, Any

from actgen.model.elements import Activity
from actgen.verify.build import build_net
from actgen.verify.findings import DEAD_NODE, KINDS, NO_BRANCH, UNMATCHED, Finding, report
from actgen.verify.guards import Analysis, World, WorldPlan, witness_formula
from actgen.verify.net import Net
from actgen.verify.scopes import variable
from actgen.verify.solver import BOOL, INT, Var, solve

if TYPE_CHECKING:
    from actgen.verify.check import Verifier


@dataclass
class DataOutcome:
    findings: list[Finding] = field(default_factory=list)
    states: int = 0
    complete: bool = True
    limit: str = ""
    note: str = ""


def verify_worlds(verifier: Verifier, activity: Activity, analysis: Analysis) -> DataOutcome:
    from actgen.verify.check import METHODS

    outcome = DataOutcome()
    kept: dict[tuple, Finding] = {}
    dead_everywhere: dict[tuple, Finding] | None = None
    reachable: set[str] = set()
    for world in analysis.worlds:
        plan = WorldPlan(analysis, world)
        net = _prune(build_net(verifier.library, activity, verifier.summarise, plan=plan, memo=verifier.memo))
        kernel, facts = METHODS[verifier.method](net, verifier.max_states, verifier.max_tokens)
        outcome.states += facts.states
        if not facts.complete:
            outcome.complete = False
            outcome.limit = "; ".join(dict.fromkeys(r for r in (outcome.limit, facts.limit) if r))
        reachable |= {net.transitions[t].node or "" for t in _live_transitions(net)}
        dead: dict[tuple, Finding] = {}
        for finding in report(net, kernel, facts):
            key = (finding.kind, tuple(finding.elements))
            if _is_dead(finding):
                dead[key] = finding
            elif key not in kept:
                finding.witness = _witness(analysis, world, finding, verifier.library, activity)
                kept[key] = finding
        if facts.complete:
            dead_everywhere = (
                dead if dead_everywhere is None else {k: f for k, f in dead_everywhere.items() if k in dead}
            )
    guarded_off = sorted({e for key, f in (dead_everywhere or {}).items() for e in f.elements if e not in reachable})
    if outcome.complete and dead_everywhere:
        kept.update({k: f for k, f in dead_everywhere.items() if any(e in reachable for e in f.elements)})
    order = {kind: i for i, kind in enumerate(KINDS)}
    outcome.findings = sorted(kept.values(), key=lambda f: order.get(f.kind, len(order)))
    for finding in outcome.findings:
        if finding.kind == NO_BRANCH and finding.witness:
            finding.message += f" (for {_inputs_text(finding.witness)})"
    outcome.note = _note(analysis, guarded_off)
    return outcome


def _is_dead(finding: Finding) -> bool:
    return finding.kind == DEAD_NODE or (finding.kind == UNMATCHED and not finding.trace)


def _live_transitions(net: Net, touched: bool = False) -> list[int]:
    """Transitions whose inputs can all be marked, ignoring token counts (the others never fire);
    with ``touched``, also those with some input that can be marked (a join one side never feeds).
    A worklist over places: each transition is looked at once per input place (linear in the net)."""
    consumers = net.consumers()
    waiting = [len(set(t.pre)) for t in net.transitions]  # distinct input places not yet markable
    fired = {index for index, count in enumerate(waiting) if count == 0}
    marked: set[int] = set()
    work = list(net.initial) + [p for index in fired for p in net.transitions[index].post]
    while work:
        place = work.pop()
        if place in marked:
            continue
        marked.add(place)
        for index in consumers[place]:
            waiting[index] -= 1
            if waiting[index] == 0:
                fired.add(index)
                work.extend(net.transitions[index].post)
    if touched:
        fired |= {i for i, t in enumerate(net.transitions) if not t.pre or any(p in marked for p in t.pre)}
    return sorted(fired)


def _prune(net: Net) -> Net:
    """The net without transitions that can never fire (branches a world rules out and what only
    they lead to), so the structural reduction sees the world's real shape."""
    live = _live_transitions(net, touched=True)  # a join stays: its branches still reduce to one Par
    if len(live) == len(net.transitions):
        return net
    pruned = Net(net.activity, net.places, [], net.initial, net.done, net.nodes, net.sequential_lanes)
    for index in live:
        t = net.transitions[index]
        pruned.add_transition(replace(t, tree=None, lanes=tuple((lane, None) for lane, _ in t.lanes), conflicts=()))
    return pruned


def _note(analysis: Analysis, guarded_off: list[str]) -> str:
    inputs = sorted(k for k, v in analysis.variables.items() if "." not in k and "~" not in k)
    over = ", ".join(inputs + (["outputs"] if len(inputs) < len(analysis.variables) else []))
    parts = [
        f"guards read as constraints {'over ' + over if over else '(constants only)'}; {len(analysis.worlds)} input "
        "region(s)"
    ]
    if guarded_off:
        parts.append(f"never taken (no input satisfies their guards): {', '.join(guarded_off)}")
    return "; ".join(parts)


def _witness(analysis: Analysis, world: World, finding: Finding, library: Any, activity: Activity) -> dict | None:
    formula, variables, outputs = witness_formula(analysis, world, finding.trace)
    for p in activity.parameters:  # every input simulate needs, even those no guard reads
        var = analysis.variables.get(p.name) or variable(p.name, p.type, p.range)
        if var is not None:
            variables.setdefault(p.name, var)
    result = solve(formula, variables)
    if result.model is None:
        return None
    model = result.model
    inputs = {
        p.name: _value(model[p.name], variables[p.name])
        for p in activity.parameters
        if p.name in variables and p.name in model
    }
    witness: dict = {"inputs": inputs}
    settled = [(k, "") for k in sorted(variables) if ("." in k or "~" in k) and "#" not in k and k in model]
    readings = [
        _reading(key, qid, _value(model[key], variables[key])) for key, qid in settled + outputs if key in model
    ]
    if readings:
        witness["outputs"] = readings
    return witness


def _reading(key: str, qid: str, value: Any) -> dict:
    """One output value a decision reads: ``{"name": pin, "node": writer (when one), ...}``."""
    symbol = key.split("#")[0]
    reading: dict = {"name": symbol.split("~")[-1]}
    if "~" not in symbol:  # a bare pin name is whichever node wrote it last
        node, _, reading["name"] = symbol.rpartition(".")
        reading["node"] = node
    if qid:  # fresh at every firing: the value this decision reads (else: written once)
        reading["read_by"] = qid
    reading["value"] = value
    return reading


def witness_text(model: dict, variables: dict[str, Var]) -> str:
    """``x = 0, ok = false``: a model in the names users wrote (outputs without their prefix)."""
    return ", ".join(
        f"{key.split('~')[-1]} = {_show(_value(model[key], var))}"
        for key, var in sorted(variables.items())
        if key in model
    )


def _value(value: Any, var: Var) -> Any:
    if var.kind == BOOL:
        return bool(value)
    number = Fraction(value)
    if var.kind == INT or number.denominator == 1:
        return int(number)
    return float(number)


def _inputs_text(witness: dict) -> str:
    inputs = ", ".join(f"{k} = {_show(v)}" for k, v in witness.get("inputs", {}).items())
    outputs = ", ".join(
        f"{o.get('node', '') and o['node'] + '.'}{o['name']} = "
        f"{_show(o['value'])}{' at ' + o['read_by'] if 'read_by' in o else ''}"
        for o in witness.get("outputs", [])
    )
    return "; ".join(p for p in (inputs, outputs) if p) or "every input"


def _show(value: Any) -> str:
    return ("true" if value else "false") if isinstance(value, bool) else repr(value)


def simulate_arguments(witness: dict) -> str:
    """The ``--input`` options that reproduce a finding with ``actgen simulate``."""
    return " ".join(f"--input {k}={_show(v)}" for k, v in witness.get("inputs", {}).items())


def describe_witness(witness: dict) -> str:
    """One line for the terminal: the values, and the simulate options for the inputs."""
    text = _inputs_text(witness)
    options = simulate_arguments(witness)
    return f"{text} (simulate {options})" if options else text
