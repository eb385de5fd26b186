"""A robot's links as capsules that contain them: the conservative body the zone check sweeps.

Every link of the URDF rides on one frame of the kinematic chain (the root, or the frame after a
revolute joint; fixed joints fold in). The collision geometry riding on a frame (boxes, cylinders,
spheres, OBJ meshes; the suction cup of the cell's tool) is turned into points plus a slack that
bounds what the points miss (a cylinder rim sampled at 16 points), and one capsule is fitted that
contains all of it: of two axes (the segment between consecutive joint origins, the principal axis
of the points) the one with the smaller capsule. Containment is exact for boxes and meshes (the
distance to a segment is convex, so its maximum over a convex hull is at a vertex) and bounded by
the slack for cylinders and spheres. ``margin`` (the cell's per-robot ``zone_margin_m``) is added
to every radius: it covers the drives' tracking error and what the URDF does not model.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from lxml import etree

from actgen.errors import InputError
from actgen.geometry.kinematics import Chain, load_chain, pose_matrix, urdf_origin, urdf_root

RIM_POINTS = 16
MAX_MESH_BYTES = 32 * 1024 * 1024


@dataclass(frozen=True)
class Capsule:
    """A segment ``a``-``b`` in the frame of chain joint ``frame`` (-1: the root) and a radius."""

    frame: int
    a: np.ndarray
    b: np.ndarray
    radius: float


@dataclass(frozen=True)
class RobotBody:
    """The chain, its capsules, the base in the cell frame and the TCP on the flange."""

    chain: Chain
    limits: tuple[tuple[float, float], ...]
    capsules: tuple[Capsule, ...]
    base: np.ndarray  # 4x4, cell frame <- root link
    tcp: np.ndarray  # 4x4, flange <- TCP

    def segments(self, q: Sequence[float]) -> tuple[np.ndarray, np.ndarray]:
        """Capsule end points in the cell frame at joint angles ``q``: two (n, 3) arrays."""
        a, b = self.batch_segments(np.asarray(q, dtype=float)[None, :])
        return a[0], b[0]

    def batch_segments(self, postures: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Capsule end points for ``postures`` (s, joints): two (s, n, 3) arrays, cell frame."""
        frames = [np.broadcast_to(self.base, (len(postures), 4, 4))]
        for i, joint in enumerate(self.chain.joints):
            frames.append(frames[-1] @ joint.origin @ _batch_rotation(joint.axis, postures[:, i]))
        a = np.stack([frames[c.frame + 1][:, :3, :3] @ c.a + frames[c.frame + 1][:, :3, 3] for c in self.capsules], 1)
        b = np.stack([frames[c.frame + 1][:, :3, :3] @ c.b + frames[c.frame + 1][:, :3, 3] for c in self.capsules], 1)
        return a, b

    def radii(self) -> np.ndarray:
        return np.array([c.radius for c in self.capsules])

    def flange_target(self, tcp_in_base: np.ndarray) -> np.ndarray:
        """The flange pose (root frame) that puts the TCP at ``tcp_in_base`` (robot base frame)."""
        return tcp_in_base @ np.linalg.inv(self.tcp)

    def reach(self) -> np.ndarray:
        """``reach[j, k]``: a bound on the distance from joint ``j``'s origin to any point of capsule
        ``k``'s segment in every posture (link lengths along the chain; 0 where ``j`` does not move ``k``)."""
        offsets = [float(np.linalg.norm(j.origin[:3, 3])) for j in self.chain.joints]
        out = np.zeros((len(self.chain.joints), len(self.capsules)))
        for k, capsule in enumerate(self.capsules):
            tip = max(float(np.linalg.norm(capsule.a)), float(np.linalg.norm(capsule.b)))
            for j in range(capsule.frame + 1):
                out[j, k] = sum(offsets[j + 1 : capsule.frame + 1]) + tip
        return out


def _batch_rotation(axis: np.ndarray, angles: np.ndarray) -> np.ndarray:
    """(s, 4, 4) rotations about the unit ``axis`` by ``angles`` (Rodrigues)."""
    x, y, z = axis
    k = np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])
    c, s = np.cos(angles)[:, None, None], np.sin(angles)[:, None, None]
    out = np.zeros((len(angles), 4, 4))
    out[:, :3, :3] = np.eye(3) + s * k + (1 - c) * (k @ k)
    out[:, 3, 3] = 1.0
    return out


