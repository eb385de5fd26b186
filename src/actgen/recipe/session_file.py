"""The one reader of session files (``actgen-session/2``), for every geometry source.

A session says, once: the task, the cell, where the geometry comes from (``geometry``: inline
``parts`` with vertices and faces or an OBJ ``mesh`` each, and/or a ``step`` file; with
``annotations: true`` the skill sequence and targets are the STEP file's skill annotations),
how each skill type's parameters derive (``rules``), and the skill entries (``skills``: the
sequence, or for annotated STEP per-order additions), each with optional ``parameters``
overrides, ``retry`` and ``fallback``. The two older spellings (``session: actgen-session/1``
and ``cad_session: 1``) are read through ``upgrade`` into this shape, lines kept, so old files
keep working and every later message names the line the user wrote.

Only the shape is checked here (keys, with a suggestion for a mistyped one; retry and fallback);
the routes derive the parameters: ``actgen.recipe.session`` (inline, OBJ and STEP instances) and
``actgen.cad.session`` (annotated STEP), both on ``actgen.recipe.derivation``.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

from actgen.errors import Diagnostic, ModelError, SourceLocation
from actgen.loaders.documents import read_yaml_mapping
from actgen.loaders.yaml_tree import YList, YMap
from actgen.recipe.session_parts import SessionProblem, allowed_keys, mapping

FORMAT = "actgen-session/2"
V1 = "actgen-session/1"
CAD_V1 = "cad_session: 1"
TOP_KEYS = (
    "session", "task", "cell", "library", "doc", "geometry", "instances", "targets", "rules", "skills", "tolerances",
)  # fmt: skip
GEOMETRY_KEYS = ("parts", "step", "annotations")
SKILL_KEYS = ("type", "part", "targets", "order", "doc", "parameters", "retry", "fallback")
ANNOTATED_SKILL_KEYS = ("order", "doc", "parameters", "retry", "fallback")  # type and targets: the annotation's
FALLBACK_KEYS = ("type", "part", "targets", "doc", "parameters", "retry")
ANNOTATED_FALLBACK_KEYS = ("type", "doc", "parameters", "retry")
MAX_RETRY = 1000
V1_TOP_KEYS = ("session", "task", "cell", "doc", "parts", "instances", "templates", "skills", "tolerances")
V1_TEMPLATE_KEYS = ("type", "part", "targets", "doc", "parameters")
CAD_V1_KEYS = ("cad_session", "task", "cell", "step", "library", "doc", "targets", "rules", "tolerances")


@dataclass
class SessionFile:
    """A session in the ``actgen-session/2`` shape, with the spelling its file used."""

    path: Path
    tree: YMap
    spelling: str

    @property
    def geometry(self) -> YMap:
        return self.tree.get("geometry") or YMap()

    @property
    def annotated(self) -> bool:
        """Skills from the STEP file's annotations (the CAD route) rather than listed here."""
        return self.geometry.get("annotations") is True

    def step(self) -> Path | None:
        """The session's own STEP file (the default of ``--step``), relative to the session."""
        step = self.geometry.get("step")
        return self.path.parent / str(step) if step else None

    def location(self, line: int | None) -> SourceLocation:
        return SourceLocation(str(self.path), line)


def read_session(path: str | Path) -> SessionFile:
    """The session at ``path`` (any spelling), its shape checked; problems raise ModelError with lines."""
    path = Path(path)
    tree = read_yaml_mapping(path, "session file")
    try:
        upgraded, spelling = upgrade(tree)
        problems = check_shape(upgraded)
    except SessionProblem as exc:
        problems = [exc]
    if problems:  # each skill entry's problem, or the first of the top level
        where = [SourceLocation(str(path), exc.line or tree.line) for exc in problems]
        raise ModelError([Diagnostic("session", str(exc), at) for exc, at in zip(problems, where)])
    return SessionFile(path, upgraded, spelling)


