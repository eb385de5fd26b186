"""The robot languages: one folder each, found here (floor 5, above codegen and robotcode).

A language folder is a package whose ``__init__`` defines ``LANGUAGE``, a
``actgen.wire.language.LanguageDescription``. Three ways in, one registry:

- every sub-package of ``actgen.languages`` (``krl``, ``urscript``, ``rapid``);
- packages of other distributions named in the ``actgen.languages`` entry-point group
  (``name = "package.module:LANGUAGE"``);
- ``add_folder(path)``: a folder outside any installed package (a test fixture, a prototype).

Discovery happens on first use; describing a language builds no grammar and imports neither its
backend nor its interpreter. ``generate``/``preflight`` hand the generator its backends
(``codegen`` never imports this package); ``load_program`` finds a program's language.
"""

from __future__ import annotations

import importlib
import importlib.util
import pkgutil
import sys
from collections.abc import Callable, Iterable, Mapping
from importlib.metadata import entry_points
from pathlib import Path
from typing import Any

from actgen.errors import InputError
from actgen.wire import protocol
from actgen.wire.encodings import encoding
from actgen.wire.language import LanguageDescription
from actgen.wire.protocol import Encoding

ENTRY_POINT_GROUP = "actgen.languages"
_REGISTRY: dict[str, LanguageDescription] = {}
_discovered = False


class LanguageError(InputError):
    """A language that is not known, or a folder that does not describe one."""


def register(description: LanguageDescription) -> LanguageDescription:
    """Add a language; a name is registered once (the same description again is a no-op). Its
    message framing joins the wire's table, so the PC side speaks to its programs."""
    known = _REGISTRY.get(description.name)
    if known is not None and known is not description:
        raise LanguageError(f"robot language {description.name!r} is registered twice")
    framing = Encoding(description.frame_encoding)
    if protocol.ENCODING_OF.setdefault(description.name, framing) is not framing:
        known = protocol.ENCODING_OF[description.name].value
        raise LanguageError(f"robot language {description.name!r}: the wire already frames it as {known}")
    encoding(description.wire_encoding)  # an unknown pose encoding is refused here, not at the first command
    _REGISTRY[description.name] = description
    return description


def unregister(name: str) -> None:
    """Forget a language added by ``register``/``add_folder`` (a test's fixture, a reloaded prototype)."""
    description = _REGISTRY.pop(name, None)
    if description is not None and protocol.ENCODING_OF.get(name) is Encoding(description.frame_encoding):
        del protocol.ENCODING_OF[name]


def add_folder(path: str | Path, package: str | None = None) -> LanguageDescription:
    """Import the language folder at ``path`` as package ``package`` (default: ``actgen_language_<name>``)
    and register its ``LANGUAGE``."""
    folder = Path(path).resolve()
    name = package or f"actgen_language_{folder.name}"
    init = folder / "__init__.py"
    spec = importlib.util.spec_from_file_location(name, init, submodule_search_locations=[str(folder)])
    if spec is None or spec.loader is None or not init.is_file():
        raise LanguageError(f"{folder}: not a language folder (no __init__.py)")
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    spec.loader.exec_module(module)
    return register(_description_of(module, str(folder)))


def _description_of(module: Any, where: str) -> LanguageDescription:
    description = getattr(module, "LANGUAGE", None)
    if not isinstance(description, LanguageDescription):
        raise LanguageError(f"{where}: defines no LANGUAGE (a LanguageDescription)")
    return description


def _discover() -> None:
    global _discovered
    if _discovered:
        return
    _discovered = True
    for info in sorted(pkgutil.iter_modules(__path__), key=lambda i: i.name):
        if info.ispkg:
            register(_description_of(importlib.import_module(f"{__name__}.{info.name}"), info.name))
    for point in entry_points(group=ENTRY_POINT_GROUP):
        register(_description_of(type("M", (), {"LANGUAGE": point.load()}), f"entry point {point.name}"))


def languages() -> dict[str, LanguageDescription]:
    """Every known language by name, in discovery order."""
    _discover()
    return dict(_REGISTRY)


def language(name: str) -> LanguageDescription:
    known = languages()
    try:
        return known[name]
    except KeyError:
        raise LanguageError(f"unknown robot language {name!r} (known: {', '.join(known)})") from None


def language_of(path: str | Path) -> LanguageDescription:
    """The language whose program files end like ``path``."""
    suffix = Path(path).suffix.lower()
    known = languages().values()
    for candidate in known:
        if suffix in candidate.suffixes:
            return candidate
    suffixes = ", ".join(s for c in known for s in c.suffixes)
    raise LanguageError(f"{path}: cannot tell the robot language from the suffix {suffix!r} (known: {suffixes})")


def load_program(path: str | Path, name: str | None = None) -> tuple[Any, LanguageDescription]:
    """Parse and check a program file (``robotcode.program.load_program``) in its language."""
    from actgen.robotcode.program import load_program as load

    chosen = language(name) if name else language_of(path)
    return load(path, chosen), chosen


# --- code generation -------------------------------------------------------------------------


def backends() -> dict[str, Callable[..., Any]]:
    """Target name -> backend factory ``(program, config)``: the Python controller, then every language."""
    from actgen.codegen.backends.python import PythonBackend

    found: dict[str, Callable[..., Any]] = {"python": PythonBackend}
    for name, description in languages().items():
        found[name] = RobotFactory(description)
    return found


class RobotFactory:
    """A robot language's backend factory ``(program, config)``; ``prepare`` imports what its
    render and parse check need (the backend and what it renders with, the parser, lark), so that
    the generator can do it once before it forks the targets' workers rather than in each of them."""

    def __init__(self, description: LanguageDescription):
        self.description = description

    def __call__(self, program: Any, config: Any) -> Any:
        return self.description.backend()(program, config, self.description)

    def prepare(self) -> None:
        prepare = getattr(self.description.backend(), "prepare", None)  # a plug-in backend may have none
        if prepare is not None:
            prepare()
        self.description.interpretation()


def targets() -> tuple[str, ...]:
    return tuple(backends())


def generate(
    library: Any,
    targets: Iterable[str] | None = None,
    config: Any = None,
    previous_table: Mapping[str, Any] | None = None,
    check: bool = True,
) -> Any:
    """``actgen.codegen.generator.generate`` with every known language's backend."""
    from actgen.codegen.generator import generate as run

    found = backends()
    return run(library, list(found) if targets is None else targets, config, previous_table, check, backends=found)


def preflight(library: Any, config: Any = None, targets: Iterable[str] | None = None) -> list:
    """``actgen.codegen.generator.preflight`` with every known language's backend."""
    from actgen.codegen.generator import preflight as run

    found = backends()
    return run(library, config, list(found) if targets is None else targets, backends=found)
