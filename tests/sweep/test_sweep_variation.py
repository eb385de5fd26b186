"""The variation hook's arithmetic without a physics world: depth noise, camera calibration error,
vacuum draws, speed scaling; the envelope bisection on the dry cell; run --vary's refusals."""

from __future__ import annotations

import numpy as np
import pytest
from sweep_helpers import CELL, RECIPE, WORKERS, note_worker

from actgen.cli import main
from actgen.geometry import Pose
from actgen.sim.bullet import CameraImage
from actgen.sim.variation import Variation
from actgen.sim.vision import back_project
from actgen.sweep import Sweep, envelope, parse_vary

NEAR, FAR = 0.3, 2.0


def _image(depth_m: float) -> tuple[CameraImage, Pose]:
    """A 40x30 image of a plane depth_m in front of a camera at 1.2 m looking down."""
    camera = Pose((0.55, 0.05, 1.2), (0.0, 1.0, 0.0, 0.0))
    f = 1.0 / np.tan(np.radians(35) / 2)
    projection = np.array(
        [
            [f * 30 / 40, 0, 0, 0],
            [0, f, 0, 0],
            [0, 0, (FAR + NEAR) / (NEAR - FAR), 2 * FAR * NEAR / (NEAR - FAR)],
            [0, 0, -1, 0],
        ]
    )
    gl = Pose((0, 0, 0), (0.0, 1.0, 0.0, 0.0))  # OpenGL eye looks along -z: turn the optical frame
    view = (camera * gl).inverse().to_matrix()
    ndc = (FAR + NEAR) / (FAR - NEAR) - 2 * FAR * NEAR / ((FAR - NEAR) * depth_m)
    depth = np.full((30, 40), (ndc + 1) / 2, dtype=np.float32)
    shape = depth.shape
    return CameraImage(np.zeros((*shape, 3), np.uint8), depth, np.zeros(shape, np.int32), view, projection), camera


def _points(image: CameraImage) -> np.ndarray:
    return back_project(image, np.ones(image.depth.shape, bool), np.linalg.inv(image.projection @ image.view))


def test_depth_noise_has_the_drawn_sigma_and_keeps_the_mean():
    image, camera = _image(1.0)
    clean = _points(image)
    noisy = _points(Variation(seed=3, depth_sigma_m=0.001).camera_image(image, camera, NEAR, FAR))
    dz = noisy[:, 2] - clean[:, 2]
    assert np.std(dz) == pytest.approx(0.001, rel=0.15) and abs(np.mean(dz)) < 0.0003
    again = _points(Variation(seed=3, depth_sigma_m=0.001).camera_image(image, camera, NEAR, FAR))
    assert np.array_equal(noisy, again)  # the same seed, the same noise


def test_camera_calibration_error_moves_what_the_vision_system_sees():
    image, camera = _image(1.0)
    clean = _points(image)
    error = Pose((0.002, 0.0, 0.0), (1.0, 0.0, 0.0, 0.0))
    seen = _points(Variation(camera_error=error).camera_image(image, camera, NEAR, FAR))
    expected = (camera * error.inverse() * camera.inverse()).apply(clean)
    assert seen == pytest.approx(expected, abs=1e-9)
    assert np.linalg.norm(seen - clean, axis=1) == pytest.approx(np.full(len(clean), 0.002), abs=1e-9)


def test_vacuum_failures_follow_the_probability_and_the_seed():
    draws = [Variation(seed=s, vacuum_failure=0.3).vacuum_grips() for s in range(2000)]
    assert 1 - np.mean(draws) == pytest.approx(0.3, abs=0.04)
    assert Variation(seed=1).vacuum_grips() is True


def test_speed_scaling_touches_motion_speeds_only():
    variation = Variation(speed_scale=0.5)
    assert variation.motion_arguments("move_lin", {"speed": 0.2, "target": 1}) == {"speed": 0.1, "target": 1}
    assert variation.motion_arguments("dwell", {"speed": 0.2}) == {"speed": 0.2}


