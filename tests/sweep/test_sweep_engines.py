"""The same seeds give the same per-sample results on every engine (local processes, Ray), and a
pybullet sweep sample is what ``actgen run --seed S --vary ...`` of its seed gives."""

from __future__ import annotations

import json
import os

import pytest
from sweep_helpers import CELL, RECIPE, ROOT

import background
from actgen.sweep import Sweep, parse_vary
from one_process import run_in_one_process

os.environ.setdefault("RAY_USAGE_STATS_ENABLED", "0")  # no usage report leaves the machine
import ray  # noqa: E402 - the cluster extra; `make test` installs it

SIM_VARY = ["part.position=uniform:2", "part.angle=uniform:2", "camera.noise=uniform:0.5", "robot.speed=uniform:0.1"]


def _without_timing(samples):
    return [{k: v for k, v in s.items() if k != "wall_seconds"} for s in samples]


@pytest.fixture(scope="module")
def local_ray():
    ray.init(
        num_cpus=2, include_dashboard=False, log_to_driver=False, configure_logging=False, _node_ip_address="127.0.0.1"
    )
    yield
    ray.shutdown()


@background.job("pybullet_sweep")
def _pybullet_sweep(folder):
    """Two pybullet samples with the demo's part noise, on two local workers; then sample 1's
    reproducing command, and the same without --vary, one after the other in one child process
    (tests/one_process.py). In the background lane (tests/background.py): away from the module's
    Ray cluster, whose threads would make those commands fall back from a fork of this process to
    a new interpreter (tests/forked_cli.py)."""
    sweep = Sweep(RECIPE, CELL, 2, 21, parse_vary(SIM_VARY), jobs=2)
    ran = sweep.run()
    command = sweep.reproduce(ran["samples"][1]["seed"]).split()
    plain_command = command[1 : command.index("--vary=" + SIM_VARY[0])]
    again = run_in_one_process([([*command[1:], "--json"], ROOT), ([*plain_command, "--json"], ROOT)], folder)
    return sweep, ran, again


@pytest.fixture(scope="module")
def pybullet_sweep(tmp_path_factory):
    return background.result("pybullet_sweep", tmp_path_factory)


@pytest.fixture(scope="module")
def sim_sweep(pybullet_sweep):
    return pybullet_sweep[:2]


def test_dry_sweep_is_the_same_on_ray_and_local(local_ray):
    sweep = Sweep(RECIPE, "dry", 8, 3, parse_vary(["vacuum.failure=0.2"]), jobs=1)  # the engine is the point
    local = sweep.run()
    sweep.engine = "ray"
    remote = sweep.run()
    assert not remote["lost"] and len(remote["samples"]) == 8
    assert {s["status"] for s in local["samples"]} == {"succeeded", "failed"}
    assert _without_timing(remote["samples"]) == _without_timing(local["samples"])


def test_pybullet_sample_k_is_run_with_its_seed(sim_sweep, pybullet_sweep):
    sweep, ran = sim_sweep
    sample = ran["samples"][1]
    assert sample["noise"]["part.position"] > 0 and sample["parts"]
    assert sweep.reproduce(sample["seed"]).split()[:2] == ["actgen", "run"]
    done, plain = pybullet_sweep[2]  # the reproducing command, and the same without --vary
    single = json.loads(done.stdout)
    assert single["parts"] == sample["parts"]  # the same physics to the last digit printed
    assert single["status"] == sample["status"]
    assert [(s["order"], s["status"], s["message"]) for s in single["skills"]] == [
        (s["order"], s["status"], s["message"]) for s in sample["skills"]
    ]
    assert single["sim_seconds"] == sample["sim_seconds"]
    # the variation really changed the run: without --vary the same seed ends elsewhere
    assert json.loads(plain.stdout)["parts"] != sample["parts"]


def test_pybullet_sample_is_the_same_on_ray(local_ray, sim_sweep):
    sweep, local = sim_sweep
    one = Sweep(RECIPE, CELL, 2, 21, parse_vary(SIM_VARY), engine="ray")
    remote = one.run()
    assert _without_timing(remote["samples"]) == _without_timing(local["samples"])
