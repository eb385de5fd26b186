"""``validate``'s check that a decision's guards cover every value its parameters and outputs may take.

Per decision without an ``else`` branch, the guards alone (no path, no other decision) are read as
constraints over the activity's typed parameters and declared outputs; when no guard holds for
some value the decision would stop a run there, so ``validate`` warns with that value. Guards that
read something with no declared domain are left to ``verify`` (which says so).
"""

from __future__ import annotations

from actgen.errors import Diagnostic, Severity
from actgen.library import Library
from actgen.model.elements import Activity, NodeKind
from actgen.verify.datacheck import witness_text
from actgen.verify.guards import Recorder
from actgen.verify.scopes import top_env
from actgen.verify.solver import neg, solve

CODE = "guards-not-exhaustive"


def guard_warnings(library: Library) -> list[Diagnostic]:
    """One warning per decision whose guards leave some value with no branch to take."""
    found: list[Diagnostic] = []
    for activity in library.activities.values():
        found.extend(_activity_warnings(library, activity))
    return found


def _activity_warnings(library: Library, activity: Activity) -> list[Diagnostic]:
    env = top_env(library, activity)
    warnings: list[Diagnostic] = []
    for node in activity.nodes:
        edges = activity.outgoing(node.id)
        if node.kind is not NodeKind.DECISION or not edges or any(e.is_else for e in edges):
            continue
        recorder = Recorder(library)
        decision = recorder.read(node.id, node, activity, env, edges)
        if recorder.problems or not decision.reads_names:
            continue
        outcome = solve(neg(decision.cover()), decision.variables)
        if outcome.status != "sat":
            continue
        values = witness_text(outcome.model or {}, decision.variables)
        guards = ", ".join(repr(e.guard) for e in edges if e.guard is not None)
        message = f"decision {node.id}: no guard holds for {values} (guards {guards}, no else branch): a run stops here"
        warnings.append(Diagnostic(CODE, message, node.loc, node.id, Severity.WARNING, activity.name))
    return warnings
