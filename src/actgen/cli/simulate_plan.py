"""``simulate`` from the plan cache: a repeated run of unchanged models skips the load.

A plan (``actgen.semantics.plan``) is the compiled activity a run executed, kept in the user
cache under a key made of every model file's path and bytes, the activity asked for and the size
limit. Only the plain command has one: YAML models, no inputs, the ``timing`` devices, no
``--gantt`` or ``--html`` (those read the model), and a library without errors. Anything else,
and any miss, runs the usual way (which stores the plan for next time when it can).
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from actgen.errors import ActgenError
from actgen.library import Library, model_files
from actgen.loaders import CACHEABLE
from actgen.loaders.cache import CORRUPT, cache_dir, read_entry, write_entry
from actgen.loaders.limited import max_model_bytes, read_limited
from actgen.semantics.compiled import compiled
from actgen.semantics.inputs import bind_inputs
from actgen.semantics.plan import FORM, KIND, PlanActivity, decode, encode, plain, plan_key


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


def cached_plan(key: str, paths: list[str]) -> tuple[str, list[str], dict[str, Any], Any] | None:
    """(activity, its output names, its parameter values, its compiled form) of the plan ``key``, or None."""

    def load_model(name: str):  # only a message needs the model itself
        return lambda: Library.load(paths).get(name)

    def unpack(body: Any) -> tuple[str, list[str], dict[str, Any], Any]:
        name, outputs, params = body["activity"], body["outputs"], body["params"]
        if name.__class__ is not str or outputs.__class__ is not list or not set(map(type, outputs)) <= {str}:
            raise ValueError("not a plan")
        if params.__class__ is not dict:
            raise ValueError("not a plan")
        return name, outputs, params, decode(body["form"], PlanActivity(name, load_model(name)))

    return read_entry(KIND, key, FORM, "plan", unpack)


def store_plan(key: str, library: Library, name: str) -> None:
    """Keep the plan of ``name`` for the next run, when it has one (``semantics.plan.encode``)."""
    if not library.ok:
        return
    activity = library.get(name)
    try:
        params = bind_inputs(activity, {})  # the run had no inputs: its parameters' defaults
        form = encode(compiled(activity), activity)
    except (ActgenError, *CORRUPT):  # a required parameter, or a value a plan cannot hold: not cached
        return
    if form is not None and plain(params):
        body = {"activity": name, "outputs": list(activity.output_map), "params": params, "form": form}
        write_entry(KIND, key, FORM, "plan", body)
