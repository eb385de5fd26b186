"""The skill-selector protocol: one logical protocol, three wire encodings (docs/protocol.md).

This module is the reference encoder/decoder. The generated robot programs (KRL, URScript,
RAPID), the generated Python task controller, the virtual robot controller and the robot-code
interpreters all follow it, so every rule lives here once: message shapes, framing, number
format, status codes, the robot-side command checks and the timeouts.

A message is a header frame ``(type, seq, code, n)`` followed by ``ceil(n / 5)`` data frames of
exactly five numbers each (zero padded). Each encoding only changes how one frame is written.
"""

from __future__ import annotations

import math
import re
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, field
from enum import Enum, IntEnum
from functools import cache
from typing import Any

from actgen.errors import ActgenError
from actgen.linktoken import NO_TOKEN

# 2: RAPID poses carry the arm configuration (11 numbers, was 7); 384 values: 32 such poses fit
PROTOCOL_VERSION = 2
VALUES_PER_FRAME = 5
MAX_VALUES = 384
MAX_SEQ = 16_777_215  # 2**24 - 1: exact in a 32-bit REAL/num
VALUE_LIMIT = 1_000_000.0  # |v| on the wire; keeps a data frame within RAPID's 80 characters
MAX_PATH_POSES = 32
PING_SKILL_ID = 0
HELLO_VALUES = 5  # library hash + four token groups: exactly one data frame
RAPID_FRAME_BYTES = 80

# Timeouts and retry periods in seconds (docs/protocol.md, "Timeouts and reconnecting").
CONNECT_RETRY_S = 1.0
HELLO_TIMEOUT_S = 10.0
IDLE_TIMEOUT_S = 30.0
KEEPALIVE_S = 10.0
FRAME_TIMEOUT_S = 2.0  # per frame of a started message, counted from its first byte (not reset per byte)
REPLY_TIMEOUT_S = 120.0


class MessageType(IntEnum):
    COMMAND = 1  # PC -> robot: code = skill id, values = parameters
    REPLY = 2  # robot -> PC: code = status, values = outputs
    HELLO = 3  # robot -> PC after connecting: code = protocol version, values = [library hash]


class Status(IntEnum):
    OK = 0
    UNKNOWN_SKILL = 10
    BAD_COUNT = 11
    BAD_VALUE = 12
    MALFORMED = 13
    BAD_SEQUENCE = 14
    DEVICE_ERROR = 20


class Encoding(str, Enum):
    ASCII = "ascii"  # URScript: "(1,17,3,18)\n", read with socket_read_ascii_float
    DELIMITED = "delimited"  # RAPID: fixed 80-byte frames "1;17;3;18   ...\n"
    # KRL EthernetKRL: <Frame><H T="1" S="17" C="3" N="18"></H></Frame>, then <Frame><D V1=".." .. V5=".."></D></Frame>
    XML = "xml"


ENCODING_OF: dict[str, Encoding] = {"krl": Encoding.XML, "urscript": Encoding.ASCII, "rapid": Encoding.DELIMITED}


class ProtocolError(ActgenError, ValueError):
    """A frame or message that breaks the protocol; the robot answers MALFORMED and reconnects."""

    status = Status.MALFORMED


@dataclass(frozen=True)
class Message:
    type: MessageType
    seq: int
    code: int
    values: tuple[float, ...] = ()

    def __post_init__(self) -> None:
        if not 0 <= self.seq <= MAX_SEQ:
            raise ProtocolError(f"sequence number {self.seq} outside 0..{MAX_SEQ}")
        if not 0 <= self.code <= MAX_SEQ:
            raise ProtocolError(f"code {self.code} outside 0..{MAX_SEQ}")
        if len(self.values) > MAX_VALUES:
            raise ProtocolError(f"{len(self.values)} values; at most {MAX_VALUES}")
        for value in self.values:
            check_number(value)


def command(seq: int, skill_id: int, values: Iterable[float] = ()) -> Message:
    return Message(MessageType.COMMAND, seq, skill_id, tuple(float(v) for v in values))


def reply(seq: int, status: Status, values: Iterable[float] = ()) -> Message:
    return Message(MessageType.REPLY, seq, int(status), tuple(float(v) for v in values))


