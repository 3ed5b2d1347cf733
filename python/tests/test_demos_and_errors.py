# Expert demos through get_demos(), and bad input: every one raises a Python exception naming it.
import numpy as np
import pytest

import mjbench


def test_get_demos_records_the_expert_and_its_actions_replay(close_jar):
    close_jar.set_variation(-1)
    (demo,) = close_jar.get_demos(1, live=True, from_episode_number=2)
    assert len(demo) == demo.actions.shape[0] + 1 and demo.actions.shape[1] == 9
    assert demo.random_seed % 2 == 0  # a training seed
    assert all(d for d in demo.instructions)
    first, last = demo[0], demo[-1]
    assert first.front_rgb.shape == (128, 128, 3) and last.wrist_depth.shape == (128, 128)
    assert [o.ignore_collisions for o in demo][:-1] == [float(a[8]) for a in demo.actions]
    np.testing.assert_allclose(last.gripper_pose[:3], demo.actions[-1][:3], atol=0.01)
    dense = demo.dense
    n = dense["time"].shape[0]
    assert dense["gripper_pose"].shape == (n, 7) and dense["joint_positions"].shape == (n, 7)
    assert len(demo.keyframe_ticks) == demo.actions.shape[0] and demo.keyframe_ticks[-1] == n - 1
    with pytest.raises(RuntimeError, match="call task.reset"):
        close_jar.step(demo.actions[0])
    # The demo's episode, reset from its seed and variation, is solved by its actions again.
    close_jar.set_variation(demo.variation_number)
    _, obs = close_jar.reset(seed=demo.random_seed)
    assert obs.front_rgb.tobytes() == first.front_rgb.tobytes()
    for action in demo.actions:
        obs, reward, terminate = close_jar.step(action)
    assert terminate and reward == 1.0


def test_bad_actions_raise_naming_them(close_jar):
    close_jar.set_variation(0)
    close_jar.reset(episode=0)
    good = [0.2, 0.0, 1.0, 0.0, 1.0, 0.0, 0.0, 1.0, 0.0]
    cases = [
        ([0.2, 0.0, 1.0], r"shape \(3,\); expected \(9,\)"),
        (np.zeros((9, 1)), r"shape \(9, 1\); expected \(9,\)"),
        (good[:3] + [float("nan")] + good[4:], "action value qx is nan; expected a finite number"),
        (good[:3] + [0, 2.0, 0, 0] + good[7:], "has norm 2; expected a unit quaternion"),
        (["a"] * 9, "is not an array of numbers"),
        ([9.0] + good[1:], "outside"),
    ]
    for action, message in cases:
        with pytest.raises(mjbench.InvalidActionError, match=message):
            close_jar.step(action)
    assert issubclass(mjbench.InvalidActionError, ValueError)


def test_bad_task_variation_and_seed_raise_naming_them(env, close_jar):
    with pytest.raises(KeyError, match="unknown task 'close_jars'; expected one of: .*close_jar"):
        env.get_task("close_jars")
    with pytest.raises(TypeError, match="task name"):
        env.get_task(3)
    for v, message in [(20, "variation 20 of task close_jar is out of range; expected 0..19"),
                       (-2, "variation -2 .* out of range"), ("1", "is not an int")]:
        with pytest.raises(ValueError, match=message):
            close_jar.set_variation(v)
    with pytest.raises(ValueError, match="seed -1 is out of range"):
        close_jar.reset(seed=-1)
    with pytest.raises(ValueError, match="both seed and episode"):
        close_jar.reset(seed=1, episode=1)
    with pytest.raises(ValueError, match="amount 0 is out of range"):
        close_jar.get_demos(0)
    with pytest.raises(ValueError, match="live_demos=False"):
        close_jar.get_demos(1, live_demos=False)
    with pytest.raises(KeyError, match="unknown task"):
        mjbench.episode_seed("nope", 0)


def test_bad_environment_settings_raise_naming_them():
    cases = [
        (dict(cameras=["front", "bogus"]), "camera 'bogus' is not one of RLBench's cameras"),
        (dict(cameras=["front", "front"]), "listed twice"),
        (dict(cameras="front"), "not the string 'front'"),
        (dict(image_size=8), "image_size 8 is out of range; expected 16..1024"),
        (dict(image_size=(128, 2000)), "image_size height 2000 is out of range"),
        (dict(image_size="big"), "neither an int nor"),
        (dict(headless=False), "headless=False"),
        (dict(observation=["rgb", "heat"]), "observation 'heat' is not one of"),
    ]
    for kwargs, message in cases:
        with pytest.raises(ValueError, match=message):
            mjbench.Environment(**kwargs)
