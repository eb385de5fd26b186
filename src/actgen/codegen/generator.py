"""One generator, many targets: lower the library once, let each backend render its files.

``generate(library, targets, config, backends=...)`` returns the files as text keyed by their path relative to
the output directory (``python/``, ``krl/``, ``urscript/``, ``rapid/`` and ``skill_table.json``).
Nothing is written here (see ``writer``); the same inputs always give the same bytes. The
backends are handed in (``actgen.languages.generate`` passes every known language's), so code
generation never imports a language.
"""

from __future__ import annotations

import json
import re
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

from actgen.catalogue.constraints import ROBOT_LANGUAGES, Deployment, runs_on_robot, wire_problem
from actgen.catalogue.constraints import check as check_constraints
from actgen.cell_defaults import Limits, Pose
from actgen.codegen.backends.base import GenerateConfig, codegen_error
from actgen.codegen.fanout import render_targets
from actgen.codegen.lowering import lower
from actgen.errors import Diagnostic, InputError, ModelError, has_errors
from actgen.gcpause import paused_gc
from actgen.library import Library
from actgen.linktoken import ROBOT_TOKEN_ENV, TokenError, robot_token, token_groups
from actgen.wire.skilltable import previous_ids, table_json

if TYPE_CHECKING:  # a cell comes in already parsed (pydantic only where one is read)
    from actgen.cell import Cell

Backends = Mapping[str, Callable[..., Any]]  # target name -> (program, config) -> backend with .render(check)
TABLE_FILE = "skill_table.json"
HOST_RE = re.compile(r"[A-Za-z0-9][A-Za-z0-9.\-]{0,62}")
ROBOT_CONTROLLERS = frozenset(ROBOT_LANGUAGES)  # the values of the cell's ControllerKind that are robot languages


@dataclass
class Generated:
    files: dict[str, str]
    warnings: list[Diagnostic] = field(default_factory=list)


def config_from_cell(cell: Cell | None) -> GenerateConfig:
    """Network, program name and I/O numbers of the robot lane from a cell file."""
    return GenerateConfig() if cell is None else config_from_facts(cell_facts(cell))


def cell_facts(cell: Cell) -> dict[str, Any]:
    """What generation reads of a validated cell, as JSON data (``config_from_facts`` makes the
    config of it; ``cli.generate`` keeps it in the user cache, so a command whose cell file did not
    change does not import pydantic and the cell's models again). A cell with two robot lanes is
    refused here."""
    robots = [(lane, d) for lane, d in sorted(cell.deployment.items()) if d.controller.value in ROBOT_CONTROLLERS]
    if len(robots) > 1:
        raise InputError(
            f"cell {cell.cell!r} deploys {len(robots)} robot lanes ({', '.join(lane for lane, _ in robots)}); "
            "one is supported"
        )
    movable = [p for p in cell.parts if not p.fixed]
    heaviest = max(movable, key=lambda p: p.mass, default=None)
    limits = {name: getattr(cell.limits, name) for name in LIMIT_FIELDS}
    facts: dict[str, Any] = {
        "cell": cell.cell,
        "io_outputs": dict(cell.io.outputs),
        "io_inputs": dict(cell.io.inputs),
        "limits": {k: list(v) if isinstance(v, tuple) else v for k, v in limits.items()},
        "tcp": [list(cell.tool.tcp.position), list(cell.tool.tcp.quaternion)],
        "tool_mass": cell.tool.mass,
        "part": [heaviest.mass, heaviest.size[2]] if heaviest else [0.0, 0.0],
        "robot": [cell.robot.urdf, cell.robot.flange_link, list(cell.robot.home_joints), cell.robot.max_joint_speed],
        "lane": None,
    }
    if robots:
        lane, d = robots[0]
        facts["lane"] = {"lane": lane, "language": d.controller.value}
        facts["lane"].update({name: getattr(d, name) for name in LANE_FIELDS})
        facts["lane"].update(eki_flags=list(d.eki_flags), timers=list(d.timers))
    return facts


# the cell's limits and its robot lane's settings as the config takes them (``cell_facts``)
LIMIT_FIELDS = ("ptp_speed", "tcp_speed", "dwell_s", "timeout_s", "workspace_min", "workspace_max")
LANE_FIELDS = (
    *("host", "port", "program", "pc_address", "interrupt", "token"),
    *("tool_number", "base_number", "tool_name", "wobj_name"),
)


def config_from_facts(facts: dict[str, Any]) -> GenerateConfig:
    """The config of a cell's ``cell_facts``; the robot-link token from the environment wins over
    the cell's (checked here, on every run), and a bad host or token is an ``InputError``."""
    config = GenerateConfig()
    config.cell = facts["cell"]
    config.io_outputs, config.io_inputs = dict(facts["io_outputs"]), dict(facts["io_inputs"])
    limits = facts["limits"]
    config.limits = Limits(**{k: tuple(v) if isinstance(v, list) else v for k, v in limits.items()})
    config.tcp = Pose(tuple(facts["tcp"][0]), tuple(facts["tcp"][1]))
    config.tool_mass = facts["tool_mass"]
    config.part_mass, config.part_height = facts["part"]
    config.robot_model, config.robot_flange, home, config.max_joint_speed = facts["robot"]
    config.home_joints = tuple(home)
    config.from_cell = True
    lane = facts["lane"]
    if lane is not None:
        config.robot_lane, config.robot_language = lane["lane"], lane["language"]
        config.host = lane["host"]
        config.port = lane["port"] or config.port
        config.program = lane["program"] or config.program
        config.pc_address = lane["pc_address"]
        config.eki_flags, config.timers, config.interrupt = (
            tuple(lane["eki_flags"]),
            tuple(lane["timers"]),
            lane["interrupt"],
        )
        config.tool_number, config.base_number = lane["tool_number"], lane["base_number"]
        config.tool_name, config.wobj_name = lane["tool_name"], lane["wobj_name"]
    try:
        config.token = robot_token(lane["token"] if lane is not None else None)
        token_groups(config.token)
    except TokenError as exc:
        raise InputError(f"cell {config.cell!r}: robot-link token ({ROBOT_TOKEN_ENV}): {exc}") from None
    for what, host in (("host", config.host), ("pc_address", config.robot_host)):
        if not HOST_RE.fullmatch(host):
            raise InputError(
                f"cell {config.cell!r}: robot lane {what} {host[:80]!r} is not an IPv4 address or host name"
            )
    return config


