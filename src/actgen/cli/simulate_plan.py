"""``simulate`` from the plan cache: a repeated run of unchanged models skips the load.

A plan (``actgen.semantics.plan``) is the compiled activity a run executed and the compiled
activities it calls, kept in the user cache under a key made of every model file's path and
bytes, the activity asked for and the size limit. Only the plain command has one: YAML models,
no inputs, the ``timing`` devices, no ``--gantt`` or ``--html`` (those read the model), and a
library without errors. Anything else, and any miss, runs the usual way (which stores the plan
for next time when it can)."""

from __future__ import annotations

import argparse
from collections.abc import Callable
from pathlib import Path
from typing import Any, NamedTuple

from actgen.errors import ActgenError
from actgen.library import Library, model_files
from actgen.loaders import CACHEABLE
from actgen.loaders.cache import CORRUPT, cache_dir, read_entry, write_entry
from actgen.loaders.limited import max_model_bytes, read_limited
from actgen.model.elements import Activity, Layer
from actgen.semantics.compiled import compiled, remember
from actgen.semantics.inputs import bind_inputs
from actgen.semantics.plan import FORM, KIND, PlanActivity, decode, encode, plain, plan_key, planned, signature


class Plan(NamedTuple):
    """What a run from the plan cache needs: no library, no model."""

    name: str
    outputs: list[str]  # the activity's output names (whether it reports ``ok``)
    params: dict[str, Any]  # the values its parameters start with
    skills: set[str]  # the skills among the activities it calls (naming the one that failed)
    activities: dict[str, PlanActivity]  # it and every activity it calls, their forms remembered


def key_of(args: argparse.Namespace) -> str | None:
    """The plan key of this command, or None when it cannot have a plan (see the module)."""
    if args.input or args.inputs or args.sample_inputs or args.gantt or getattr(args, "html", None):
        return None
    if args.devices != "timing" or cache_dir() is None:
        return None
    try:
        limit = max_model_bytes()
        files = []
        for path in map(Path, args.paths):
            unreadable: list[OSError] = []
            found = model_files(path, unreadable) if path.exists() else []
            if not found or unreadable:
                return None
            for file in found:
                data = read_limited(file)
                if file.suffix.lower() not in CACHEABLE or len(data) > limit:
                    return None  # the usual way reports it, or reads what the plan cannot key
                files.append((str(file), data))
    except (OSError, ActgenError):
        return None  # the usual way says what is wrong
    return plan_key(files, args.activity, limit)


def cached_plan(key: str, paths: list[str]) -> Plan | None:
    """The plan ``key`` from the cache, its activities' compiled forms remembered, or None."""
    return read_entry(KIND, key, FORM, "plan", lambda body: _unpack(body, paths))


def _unpack(body: Any, paths: list[str]) -> Plan:
    name, params, skills, forms = body["activity"], body["params"], body["skills"], body["forms"]
    if name.__class__ is not str or params.__class__ is not dict or forms.__class__ is not dict or name not in forms:
        raise ValueError("not a plan")
    if not set(map(type, skills)) <= {str}:
        raise ValueError("not a plan")
    library: list[Library] = []

    def load_model(name: str) -> Callable[[], Activity]:  # only a message needs the model itself
        def load() -> Activity:
            if not library:
                library.append(Library.load(paths))
            return library[0].get(name)

        return load

    activities = {}
    for callee, entry in forms.items():
        activity = planned(callee, entry, load_model(callee))
        activities[callee] = activity
        remember(decode(entry["form"], activity))
    return Plan(name, [p.name for p in activities[name].outputs], params, set(skills), activities)


def store_plan(key: str, library: Library, name: str) -> None:
    """Keep the plan of ``name`` and what it calls for the next run, when it has one
    (``semantics.plan.encode``)."""
    if not library.ok:
        return
    root = library.get(name)
    forms = {}
    try:
        params = bind_inputs(root, {})  # the run had no inputs: its parameters' defaults
        for callee in sorted(library.call_closure(name)):
            activity = library.get(callee)
            form, call = encode(compiled(activity), activity), signature(activity)
            if form is None or call is None:
                return
            forms[callee] = {**call, "form": form}
    except (ActgenError, *CORRUPT):  # a required parameter, or a value a plan cannot hold: not cached
        return
    if plain(params):
        skills = sorted(n for n in forms if library.get(n).layer is Layer.SKILL)
        write_entry(KIND, key, FORM, "plan", {"activity": name, "params": params, "skills": skills, "forms": forms})
