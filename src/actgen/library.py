"""A resolved model library: every activity of a directory tree, its calls checked.

Loading a library runs each file's loader, the single-activity well-formedness checks, and the
checks that need more than one activity: unknown behaviours, argument names and types, the layer
rules of the paper (task -> skill -> primitive) and recursive call cycles.
"""

from __future__ import annotations

import os
import re
from collections.abc import Iterable, Iterator, Sequence
from pathlib import Path

from actgen.errors import Diagnostic, InputError, ModelError, Severity, SourceLocation, has_errors
from actgen.gcpause import paused_gc
from actgen.loaders import LOADERS, load_checked
from actgen.loaders.limited import read_limited
from actgen.model.elements import PURE_OPS, Activity, EdgeKind, Layer, Node, NodeKind, is_boundary_ref
from actgen.model.types import ValueType, parse_type, value_matches
from actgen.model.wellformed import check_activity, check_guard_names
from actgen.stdlib import FUNCTIONS, standard_activity
from actgen.suggest import did_you_mean

MAX_CALL_DEPTH = 100  # the paper's hierarchy is 3 deep; 3,000 levels overflowed the verifier's recursion

# Sub-directories of a model tree that hold other documents (cells, recipes, CAD sessions).
NON_MODEL_DIRS = frozenset({"cells", "recipes", "sessions", "cad", "multirobot"})

ALLOWED_CALLEES: dict[Layer, frozenset[Layer]] = {
    Layer.TASK: frozenset({Layer.SKILL}),
    Layer.SKILL: frozenset({Layer.SKILL, Layer.PRIMITIVE}),
    Layer.PRIMITIVE: frozenset({Layer.PRIMITIVE}),
}


