"""Where a run left things behind (stuck tokens after a deadlock, leftovers at an activity final),
and the result record built from a finished run.

Every entry names the node path, its lane and the edge the token sits on, and says what the node
is waiting for, so a deadlock report points straight at the join or action that cannot fire.
"""

from __future__ import annotations

from collections.abc import Iterator
from itertools import compress
from operator import attrgetter, itemgetter
from typing import TYPE_CHECKING

from actgen.model.elements import NodeKind
from actgen.semantics.compiled import CNode
from actgen.semantics.state import Execution
from actgen.semantics.trace import EventRows, ExecutionResult, Status, StuckToken, critical_chain

# in C: a generator over a long trace costs 1 ms per 15,000 events
_ID = attrgetter("id")
_END = itemgetter(1)  # an event row's end (trace.EventRows)

if TYPE_CHECKING:
    from actgen.semantics.executor import Run


def _waiting_reason(run: Run, execution: Execution, node: CNode) -> str:
    missing = execution.missing_inputs(node)
    if node.kind is NodeKind.JOIN:
        return f"join {node.id} waits for a token on {', '.join(missing)}" if missing else f"join {node.id} cannot fire"
    if node.kind is NodeKind.ACCEPT and not missing:
        return f"accept {node.id} waits for signal {node.signal!r}, which nobody sent"
    if missing:
        return f"{node.kind.value} {node.id} waits for all its inputs (implicit join); missing: {', '.join(missing)}"
    return f"{node.kind.value} {node.id} holds a token it cannot use"


def _token_entries(run: Run, execution: Execution, reason: str | None) -> Iterator[StuckToken]:
    nodes = execution.compiled.nodes
    for edge in execution.compiled.edges:
        count = execution.live[edge.index] if edge.target >= 0 else 0
        if not count:
            continue
        node = nodes[edge.target]
        why = reason or _waiting_reason(run, execution, node)
        tokens = f"{count} tokens" if count > 1 else "a token"
        yield StuckToken(
            execution.node_path(node), node.id, node.lane, execution.compiled.edge_text(edge.index), f"{tokens}: {why}"
        )
    for index, why in execution.blocked:
        node = nodes[index]
        yield StuckToken(execution.node_path(node), node.id, node.lane, None, f"{node.kind.value} {node.id}: {why}")


def collect_stuck(run: Run, execution: Execution) -> list[StuckToken]:
    """Everything still waiting in ``execution`` and its running calls at a deadlock."""
    found = list(_token_entries(run, execution, None))
    nodes = execution.compiled.nodes
    for index in execution.compiled.root_accepts:
        if index not in execution.fired_accepts:
            node = nodes[index]
            found.append(
                StuckToken(
                    execution.node_path(node),
                    node.id,
                    node.lane,
                    None,
                    f"accept {node.id} waits for signal {node.signal!r}, which nobody sent",
                )
            )
    for index, child in execution.children.items():
        node = nodes[index]
        found.append(
            StuckToken(
                execution.node_path(node), node.id, node.lane, None, f"call {node.id} waits for {child.path} to finish"
            )
        )
        found.extend(collect_stuck(run, child))
    return found


def leftovers(run: Run, execution: Execution, reason: str) -> list[StuckToken]:
    """What an activity final destroys: tokens, running actions and calls (improper completion)."""
    found = list(_token_entries(run, execution, reason))
    nodes = execution.compiled.nodes
    for index, running in execution.running.items():
        node = nodes[index]
        state = "still running" if running.event is not None else f"still waiting for lane {node.lane}"
        found.append(
            StuckToken(execution.node_path(node), node.id, node.lane, None, f"action {node.id} {state}: {reason}")
        )
    for index, child in execution.children.items():
        node = nodes[index]
        found.append(
            StuckToken(execution.node_path(node), node.id, node.lane, None, f"call {node.id} still running: {reason}")
        )
        found.extend(leftovers(run, child, reason))
    return found


def _status(run: Run, root: Execution) -> tuple[Status, str]:
    if not root.done:
        run.stuck.extend(collect_stuck(run, root))
        first = run.stuck[0].format() if run.stuck else "nothing can move"
        return Status.DEADLOCK, f"deadlock at t={run.now:g}: {len(run.stuck)} stuck; first: {first}"
    for signal, pending in run.signals.items():
        if pending:
            run.stuck.append(
                StuckToken(
                    root.path, signal, None, None, f"{len(pending)} signal(s) {signal!r} sent but never accepted"
                )
            )
    if run.stuck:
        return (
            Status.IMPROPER_COMPLETION,
            f"completed with {len(run.stuck)} thing(s) left over; first: {run.stuck[0].format()}",
        )
    return Status.COMPLETED, f"completed at t={run.now:g}"


def build_result(run: Run, root: Execution, status: Status | None, message: str) -> ExecutionResult:
    """The result of ``run``; ``status`` None means: decide from what the run left behind."""
    if status is None:
        status, message = _status(run, root)
    chain = critical_chain(run.events)
    executions: dict[str, int] = {}
    for execution in run.executions:  # each fired node's path and count, in node order (made in C)
        counts = execution.counts
        fired = compress(map(_ID, execution.compiled.nodes), counts)
        executions.update(zip(map((execution.path + "/").__add__, fired), filter(None, counts)))
    return ExecutionResult(
        activity=root.compiled.name,
        status=status,
        makespan=max(map(_END, run.events), default=0.0),
        events=EventRows(run.events),  # made into Event objects only if read
        executions=executions,
        outputs=dict(root.outputs),
        stuck=run.stuck,
        critical_path=[run.events[i][4] for i in chain],
        message=message,
        steps=run.steps,
        critical_events=chain,
        console=list(run.console.output),
    )
