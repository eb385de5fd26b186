"""``actgen serve opcua``: the skill library as an OPC UA server (docs/opcua.md).

Also the two security chores that server needs: ``--make-cert DIR`` writes a self-signed
certificate, ``--add-user FILE NAME`` adds a user (the password is read from standard input).
"""

from __future__ import annotations

import argparse
import asyncio
import getpass
import signal
import sys

from actgen.errors import InputError

DEFAULT_ENDPOINT = "opc.tcp://127.0.0.1:4840"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    sub = parser.add_subparsers(dest="protocol", metavar="PROTOCOL", required=True)
    opcua = sub.add_parser("opcua", help="OPC UA server: one Part 10 Program per skill, task and recipe")
    opcua.add_argument("--library", help="model tree (default: the shipped activity_models)")
    opcua.add_argument(
        "--cell", default="dry", help="dry, a cell file (.yaml) or tcp://HOST:PORT (a robot controller connects there)"
    )
    opcua.add_argument(
        "--robot-cell", metavar="CELL.yaml", help="with --cell tcp://: the cell the robot program was generated for"
    )
    opcua.add_argument(
        "--camera", metavar="HOST:PORT", help="with --cell tcp://: the cell service for vision operations"
    )
    opcua.add_argument(
        "--generated", metavar="DIR", help="with --cell tcp://: the generated code (default: generated now)"
    )
    opcua.add_argument("--endpoint", default=DEFAULT_ENDPOINT, help=f"opc.tcp://HOST:PORT (default {DEFAULT_ENDPOINT})")
    opcua.add_argument("--cert", metavar="DIR", help="server certificate folder (needed off loopback)")
    opcua.add_argument("--users", metavar="FILE", help="users file (needed off loopback; see --add-user)")
    opcua.add_argument("--trust", metavar="DIR", help="accept only the client certificates in DIR (with --cert)")
    opcua.add_argument(
        "--recipe",
        action="append",
        default=[],
        metavar="FILE",
        help="recipe to serve (default: LIBRARY/recipes/*.json)",
    )
    opcua.add_argument("--seed", type=int, help="part start poses of the pybullet cell")
    opcua.add_argument("--make-cert", metavar="DIR", help="write a self-signed certificate and key to DIR and exit")
    opcua.add_argument("--host-name", help="host name written into the certificate (with --make-cert)")
    opcua.add_argument(
        "--add-user", nargs=2, metavar=("FILE", "NAME"), help="add NAME to the users FILE (password on stdin) and exit"
    )


def run(args: argparse.Namespace) -> int:
    from actgen.serve.opcua import security

    if args.make_cert:
        for path in security.make_cert(args.make_cert, args.host_name):
            print(f"wrote {path}")
        return 0
    if args.add_user:
        path, name = args.add_user
        password = (
            getpass.getpass(f"password for {name}: ") if sys.stdin.isatty() else sys.stdin.readline().rstrip("\n")
        )
        security.add_user(path, name, password)
        print(f"{path}: user {name} added")
        return 0
    return asyncio.run(_serve(args))


async def _serve(args: argparse.Namespace) -> int:
    from actgen.recipe import SHIPPED_MODELS
    from actgen.serve.opcua import OpcuaService, ServeOptions

    options = ServeOptions(
        library=args.library or str(SHIPPED_MODELS),
        cell=args.cell,
        endpoint=args.endpoint,
        cert=args.cert,
        users=args.users,
        trust=args.trust,
        robot_cell=args.robot_cell,
        camera=args.camera,
        generated=args.generated,
        seed=args.seed,
        recipes=list(args.recipe),
    )
    service = OpcuaService(options)  # refuses bad options before anything is opened
    stop = asyncio.Event()
    loop = asyncio.get_running_loop()
    for signum in (signal.SIGINT, signal.SIGTERM):
        loop.add_signal_handler(signum, stop.set)
    try:
        await service.start()
    except OSError as exc:
        await service.stop()
        raise InputError(f"--endpoint {args.endpoint}: cannot listen there: {exc.strerror or exc}") from None
    except BaseException:  # an interrupt, a server that failed: close the cell that was opened
        await service.stop()
        raise
    try:
        if service.skipped:
            print(f"not served (a parameter cannot cross OPC UA): {', '.join(service.skipped)}", flush=True)
        print(f"actgen: {service.describe()}", flush=True)
        await stop.wait()
    finally:
        await service.stop()
    print("actgen: OPC UA server stopped", flush=True)
    return 0