class Library:
    """Activities by name, every diagnostic of loading and checking them, and the files read."""

    def __init__(
        self,
        activities: dict[str, Activity] | None = None,
        diagnostics: list[Diagnostic] | None = None,
        files: list[str] | None = None,
        failed_files: list[str] | None = None,
    ):
        self.activities: dict[str, Activity] = {} if activities is None else activities
        self.diagnostics: list[Diagnostic] = [] if diagnostics is None else diagnostics
        self.files: list[str] = [] if files is None else files
        self.failed_files: list[str] = [] if failed_files is None else failed_files  # load errors: activities lost

    def __repr__(self) -> str:
        counts = f"{len(self.activities)} activities, {len(self.diagnostics)} diagnostics, {len(self.files)} files"
        return f"Library({counts})"

    # --- access -------------------------------------------------------------------------------

    def get(self, name: str) -> Activity:
        """The activity called ``name``; an unknown name is an error listing the known ones."""
        try:
            return self.activities[name]
        except KeyError:
            known = ", ".join(sorted(self.activities)) or "none"
            raise InputError(
                f"unknown activity {name!r}{did_you_mean(name, self.activities)}; known activities: {known}"
            ) from None

    def callee(self, node: Node) -> Activity | None:
        return self.activities.get(node.behavior or "")

    def call_outputs(self, activity: Activity) -> dict[str, list[str]]:
        """For each call node of ``activity``, the output names of the activity it calls."""
        table: dict[str, list[str]] = {}
        for node in activity.calls():
            callee = self.callee(node)
            if callee is not None:
                table[node.id] = [p.name for p in callee.outputs]
        return table

    def by_layer(self, layer: Layer) -> list[Activity]:
        return [a for a in self.activities.values() if a.layer is layer]

    @property
    def ok(self) -> bool:
        return not has_errors(self.diagnostics)

    def raise_for_errors(self, activity: str | None = None) -> None:
        """Raise ModelError for the library's errors; with ``activity``, only for the errors that
        affect it: in itself, in what it calls, and file-level errors of their files."""
        errors = [d for d in self.diagnostics if d.severity is Severity.ERROR]
        if activity is not None and activity in self.activities:
            scope = self.call_closure(activity)
            files = {self.activities[name].loc.file for name in scope}
            errors = [d for d in errors if d.activity in scope or (d.activity is None and d.location.file in files)]
        if errors:
            raise ModelError(errors)

    def call_closure(self, name: str) -> set[str]:
        """``name`` and every activity it calls, directly or through others."""
        seen, stack = {name}, [name]
        while stack:
            for node in self.activities[stack.pop()].calls():
                if node.behavior in self.activities and node.behavior not in seen:
                    seen.add(node.behavior)
                    stack.append(node.behavior)
        return seen

    def _record(self, owner: str, diagnostics: Iterable[Diagnostic]) -> None:
        self.diagnostics.extend(d if d.activity else d.replace(activity=owner) for d in diagnostics)

    # --- building -----------------------------------------------------------------------------

    @classmethod
    def load(cls, paths: Sequence[Path | str] | Path | str) -> Library:
        """Load files and directory trees (recursively, by registered suffix) and check them."""
        if isinstance(paths, (str, Path)):
            paths = [paths]
        library = cls()
        with paused_gc(settle=True):  # a large library is hundreds of thousands of long-lived objects
            for path in paths:
                path = Path(path)
                if not path.exists():
                    library.diagnostics.append(
                        Diagnostic("not-found", "no such file or directory", SourceLocation(str(path)))
                    )
                    continue
                unreadable: list[OSError] = []
                files = model_files(path, unreadable)
                for problem in unreadable:  # a permission error is an error, not "no model files"
                    library.diagnostics.append(
                        Diagnostic(
                            "unreadable",
                            f"cannot read directory: {problem.strerror}",
                            SourceLocation(str(problem.filename or path)),
                        )
                    )
                if not files and not unreadable:  # else a mistyped or empty folder validates as "no problems found"
                    library.diagnostics.append(
                        Diagnostic(
                            "no-models",
                            f"no model files ({', '.join(sorted(LOADERS))}) in this directory",
                            SourceLocation(str(path)),
                            severity=Severity.WARNING,
                        )
                    )
                for file in files:
                    library.add_file(file)
            library.check()
        return library

    @classmethod
    def from_activities(cls, activities: Iterable[Activity]) -> Library:
        """A library from activities built in code (tests, generators, converters)."""
        library = cls()
        for activity in activities:
            library._add(activity)
            library._record(activity.name, check_activity(activity))
        library.check()
        return library

    def add_file(self, path: Path | str) -> None:
        result, checks = load_checked(path)  # from the user's cache when the file is unchanged
        self.files.append(str(path))
        self.diagnostics.extend(result.diagnostics)
        if has_errors(result.diagnostics):
            self.failed_files.append(str(path))
        for activity, found in zip(result.activities, checks):
            self._record(activity.name, found)
            self._add(activity)

    def _add(self, activity: Activity) -> None:
        first = self.activities.get(activity.name)
        if first is not None:
            self.diagnostics.append(
                Diagnostic(
                    "duplicate-activity",
                    f"activity {activity.name!r} is already defined at {first.loc}",
                    activity.loc,
                    activity.name,
                )
            )
            return
        self.activities[activity.name] = activity

    def check(self) -> None:
        self._add_standard_behaviours()
        calls: list[Diagnostic] = []
        for activity in self.activities.values():
            calls.extend(d if d.activity else d.replace(activity=activity.name) for d in check_calls(self, activity))
            unresolved = frozenset(n.id for n in activity.calls() if self.callee(n) is None)
            self._record(activity.name, check_guard_names(activity, self.call_outputs(activity), unresolved))
        self.diagnostics.extend(fold_cascade(self, calls))
        self.diagnostics.extend(check_call_cycles(self))

    def _add_standard_behaviours(self) -> None:
        """Calls to library functions (fUML's IntegerPlus, ...) resolve to built-in activities."""
        wanted = {n.behavior for a in list(self.activities.values()) for n in a.calls() if n.behavior}
        for name in sorted(wanted - set(self.activities)):
            activity = standard_activity(name)
            if activity is not None:
                self.activities[name] = activity


def model_files(path: Path, unreadable: list[OSError] | None = None) -> list[Path]:
    """Model files under ``path`` in a stable order; anything given by name that is not a
    directory is taken (its reader refuses FIFOs and devices); directories that cannot be listed
    go to ``unreadable``."""
    if not path.is_dir():
        return [path]
    found: list[Path] = []
    splitext = os.path.splitext  # (a Path per name only for the files taken: a thousand cost 15 ms)
    for root, dirs, files in os.walk(path, onerror=unreadable.append if unreadable is not None else None):
        dirs[:] = sorted(d for d in dirs if d not in NON_MODEL_DIRS and not d.startswith("."))
        folder = Path(root)
        for name in sorted(files):
            if splitext(name)[1].lower() in LOADERS:
                found.append(folder / name)
    return found