def hello(library_hash: int, token: Sequence[int] = NO_TOKEN) -> Message:
    """The robot's greeting: the library hash, then the four groups of the pre-shared token."""
    return Message(MessageType.HELLO, 0, PROTOCOL_VERSION, (float(library_hash), *(float(g) for g in token)))


def hello_token(message: Message) -> tuple[float, ...]:
    """The token groups a HELLO carries (after the library hash)."""
    return tuple(message.values[1:])


def next_seq(seq: int) -> int:
    """The PC's next sequence number: 1, 2, ... MAX_SEQ, then 1 again (0 is never a command)."""
    return 1 if seq >= MAX_SEQ else seq + 1


# --- numbers ------------------------------------------------------------------------------------

NUMBER_RE = re.compile(r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?")


def check_number(value: float) -> None:
    if not isinstance(value, (int, float)) or isinstance(value, bool) or not math.isfinite(value):
        raise ProtocolError(f"value {value!r} is not a finite number")
    if abs(value) > VALUE_LIMIT:
        raise ProtocolError(f"value {value!r} exceeds the wire limit {VALUE_LIMIT:g}")


def format_number(value: float) -> str:
    """The canonical wire text of a number: fixed point, 6 decimals, trailing zeros removed."""
    if not math.isfinite(value):
        raise ProtocolError(f"value {value!r} is not a finite number")
    text = f"{value:.6f}".rstrip("0").rstrip(".")
    return "0" if text in ("-0", "") else text


def parse_number(text: str) -> float:
    text = text.strip()
    if not NUMBER_RE.fullmatch(text):
        raise ProtocolError(f"not a number: {text[:40]!r}")
    value = float(text)
    if not math.isfinite(value) or abs(value) > MAX_SEQ:
        raise ProtocolError(f"number {text[:40]!r} out of range")
    return value


def _integral(value: float, what: str, low: int, high: int) -> int:
    if value != int(value) or not low <= value <= high:
        raise ProtocolError(f"{what} {format_number(value)} is not an integer in {low}..{high}")
    return int(value)


# --- framing ------------------------------------------------------------------------------------


def frames_of(message: Message) -> list[tuple[float, ...]]:
    """The header frame and the zero-padded data frames of a message."""
    values = list(message.values)
    frames: list[tuple[float, ...]] = [(message.type, message.seq, message.code, len(values))]
    for start in range(0, len(values), VALUES_PER_FRAME):
        chunk = values[start : start + VALUES_PER_FRAME]
        frames.append(tuple(chunk + [0.0] * (VALUES_PER_FRAME - len(chunk))))
    return frames


def data_frame_count(n: int) -> int:
    return -(-n // VALUES_PER_FRAME)


def _ascii_frame(numbers: Sequence[float]) -> bytes:
    return ("(" + ",".join(format_number(v) for v in numbers) + ")\n").encode("ascii")


def _delimited_frame(numbers: Sequence[float]) -> bytes:
    text = ";".join(format_number(v) for v in numbers)
    return (text.ljust(RAPID_FRAME_BYTES - 1) + "\n").encode("ascii")


def _xml_frame(numbers: Sequence[float], header: bool) -> bytes:
    """``<Frame><H T=".." S=".." C=".." N=".."></H></Frame>`` (or ``D`` with V1..V5): one root
    element per frame, explicit end tags, as EthernetKRL writes a partial send (``EKI_Send(ch,
    "Frame/H")``)."""
    tag = "H" if header else "D"
    attrs = " ".join(f'{name}="{format_number(v)}"' for name, v in zip(XML_FIELDS[tag], numbers))
    return f"<{XML_ROOT}><{tag} {attrs}></{tag}></{XML_ROOT}>".encode("ascii")


def encode(message: Message, encoding: Encoding) -> bytes:
    """The bytes of one message in one wire encoding."""
    out = []
    for index, numbers in enumerate(frames_of(message)):
        if encoding is Encoding.ASCII:
            out.append(_ascii_frame(numbers))
        elif encoding is Encoding.DELIMITED:
            out.append(_delimited_frame(numbers))
        else:
            out.append(_xml_frame(numbers, header=index == 0))
    return b"".join(out)


# The xml encoding: one root element per frame (EthernetKRL maps one root per channel).
XML_ROOT = "Frame"
XML_FIELDS = {"H": ("T", "S", "C", "N"), "D": tuple(f"V{i}" for i in range(1, VALUES_PER_FRAME + 1))}
_XML_END = re.compile(rb"</" + XML_ROOT.encode() + rb"\s*>")
_XML_DECL = re.compile(rb"<\?xml[^<>]*\?>")
_MAX_FRAME_BYTES = 200
_DELIMITED_BODY = re.compile(rb"[0-9eE+\-.;]+ *")
_MAX_XML_FRAME_BYTES = 512


@cache
def _xml_parser() -> Any:
    """lxml's parser with entities, DTDs and network off; lxml is imported with the first xml
    frame read (code generation and the other framings never need it: 30 ms at start-up)."""
    from lxml import etree

    return etree.XMLParser(
        resolve_entities=False, no_network=True, load_dtd=False, dtd_validation=False, huge_tree=False
    )


def _split_ascii(buffer: bytearray, header: bool) -> tuple[list[float], int] | None:
    # blank lines between frames are the URScript link watchdog's keep-alives: skipped
    start = len(buffer) - len(bytes(buffer).lstrip())
    end = buffer.find(b"\n", start)
    if end < 0:
        if len(buffer) - start > _MAX_FRAME_BYTES:
            raise ProtocolError("ascii frame without a newline")
        return None
    text = bytes(buffer[start:end]).decode("ascii", errors="replace").strip()
    if not (text.startswith("(") and text.endswith(")")):
        raise ProtocolError(f"ascii frame is not a '(...)' tuple: {text[:40]!r}")
    return [parse_number(part) for part in text[1:-1].split(",")], end + 1


def _split_delimited(buffer: bytearray, header: bool) -> tuple[list[float], int] | None:
    if len(buffer) < RAPID_FRAME_BYTES:
        return None
    frame = bytes(buffer[:RAPID_FRAME_BYTES])
    if not frame.endswith(b"\n"):
        raise ProtocolError("delimited frame is not 80 bytes ending in a newline")
    body = frame[:-1]
    if not _DELIMITED_BODY.fullmatch(body):  # protocol.md: fields, then spaces only (no tab, no newline)
        raise ProtocolError(
            f"delimited frame holds more than ';'-separated numbers padded with spaces: {body.rstrip(b' ')[:40]!r}"
        )
    text = body.decode("ascii").rstrip(" ")
    return [parse_number(part) for part in text.split(";")], RAPID_FRAME_BYTES


def _split_xml(buffer: bytearray, header: bool) -> tuple[list[float], int] | None:
    """One ``<Frame>`` element off the front of ``buffer`` (whitespace and an XML declaration
    before it are skipped), parsed by lxml with entities, DTDs and network off; None until the
    end tag has arrived. Self-closing and explicit end tags are both fine inside the root."""
    data = bytes(buffer[: _MAX_XML_FRAME_BYTES + 64])
    start = len(data) - len(data.lstrip())
    declaration = _XML_DECL.match(data, start)
    if declaration is not None:
        start = declaration.end()
        start += len(data[start:]) - len(data[start:].lstrip())
    elif data[start:].startswith(b"<?") and b"?>" not in data[start:]:
        return _incomplete(data, start)
    if start == len(data):
        return None if len(buffer) <= _MAX_XML_FRAME_BYTES else _too_long()
    if data[start : start + 1] != b"<":
        raise ProtocolError(f"xml frame does not start with an element: {data[start : start + 40]!r}")
    end = _XML_END.search(data, start)
    if end is None:
        return _incomplete(data, start)
    return _xml_numbers(data[start : end.end()], header), end.end()


def _incomplete(data: bytes, start: int) -> None:
    if len(data) - start > _MAX_XML_FRAME_BYTES:
        _too_long()
    return None


def _too_long() -> None:
    raise ProtocolError(f"xml frame longer than {_MAX_XML_FRAME_BYTES} bytes without </{XML_ROOT}>")


def _xml_numbers(text: bytes, header: bool) -> list[float]:
    if b"<!" in text or b"<?" in text:
        raise ProtocolError("xml frame with a DTD, comment, CDATA or processing instruction")
    from lxml import etree

    try:
        root = etree.fromstring(text, _xml_parser())
    except etree.XMLSyntaxError as exc:
        raise ProtocolError(f"xml frame does not parse: {exc}; {text[:60]!r}") from None
    tag = "H" if header else "D"
    kind = f"<{XML_ROOT}><{tag} {' '.join(XML_FIELDS[tag])}/></{XML_ROOT}>"
    children = list(root)
    if root.tag != XML_ROOT or root.attrib or (root.text or "").strip() or len(children) != 1:
        raise ProtocolError(f"xml frame is not a {kind} element: {text[:60]!r}")
    frame = children[0]
    if frame.tag != tag or len(frame) or (frame.text or "").strip() or (frame.tail or "").strip():
        raise ProtocolError(f"xml frame is not a {kind} element: {text[:60]!r}")
    if set(frame.attrib) != set(XML_FIELDS[tag]):
        raise ProtocolError(f"xml frame {tag} has attributes {sorted(frame.attrib)}; expected {list(XML_FIELDS[tag])}")
    return [parse_number(frame.attrib[name]) for name in XML_FIELDS[tag]]


_SPLITTERS: dict[Encoding, Callable[[bytearray, bool], tuple[list[float], int] | None]] = {
    Encoding.ASCII: _split_ascii,
    Encoding.DELIMITED: _split_delimited,
    Encoding.XML: _split_xml,
}


@dataclass
class Decoder:
    """Incremental decoder: ``feed`` bytes as they arrive, get the complete messages back.

    A ProtocolError leaves the decoder unusable: the connection must be closed (the robot replies
    MALFORMED first), since framing cannot be trusted after it.
    """

    encoding: Encoding
    _buffer: bytearray = field(default_factory=bytearray)
    _header: tuple[int, int, int, int] | None = None
    _values: list[float] = field(default_factory=list)

    def feed(self, data: bytes) -> list[Message]:
        self._buffer.extend(data)
        messages = []
        split = _SPLITTERS[self.encoding]
        while True:
            found = split(self._buffer, self._header is None)
            if found is None:
                return messages
            numbers, used = found
            del self._buffer[:used]
            message = self._take(numbers)
            if message is not None:
                messages.append(message)

    @property
    def frames_expected(self) -> int:
        """Frames of the message being read: 1 before its header is complete, then 1 + data frames."""
        return 1 if self._header is None else 1 + data_frame_count(self._header[3])

    @property
    def idle(self) -> bool:
        """True between messages (no partial frame or message buffered)."""
        return self._header is None and not self._buffer.strip()

    def _take(self, numbers: list[float]) -> Message | None:
        if self._header is None:
            if len(numbers) != 4:
                raise ProtocolError(f"header frame has {len(numbers)} numbers; expected 4 (type, seq, code, n)")
            kind = _integral(numbers[0], "message type", 1, 3)
            seq = _integral(numbers[1], "sequence number", 0, MAX_SEQ)
            code = _integral(numbers[2], "code", 0, MAX_SEQ)
            n = _integral(numbers[3], "value count", 0, MAX_VALUES)
            self._header = (kind, seq, code, n)
            self._values = []
        else:
            if len(numbers) != VALUES_PER_FRAME:
                raise ProtocolError(f"data frame has {len(numbers)} numbers; expected {VALUES_PER_FRAME}")
            for value in numbers:
                check_number(value)
            self._values.extend(numbers)
        kind, seq, code, n = self._header
        if len(self._values) < n:
            return None
        self._header = None
        return Message(MessageType(kind), seq, code, tuple(self._values[:n]))


def decode(data: bytes, encoding: Encoding) -> list[Message]:
    """All messages in ``data``, which must end on a message boundary."""
    decoder = Decoder(encoding)
    messages = decoder.feed(data)
    if not decoder.idle:
        raise ProtocolError("data ends inside a frame or message")
    return messages
