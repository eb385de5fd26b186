"""The one door to OpenCascade (OCP): lazy import, silenced messages, STEP documents in and out.

``import OCP`` costs about a second and 240 MB, so nothing imports it at module level; every CAD
function calls :func:`ocp` first. OCCT's writers print statistics on stdout, which would corrupt
``--json`` output, so its message printers are muted once. Documents are XCAF documents (shapes,
names, metadata, dimensions); files are written to a temporary name and renamed, so a failed
write leaves no partial STEP file.
"""

from __future__ import annotations

import ctypes
import importlib
import os
import re
import sys
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from functools import lru_cache
from pathlib import Path
from types import SimpleNamespace
from typing import Any

from actgen.atomic import staged_file
from actgen.cad.prescan import prescan_step
from actgen.errors import ActgenError, InputError
from actgen.gcpause import paused_gc

MM = 0.001  # OCCT works in millimetres; actgen in metres
# (module, names) pulled into one namespace; the only list of OCP names actgen uses.
_IMPORTS: dict[str, tuple[str, ...]] = {
    "OCP.XCAFApp": ("XCAFApp_Application",),
    "OCP.TDocStd": ("TDocStd_Document",),
    "OCP.TCollection": ("TCollection_ExtendedString", "TCollection_HAsciiString"),
    "OCP.XCAFDoc": ("XCAFDoc_DocumentTool", "XCAFDoc_ShapeTool", "XCAFDoc_Dimension", "XCAFDoc_DimTolTool"),
    "OCP.XCAFDimTolObjects": ("XCAFDimTolObjects_DimensionType",),
    "OCP.TDataStd": ("TDataStd_Name", "TDataStd_NamedData"),
    "OCP.TDF": ("TDF_Label",),
    "OCP.collections": ("Sequence_TDF_Label", "IndexedMap_TopoDS_Shape_TopTools_ShapeMapHasher"),
    "OCP.STEPCAFControl": ("STEPCAFControl_Reader", "STEPCAFControl_Writer"),
    "OCP.STEPControl": ("STEPControl_AsIs",),
    "OCP.IFSelect": ("IFSelect_ReturnStatus",),
    "OCP.Interface": ("Interface_Static",),
    "OCP.Message": ("Message", "Message_Gravity"),
    "OCP.TopLoc": ("TopLoc_Location",),
    "OCP.gp": ("gp_Trsf", "gp_Vec", "gp_Pnt", "gp_Ax2", "gp_Dir"),
    "OCP.TopAbs": ("TopAbs_FACE", "TopAbs_WIRE", "TopAbs_EDGE", "TopAbs_VERTEX", "TopAbs_REVERSED"),
    "OCP.TopExp": ("TopExp", "TopExp_Explorer"),
    "OCP.TopoDS": ("TopoDS",),
    "OCP.BRep": ("BRep_Tool",),
    "OCP.BRepTools": ("BRepTools", "BRepTools_WireExplorer"),
    "OCP.BRepAdaptor": ("BRepAdaptor_Surface", "BRepAdaptor_Curve"),
    "OCP.BRepGProp": ("BRepGProp_Face",),
    "OCP.BRepMesh": ("BRepMesh_IncrementalMesh",),
    "OCP.GCPnts": ("GCPnts_QuasiUniformDeflection", "GCPnts_AbscissaPoint"),
    "OCP.BRepPrimAPI": ("BRepPrimAPI_MakeBox", "BRepPrimAPI_MakeCylinder"),
    "OCP.BRepAlgoAPI": ("BRepAlgoAPI_Cut",),
}


@lru_cache(maxsize=1)
def ocp() -> SimpleNamespace:
    """The OCP classes actgen uses, imported on first call; messages muted."""
    names: dict[str, Any] = {}
    try:
        # the import makes ~100,000 objects that live as long as the process: the collector, run
        # again and again over them during the import, cost a fifth of its CPU time
        with paused_gc(settle=True):
            for module_name, wanted in _IMPORTS.items():
                module = importlib.import_module(module_name)
                for name in wanted:
                    names[name] = getattr(module, name)
    except ImportError as exc:
        raise ActgenError(
            f"OpenCascade is not available ({exc}); install the CAD extra: pip install 'actgen[cad]' "
            "(needs the system libraries libgl1 and libx11-6)"
        ) from None
    occ = SimpleNamespace(**names, NAME_GUID=names["TDataStd_Name"].GetID_s())
    for printer in occ.Message.DefaultMessenger_s().Printers():
        printer.SetTraceLevel(occ.Message_Gravity.Message_Fail)
    return occ