def _diag(code: str, message: str, node: Node, hint: str | None = None) -> Diagnostic:
    return Diagnostic(code, message, node.loc, node.id, hint=hint)


def fold_cascade(library: Library, diagnostics: list[Diagnostic]) -> list[Diagnostic]:
    """No error cascade: a call to a behaviour that a file failed to load (its name appears in
    that file's text) is not an error of its own; the calls are folded into one note per file."""
    if not any(d.code == "unknown-behavior" for d in diagnostics):
        return diagnostics  # nothing can have cascaded: the failed files are not read again
    texts = {path: _text(path) for path in library.failed_files}
    waiting: dict[str, list[tuple[str, Diagnostic]]] = {}
    kept: list[Diagnostic] = []
    for d in diagnostics:
        name = _missing_behaviour(library, d)
        home = next((path for path, text in texts.items() if name and _names(text, name)), None)
        if home is None or name is None:
            kept.append(d)
        else:
            waiting.setdefault(home, []).append((name, d))
    for path, folded in waiting.items():
        names = sorted({name for name, _ in folded})
        callers = sorted({d.activity or "?" for _, d in folded})
        kept.append(
            Diagnostic(
                "unresolved-calls",
                f"{len(folded)} call(s) to {', '.join(map(repr, names))} (from {', '.join(callers)}) "
                "wait for this file, which failed to load; they resolve once its errors are fixed",
                SourceLocation(path),
                None,
                Severity.WARNING,
            )
        )
    return kept


def _missing_behaviour(library: Library, diagnostic: Diagnostic) -> str | None:
    if diagnostic.code != "unknown-behavior" or diagnostic.activity not in library.activities:
        return None
    node = library.activities[diagnostic.activity].node_map.get(diagnostic.element or "")
    return node.behavior if node is not None else None


def _names(text: str, name: str) -> bool:
    """``name`` occurs in ``text`` as a whole name (``pick`` not inside ``pick_localized``)."""
    return re.search(rf"(?<![\w-]){re.escape(name)}(?![\w-])", text) is not None


def _text(path: str) -> str:
    """A failed file's text, read within the input limit (a FIFO or /dev/zero gives nothing)."""
    try:
        return read_limited(path).decode("utf-8", errors="replace")
    except OSError:  # InputLimitError is one
        return ""


def check_calls(library: Library, activity: Activity) -> Iterator[Diagnostic]:
    """Calls name known activities of an allowed layer with arguments their callee accepts."""
    fed_by_flow: dict[str, set[str]] = {}
    object_flow, action, call = EdgeKind.OBJECT, NodeKind.ACTION, NodeKind.CALL  # looked up once, not per element
    for edge in activity.edges if object_flow in activity.edge_column("kind") else ():
        if edge.kind is object_flow and edge.target_pin and not is_boundary_ref(edge.target):
            fed_by_flow.setdefault(edge.target, set()).add(edge.target_pin)
    # in a primitive only call nodes can be wrong here: walk those alone (same findings, same order)
    for node in activity.nodes if activity.layer is not Layer.PRIMITIVE else activity.calls():
        if node.kind is action and node.op and node.op not in PURE_OPS and activity.layer is not Layer.PRIMITIVE:
            yield _diag(
                "layer-violation",
                f"device operation {node.op!r} in a {activity.layer.value}: only primitives drive devices (call a "
                "primitive instead)",
                node,
            )
        if node.kind is not call or not node.behavior:
            continue
        callee = library.callee(node)
        if callee is None:
            known = ", ".join(sorted(library.activities)) or "none"
            yield _diag(
                "unknown-behavior",
                f"call to unknown behaviour {node.behavior!r}{did_you_mean(node.behavior, library.activities)}",
                node,
                f"known activities: {known}",
            )
            continue
        allowed = ALLOWED_CALLEES[activity.layer]
        pure = callee.name in FUNCTIONS and callee is standard_activity(callee.name)  # computes, drives nothing
        if callee.layer not in allowed and not pure:
            yield _diag(
                "layer-violation",
                f"a {activity.layer.value} may call {' or '.join(sorted(layer.value for layer in allowed))} "
                "activities, "
                f"but {callee.name!r} is a {callee.layer.value}",
                node,
            )
        yield from _check_arguments(activity, node, callee, fed_by_flow.get(node.id, set()))
    yield from _check_output_pins(library, activity)


