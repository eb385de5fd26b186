"""The CAD route of a session file: skills from a STEP file's annotations, rules per skill type.

A session (``actgen.recipe.session_file``, ``actgen-session/2``) whose ``geometry`` is
``{step: FILE.step, annotations: true}`` names the task file, the cell and the default STEP
file; gives each task step its target parts (``targets``, used by ``actgen cad annotate``); and,
per skill *type*, the geometry rules that turn an annotated skill's targets into its parameters
(``rules``); ``skills`` entries, by the annotated ``order``, add ``parameters`` overrides,
``retry`` and ``fallback``. The old ``cad_session: 1`` spelling is read through the same loader.
A rule is one of

- a literal pose ``{position, quaternion}`` (or any other literal value),
- ``{select, target, frame, offset}``: a pose from selected vertices (figure 6),
- ``{relative_to, offset}``: another parameter of the skill, offset in its own frame,
- ``{features: [...], target, spacing}``: the localisation-feature recipe (figure 7).

``select`` has exactly one of ``face`` (face index), ``face_normal`` (the one face whose outward
normal, in the part's frame, is within ``tolerance_deg``), ``vertices`` (vertex ids, in order) or,
for features, ``edges`` (a chain of edge ids); ``wire`` picks a face's wire (0 outer, 1.. holes).
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Any, Literal

from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator

from actgen.errors import Diagnostic, ModelError, SourceLocation
from actgen.loaders.documents import line_at, validation_diagnostics
from actgen.loaders.yaml_tree import YMap, plain
from actgen.recipe.session_file import SessionFile, read_session

Vector3 = Annotated[list[float], Field(min_length=3, max_length=3)]


class _Strict(BaseModel):
    model_config = ConfigDict(frozen=True, extra="forbid", allow_inf_nan=False)


class Select(_Strict):
    face: int | None = Field(default=None, ge=0)
    face_normal: Vector3 | None = None
    vertices: list[Annotated[int, Field(ge=0)]] | None = None
    edges: list[Annotated[int, Field(ge=0)]] | None = None
    wire: int | None = Field(default=None, ge=0)
    tolerance_deg: float = Field(default=5.0, gt=0, le=90)

    @model_validator(mode="after")
    def _one_kind(self) -> Select:
        given = [k for k in ("face", "face_normal", "vertices", "edges") if getattr(self, k) is not None]
        if len(given) != 1:
            raise ValueError(
                f"select needs exactly one of face, face_normal, vertices, edges (got {', '.join(given) or 'none'})"
            )
        if self.wire is not None and given[0] not in ("face", "face_normal"):
            raise ValueError("'wire' goes with 'face' or 'face_normal'")
        return self


class Offset(_Strict):
    translate: Vector3 = Field(default_factory=lambda: [0.0, 0.0, 0.0])
    rotate_deg: Vector3 = Field(default_factory=lambda: [0.0, 0.0, 0.0])


class SelectedPose(_Strict):
    select: Select
    target: int = Field(default=1, ge=1, description="which of the skill's targets (1 = the first)")
    frame: Literal["part", "world"] = "world"
    offset: Offset = Offset()


class RelativePose(_Strict):
    relative_to: str
    offset: Offset = Offset()


class FeatureRule(_Strict):
    id: str = Field(pattern=r"^[A-Za-z_][A-Za-z0-9_\-]{0,63}$")
    kind: str
    select: Select


class FeaturesRule(_Strict):
    features: list[FeatureRule] = Field(min_length=1)
    target: int = Field(default=1, ge=1)
    spacing: float = Field(default=0.004, gt=0, le=1.0)


RULE_KINDS: dict[str, type[_Strict]] = {"select": SelectedPose, "relative_to": RelativePose, "features": FeaturesRule}


class CadSession(_Strict):
    task: str
    cell: str
    step: str | None = None
    library: str | None = None
    doc: str = ""
    targets: dict[str, list[str]] = Field(default_factory=dict)
    rules: dict[str, dict[str, Any]] = Field(default_factory=dict)
    tolerances: dict[str, dict[str, Any]] = Field(default_factory=dict)  # copied to the recipe, checked there


Rules = dict[str, Any]  # parameter name -> validated rule (a RULE_KINDS model) or literal value


class Session:
    """A validated session with its file's directory (paths in it are relative to the file)."""

    def __init__(self, file: SessionFile, data: CadSession, rules: dict[str, Rules], entries: dict[int, YMap]):
        self.path = file.path
        self.file = file
        self.data = data
        self.rules = rules
        self.entries = entries  # annotated order -> its skill entry (parameters, retry, fallback)
        self.overrides: dict[tuple[int, bool], Rules] = {}  # (order, of its fallback) -> validated parameters

    def resolve(self, relative: str) -> Path:
        return (self.path.parent / relative).resolve()

    def line(self, *keys: str | int) -> SourceLocation:
        return SourceLocation(str(self.path), line_at(self.file.tree, keys))

    def rules_for(self, skill_type: str, order: int, fallback: bool = False) -> Rules | None:
        """The type's rules with the skill entry's (or its fallback's) ``parameters`` over them."""
        base = self.rules.get(skill_type)
        override = self.overrides.get((order, fallback), {})
        if base is None and not override:
            return None
        return {**(base or {}), **override}