def robot_body(
    urdf: Path,
    flange_link: str,
    base: tuple[Sequence[float], Sequence[float]],
    tcp: tuple[Sequence[float], Sequence[float]],
    cup: tuple[float, float],
    margin: float,
    limits: Sequence[tuple[float, float]],
) -> RobotBody:
    """The capsule body of the arm in ``urdf`` up to ``flange_link``, with a suction cup of
    (radius, length) ending at the TCP, every radius grown by ``margin``."""
    chain = load_chain(urdf, flange_link, lenient=True)
    tcp_matrix = pose_matrix(*tcp)
    geometry = _geometry_by_frame(urdf, flange_link, chain)
    last = len(chain.joints) - 1
    cup_radius, cup_length = cup
    on_flange = chain.flange @ tcp_matrix
    axis = on_flange[:3, :3] @ np.array([0.0, 0.0, 1.0])
    ring = [
        on_flange[:3, 3] - axis * cup_length * s + on_flange[:3, :3] @ p
        for s in (0.0, 1.0)
        for p in _circle(cup_radius)
    ]
    geometry.setdefault(last, []).append((np.array(ring), _rim_slack(cup_radius)))
    ends = _joint_ends(chain, on_flange[:3, 3])
    capsules = []
    for frame in sorted(geometry):
        points, slack = _stack(geometry[frame])
        capsules.append(_fit(frame, points, slack, ends[frame], margin))
    return RobotBody(chain, tuple(limits), tuple(capsules), pose_matrix(*base), tcp_matrix)


def _joint_ends(chain: Chain, tcp_point: np.ndarray) -> dict[int, tuple[np.ndarray, np.ndarray]]:
    """Per frame (-1: root), the segment from its origin to the next joint's origin (the TCP after the last)."""
    ends = {-1: (np.zeros(3), chain.joints[0].origin[:3, 3].copy())}
    for i in range(len(chain.joints)):
        nxt = chain.joints[i + 1].origin[:3, 3] if i + 1 < len(chain.joints) else tcp_point
        ends[i] = (np.zeros(3), np.array(nxt, dtype=float))
    return ends


def _stack(items: list[tuple[np.ndarray, float | np.ndarray]]) -> tuple[np.ndarray, np.ndarray]:
    points = np.concatenate([p for p, _ in items])
    slack = np.concatenate([np.broadcast_to(np.asarray(s, dtype=float), (len(p),)) for p, s in items])
    return points, slack


