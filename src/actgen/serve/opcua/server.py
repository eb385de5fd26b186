"""The OPC UA server: address space, security and the cell, started and stopped as one.

Address space (namespace ``urn:actgen:skills``; details in docs/opcua.md)::

    Objects/
      MotionDeviceSystem/                     OPC 40010 names
        MotionDevices/Robot                   Manufacturer, Model, ProductCode, SerialNumber
          ParameterSet/TcpPose, MotionCount   where the robot is, how many motions it was sent
        Controllers/Controller                Manufacturer, Model (the backend), SoftwareRevision
      Skills/<skill>, Tasks/<task>, Recipes/<recipe>   ProgramStateMachineType instances
      Recipes/RunRecipe                      Start(recipe JSON): any checked control recipe
"""

from __future__ import annotations

import asyncio
import json
import logging
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from asyncua import Node, Server, ua

from actgen import __version__
from actgen.errors import InputError, Severity
from actgen.library import Library
from actgen.model.elements import Activity, Layer
from actgen.recipe.model import Recipe
from actgen.recipe.validate import check_recipe, load_recipe
from actgen.serve.opcua.arguments import ArgumentError, servable
from actgen.serve.opcua.cellside import CellBase, open_cell
from actgen.serve.opcua.nodeshelf import initialised
from actgen.serve.opcua.program import (
    NO_ARGUMENTS,
    ProgramObject,
    Signature,
    StandardIds,
    activity_signature,
    standard_ids,
)
from actgen.serve.opcua.security import APP_URI, PasswordUsers, cert_files, parse_endpoint, read_users, trusted_clients

NAMESPACE = "urn:actgen:skills"
DEFAULT_ENDPOINT = "opc.tcp://127.0.0.1:4840"
RECIPE_PROGRAM = "RunRecipe"  # Recipes/RunRecipe: Start(recipe JSON)
MAX_RECIPE_CHARS = 8_000_000  # as the model files' limit
log = logging.getLogger("actgen.opcua")


@dataclass
class ServeOptions:
    library: str
    cell: str = "dry"
    endpoint: str = DEFAULT_ENDPOINT
    cert: str | None = None
    users: str | None = None
    trust: str | None = None  # folder of client certificates; without it any client certificate may open a channel
    robot_cell: str | None = None  # --cell tcp://: the cell file the robot program was generated for
    camera: str | None = None  # --cell tcp://: the cell service answering vision ops, HOST:PORT
    generated: str | None = None  # --cell tcp://: generated code to use (default: generated fresh)
    seed: int | None = None
    recipes: list[str] = field(default_factory=list)  # recipe files; default: LIBRARY/recipes/*.json


