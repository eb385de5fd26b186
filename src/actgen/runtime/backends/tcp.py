"""The ``tcp`` route: ``--cell tcp://HOST:PORT``, the generated task controller and a real robot.

The PC listens there for the robot controller (its generated skill selector) and runs the recipe
through the generated task controller; vision operations go to a cell service at ``camera``.
There is no simulated clock: a skill's ``seconds`` are its wall seconds, the robot's own time.
The generated code is configured from the recipe's cell file (``find_cell``).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from typing import Any

from actgen.cell import Cell, load_cell
from actgen.codegen.generator import config_from_cell
from actgen.errors import InputError
from actgen.library import Library
from actgen.recipe.model import Recipe
from actgen.runtime.backends import BackendRequest
from actgen.runtime.backends.controller import PcSide
from actgen.runtime.early import find_cell
from actgen.semantics.devices import DeviceError
from actgen.sim.localisation import check_localised_parts
from actgen.sim.remote import CellClient

ACCEPT_TIMEOUT_S = 60.0  # how long the PC waits for the robot controller


class TcpRoute(PcSide):
    name = "tcp"
    clock = "wall"

    def _robot_name(self) -> str:
        return "robot"

    def _open(self, request: BackendRequest) -> None:
        options = request.options
        host, port = parse_address(request.spec.removeprefix("tcp://"), "--cell tcp://HOST:PORT")
        cell = self.cell
        check_localised_parts(cell, self.recipe.skills)  # the cell's vision follows the convention too
        self._code(cell)
        try:
            link = self._listen(host, port, self.module.ROBOT.language, config_from_cell(cell).token)
        except DeviceError as exc:  # a port in use, a host that does not resolve or is not ours
            raise InputError(f"--cell {request.spec}: {exc}") from None
        timeout = float(options.get("accept_timeout", ACCEPT_TIMEOUT_S))
        notify: Callable[[str], None] | None = options.get("notify")
        if notify is not None:
            notify(
                f"listening on {host}:{link.port} for the robot controller ({self.module.ROBOT.language}); "
                f"waiting up to {timeout:g} s for it to connect"
            )
        camera = options.get("camera")
        self.client = CellClient(*parse_address(camera, "--camera HOST:PORT")) if camera else None
        self._accept(timeout)

    def complete(self, result: dict[str, Any]) -> dict[str, Any]:
        return result  # no cell process: nothing recorded beside its pictures


def open_tcp_backend(request: BackendRequest) -> TcpRoute:
    cell = request.cell
    if cell is None:
        models = request.options.get("library_paths") or ()
        if not models:
            raise InputError(
                f"--cell {request.spec}: the models folder (its cells/) is needed to configure the generated code"
            )
        cell = find_cell(str(models[0]), request.recipe.cell)
    return TcpRoute(request, cell)


def run_on_robot(
    recipe: Recipe,
    library: Library,
    address: str,
    generated: str | None,
    cell: Cell | str,
    camera: str | None = None,
    accept_timeout: float = ACCEPT_TIMEOUT_S,
    on_skill: Callable[[Mapping[str, Any]], None] | None = None,
    notify: Callable[[str], None] | None = None,
) -> dict[str, Any]:
    """``--cell tcp://HOST:PORT`` as a call: the run report. ``notify`` hears at once where the PC
    listens and how long it waits for the robot."""
    from actgen.runtime.route import run_route

    options = {"generated": generated, "camera": camera, "accept_timeout": accept_timeout, "notify": notify}
    return run_route(
        address, recipe, library, options, on_skill=on_skill, cell=cell if isinstance(cell, Cell) else load_cell(cell)
    )


def parse_address(text: str, what: str) -> tuple[str, int]:
    host, _, port = text.rpartition(":")
    if not host or not port.isdigit() or not 0 < int(port) < 65536:
        raise InputError(f"{what}: expected HOST:PORT, got {text!r}")
    return host, int(port)
