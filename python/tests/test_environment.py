# The module's observations, resets and steps on close_jar, against what RLBench's API promises.
import json
import math
import os
import subprocess
from pathlib import Path

import numpy as np
import pytest

import mjbench
from conftest import POLICY_CAMERAS

IMAGE_FIELDS = {"rgb": ((128, 128, 3), np.uint8), "depth": ((128, 128), np.float32),
                "point_cloud": ((128, 128, 3), np.float32), "mask": ((128, 128), np.int32)}


def arrays_of(obs):
    """Every array of an observation, by field name (misc's included), for bit-for-bit comparison."""
    out = {k: v for k, v in vars(obs).items() if isinstance(v, np.ndarray)}
    out.update({"misc." + k: np.asarray(v) for k, v in obs.misc.items()})
    return out


def assert_same_bits(a, b):
    fa, fb = arrays_of(a), arrays_of(b)
    assert fa.keys() == fb.keys()
    for k in fa:
        assert fa[k].dtype == fb[k].dtype and fa[k].shape == fb[k].shape, k
        assert fa[k].tobytes() == fb[k].tobytes(), f"{k} differs"


def test_observation_has_rlbench_fields_shapes_and_types(close_jar):
    close_jar.set_variation(0)
    descriptions, obs = close_jar.reset(episode=0)
    assert descriptions and all(isinstance(d, str) for d in descriptions)
    assert "jar" in descriptions[0]
    for cam in POLICY_CAMERAS:
        for kind, (shape, dtype) in IMAGE_FIELDS.items():
            value = getattr(obs, f"{cam}_{kind}")
            assert isinstance(value, np.ndarray), f"{cam}_{kind}"
            assert value.shape == shape and value.dtype == dtype, f"{cam}_{kind}: {value.shape} {value.dtype}"
        assert obs.misc[f"{cam}_camera_intrinsics"].shape == (3, 3)
        extrinsics = obs.misc[f"{cam}_camera_extrinsics"]
        assert extrinsics.shape == (4, 4)
        np.testing.assert_allclose(extrinsics[3], [0, 0, 0, 1])
        np.testing.assert_allclose(extrinsics[:3, :3] @ extrinsics[:3, :3].T, np.eye(3), atol=1e-9)
        assert 0 < obs.misc[f"{cam}_camera_near"] < obs.misc[f"{cam}_camera_far"]
    for kind in IMAGE_FIELDS:  # a camera that was not asked for is None, as in RLBench
        assert getattr(obs, f"overhead_{kind}") is None
    assert "overhead_camera_intrinsics" not in obs.misc
    assert obs.misc["variation_index"] == 0
    # RLBench's 40 degree cameras at 128 px: |f| = 64 / tan(20 deg) = 175.839 (positive here: OpenCV's sign).
    np.testing.assert_allclose(obs.misc["front_camera_intrinsics"],
                               [[175.839, 0, 64], [0, 175.839, 64], [0, 0, 1]], atol=1e-3)
    assert obs.gripper_pose.shape == (7,) and obs.gripper_pose.dtype == np.float64
    assert abs(np.linalg.norm(obs.gripper_pose[3:]) - 1) < 1e-9 and obs.gripper_pose[6] >= 0
    np.testing.assert_allclose(obs.gripper_matrix[:3, 3], obs.gripper_pose[:3])
    assert obs.joint_positions.shape == (7,) and obs.joint_velocities.shape == (7,)
    assert obs.gripper_joint_positions.shape == (2,)
    assert obs.gripper_open == 1.0
    low_dim = obs.get_low_dim_data()
    assert low_dim.shape == (1 + 7 + 7 + 7 + 2,) and low_dim[0] == 1.0


def test_point_cloud_is_the_depth_through_the_camera_model(close_jar):
    _, obs = close_jar.reset(episode=0)
    for cam in POLICY_CAMERAS:
        depth, points = getattr(obs, f"{cam}_depth"), getattr(obs, f"{cam}_point_cloud")
        K, E = obs.misc[f"{cam}_camera_intrinsics"], obs.misc[f"{cam}_camera_extrinsics"]
        v, u = 70, 50
        d = float(depth[v, u])
        assert d < obs.misc[f"{cam}_camera_far"]
        camera_point = [(u + 0.5 - K[0, 2]) * d / K[0, 0], (v + 0.5 - K[1, 2]) * d / K[1, 1], d]
        np.testing.assert_allclose(E[:3, :3] @ camera_point + E[:3, 3], points[v, u], atol=1e-4)


def test_mask_ids_name_the_scene_bodies(close_jar):
    _, obs = close_jar.reset(episode=0)
    names = close_jar.body_names()
    seen = {names[i] for i in np.unique(obs.front_mask)}
    assert "table" in seen
    assert any(n.startswith("panda_") for n in seen)