def text(value: str) -> Any:
    """A UTF-8 aware OCCT extended string."""
    return ocp().TCollection_ExtendedString(value, True)


def new_document() -> Any:
    occ = ocp()
    document = occ.TDocStd_Document(occ.TCollection_ExtendedString("XmlXCAF"))
    occ.XCAFApp_Application.GetApplication_s().InitDocument(document)
    return document


def shape_tool(document: Any) -> Any:
    return ocp().XCAFDoc_DocumentTool.ShapeTool_s(document.Main())


def dimtol_tool(document: Any) -> Any:
    return ocp().XCAFDoc_DocumentTool.DimTolTool_s(document.Main())


def label_name(label: Any) -> str:
    """The name of a label, or "" (checked first: ``FindAttribute`` on a missing one segfaults)."""
    occ = ocp()
    guid = occ.NAME_GUID
    if not label.IsAttribute(guid):
        return ""
    attribute = occ.TDataStd_Name()
    label.FindAttribute(guid, attribute)
    return attribute.Get().ToExtString()


def set_name(label: Any, name: str) -> None:
    ocp().TDataStd_Name.Set_s(label, text(name))


def check_step_file(path: Path) -> None:
    """Refuse what is not a safe STEP Part 21 file before OCCT sees it (clear message, no crash):
    the magic, a size limit, no FIFO or device, bounded nesting and numbers (``cad.prescan``)."""
    prescan_step(path)


_PARSER_ERROR = re.compile(r"Line (?P<line>\d+): (?P<message>[^*\n]+)")


class _Printed:
    text = ""


@contextmanager
def _stdout_captured() -> Iterator[_Printed]:
    """What OCCT's STEP parser prints on file descriptor 1 (it bypasses the message printers):
    kept out of the user's stdout, and given back so its line number can name the bad line."""
    printed = _Printed()
    sys.stdout.flush()
    saved = os.dup(1)
    with tempfile.TemporaryFile() as sink:
        os.dup2(sink.fileno(), 1)
        try:
            yield printed
        finally:
            ctypes.CDLL(None).fflush(None)
            os.dup2(saved, 1)
            os.close(saved)
            sink.seek(0)
            printed.text = sink.read().decode("utf-8", errors="replace")


def _line_count(path: Path) -> int:
    with path.open("rb") as handle:
        data = handle.read()
    return data.count(b"\n") + (0 if data.endswith(b"\n") else 1)


def read_step(path: str | Path) -> Any:
    """An XCAF document from a STEP file, names, metadata and dimensions included, in millimetres."""
    path = Path(path)
    check_step_file(path)
    occ = ocp()
    document = new_document()
    occ.XCAFDoc_DocumentTool.SetLengthUnit_s(document, MM)  # the reader scales into this unit
    reader = occ.STEPCAFControl_Reader()
    reader.SetNameMode(True)
    reader.SetMetaMode(True)
    reader.SetMatMode(False)  # else the first metadata entry is taken for a material
    reader.SetGDTMode(True)
    with _stdout_captured() as printed:
        status = reader.ReadFile(str(path))
    if status != occ.IFSelect_ReturnStatus.IFSelect_RetDone:
        found = _PARSER_ERROR.search(printed.text)
        if found:  # the parser counts the end of file as one line past the last
            line = min(int(found["line"]), _line_count(path))
            raise InputError(f"{path}:{line}: not a readable STEP file: {found['message'].strip()}")
        raise InputError(f"{path}: the STEP reader rejected the file ({status.name})")
    with _stdout_captured():
        transferred = reader.Transfer(document)
    if not transferred:
        raise InputError(f"{path}: the STEP file holds no shapes that could be transferred")
    return document


def write_step(document: Any, path: str | Path) -> None:
    """Write ``document`` as AP242 (needed for dimensions) via a temporary file and a rename."""
    occ = ocp()
    path = Path(path)
    occ.STEPCAFControl_Writer()  # initialises the STEP statics before they are set
    occ.Interface_Static.SetCVal_s("write.step.schema", "AP242DIS")
    writer = occ.STEPCAFControl_Writer()
    writer.SetNameMode(True)
    writer.SetMetadataMode(True)
    writer.SetDimTolMode(True)
    if not writer.Transfer(document, occ.STEPControl_AsIs):
        raise ActgenError(f"{path}: OpenCascade could not translate the document to STEP")
    with staged_file(path, suffix=".step") as temporary:  # whole or not at all, the user's umask
        status = writer.Write(str(temporary))
        if status != occ.IFSelect_ReturnStatus.IFSelect_RetDone:
            raise ActgenError(f"{path}: the STEP writer failed ({status.name})")