def segment_distances(points: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Distance of each point to the segment a-b."""
    d = b - a
    length2 = float(d @ d)
    t = np.zeros(len(points)) if length2 < 1e-18 else np.clip((points - a) @ d / length2, 0.0, 1.0)
    return np.linalg.norm(points - (a + t[:, None] * d), axis=1)


def _fit(
    frame: int, points: np.ndarray, slack: np.ndarray, joints: tuple[np.ndarray, np.ndarray], margin: float
) -> Capsule:
    """The smaller of two capsules containing the points (each grown by its slack), plus ``margin``."""
    candidates = [joints, _principal(points, slack)]
    best = None
    for a, b in candidates:
        radius = float(np.max(segment_distances(points, a, b) + slack))
        volume = math.pi * radius**2 * float(np.linalg.norm(b - a)) + 4 / 3 * math.pi * radius**3
        if best is None or volume < best[0]:
            best = (volume, a, b, radius)
    assert best is not None
    _, a, b, radius = best
    return Capsule(frame, np.asarray(a, dtype=float), np.asarray(b, dtype=float), radius + margin)


def _principal(points: np.ndarray, slack: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """A segment on the points' principal axis, as short as the caps allow: the radius is the
    largest distance from the axis; each end is pulled in as far as every point stays covered."""
    centre = points.mean(axis=0)
    if len(points) < 2:
        return centre, centre
    _, _, vt = np.linalg.svd(points - centre, full_matrices=False)
    u = vt[0]
    t = (points - centre) @ u
    d = np.linalg.norm(points - centre - t[:, None] * u, axis=1)
    radius = float(np.max(d + slack))
    room = np.sqrt(np.maximum((radius - slack) ** 2 - d**2, 0.0))
    low, high = float(np.min(t + room)), float(np.max(t - room))
    if low > high:
        low = high = (low + high) / 2
    return centre + low * u, centre + high * u


def _circle(radius: float) -> list[np.ndarray]:
    angles = np.arange(RIM_POINTS) * 2 * math.pi / RIM_POINTS
    return [np.array([radius * math.cos(a), radius * math.sin(a), 0.0]) for a in angles]


def _rim_slack(radius: float) -> float:
    """The farthest a rim point is from the nearest of the sampled ones (distances are 1-Lipschitz)."""
    return 2 * radius * math.sin(math.pi / (2 * RIM_POINTS))


def _geometry_by_frame(urdf: Path, flange_link: str, chain: Chain) -> dict[int, list]:
    """Collision geometry (points, slack) of every link, in the chain frame it rides on."""
    root = urdf_root(urdf, lenient=True)
    joints = {j.find("child").get("link"): j for j in root.iter("joint") if j.find("child") is not None}
    names = [j.name for j in chain.joints]
    placed: dict[str, tuple[int, np.ndarray]] = {}

    def place(link: str, depth: int = 0) -> tuple[int, np.ndarray]:
        if link in placed:
            return placed[link]
        joint = joints.get(link)
        if joint is None or depth > 200:  # the root: the chain's frames start in it
            found = (-1, np.eye(4))
        elif joint.get("name") in names:
            found = (names.index(joint.get("name")), np.eye(4))
        elif joint.get("type") == "fixed":
            frame, offset = place(joint.find("parent").get("link"), depth + 1)
            found = (frame, offset @ urdf_origin(joint))
        else:
            raise InputError(
                f"{urdf}: link {link!r} moves by joint {joint.get('name')!r}, which is not on the chain to "
                f"{flange_link!r}: its swept volume cannot be derived"
            )
        placed[link] = found
        return found

    out: dict[int, list] = {}
    for link in root.iter("link"):
        shapes = [_shape(urdf, link.get("name"), c) for c in link.iter("collision")]
        if not shapes:
            continue
        frame, offset = place(link.get("name"))
        for points, slack in shapes:
            moved = points @ offset[:3, :3].T + offset[:3, 3]
            out.setdefault(frame, []).append((moved, slack))
    return out


def _shape(urdf: Path, link: str, collision: etree._Element) -> tuple[np.ndarray, float | np.ndarray]:
    """Points (in the link frame) and slack of one collision element."""
    offset = urdf_origin(collision)
    geometry = collision.find("geometry")
    shape = geometry[0] if geometry is not None and len(geometry) else None
    if shape is None:
        raise InputError(f"{urdf}: link {link!r} has a collision element without geometry")
    tag = shape.tag
    try:
        if tag == "box":
            size = np.array([float(v) for v in shape.get("size").split()]) / 2
            local, slack = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)]) * size, 0.0
        elif tag == "cylinder":
            r, h = float(shape.get("radius")), float(shape.get("length"))
            local = np.array([p + [0.0, 0.0, z] for z in (-h / 2, h / 2) for p in _circle(r)])
            slack = _rim_slack(r)
        elif tag == "sphere":
            local, slack = np.zeros((1, 3)), float(shape.get("radius"))
        elif tag == "mesh":
            local, slack = _mesh_points(urdf, link, shape), 0.0
        else:
            raise InputError(f"{urdf}: link {link!r}: collision geometry <{tag}> is not supported")
    except (TypeError, ValueError, AttributeError) as exc:
        raise InputError(f"{urdf}: link {link!r}: collision <{tag}> is malformed: {exc}") from None
    return local @ offset[:3, :3].T + offset[:3, 3], slack


def _mesh_points(urdf: Path, link: str, shape: etree._Element) -> np.ndarray:
    """The vertices of an OBJ mesh (scaled); other formats are refused with the link named."""
    name = shape.get("filename") or ""
    path = urdf.parent / name if not Path(name).is_absolute() else Path(name)
    if path.suffix.lower() != ".obj":
        raise InputError(f"{urdf}: link {link!r}: collision mesh {name!r}: only OBJ meshes are read for zone volumes")
    if not path.is_file() or path.stat().st_size > MAX_MESH_BYTES:
        raise InputError(f"{urdf}: link {link!r}: collision mesh {path} is missing (or larger than {MAX_MESH_BYTES} B)")
    scale = np.array([float(v) for v in (shape.get("scale") or "1 1 1").split()])
    lines = path.read_text(encoding="utf-8", errors="replace").splitlines()
    vertices = [line.split()[1:4] for line in lines if line.startswith("v ")]
    if not vertices:
        raise InputError(f"{urdf}: link {link!r}: collision mesh {path} has no vertices")
    return np.array(vertices, dtype=float) * scale
