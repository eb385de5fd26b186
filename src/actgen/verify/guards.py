"""Guards as constraints: which branches of each decision can be taken, for which inputs.

A first build of the net (``Recorder``) reads every decision's guards as formulas over symbols
(``actgen.verify.scopes``). Decisions then fall in two classes:

- **local**: the decision reads outputs (fresh at every firing), or parameters no other decision
  reads, and is on no cycle. Its branches are the satisfiable ones; when the guards without
  ``else`` do not cover every value, a ``no_branch`` transition takes the token to a stuck place.
  The choice stays free between those (a value is chosen once, nothing else depends on it).
- **correlated**: parameters read by several decisions, or by a decision on a cycle (a loop guard
  on a value the loop never changes). Their comparisons (atoms) are enumerated as *worlds*: every
  satisfiable assignment of truth values, each a consistent input region; in a world those guards
  are constants, so each world is an ordinary net for the fast searches.

A finding's witness is the world's constraints and the constraints of the local branches its
trace takes, solved together.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass, field
from itertools import product

from actgen import graphs
from actgen.library import Library
from actgen.model.elements import Activity, Edge, Node
from actgen.model.expr import ExpressionError, Literal, free_names, parse
from actgen.verify.build import build_net, decision_branches
from actgen.verify.net import Net
from actgen.verify.scopes import Env, callee_env, decision_value, top_env
from actgen.verify.solver import TRUE, Formula, Var, conj, disj, keys_of, neg, solve
from actgen.verify.terms import NoDomain, Opaque, Symbol, translate

MAX_WORLDS = 512


@dataclass
class Decision:
    qid: str
    node: Node
    branches: list[tuple[Edge, Formula | None]]  # None: the else branch
    symbols: dict[str, Symbol]
    reads_names: bool
    correlated: bool = False

    @property
    def has_else(self) -> bool:
        return any(f is None for _, f in self.branches)

    def cover(self) -> Formula:
        """Some non-else guard holds."""
        return disj(*(f for _, f in self.branches if f is not None))

    def taken(self, edge: Edge) -> Formula:
        formula = dict((id(e), f) for e, f in self.branches)[id(edge)]
        return neg(self.cover()) if formula is None else formula

    @property
    def fresh(self) -> bool:
        return any(s.fresh for s in self.symbols.values())

    @property
    def variables(self) -> dict[str, Var]:
        return {k: s.var for k, s in self.symbols.items()}


class Recorder:
    """The guard plan of the first build: records decisions, keeps the free-choice branches."""

    def __init__(self, library: Library):
        self.library = library
        self.decisions: dict[str, Decision] = {}
        self.problems: list[str] = []  # guards with no declared domain: why

    def top_env(self, activity: Activity) -> Env:
        return top_env(self.library, activity)

    def callee_env(self, caller: Activity, call: Node, outer: Env, callee: Activity, prefix: str) -> Env:
        return callee_env(self.library, caller, call, outer, callee, prefix)

    def branches(
        self, qid: str, node: Node, activity: Activity, env: Env, edges: list[Edge]
    ) -> tuple[list[Edge], bool]:
        self.decisions[qid] = self.read(qid, node, activity, env, edges)
        return decision_branches(edges), False

    def other_guards(self, qid: str, edges: list[Edge]) -> None:
        for edge in edges:
            if edge.guard is not None and not edge.is_else and _names(edge.guard):
                self.problems.append(
                    f"guard {edge.guard!r} of {qid} -> {edge.target} is on a node that is not a decision (not read as "
                    "a constraint)"
                )

    def read(self, qid: str, node: Node, activity: Activity, env: Env, edges: list[Edge]) -> Decision:
        value = decision_value(activity, node, env)
        scope = dict(env)
        if value is not None:
            scope["value"] = value
        symbols: dict[str, Symbol] = {}
        branches: list[tuple[Edge, Formula | None]] = []
        names = False
        for edge in edges:
            if edge.is_else:
                branches.append((edge, None))
                continue
            if edge.guard is None:
                branches.append((edge, TRUE))
                continue
            try:
                expr = parse(edge.guard)
                if isinstance(expr, Literal) and value is not None:
                    expr = parse(f"value == {edge.guard}")
                names = (
                    names or bool(_names(edge.guard)) or (value is not None and isinstance(parse(edge.guard), Literal))
                )
                branches.append(
                    (
                        edge,
                        translate(
                            expr,
                            lambda n: scope.get(n, Opaque(f"{n!r} is not a parameter or declared output")),
                            symbols,
                        ),
                    )
                )
            except NoDomain as exc:
                self.problems.append(f"guard {edge.guard!r} of {qid} -> {edge.target}: {exc}")
                branches.append((edge, TRUE))
            except ExpressionError as exc:  # pragma: no cover - the loader already parsed every guard
                self.problems.append(f"guard {edge.guard!r} of {qid}: {exc}")
                branches.append((edge, TRUE))
        return Decision(qid, node, branches, symbols, names or bool(symbols))


def _names(guard: str) -> set[str]:
    try:
        return free_names(parse(guard))
    except ExpressionError:  # pragma: no cover
        return set()


@dataclass
class World:
    """One consistent truth assignment of the correlated atoms (empty: no correlated decision)."""

    atoms: dict[Formula, bool] = field(default_factory=dict)

    def formula(self) -> Formula:
        return conj(*(a if v else neg(a) for a, v in self.atoms.items()))


class WorldPlan:
    """The guard plan of one world: branches from the analysis, the same environments."""

    def __init__(self, analysis: Analysis, world: World):
        self.analysis, self.world = analysis, world
        self.library = analysis.recorder.library

    def top_env(self, activity: Activity) -> Env:
        return top_env(self.library, activity)

    def callee_env(self, caller: Activity, call: Node, outer: Env, callee: Activity, prefix: str) -> Env:
        return callee_env(self.library, caller, call, outer, callee, prefix)

    def other_guards(self, qid: str, edges: list[Edge]) -> None:
        return None

    def branches(
        self, qid: str, node: Node, activity: Activity, env: Env, edges: list[Edge]
    ) -> tuple[list[Edge], bool]:
        decision = self.analysis.recorder.decisions[qid]
        if not decision.correlated:
            return self.analysis.local[qid]
        values = [(e, _substitute(decision.taken(e), self.world.atoms)) for e, f in decision.branches if f is not None]
        chosen = [e for e, v in values if v]
        if not chosen:
            chosen = [e for e, f in decision.branches if f is None]
        return chosen, not chosen


def _substitute(formula: Formula, atoms: dict[Formula, bool]) -> bool:
    tag = formula[0]
    if tag == "const":
        return formula[1]
    if tag in ("and", "or"):
        a, b = _substitute(formula[1], atoms), _substitute(formula[2], atoms)
        return (a and b) if tag == "and" else (a or b)
    if tag == "not":
        return not _substitute(formula[1], atoms)
    return atoms[_atom(formula)[0]] == _atom(formula)[1]


def _atom(literal: Formula) -> tuple[Formula, bool]:
    """An atom in one canonical polarity: ``("bool", k, True)`` for flags, comparisons as written."""
    if literal[0] == "bool":
        return ("bool", literal[1], True), literal[2]
    return literal, True


def _atoms(formula: Formula) -> Iterator[Formula]:
    tag = formula[0]
    if tag in ("and", "or"):
        yield from _atoms(formula[1])
        yield from _atoms(formula[2])
    elif tag == "not":
        yield from _atoms(formula[1])
    elif tag != "const":
        yield _atom(formula)[0]


@dataclass
class Analysis:
    recorder: Recorder
    free_net: Net
    local: dict[str, tuple[list[Edge], bool]] = field(default_factory=dict)
    variables: dict[str, Var] = field(default_factory=dict)
    worlds: list[World] = field(default_factory=list)
    problems: list[str] = field(default_factory=list)

    @property
    def data(self) -> bool:
        """Some guard reads a name: the data reading changes something."""
        return any(d.reads_names for d in self.recorder.decisions.values())


def analyse(library: Library, activity: Activity, summarise) -> Analysis:
    """Read every guard (the free-choice net is built on the way); ``classify`` does the rest."""
    recorder = Recorder(library)
    net = build_net(library, activity, summarise, plan=recorder)
    return Analysis(recorder, net, problems=list(recorder.problems))


def classify(analysis: Analysis) -> None:
    """Local and correlated decisions, the local branches, the worlds (or a problem: too many)."""
    decisions = analysis.recorder.decisions
    net = analysis.free_net
    cyclic = _cyclic_nodes(net)
    for d in decisions.values():
        _settle(d, cyclic, net, analysis.problems)
    if analysis.problems:
        return
    readers: dict[str, set[str]] = {}
    for d in decisions.values():
        analysis.variables.update(d.variables)
        for key, s in d.symbols.items():
            if not s.fresh:
                readers.setdefault(key, set()).add(d.qid)
    for d in decisions.values():
        if d.fresh:
            continue
        d.correlated = d.qid in cyclic or any(len(readers[k]) > 1 for k in d.symbols)
    for d in decisions.values():
        if not d.correlated:
            analysis.local[d.qid] = _local_branches(d)
    worlds = _worlds([d for d in decisions.values() if d.correlated], analysis.variables)
    if worlds is None:
        analysis.problems.append(f"the guards split the inputs into more than {MAX_WORLDS} regions")
    else:
        analysis.worlds = worlds


def _settle(d: Decision, cyclic: set[str], net: Net, problems: list[str]) -> None:
    """An output whose writers are on no cycle is written once: from then on it is a constant, so
    it is read like a parameter (a loop testing it never sees it change). An output a loop tests
    without writing it again is beyond this reading: ``problems`` says so (free choice)."""
    for key, symbol in list(d.symbols.items()):
        if not symbol.fresh:
            continue
        if not any(w in cyclic for w in symbol.writers):
            d.symbols[key] = Symbol(symbol.var, False, symbol.writers)
        elif d.qid in _cyclic_nodes(net, avoiding=set(symbol.writers)):
            problems.append(
                f"decision {d.qid} reads {key.split('~')[-1]}, which a loop through it does not write again"
            )


def _local_branches(d: Decision) -> tuple[list[Edge], bool]:
    variables = d.variables
    taken = [e for e, f in d.branches if solve(d.taken(e), variables).possible]
    stuck = not d.has_else and solve(neg(d.cover()), variables).possible
    return taken, stuck


def _cyclic_nodes(net: Net, avoiding: set[str] = frozenset()) -> set[str]:  # type: ignore[assignment]
    """Nodes with a transition on a cycle (of transitions not belonging to ``avoiding`` nodes)."""
    consumers = net.consumers()
    succ = {
        t: [u for p in tr.post for u in consumers[p] if net.transitions[u].node not in avoiding]
        for t, tr in enumerate(net.transitions)
        if tr.node not in avoiding
    }
    return {net.transitions[t].node or "" for t in graphs.on_cycles(succ)}


def _worlds(decisions: list[Decision], variables: dict[str, Var]) -> list[World] | None:
    """Every satisfiable truth assignment of the correlated atoms, per group of shared names."""
    atoms = list(dict.fromkeys(a for d in decisions for _, f in d.branches if f is not None for a in _atoms(f)))
    groups: list[list[Formula]] = []
    for atom in atoms:
        keys = keys_of(atom)
        joined = [g for g in groups if any(keys & keys_of(a) for a in g)]
        merged = [a for g in joined for a in g] + [atom]
        groups = [g for g in groups if g not in joined] + [merged]
    per_group: list[list[dict[Formula, bool]]] = []
    total = 1
    for group in groups:
        found = _assignments(group, variables)
        total *= len(found)
        if total > MAX_WORLDS:
            return None
        per_group.append(found)
    return [World({a: v for part in combo for a, v in part.items()}) for combo in product(*per_group)]


def _assignments(group: list[Formula], variables: dict[str, Var]) -> list[dict[Formula, bool]]:
    found: list[dict[Formula, bool]] = []

    def extend(done: dict[Formula, bool], formula: Formula) -> None:
        if len(found) > MAX_WORLDS:
            return
        if len(done) == len(group):
            found.append(done)
            return
        atom = group[len(done)]
        for value in (True, False):
            step = conj(formula, atom if value else neg(atom))
            if solve(step, variables).possible:
                extend({**done, atom: value}, step)

    extend({}, TRUE)
    return found


def witness_formula(
    analysis: Analysis, world: World, labels: list[str]
) -> tuple[Formula, dict[str, Var], list[tuple[str, str]]]:
    """The constraints a trace needs: the world's and each local branch it takes (outputs renamed
    per firing, since each firing reads a fresh value). Also the fresh names, in trace order."""
    parts = [world.formula()]
    variables = {k: v for k, v in analysis.variables.items() if not _fresh(analysis, k)}
    outputs: list[tuple[str, str]] = []
    seen: dict[str, int] = {}
    for label in labels:
        qid, edge = _branch_of(analysis, label)
        if qid is None:
            continue
        decision = analysis.recorder.decisions[qid]
        formula = neg(decision.cover()) if edge is None else decision.taken(edge)
        if decision.correlated:
            continue
        count = seen[qid] = seen.get(qid, 0) + 1
        renames = {k: f"{k}#{count}@{qid}" for k, s in decision.symbols.items() if s.fresh}
        for old, new in renames.items():
            var = decision.symbols[old].var
            variables[new] = Var(new, var.kind, var.low, var.high)
            outputs.append((new, qid))
        parts.append(_rename(formula, renames))
    return conj(*parts), variables, outputs


def _fresh(analysis: Analysis, key: str) -> bool:
    return any(key in d.symbols and d.symbols[key].fresh for d in analysis.recorder.decisions.values())


def _branch_of(analysis: Analysis, label: str) -> tuple[str | None, Edge | None]:
    if label.endswith(":no_branch"):
        return label[: -len(":no_branch")], None
    source, arrow, target = label.partition("->")
    decision = analysis.recorder.decisions.get(source) if arrow else None
    if decision is None:
        return None, None
    prefix = source.rsplit("/", 1)[0] + "/" if "/" in source else ""
    for edge, _f in decision.branches:
        if prefix + edge.target == target:
            return source, edge
    return None, None


def _rename(formula: Formula, renames: dict[str, str]) -> Formula:
    if not renames:
        return formula
    tag = formula[0]
    if tag == "bool":
        return ("bool", renames.get(formula[1], formula[1]), formula[2])
    if tag == "cmp":
        return ("cmp", tuple(sorted((renames.get(k, k), c) for k, c in formula[1])), formula[2], formula[3])
    if tag in ("and", "or"):
        return (tag, _rename(formula[1], renames), _rename(formula[2], renames))
    if tag == "not":
        return ("not", _rename(formula[1], renames))
    return formula