def test_reset_with_a_seed_is_the_same_observation_bit_for_bit(close_jar):
    close_jar.set_variation(-1)
    seed = mjbench.episode_seed("close_jar", 2)
    _, first = close_jar.reset(seed=seed)
    close_jar.step(close_jar.expert_keyframes()[0])  # move things before the second reset
    close_jar.reset(seed=seed + 2)
    descriptions, again = close_jar.reset(seed=seed)
    assert_same_bits(first, again)
    _, other = close_jar.reset(seed=seed + 2)
    assert other.front_rgb.tobytes() != first.front_rgb.tobytes()
    # A fresh world of a fresh environment: the same bits, whatever ran before.
    fresh = mjbench.Environment(cameras=POLICY_CAMERAS, image_size=128).get_task("close_jar")
    fresh.set_variation(-1)
    with pytest.raises(RuntimeError, match=r"step\(\) needs an episode: call task.reset\(\) first"):
        fresh.step([0.2, 0, 1.0, 0, 1, 0, 0, 1, 0])
    fresh_descriptions, fresh_obs = fresh.reset(seed=seed)
    assert fresh_descriptions == descriptions
    assert_same_bits(first, fresh_obs)


def test_episode_is_the_protocol_test_episode(close_jar):
    close_jar.set_variation(-1)
    close_jar.reset(episode=3)
    assert close_jar.episode_seed() == mjbench.episode_seed("close_jar", 3)
    assert close_jar.episode_seed() % 2 == 1  # test seeds are odd
    close_jar.reset(episode=3, base_seed=7)
    assert close_jar.episode_seed() == mjbench.episode_seed("close_jar", 3, base_seed=7)
    close_jar.reset()
    drawn = close_jar.episode_seed()
    assert drawn % 2 == 0  # a drawn placement is never a test episode
    close_jar.reset()
    assert close_jar.episode_seed() != drawn


def test_variation_is_the_one_set(close_jar):
    assert close_jar.variation_count() == 20
    close_jar.set_variation(5)
    descriptions, obs = close_jar.reset(episode=0)
    assert obs.misc["variation_index"] == 5 and close_jar.get_variation() == 5
    close_jar.set_variation(6)
    other, _ = close_jar.reset(episode=0)
    assert other != descriptions


def test_a_step_to_the_expert_first_keyframe_moves_the_gripper_there(close_jar):
    close_jar.set_variation(0)
    _, start = close_jar.reset(episode=1)
    target = close_jar.expert_keyframes()[0]
    assert np.linalg.norm(start.gripper_pose[:3] - target[:3]) > 0.05
    obs, reward, terminate = close_jar.step(target)
    assert reward == 0.0 and terminate is False
    assert np.linalg.norm(obs.gripper_pose[:3] - target[:3]) < 0.005
    angle = 2 * math.degrees(math.acos(min(1.0, abs(float(np.dot(obs.gripper_pose[3:], target[3:7]))))))
    assert angle < 2.0
    assert obs.gripper_open == (1.0 if target[7] > 0.5 else 0.0)


def test_the_expert_solves_close_jar(close_jar):
    for episode in (0, 1):
        close_jar.set_variation(-1)
        close_jar.reset(episode=episode)
        terminate, steps = False, 0
        for action in close_jar.expert_keyframes():
            obs, reward, terminate = close_jar.step(action)
            steps += 1
            if terminate:
                break
        assert terminate and reward == 1.0, f"episode {episode} not solved after {steps} expert keyframes"


def test_a_failed_action_leaves_the_world_as_it_was(close_jar):
    close_jar.set_variation(0)
    _, before = close_jar.reset(episode=0)
    with pytest.raises(mjbench.InvalidActionError, match="outside"):
        close_jar.step([5.0, 0, 1.0, 0, 1, 0, 0, 1, 0])
    assert_same_bits(before, close_jar.get_observation())


def test_small_camera_set_and_non_square_images():
    env = mjbench.Environment(cameras=["wrist"], image_size=(64, 48), observation=["rgb", "mask"])
    task = env.get_task("reach_target")
    _, obs = task.reset(episode=0)
    assert obs.wrist_rgb.shape == (48, 64, 3) and obs.wrist_mask.shape == (48, 64)
    assert obs.wrist_depth is None and obs.wrist_point_cloud is None and obs.front_rgb is None
    assert set(k for k in obs.misc if k.endswith("_intrinsics")) == {"wrist_camera_intrinsics"}
    env.shutdown()
    with pytest.raises(RuntimeError, match="shut down"):
        task.reset()
    with pytest.raises(RuntimeError, match="shut down"):
        env.get_task("reach_target")


def test_episode_k_is_the_one_mjbench_eval_runs(close_jar, tmp_path):
    """The oracle through `mjbench eval` and the expert's keyframes through the module: the same
    seeds, variations, instructions, steps and outcomes."""
    cli = os.environ.get("MJBENCH_CLI") or str(Path(mjbench.__file__).resolve().parent.parent / "cli" / "mjbench")
    subprocess.run([cli, "eval", "--task", "close_jar", "--policy", "oracle", "--episodes", "3", "--out",
                    str(tmp_path)], check=True, capture_output=True)
    records = [json.loads(line) for line in (tmp_path / "records-0of1.jsonl").read_text().splitlines()]
    assert [r["episode"] for r in records] == [0, 1, 2]
    close_jar.set_variation(-1)
    for r in records:
        descriptions, obs = close_jar.reset(episode=r["episode"])
        assert close_jar.episode_seed() == r["seed"]
        assert obs.misc["variation_index"] == r["variation"] and descriptions[0] == r["instruction"]
        steps, terminate = 0, False
        for action in close_jar.expert_keyframes():
            _, _, terminate = close_jar.step(action)
            steps += 1
            if terminate:
                break
        assert (steps, terminate) == (r["steps"], r["success"])