def load_session(path: str | Path) -> Session:
    """Read and check a CAD session file (either spelling); every problem is reported with its line."""
    file = read_session(path)
    name, tree = str(file.path), file.tree
    if not file.annotated:
        message = "not a CAD session: its geometry has no 'annotations: true' (docs/cad.md)"
        raise ModelError([Diagnostic("session", message, file.location(tree.line_of("geometry")))])
    problems: list[Diagnostic] = []
    fields = {k: v for k, v in tree.items() if k not in ("session", "geometry", "skills")}
    if "step" in file.geometry:
        fields["step"] = file.geometry["step"]
    data = None
    try:
        data = CadSession.model_validate(fields)
    except ValidationError as exc:
        problems.extend(validation_diagnostics(name, tree, exc, ()))
    rules = {
        skill: _rules(params, ("rules", skill), name, tree, problems)
        for skill, params in (data.rules if data else {}).items()
    }
    if data is None:
        raise ModelError(problems)
    session = Session(file, data, rules, {})
    _read_entries(session, problems)
    if problems:
        raise ModelError(problems)
    return session


def _read_entries(session: Session, problems: list[Diagnostic]) -> None:
    """The skill entries by annotated order, their (and their fallbacks') parameters validated as rules."""
    tree = session.file.tree
    for index, entry in enumerate(tree.get("skills", [])):
        order = entry["order"]
        if isinstance(order, bool) or not isinstance(order, int) or order < 1 or order in session.entries:
            message = f"skill entry order {order!r}: the order of an annotated skill, one entry each"
            problems.append(Diagnostic("session", message, session.file.location(entry.line_of("order"))))
            continue
        session.entries[order] = entry
        for is_fallback, holder in ((False, entry), (True, entry.get("fallback"))):
            if isinstance(holder, YMap) and "parameters" in holder:
                where = ("skills", index, *(("fallback",) if is_fallback else ()), "parameters")
                rules = _rules(holder["parameters"], where, str(session.path), tree, problems)
                session.overrides[(order, is_fallback)] = rules


def _rules(params: Any, where: tuple, name: str, tree: YMap, problems: list[Diagnostic]) -> Rules:
    """Each parameter's rule validated (a literal stays as written); problems are collected."""
    if not isinstance(params, dict):
        message = f"{'.'.join(map(str, where))}: a mapping of parameters"
        problems.append(Diagnostic("session", message, SourceLocation(name, line_at(tree, where))))
        return {}
    rules: Rules = {}
    for param, value in params.items():
        kind = next((k for k in RULE_KINDS if isinstance(value, dict) and k in value), None)
        if kind is None:
            rules[param] = plain(value)  # a literal value
            continue
        try:
            rules[param] = RULE_KINDS[kind].model_validate(plain(value))
        except ValidationError as exc:
            problems.extend(validation_diagnostics(name, tree, exc, (*where, param)))
    return rules