class OpcuaService:
    """Checks the options (security first: nothing is opened when they are refused), then
    ``start`` opens the cell and the server, ``stop`` closes both."""

    def __init__(self, options: ServeOptions):
        self.options = options
        self.endpoint = parse_endpoint(options.endpoint)
        self.secure = bool(options.cert or options.users)
        if not self.endpoint.loopback and not (options.cert and options.users):
            raise InputError(
                f"--endpoint {options.endpoint}: not a loopback address, so anonymous access is refused; "
                "give --cert DIR (made by --make-cert DIR) and --users FILE (see docs/opcua.md, Security)"
            )
        if self.secure and not (options.cert and options.users):
            raise InputError("--cert and --users go together: Sign&Encrypt with user-name logins")
        if (options.robot_cell or options.camera or options.generated) and not options.cell.startswith("tcp://"):
            raise InputError("--robot-cell, --camera and --generated work only with --cell tcp://HOST:PORT")
        self.certificate = cert_files(options.cert) if options.cert else None
        self.users = PasswordUsers(read_users(options.users)) if options.users else None
        if options.trust and not self.certificate:
            raise InputError("--trust needs --cert and --users: client certificates are checked on encrypted channels")
        if options.trust and not Path(options.trust).is_dir():
            raise InputError(f"--trust {options.trust}: not a folder of client certificates (.der or .pem)")
        self.library = Library.load(options.library)
        self.library.raise_for_errors()
        self.recipes = self._checked_recipes()  # a bad recipe file is refused before the cell opens
        self.cell: CellBase | None = None
        self.server: Server | None = None
        self.programs: dict[str, ProgramObject] = {}
        self.skipped: list[str] = []

    async def start(self) -> None:
        options = self.options
        self.endpoint.check_free()  # a port in use is named before anything is opened
        self.cell = await asyncio.to_thread(
            open_cell, options.cell, self.library, options.seed, options.robot_cell, options.camera, options.generated
        )
        users = self.users
        server = await initialised(lambda: Server(user_manager=users) if users else Server())
        server.set_endpoint(self.endpoint.url)
        server.set_server_name(f"actgen {__version__} skill server ({self.cell.name})")
        await server.set_application_uri(APP_URI)
        if self.certificate:
            server.set_security_policy([ua.SecurityPolicyType.Basic256Sha256_SignAndEncrypt])
            server.set_identity_tokens([ua.UserNameIdentityToken])
            await server.load_certificate(str(self.certificate[0]))
            await server.load_private_key(str(self.certificate[1]))
            if self.options.trust:
                server.set_certificate_validator(await trusted_clients(self.options.trust))
        else:
            server.set_security_policy([ua.SecurityPolicyType.NoSecurity])
            server.set_identity_tokens([ua.AnonymousIdentityToken])
        ns = await server.register_namespace(NAMESPACE)
        ids = await standard_ids(server.get_node)
        await self._motion_device_system(server, ns)
        await self._programs(server, ns, ids)
        self.server = server
        await server.start()

    async def stop(self) -> None:
        for program in self.programs.values():  # a run in progress stops where it is
            if program.control is not None:
                program.control.halt()
        if self.server is not None:
            await self.server.stop()
            self.server = None
        if self.cell is not None:
            await asyncio.to_thread(self.cell.close)
            self.cell = None

    def describe(self) -> str:
        kinds = {"Skills": 0, "Tasks": 0, "Recipes": 0}
        for path in self.programs:
            kinds[path.split("/")[0]] += 1
        counts = ", ".join(f"{n} {k.lower()}" for k, n in kinds.items())
        mode = "Basic256Sha256 SignAndEncrypt, user names" if self.certificate else "anonymous, loopback only"
        if self.options.trust:
            mode += f", client certificates from {self.options.trust}"
        return (
            f"OPC UA server listening on {self.endpoint.url} ({counts}; cell {self.cell.name if self.cell else '?'}; "
            f"{mode})"
        )

    # -- address space -----------------------------------------------------------------------
    async def _motion_device_system(self, server: Server, ns: int) -> None:
        cell = self.cell
        assert cell is not None
        system = await server.nodes.objects.add_object(
            ua.NodeId("MotionDeviceSystem", ns), ua.QualifiedName("MotionDeviceSystem", ns)
        )
        devices = await system.add_folder(
            ua.NodeId("MotionDeviceSystem.MotionDevices", ns), ua.QualifiedName("MotionDevices", ns)
        )
        robot = await devices.add_object(ua.NodeId("Robot", ns), ua.QualifiedName("Robot", ns))
        await _identification(
            robot,
            ns,
            "Robot",
            {
                "Manufacturer": "actgen cell",
                "Model": cell.robot_model(),
                "ProductCode": cell.name,
                "SerialNumber": cell.spec,
            },
        )
        parameters = await robot.add_object(ua.NodeId("Robot.ParameterSet", ns), ua.QualifiedName("ParameterSet", 0))
        pose = await parameters.add_variable(
            ua.NodeId("Robot.TcpPose", ns),
            ua.QualifiedName("TcpPose", ns),
            ua.Variant(list(cell.pose), ua.VariantType.Double, is_array=True),
        )
        count = await parameters.add_variable(
            ua.NodeId("Robot.MotionCount", ns),
            ua.QualifiedName("MotionCount", ns),
            ua.Variant(0, ua.VariantType.UInt64),
        )
        loop = asyncio.get_running_loop()

        def publish() -> None:  # called in the cell's thread
            values = (list(cell.pose), cell.motions)
            loop.call_soon_threadsafe(lambda: loop.create_task(_write_robot(pose, count, *values)))

        cell.on_pose = publish
        controllers = await system.add_folder(
            ua.NodeId("MotionDeviceSystem.Controllers", ns), ua.QualifiedName("Controllers", ns)
        )
        controller = await controllers.add_object(ua.NodeId("Controller", ns), ua.QualifiedName("Controller", ns))
        await _identification(
            controller,
            ns,
            "Controller",
            {
                "Manufacturer": "actgen",
                "Model": f"{cell.kind} backend",
                "SoftwareRevision": __version__,
                "SerialNumber": cell.spec,
            },
        )

    async def _programs(self, server: Server, ns: int, ids: StandardIds) -> None:
        cell = self.cell
        assert cell is not None
        folders = {
            name: await server.nodes.objects.add_folder(ua.NodeId(name, ns), ua.QualifiedName(name, ns))
            for name in ("Skills", "Tasks", "Recipes")
        }
        for activity in sorted(self.library.activities.values(), key=lambda a: a.name):
            if activity.layer is Layer.PRIMITIVE:
                continue
            if not servable(activity):
                self.skipped.append(activity.name)
                continue
            folder = "Skills" if activity.layer is Layer.SKILL else "Tasks"
            await self._add(
                server,
                folders[folder],
                ns,
                ids,
                f"{folder}/{activity.name}",
                _activity_runner(cell, activity),
                activity_signature(activity, cell.limits),
                activity.doc,
            )
        for path, recipe in self._recipes():
            doc = f"recipe {path.name}: task {recipe.task}, {len(recipe.skills)} skill(s); Start runs them all in order"
            await self._add(
                server,
                folders["Recipes"],
                ns,
                ids,
                f"Recipes/{path.stem.replace('.', '_')}",
                _recipe_runner(cell, recipe),
                NO_ARGUMENTS,
                doc,
            )
        await self._add(
            server,
            folders["Recipes"],
            ns,
            ids,
            f"Recipes/{RECIPE_PROGRAM}",
            lambda inputs, control: cell.run_recipe(inputs["recipe"], control),
            recipe_signature(self.library, cell),
            "Start(recipe) runs a control recipe sent as JSON (docs/recipe.md)",
        )

    async def _add(
        self,
        server: Server,
        folder: Node,
        ns: int,
        ids: StandardIds,
        path: str,
        runner: Any,
        signature: Signature,
        doc: str,
    ) -> None:
        program = ProgramObject(path.split("/")[1], self.cell, runner, signature, ids)  # type: ignore[arg-type]
        await program.build(
            folder,
            ns,
            doc or path,
            lambda node: server.get_event_generator(ua.ObjectIds.ProgramTransitionEventType, node),
        )
        self.programs[path] = program

    def _checked_recipes(self) -> list[tuple[Path, Recipe]]:
        """Every recipe file to serve, read and checked against the library (raises on the first bad one)."""
        files = [Path(p) for p in self.options.recipes] or sorted(
            (Path(self.options.library) / "recipes").glob("*.json")
        )
        return [(path, load_recipe(path, self.library).raise_for_errors()) for path in files]

    def _recipes(self) -> list[tuple[Path, Recipe]]:
        """The checked recipes for the opened cell (any cell's on the dry one)."""
        found = []
        for path, recipe in self.recipes:
            if self.cell is not None and self.cell.kind != "dry" and recipe.cell != self.cell.name:
                log.warning("%s: for cell %s, not %s: not served", path, recipe.cell, self.cell.name)
                continue
            found.append((path, recipe))
        return found


