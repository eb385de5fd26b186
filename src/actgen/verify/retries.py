"""Unbounded retries: loops that try again after a failure with nothing bounding the attempts.

The state-space search cannot see this: a loop whose outcome is a fresh value each time can
always leave (so it is no ``livelock``), yet nothing stops it from trying forever. A loop is a
*retry* when a decision on it goes round again on a failed outcome (a branch guarded ``not
pick.ok`` or ``pick.ok == false``, or the ``else`` beside ``pick.ok == true``; ``ok``/``found``
are the outcome outputs of every skill). It is *bounded* when it carries a counter: a fUML
``IntegerPlus``/``IntegerMinus`` with a literal step, fed back from the loop itself, that a
decision on the loop compares (``value < 3`` on the counter's token, or ``count.result < 3``).
That is how ``actgen recipe compile`` writes ``retry(times=N)``; a loop without one is reported.
"""

from __future__ import annotations

from collections.abc import Iterator

from actgen import graphs
from actgen.model.elements import Activity, Edge, Node, NodeKind, is_boundary_ref
from actgen.model.expr import Binary, Expr, ExpressionError, Literal, Name, Unary, free_names, parse
from actgen.verify.findings import Finding

UNBOUNDED_RETRY = "unbounded_retry"
OUTCOMES = ("ok", "found")
COUNTERS = ("IntegerPlus", "IntegerMinus")
COMPARISONS = ("<", "<=", ">", ">=")


def unbounded_retries(activity: Activity) -> list[Finding]:
    """One finding per loop of ``activity`` that retries after a failure without a counter."""
    succ = graphs.adjacency(
        (n.id for n in activity.nodes),
        ((e.source, e.target) for e in activity.edges if not (is_boundary_ref(e.source) or is_boundary_ref(e.target))),
    )
    findings = []
    for component in graphs.strongly_connected(succ):
        if len(component) < 2 and not any(n in succ[n] for n in component):
            continue
        retry = next(_retry_decisions(activity, component), None)
        if retry is None or _bounded(activity, component):
            continue
        decision, outcome = retry
        nodes = sorted(component)
        findings.append(
            Finding(
                UNBOUNDED_RETRY,
                f"the loop through {', '.join(nodes)} tries again when {outcome} fails, and no counter bounds the "
                f"attempts: it can retry forever (count them: an IntegerPlus on the loop whose result a decision "
                f"compares, as 'actgen recipe compile' writes retry(times=N))",
                nodes,
                lane=decision.lane,
                file=decision.loc.file or "",
                line=decision.loc.line,
                call_path=activity.name,
                locations=[_location(activity.node(n)) for n in nodes],
            )
        )
    return findings


def _location(node: Node) -> dict:
    return {"element": node.id, "file": node.loc.file or "", "line": node.loc.line}


def _retry_decisions(activity: Activity, component: set[str]) -> Iterator[tuple[Node, str]]:
    """Decisions of the loop with a branch back into it taken on a failed outcome (and the outcome)."""
    for node_id in sorted(component):
        node = activity.node(node_id)
        if node.kind is not NodeKind.DECISION:
            continue
        branches = activity.outgoing(node_id)
        successes = [o for e in branches if not e.is_else for o in _outcome_tests(_parsed(e), True)]
        for edge in branches:
            if edge.target not in component:
                continue
            failed = successes if edge.is_else else list(_outcome_tests(_parsed(edge), False))
            if failed:
                yield node, failed[0]
                break


def _parsed(edge: Edge) -> Expr | None:
    if edge.guard is None or edge.is_else:
        return None
    try:
        return parse(edge.guard)
    except ExpressionError:  # pragma: no cover - the loader parsed every guard
        return None


def _outcome_tests(expr: Expr | None, wanted: bool) -> Iterator[str]:
    """Outcome names that ``expr`` requires to be ``wanted`` (in a conjunction)."""
    if isinstance(expr, Name) and _is_outcome(expr.name):
        if wanted:
            yield expr.name
    elif isinstance(expr, Unary) and expr.op == "not":
        yield from _outcome_tests(expr.operand, not wanted)
    elif isinstance(expr, Binary) and expr.op == "and":
        yield from _outcome_tests(expr.left, wanted)
        yield from _outcome_tests(expr.right, wanted)
    elif isinstance(expr, Binary) and expr.op in ("==", "!="):
        name, value = (expr.left, expr.right) if isinstance(expr.left, Name) else (expr.right, expr.left)
        if isinstance(name, Name) and isinstance(value, Literal) and isinstance(value.value, bool):
            if _is_outcome(name.name) and (value.value == (expr.op == "==")) == wanted:
                yield name.name


def _is_outcome(name: str) -> bool:
    return name.rsplit(".", 1)[-1] in OUTCOMES


def _bounded(activity: Activity, component: set[str]) -> bool:
    """A counter on the loop, fed back from the loop, that a decision on the loop compares."""
    counters = [
        n.id
        for n in activity.nodes
        if n.id in component
        and (n.behavior or n.op) in COUNTERS
        and isinstance(n.args.get("y"), int)
        and n.args["y"] != 0
        and any(e.source in component for e in activity.incoming(n.id) if e.target_pin == "x")
    ]
    for node_id in component:
        node = activity.node(node_id)
        if node.kind is not NodeKind.DECISION:
            continue
        fed = {e.source for e in activity.incoming(node_id) if e.source_pin}
        for edge in activity.outgoing(node_id):
            expr = _parsed(edge)
            if expr is not None and any(_compares(expr, counter, counter in fed) for counter in counters):
                return True
    return False


def _compares(expr: Expr, counter: str, is_value: bool) -> bool:
    """``expr`` compares the counter (its ``result``, or ``value`` when it feeds the decision)."""
    if isinstance(expr, Binary) and expr.op in COMPARISONS:
        names = free_names(expr)
        return f"{counter}.result" in names or (is_value and "value" in names)
    if isinstance(expr, (Binary, Unary)):
        parts = (expr.left, expr.right) if isinstance(expr, Binary) else (expr.operand,)
        return any(_compares(part, counter, is_value) for part in parts)
    return False
