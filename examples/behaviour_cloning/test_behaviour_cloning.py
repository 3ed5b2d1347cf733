# The behaviour-cloning example end to end at the smallest scale (ctest: python_behaviour_cloning,
# registered by python/CMakeLists.txt where /usr/bin/python3 imports torch): two demos of
# reach_target from `mjbench demos`, train.py for a few steps, and a sweep of two episodes with
# policy.py through `mjbench sweep --policy python:...`. It checks the pieces fit (the HDF5 layout
# train.py reads, the checkpoint policy.py loads, the observation it gets in the sweep), not that
# the policy is any good: a few steps on two demos learn nothing.
import json
import os
import subprocess
import sys
from pathlib import Path

import torch

HERE = Path(__file__).resolve().parent
POLICY = f"python:{HERE / 'policy.py'}:BehaviourCloningPolicy"
# The failures an episode of a working policy may end with; a policy_error, policy_nan,
# policy_timeout or worker_crashed means the example itself is broken.
POLICY_OUTCOMES = {"max_steps", "invalid_action", "ik_failed", "planning_failed", "planning_timeout"}


def cli():
    return os.environ["MJBENCH_CLI"]


def run(command, env=None):
    # No bytecode: the sweep's interpreters import bc_model.py from the source tree.
    r = subprocess.run([str(c) for c in command], capture_output=True, text=True,
                       env={**os.environ, "PYTHONDONTWRITEBYTECODE": "1", **(env or {})})
    assert r.returncode == 0, f"{command[:2]} failed ({r.returncode}):\n{r.stdout}\n{r.stderr}"
    return r


def write_protocol(path):
    path.write_text(json.dumps({
        "name": "behaviour_cloning_test", "tasks": ["reach_target"], "cameras": ["front"],
        "observation": ["rgb", "point_cloud"], "image_size": 64, "train_demos": 2, "eval_episodes": 2,
        "seeds": 1, "episode_length": 2, "variations": "all"}))


def test_demos_train_and_sweep(tmp_path):
    demos, model = tmp_path / "demos", tmp_path / "model.pt"
    run([cli(), "demos", "--task", "reach_target", "--episodes", "2", "--cameras", "front", "--size", "64",
         "--out", demos])
    run([sys.executable, "-B", HERE / "train.py", "--demos", demos, "--out", model, "--steps", "5", "--batch", "4",
         "--points", "256", "--log-every", "5"])
    checkpoint = torch.load(model, map_location="cpu")
    assert checkpoint["tasks"] == ["reach_target"] and checkpoint["cameras"] == ["front"]
    assert checkpoint["training"]["demos"] == 2 and checkpoint["training"]["keyframes"] == 2  # one action each
    assert {"reach", "target", "sphere"} <= set(checkpoint["vocab"])  # the instructions' words

    protocol, out = tmp_path / "protocol.json", tmp_path / "sweep"
    write_protocol(protocol)
    run([cli(), "sweep", "--protocol", protocol, "--policy", POLICY, "--workers", "1", "--out", out],
        env={"MJBENCH_BC_CHECKPOINT": str(model)})
    records = [json.loads(line) for line in (out / "records-0of1.jsonl").read_text().splitlines()]
    assert sorted(r["episode"] for r in records) == [0, 1]
    for r in records:
        assert r["policy"] == POLICY and r["task"] == "reach_target"
        if r["success"]:
            assert r["failure"] == "" and 1 <= r["steps"] <= 2
        else:
            assert r["failure"] in POLICY_OUTCOMES, f"{r['failure']}: {r['failure_detail']}"
        assert r["timings"]["policy_ms_mean"] > 0
    # The tables read the records.
    table = run([cli(), "tables", out]).stdout
    assert "reach_target" in table


def test_no_checkpoint_stops_the_evaluation_naming_the_variable(tmp_path):
    env = {k: v for k, v in os.environ.items() if k != "MJBENCH_BC_CHECKPOINT"}
    r = subprocess.run([cli(), "eval", "--task", "reach_target", "--episodes", "1", "--episode-length", "1",
                        "--policy", POLICY, "--out", str(tmp_path / "eval")],
                       capture_output=True, text=True, env={**env, "PYTHONDONTWRITEBYTECODE": "1"})
    assert r.returncode != 0 and "MJBENCH_BC_CHECKPOINT" in r.stderr, r.stderr
