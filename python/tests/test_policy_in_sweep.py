# Python policies in `mjbench eval` and `mjbench sweep` (--policy python:FILE.py:Class): the same
# records as native policies; an exception, a bad action or NaN fails that episode only.
import json
import os
import subprocess
import textwrap
from pathlib import Path

import mjbench

POLICIES = textwrap.dedent("""
    import numpy as np

    class Hold:
        '''Stays where it is; checks that it sees what mjbench.Environment would give it.'''
        def reset(self, description):
            assert description["task"] == "reach_target" and description["instruction"]
            self.episode = description["episode_index"]

        def act(self, obs):
            assert obs.front_rgb.shape == (128, 128, 3) and obs.front_rgb.dtype == np.uint8
            assert obs.wrist_depth.shape == (128, 128) and obs.wrist_depth.dtype == np.float32
            assert obs.left_shoulder_point_cloud.shape == (128, 128, 3) and obs.front_mask is None
            assert obs.overhead_rgb is None and obs.misc["front_camera_intrinsics"].shape == (3, 3)
            assert obs.get_low_dim_data().shape == (24,)
            return np.concatenate([obs.gripper_pose, [1.0, 0.0]])

    class RaisesInEpisodeZero(Hold):
        def act(self, obs):
            if self.episode == 0:
                raise ValueError("no idea in episode 0")
            return super().act(obs)

    class ReturnsNan(Hold):
        def act(self, obs):
            return [float("nan")] * 9

    class ReturnsThreeValues(Hold):
        def act(self, obs):
            return [0.1, 0.2, 0.3]
""")


def cli():
    return os.environ.get("MJBENCH_CLI") or str(Path(mjbench.__file__).resolve().parent.parent / "cli" / "mjbench")


def evaluate(tmp_path, policy_class, *extra):
    policy_file = tmp_path / "policies.py"
    policy_file.write_text(POLICIES)
    out = tmp_path / policy_class
    subprocess.run([cli(), "eval", "--task", "reach_target", "--episodes", "2", "--episode-length", "2",
                    "--policy", f"python:{policy_file}:{policy_class}", "--out", str(out), *extra],
                   check=True, capture_output=True, text=True)
    return [json.loads(line) for line in (out / "records-0of1.jsonl").read_text().splitlines()]


def test_a_python_policy_runs_its_episodes(tmp_path):
    records = sorted(evaluate(tmp_path, "Hold"), key=lambda r: r["episode"])
    assert [r["episode"] for r in records] == [0, 1]
    for r in records:
        assert r["policy"].startswith("python:") and r["policy"].endswith(":Hold")
        assert r["failure"] == "max_steps" and r["steps"] == 2, r["failure_detail"]
        assert r["timings"]["policy_ms_mean"] > 0


def test_an_exception_is_a_policy_error_and_the_evaluation_goes_on(tmp_path):
    records = {r["episode"]: r for r in evaluate(tmp_path, "RaisesInEpisodeZero")}
    assert records[0]["failure"] == "policy_error"
    assert "ValueError: no idea in episode 0 (policies.py:" in records[0]["failure_detail"]
    assert "in act)" in records[0]["failure_detail"]
    assert records[1]["failure"] == "max_steps" and records[1]["steps"] == 2


def test_nan_and_malformed_actions_are_recorded(tmp_path):
    assert {r["failure"] for r in evaluate(tmp_path, "ReturnsNan")} == {"policy_nan"}
    records = evaluate(tmp_path, "ReturnsThreeValues")
    assert {r["failure"] for r in records} == {"policy_error"}
    assert "shape (3,); expected (9,)" in records[0]["failure_detail"]


def test_a_crash_and_an_overrun_fail_their_episode_only(tmp_path):
    policy_file = tmp_path / "bad.py"
    policy_file.write_text(textwrap.dedent("""
        import os, time
        class Bad:
            def reset(self, description):
                self.episode = description["episode_index"]
            def act(self, obs):
                if self.episode == 0:
                    os.abort()
                if self.episode == 1:
                    time.sleep(3)
                return list(obs.gripper_pose) + [1.0, 0.0]
    """))
    out = tmp_path / "out"
    subprocess.run([cli(), "eval", "--task", "reach_target", "--episodes", "2", "--episode-length", "1",
                    "--act-timeout", "1", "--policy", f"python:{policy_file}:Bad", "--out", str(out)],
                   check=True, capture_output=True, text=True)
    records = {}
    for line in (out / "records-0of1.jsonl").read_text().splitlines():
        r = json.loads(line)
        records[r["episode"]] = r["failure"]
    assert records == {0: "worker_crashed", 1: "policy_timeout"}


def test_a_sweep_with_two_workers(tmp_path):
    protocol = tmp_path / "protocol.json"
    protocol.write_text(json.dumps({
        "name": "python_policy_test", "description": "two tasks, two episodes", "tasks": ["reach_target"],
        "cameras": ["front", "wrist"], "observation": ["rgb", "depth"], "image_size": 64, "train_demos": 1,
        "eval_episodes": 4, "seeds": 1, "episode_length": 1, "variations": "all"}))
    policy_file = tmp_path / "policies.py"
    policy_file.write_text(textwrap.dedent("""
        class Front:
            def reset(self, description):
                self.episode = description["episode_index"]
            def act(self, obs):
                assert obs.front_rgb.shape == (64, 64, 3) and obs.front_point_cloud is None
                if self.episode == 1:
                    raise RuntimeError("episode 1")
                return list(obs.gripper_pose) + [1.0, 0.0]
    """))
    out = tmp_path / "sweep"
    subprocess.run([cli(), "sweep", "--protocol", str(protocol), "--policy", f"python:{policy_file}:Front",
                    "--workers", "2", "--out", str(out)], check=True, capture_output=True, text=True)
    records = {}
    for f in out.glob("records-*.jsonl"):
        for line in f.read_text().splitlines():
            r = json.loads(line)
            records[r["episode"]] = r["failure"]
    assert records == {0: "max_steps", 1: "policy_error", 2: "max_steps", 3: "max_steps"}


def test_bad_policy_names_are_refused(tmp_path):
    for policy, message in [("python:missing.py:Hold", "missing.py is not a file"),
                            (f"python:{tmp_path}", "names no class")]:
        r = subprocess.run([cli(), "eval", "--task", "reach_target", "--policy", policy, "--out", str(tmp_path)],
                           capture_output=True, text=True)
        assert r.returncode != 0 and message in r.stderr, r.stderr