def upgrade(tree: YMap) -> tuple[YMap, str]:
    """``tree`` in the version-2 shape, and the spelling it had (``FORMAT``, ``V1`` or ``CAD_V1``)."""
    if "cad_session" in tree:
        allowed_keys(tree, CAD_V1_KEYS, "a CAD session (cad_session: 1)")
        if tree["cad_session"] != 1 or isinstance(tree["cad_session"], bool):
            raise SessionProblem(f"'cad_session' must be 1 (or write 'session: {FORMAT}')", tree.line_of("cad_session"))
        geometry = _ymap({"annotations": True}, tree.line_of("cad_session"))
        if "step" in tree:
            _put(geometry, "step", tree["step"], tree.line_of("step"))
        return _rebuilt(tree, {"cad_session": ("session", FORMAT)}, geometry), CAD_V1
    if tree.get("session") == V1:
        allowed_keys(tree, V1_TOP_KEYS, f"a session ({V1})")
        geometry = _ymap({}, tree.line_of("parts"))
        if "parts" in tree:
            _put(geometry, "parts", tree["parts"], tree.line_of("parts"))
        upgraded = _rebuilt(tree, {"session": ("session", FORMAT)}, geometry, drop=("parts", "templates"))
        if isinstance(tree.get("skills"), YList):
            skills = YList(_expand_template(entry, tree.get("templates")) for entry in tree["skills"])
            skills.line, skills.item_lines = tree["skills"].line, list(tree["skills"].item_lines)
            upgraded["skills"] = skills
        return upgraded, V1
    if "session" not in tree:
        raise SessionProblem(f"a session file starts with 'session: {FORMAT}'", tree.line)
    if tree["session"] != FORMAT:
        raise SessionProblem(f"'session' must be {FORMAT!r} (or the older {V1!r})", tree.line_of("session"))
    return tree, FORMAT


def check_shape(tree: YMap) -> list[SessionProblem]:
    """Top-level keys and the geometry source (the first problem raises), and each skill entry's
    keys, retry and fallback (one problem per entry, returned)."""
    allowed_keys(tree, TOP_KEYS, "a session")
    geometry = mapping(tree.get("geometry", YMap()), "'geometry'", tree.line_of("geometry"))
    allowed_keys(geometry, GEOMETRY_KEYS, "'geometry'")
    annotated = geometry.get("annotations", False)
    if not isinstance(annotated, bool):
        raise SessionProblem("'annotations' is true or false", geometry.line_of("annotations"))
    required = ("task", "cell") if annotated else ("task", "cell", "instances", "skills")  # cad annotate needs no rules
    for key in required:
        if key not in tree:
            raise SessionProblem(f"missing required key {key!r}", tree.line)
    if annotated:
        for key in ("instances", "parts"):
            if key in tree or key in geometry:
                where = tree if key in tree else geometry
                raise SessionProblem(
                    f"{key!r} goes with listed skills; with 'annotations: true' the parts are the STEP file's",
                    where.line_of(key),
                )
    elif "targets" in tree:
        raise SessionProblem(
            "'targets' (task node -> part ids) is for 'annotations: true'; a listed skill names its own targets",
            tree.line_of("targets"),
        )
    skills = tree.get("skills", YList())
    if not isinstance(skills, YList) or (not skills and not annotated):
        raise SessionProblem("'skills' must be a non-empty list", tree.line_of("skills"))
    problems = []
    for index, raw in enumerate(skills):
        try:
            _check_entry(mapping(raw, "a skill entry", skills.line_of(index)), annotated)
        except SessionProblem as exc:
            problems.append(exc)
    return problems


def _check_entry(entry: YMap, annotated: bool) -> None:
    """One skill entry: its keys (the closest suggested), ``order`` when annotated, retry, fallback."""
    keys, fallback_keys = (ANNOTATED_SKILL_KEYS, ANNOTATED_FALLBACK_KEYS) if annotated else (SKILL_KEYS, FALLBACK_KEYS)
    allowed_keys(entry, keys, "a skill entry" + (" (annotations: true)" if annotated else ""))
    if annotated and "order" not in entry:
        raise SessionProblem("with 'annotations: true' a skill entry names the annotated skill's 'order'", entry.line)
    check_retry(entry)
    if "fallback" in entry:
        alternative = entry["fallback"]
        if not isinstance(alternative, YMap):
            raise SessionProblem("fallback is a skill entry (type, parameters, retry, ...)", entry.line_of("fallback"))
        if "fallback" in alternative:
            raise SessionProblem(
                "a fallback has no fallback of its own here; write the tree in the recipe (docs/tasks.md)",
                alternative.line_of("fallback"),
            )
        allowed_keys(alternative, fallback_keys, "a fallback")
        check_retry(alternative)


