"""An edge's token queue exists only while it holds tokens: a deque is 600 bytes, and one kept for
every edge of a 100,000-node chain was most of the memory of a run."""

from __future__ import annotations

from actgen.model.elements import Activity, Edge, Lane, Layer, Node, NodeKind
from actgen.semantics.compiled import compile_activity
from actgen.semantics.state import Execution, Token


def _chain(length: int) -> Activity:
    ids = ["start", *[f"a{i}" for i in range(length)], "done"]
    nodes = [Node("start", NodeKind.INITIAL, lane="l"), Node("done", NodeKind.FINAL, lane="l")]
    nodes += [Node(f"a{i}", NodeKind.ACTION, lane="l", op="w", duration=1.0) for i in range(length)]
    edges = [Edge(a, b) for a, b in zip(ids, ids[1:])]
    return Activity("chain", Layer.PRIMITIVE, lanes=(Lane("l"),), nodes=tuple(nodes), edges=tuple(edges))


def test_taking_the_last_token_drops_the_queue():
    execution = Execution(compile_activity(_chain(2)), "chain", None, None, 0)
    first, second = Token(None, False, None), Token(None, False, None)
    execution.put(0, first)
    execution.put(0, second)
    assert execution.take(0) is first and execution.queues[0] is not None  # one left: kept
    assert execution.take(0) is second and execution.queues[0] is None
    execution.put(0, Token(1, True, None))  # a later token makes a new queue
    assert execution.live[0] == 1 and execution.take(0).value == 1 and execution.queues[0] is None


def test_a_finished_chain_holds_no_queue(monkeypatch):
    from actgen.library import Library
    from actgen.semantics import executor

    library = Library.from_activities([_chain(50)])
    seen = []
    monkeypatch.setattr(executor, "build_result", lambda run, root, *a: seen.append(root) or (run, root))
    executor.execute(library, "chain")
    (root,) = seen
    assert root.done and root.queues == [None] * len(root.queues)