def deployment(config: GenerateConfig, targets: Iterable[str] = ("python", *ROBOT_LANGUAGES)) -> Deployment:
    """The catalogue's view of a generation run: robot lane, I/O names, limits, robot targets."""
    languages = tuple(t for t in targets if t in ROBOT_LANGUAGES)
    return Deployment(config.robot_lane, languages, dict(config.io_inputs), dict(config.io_outputs), config.limits)


def preflight(
    library: Library, config: GenerateConfig | None, targets: Iterable[str], backends: Backends
) -> list[Diagnostic]:
    """What ``generate`` would refuse, as diagnostics (``validate`` reports them): the catalogue's
    rules first; when they all hold, the generator's own checks (program structure, identifiers
    per language) by generating without writing. Warnings of the catalogue are kept."""
    config = config or GenerateConfig()
    if not any(runs_on_robot(a, config.robot_lane) and wire_problem(a) is None for a in library.activities.values()):
        targets = [t for t in targets if t not in ROBOT_LANGUAGES]  # no case: no robot program to check
    found = check_constraints(library, deployment(config, targets))
    if has_errors(found) or not library.ok:
        return found
    try:
        generate(library, targets, config, check=False, backends=backends)
    except ModelError as exc:
        found.extend(exc.diagnostics)
    return found


def deployment_facts(config: GenerateConfig) -> dict[str, Any]:
    """The cell facts compiled into a robot program, which the library hash covers: a program
    for another robot (model, flange, work posture), tool, payload or I/O map is refused at HELLO (host and port are not
    among them: they only decide where the robot connects)."""
    return {
        "cell": config.cell,
        # the flange and work posture decide each target's configuration (KRL Status, RAPID confdata)
        "robot": {
            "model": config.robot_model,
            "flange": config.robot_flange,
            "home": list(config.home_joints),
            "max_joint_speed": config.max_joint_speed,
        },
        "tool": {"tcp": [list(config.tcp.position), list(config.tcp.quaternion)], "mass": config.tool_mass},
        "payload": {"mass": config.part_mass, "height": config.part_height},
        "io": {"outputs": dict(sorted(config.io_outputs.items())), "inputs": dict(sorted(config.io_inputs.items()))},
    }


def generate(
    library: Library,
    targets: Iterable[str],
    config: GenerateConfig | None = None,
    previous_table: Mapping[str, Any] | None = None,
    check: bool = True,
    *,
    backends: Backends,
) -> Generated:
    """Every file of ``targets`` for ``library``; raises ModelError/InputError on bad input.

    ``check`` parses every robot file with its grammar and checks the selector's structure
    (the CLI always does; the benchmark measures both ways)."""
    targets = list(dict.fromkeys(targets))
    unknown = [t for t in targets if t not in backends]
    if unknown:
        raise InputError(f"unknown target(s) {', '.join(unknown)}; known: {', '.join(backends)}, all")
    config = config or GenerateConfig()
    library.raise_for_errors()
    problems = [d for d in check_constraints(library, deployment(config, targets)) if d.severity.value == "error"]
    if problems:  # the catalogue's rules, all at once, as validate reports them
        raise ModelError(problems)
    facts = deployment_facts(config)
    program = lower(library, config.robot_lane, previous_ids(previous_table), config.limits, facts)
    config.warnings.extend(program.warnings)
    if not program.cases and any(t != "python" for t in targets):
        raise codegen_error(
            f"no activity runs entirely in the robot lane {config.robot_lane!r}: no skill selector to generate"
        )
    files: dict[str, str] = {}

    def table() -> None:  # in this process while the robot targets' workers run
        files[TABLE_FILE] = json.dumps(table_json(program.signatures, program.retired, facts), indent=2) + "\n"

    with paused_gc():  # the parse check builds a syntax tree per robot file and frees no cycles
        rendered = render_targets(
            targets,
            lambda t: backends[t](program, config),
            config,
            check,
            len(program.cases),
            _preparer(backends),
            table,
        )
    for target, texts in rendered.items():
        files.update({f"{target}/{name}": text for name, text in texts.items()})
    return Generated(files, list(config.warnings))


def _preparer(backends: Backends) -> Callable[[str], None]:
    """``prepare(target)``: the backend factory's own ``prepare`` (imports before a fork), if it has one."""

    def prepare(target: str) -> None:
        hook = getattr(backends[target], "prepare", None)
        if hook is not None:
            hook()

    return prepare