def check_retry(entry: YMap) -> None:
    """``retry: N`` is the largest number of attempts: an integer 1..MAX_RETRY (not a bool, not 2.0)."""
    if "retry" not in entry:
        return
    times = entry["retry"]
    if isinstance(times, bool) or not isinstance(times, int) or not 1 <= times <= MAX_RETRY:
        raise SessionProblem(
            f"retry is the largest number of attempts, an integer 1..{MAX_RETRY} (got {times!r})",
            entry.line_of("retry"),
        )


def _ymap(items: dict[str, Any], line: int) -> YMap:
    result = YMap(items)
    result.line, result.key_lines = line, {key: line for key in items}
    return result


def _put(target: YMap, key: str, value: Any, line: int) -> None:
    target[key] = value
    target.key_lines = {**target.key_lines, key: line}


def _rebuilt(tree: YMap, renamed: dict[str, tuple[str, Any]], geometry: YMap, drop: tuple[str, ...] = ()) -> YMap:
    """``tree`` with keys renamed (to new values), ``geometry`` added and ``drop`` (and ``step``) removed."""
    result = _ymap({}, tree.line)
    for key, value in tree.items():
        if key in renamed:
            new_key, new_value = renamed[key]
            _put(result, new_key, new_value, tree.line_of(key))
        elif key not in drop and not (key == "step" and "cad_session" in tree):
            _put(result, key, value, tree.line_of(key))
    if geometry:
        _put(result, "geometry", geometry, geometry.line)
    return result


def _expand_template(raw: Any, templates: Any) -> Any:
    """A version-1 skill entry (and its fallback) with its ``template`` written into it."""
    if not isinstance(raw, YMap):
        return raw
    entry = raw
    if "template" in raw:
        templates = mapping(templates if templates is not None else YMap(), "templates", raw.line)
        name = raw["template"]
        if name not in templates:
            raise SessionProblem(
                f"no template {name!r}; templates: {', '.join(templates) or 'none'}", raw.line_of("template")
            )
        template = mapping(templates[name], "a template", templates.line_of(name))
        allowed_keys(template, V1_TEMPLATE_KEYS, "a template")
        entry = overlay(template, YMap({k: v for k, v in raw.items() if k != "template"}), raw.line)
        entry.key_lines = {**template.key_lines, **raw.key_lines}
        entry.line = raw.line
        if "parameters" in template or "parameters" in raw:
            parameters = overlay(template.get("parameters"), raw.get("parameters"), raw.line)
            _put(entry, "parameters", parameters, raw.line_of("parameters") if "parameters" in raw else raw.line)
    if isinstance(entry.get("fallback"), YMap):
        _put(entry, "fallback", _expand_template(entry["fallback"], templates), entry.line_of("fallback"))
    return entry


def overlay(base: Any, top: Any, line: int | None) -> YMap:
    """``top`` over ``base`` (an entry's parameters over its type's rules), keeping each key's line."""
    base = mapping(base, "a mapping", line) if base is not None else YMap()
    top = mapping(top, "a mapping", line) if top is not None else YMap()
    merged = YMap({**base, **top})
    merged.line = top.line or base.line or (line or 0)
    merged.key_lines = {**base.key_lines, **top.key_lines}
    return merged


def upgraded_text(session: SessionFile) -> str:
    """The session as ``actgen-session/2`` YAML (``actgen recipe upgrade``): the shape ``upgrade``
    gives, so a version-1 template is written into each entry that named it; comments are not kept."""
    import yaml

    from actgen.loaders.yaml_tree import plain

    header = f"# {session.path.name}, converted from {session.spelling!r} by 'actgen recipe upgrade'\n"
    return header + yaml.safe_dump(
        plain(session.tree), sort_keys=False, allow_unicode=True, width=120, default_flow_style=None
    )