def _check_arguments(activity: Activity, node: Node, callee: Activity, fed: set[str]) -> Iterator[Diagnostic]:
    params = callee.parameter_map
    for name, value in node.args.items():
        param = params.get(name)
        if param is None:
            known = ", ".join(params) or "none"
            yield _diag(
                "unknown-argument",
                f"{callee.name!r} has no parameter {name!r}{did_you_mean(name, params)}; its parameters: {known}",
                node,
            )
            continue
        expected = parse_type(param.type)
        if expected is None:
            continue
        if isinstance(value, str) and value.startswith("$"):
            source = activity.parameter_map.get(value[1:])
            actual = parse_type(source.type) if source else None
            if actual is not None and not _compatible(actual, expected):
                yield _diag(
                    "argument-type",
                    f"argument {name!r} of {callee.name!r} expects {expected.value}, but ${source.name} is "
                    f"{actual.value}",
                    node,
                )
        elif not value_matches(value, expected):
            yield _diag(
                "argument-type",
                f"argument {name!r} of {callee.name!r} expects {expected.value}, got {value!r}"[:300],
                node,
            )
    for name in fed:
        if name not in params:
            known = ", ".join(params) or "none"
            yield _diag(
                "unknown-argument",
                f"object flow into {node.id}.{name}: {callee.name!r} has no parameter {name!r}; its parameters: "
                f"{known}",
                node,
            )
    for param in callee.parameters:
        if not param.has_default and param.name not in node.args and param.name not in fed:
            yield _diag(
                "missing-argument", f"call to {callee.name!r} does not give required parameter {param.name!r}", node
            )


def _check_output_pins(library: Library, activity: Activity) -> Iterator[Diagnostic]:
    for edge in activity.edges if any(activity.edge_column("source_pin")) else ():  # (pins are rare: in C first)
        if not edge.source_pin or is_boundary_ref(edge.source):
            continue
        node = activity.node_map.get(edge.source)
        if node is None or node.kind is not NodeKind.CALL:
            continue
        callee = library.callee(node)
        if callee is not None and edge.source_pin not in callee.output_map:
            known = ", ".join(callee.output_map) or "none"
            yield Diagnostic(
                "unknown-pin",
                f"{callee.name!r} has no output {edge.source_pin!r} (its outputs: {known})",
                edge.loc,
                node.id,
            )


def _compatible(actual: ValueType, expected: ValueType) -> bool:
    if ValueType.ANY in (actual, expected) or actual is expected:
        return True
    return actual is ValueType.INT and expected is ValueType.FLOAT


def check_call_cycles(library: Library) -> Iterator[Diagnostic]:
    """Recursive call cycles (a calls b calls a) cannot run to completion on a controller."""
    graph: dict[str, list[tuple[str, Node]]] = {}
    for activity in library.activities.values():
        graph[activity.name] = [(n.behavior, n) for n in activity.calls() if n.behavior in library.activities]
    state: dict[str, int] = {}
    depth: dict[str, int] = {}  # longest call chain below an activity, itself included
    reported: set[frozenset[str]] = set()
    for start in sorted(graph):
        if state.get(start):
            continue
        stack: list[tuple[str, Iterator[tuple[str, Node]]]] = [(start, iter(graph[start]))]
        path = [start]
        state[start] = 1
        while stack:
            name, successors = stack[-1]
            advanced = False
            for callee, node in successors:
                if state.get(callee) == 1:
                    cycle = path[path.index(callee) :] + [callee]
                    key = frozenset(cycle)
                    if key not in reported:
                        reported.add(key)
                        yield Diagnostic("call-cycle", f"recursive call cycle: {' -> '.join(cycle)}", node.loc, node.id)
                elif not state.get(callee):
                    state[callee] = 1
                    path.append(callee)
                    stack.append((callee, iter(graph[callee])))
                    advanced = True
                    break
            if not advanced:
                state[name] = 2
                depth[name] = 1 + max(
                    (depth.get(callee, 0) for callee, _ in graph[name] if state.get(callee) == 2), default=0
                )
                path.pop()
                stack.pop()
    deepest = max(depth, key=lambda n: (depth[n], n), default=None)
    if deepest is not None and depth[deepest] > MAX_CALL_DEPTH:
        activity = library.activities[deepest]
        yield Diagnostic(
            "call-depth",
            f"call hierarchy {depth[deepest]} levels deep below {deepest!r}; at most {MAX_CALL_DEPTH} "
            "(simulation, verification and the generated controllers nest once per level)",
            activity.loc,
            deepest,
        )