def _activity_runner(cell: CellBase, activity: Activity) -> Any:
    return lambda inputs, control: cell.run_skill(activity.name, inputs, control)


def _recipe_runner(cell: CellBase, recipe: Recipe) -> Any:
    return lambda inputs, control: cell.run_recipe(recipe, control)


def recipe_signature(library: Library, cell: CellBase) -> Signature:
    """One String argument, the recipe's JSON, checked as ``actgen recipe validate`` checks it."""
    text = ua.Argument()
    text.Name, text.DataType, text.ValueRank = "recipe", ua.NodeId(ua.ObjectIds.String), -1
    text.Description = ua.LocalizedText(
        "control recipe JSON (actgen-recipe/1, docs/recipe.md), checked against the library"
    )

    def decode(values: Sequence[ua.Variant]) -> dict[str, Any]:
        if len(values) != 1 or values[0].VariantType != ua.VariantType.String:
            raise ArgumentError(0, "recipe", ua.StatusCodes.BadTypeMismatch, "expected one String: the recipe's JSON")
        if len(values[0].Value or "") > MAX_RECIPE_CHARS:
            raise ArgumentError(
                0, "recipe", ua.StatusCodes.BadOutOfRange, f"a recipe of at most {MAX_RECIPE_CHARS} characters"
            )
        try:
            document = json.loads(values[0].Value or "")
        except ValueError as exc:
            raise ArgumentError(0, "recipe", ua.StatusCodes.BadTypeMismatch, f"not JSON: {exc}") from None
        check = check_recipe(document, library, "<recipe argument>")
        errors = [d for d in check.diagnostics if d.severity is Severity.ERROR]
        if errors or check.recipe is None:
            raise ArgumentError(
                0, "recipe", ua.StatusCodes.BadInvalidArgument, "; ".join(d.format() for d in errors[:3])
            )
        if cell.kind != "dry" and check.recipe.cell != cell.name:
            raise ArgumentError(
                0,
                "recipe",
                ua.StatusCodes.BadInvalidArgument,
                f"the recipe is for cell {check.recipe.cell}, this is {cell.name}",
            )
        return {"recipe": check.recipe}

    return Signature([text], decode)


async def _identification(parent: Node, ns: int, prefix: str, values: dict[str, str]) -> None:
    for name, value in values.items():
        await parent.add_property(
            ua.NodeId(f"{prefix}.{name}", ns), ua.QualifiedName(name, ns), ua.Variant(str(value), ua.VariantType.String)
        )


async def _write_robot(pose: Node, count: Node, values: list[float], motions: int) -> None:
    await pose.write_value(ua.Variant(values, ua.VariantType.Double, is_array=True))
    await count.write_value(ua.Variant(motions, ua.VariantType.UInt64))