def test_start_poses_put_a_varied_part_at_its_nominal_start_plus_the_offset():
    nominal = {"a": Pose((0.4, 0.0, 0.015)), "b": Pose((0.5, 0.0, 0.015))}
    seeded = {"a": Pose((0.41, 0.01, 0.015)), "b": Pose((0.49, 0.0, 0.015))}
    half = np.radians(2) / 2
    offset = Pose((0.001, -0.002, 0.0), (np.cos(half), 0.0, 0.0, np.sin(half)))
    poses = Variation(part_offsets={"a": offset}).start_poses(nominal, seeded)
    assert poses["b"] == seeded["b"]
    assert poses["a"].position == pytest.approx((0.401, -0.002, 0.015))
    assert np.degrees(nominal["a"].distance_to(poses["a"])[1]) == pytest.approx(2.0)


def test_envelope_finds_the_largest_failure_rate_meeting_the_target(tmp_path, monkeypatch):
    # one worker, kept for every probe (it loads the library once): the bisection is the point
    log = tmp_path / "workers.txt"
    monkeypatch.setenv(WORKERS, str(log))
    sweep = Sweep(RECIPE, "dry", 12, 2, parse_vary(["vacuum.failure=0.4"]), jobs=1, task=note_worker)
    found = envelope(sweep, "vacuum.failure", 0.75, 2)
    workers = log.read_text().split()
    assert len(workers) == 4 * 12 and len(set(workers)) == 1, set(workers)  # one worker ran all four probes
    probes = found["probes"]
    assert [p["value"] for p in probes[:2]] == [0.4, 0.0]  # both ends first
    assert probes[1]["rate"] == 1.0 and probes[0]["rate"] < 0.75
    good = [p["value"] for p in probes if p["rate"] >= 0.75]
    bad = [p["value"] for p in probes if p["rate"] < 0.75]
    assert found["largest"] == max(good) and all(v > found["largest"] for v in bad)
    assert len(probes) == 4


@pytest.mark.parametrize(
    "extra,words",
    [
        (["--cell", "dry", "--vary", "camera.noise=1"], "fault probabilities"),
        (
            ["--cell", CELL, "--via-controller", "--vary", "vacuum.failure=0.1"],
            "--vary works with --cell dry or a cell file",
        ),
    ],
)
def test_run_vary_refusals(extra, words, capsys):
    assert main(["run", RECIPE, *extra]) == 2
    assert words in capsys.readouterr().err


def test_pictures_of_a_sweep_where_every_sample_succeeded(tmp_path):
    """Regression: Wilson's upper bound at a rate of 1 is a rounding error below it, which made
    matplotlib refuse a negative error bar after a 200-sample sweep had run."""
    from actgen.sweep.plots import error_histograms, success_vs_noise

    parts = [{"id": "b", "position_error_mm": 0.1, "orientation_error_deg": 0.2}]
    samples = [{"status": "succeeded", "noise": {"part.position": k / 100}, "parts": parts} for k in range(200)]
    success_vs_noise(samples, None, {"b": (2.0, 2.0)}, tmp_path / "s.png")
    error_histograms(samples, {"b": (2.0, 2.0)}, tmp_path / "e.png")
    assert (tmp_path / "s.png").stat().st_size > 1000 and (tmp_path / "e.png").stat().st_size > 1000


def test_results_are_written_before_the_pictures(tmp_path, monkeypatch, capsys):
    import actgen.sweep.plots as plots

    def broken(*args, **kwargs):
        raise ValueError("drawing failed")

    monkeypatch.setattr(plots, "success_vs_noise", broken)
    out = tmp_path / "o"
    assert main(["sweep", RECIPE, "--cell", "dry", "--samples", "2", "--jobs", "1", "--out", str(out)]) == 3
    assert '"completed": 2' in (out / "sweep.json").read_text()
    assert not (out / "success_vs_noise.png").exists()
