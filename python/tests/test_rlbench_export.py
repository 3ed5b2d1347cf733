# `mjbench export --format rlbench`: demos recorded by `mjbench demos` (HDF5), exported to RLBench's
# on-disk layout and read back the way RLBench's loader reads it (rlbench/utils.py get_stored_demos,
# with PerAct's fork's near/far step), then compared with the HDF5 files (h5py).
import os
import pickle
import subprocess
import sys
import types
from pathlib import Path

import h5py
import numpy as np
import pytest
from PIL import Image

import mjbench

CAMERAS = ["front", "wrist"]
DEPTH_SCALE = 2**24 - 1  # RLBench's rlbench/backend/const.py


def cli():
    return os.environ.get("MJBENCH_CLI") or str(Path(mjbench.__file__).resolve().parent.parent / "cli" / "mjbench")


def run(*args):
    return subprocess.run([cli(), *args], capture_output=True, text=True)


class Observation:
    """Stand-in for rlbench.backend.observation.Observation: pickle sets its __dict__."""


class Demo:
    """Stand-in for rlbench.demo.Demo (its list behaviour)."""

    def __len__(self):
        return len(self._observations)

    def __getitem__(self, i):
        return self._observations[i]


@pytest.fixture
def rlbench_classes(monkeypatch):
    """RLBench is not installable here: its two pickled classes as modules in sys.modules."""
    for name in ["rlbench", "rlbench.backend"]:
        monkeypatch.setitem(sys.modules, name, types.ModuleType(name))
    demo_module, observation_module = types.ModuleType("rlbench.demo"), types.ModuleType("rlbench.backend.observation")
    demo_module.Demo, observation_module.Observation = Demo, Observation
    monkeypatch.setitem(sys.modules, "rlbench.demo", demo_module)
    monkeypatch.setitem(sys.modules, "rlbench.backend.observation", observation_module)


@pytest.fixture(scope="module")
def demos(tmp_path_factory):
    """Two reach_target demos, 32x32, front and wrist cameras (about 2 s)."""
    out = tmp_path_factory.mktemp("demos")
    result = run("demos", "--task", "reach_target", "--episodes", "2", "--cameras", ",".join(CAMERAS), "--size", "32",
                 "--out", str(out))
    assert result.returncode == 0, result.stderr
    files = sorted((out / "reach_target" / "train").glob("episode*.h5"))
    assert [f.name for f in files] == ["episode0.h5", "episode1.h5"]
    return out, files


def image_to_float_array(image, scale_factor):
    """RLBench's rlbench/backend/utils.py image_to_float_array, for 3-channel images."""
    image_array = np.array(image)
    return np.sum(image_array * [65536, 256, 1], axis=2) / scale_factor


def rgb_handles_to_mask(rgb_coded_handles):
    """RLBench's decoding of stored masks (since stepjam/RLBench#205: a uint8 PNG is not rescaled)."""
    handles = rgb_coded_handles.astype(int)
    return handles[:, :, 0] + handles[:, :, 1] * 256 + handles[:, :, 2] * 256 * 256


def load_episode(path, cameras):
    """get_stored_demos for one episode folder: the pickle, then every camera's PNGs."""
    with open(path / "low_dim_obs.pkl", "rb") as f:
        obs = pickle.load(f)
    for camera in cameras:
        for kind in ["rgb", "depth", "mask"]:
            if len(os.listdir(path / f"{camera}_{kind}")) != len(obs):
                raise RuntimeError("Broken dataset assumption")
    for i in range(len(obs)):
        o, si = obs[i], f"{i}.png"
        for camera in cameras:
            setattr(o, f"{camera}_rgb", np.array(Image.open(path / f"{camera}_rgb" / si)))
            depth = image_to_float_array(Image.open(path / f"{camera}_depth" / si), DEPTH_SCALE)
            near, far = o.misc[f"{camera}_camera_near"], o.misc[f"{camera}_camera_far"]
            setattr(o, f"{camera}_depth", near + depth * (far - near))  # depth_in_meters=True
            setattr(o, f"{camera}_mask", rgb_handles_to_mask(np.array(Image.open(path / f"{camera}_mask" / si))))
    return obs


def points_from_depth(depth, extrinsics, intrinsics):
    """World points from metric depth and RLBench's camera matrices (PyRep's
    pointcloud_from_depth_and_camera_params), at pixel centres (u + 0.5, v + 0.5) as mjbench's
    conventions put them (PyRep takes pixel u at u)."""
    h, w = depth.shape
    u, v = np.meshgrid(np.arange(w) + 0.5, np.arange(h) + 0.5)
    pixels = np.stack([u, v, np.ones_like(u)], -1) * depth[..., None]
    camera = pixels @ np.linalg.inv(intrinsics).T
    return camera @ extrinsics[:3, :3].T + extrinsics[:3, 3]


def check_episode(episode_dir, h5_path):
    demo = load_episode(episode_dir, CAMERAS)
    with h5py.File(h5_path, "r") as h5:
        kf = h5["keyframes"]
        assert len(demo) == h5["actions"].shape[0] + 1 == kf["time"].shape[0]
        assert demo.random_seed == int(h5.attrs["seed"]) and demo.variation_number == int(h5.attrs["variation"])
        low = kf["low_dim"]
        for i in range(len(demo)):
            o = demo[i]
            assert type(o) is Observation
            np.testing.assert_array_equal(o.gripper_pose, low["gripper_pose"][i])
            np.testing.assert_array_equal(o.joint_positions, low["joint_positions"][i])
            np.testing.assert_array_equal(o.joint_velocities, low["joint_velocities"][i])
            np.testing.assert_array_equal(o.gripper_joint_positions, low["finger_positions"][i])
            assert isinstance(o.gripper_open, float) and o.gripper_open == low["gripper_open"][i]
            assert o.gripper_pose.dtype == np.float64 and o.gripper_matrix.shape == (4, 4)
            np.testing.assert_allclose(o.gripper_matrix[:3, 3], o.gripper_pose[:3])
            assert o.joint_forces is None and o.task_low_dim_state is None and o.overhead_rgb is None
            assert o.misc["variation_index"] == demo.variation_number
            for camera in CAMERAS:
                c = kf[camera]
                np.testing.assert_array_equal(getattr(o, f"{camera}_rgb"), c["rgb"][i])
                depth = getattr(o, f"{camera}_depth")
                # 24 bits between near and far: 0.27 um steps at the front camera's 4.49 m.
                np.testing.assert_allclose(depth, np.minimum(c["depth"][i], c.attrs["far"]), rtol=0, atol=2e-6)
                np.testing.assert_array_equal(getattr(o, f"{camera}_mask"), c["mask"][i])
                assert o.misc[f"{camera}_camera_near"] == c.attrs["near"]
                extrinsics, intrinsics = o.misc[f"{camera}_camera_extrinsics"], o.misc[f"{camera}_camera_intrinsics"]
                # CoppeliaSim's convention: negative focal lengths, x and y axes reversed.
                assert intrinsics[0, 0] < 0 and intrinsics[1, 1] < 0
                np.testing.assert_allclose(extrinsics, c["extrinsics"][i] @ np.diag([-1, -1, 1, 1]))
                points = points_from_depth(depth, extrinsics, intrinsics)
                hit = np.isfinite(c["points"][i]).all(-1)
                assert hit.mean() > 0.5
                np.testing.assert_allclose(points[hit], c["points"][i][hit], rtol=0, atol=1e-4)
        actions = h5["actions"][()]
        assert [demo[i].ignore_collisions for i in range(len(demo) - 1)] == [float(a[8]) for a in actions]
        instructions = [s.decode() if isinstance(s, bytes) else s for s in h5.attrs["instructions"]]
    with open(episode_dir / "variation_descriptions.pkl", "rb") as f:
        assert pickle.load(f) == instructions
    with open(episode_dir / "variation_number.pkl", "rb") as f:
        assert pickle.load(f) == demo.variation_number
    return instructions


def test_export_reads_back_as_rlbench_demos(tmp_path, demos, rlbench_classes):
    demo_dir, files = demos
    result = run("export", "--format", "rlbench", "--demos", str(demo_dir), "--out", str(tmp_path / "data"))
    assert result.returncode == 0, result.stderr
    assert "exported 2 demos" in result.stdout
    task_root = tmp_path / "data" / "reach_target"
    seen = {}
    for h5_path in files:
        with h5py.File(h5_path, "r") as h5:
            variation = int(h5.attrs["variation"])
        episode = seen.setdefault(variation, -1) + 1
        seen[variation] = episode
        variation_dir = task_root / f"variation{variation}"
        instructions = check_episode(variation_dir / "episodes" / f"episode{episode}", h5_path)
        with open(variation_dir / "variation_descriptions.pkl", "rb") as f:
            assert pickle.load(f) == instructions
    assert not (tmp_path / "data" / ".mjbench_export").exists()
    with open(task_root / f"variation{variation}" / "episodes" / "episode0" / "low_dim_obs.pkl", "rb") as f:
        assert f.read(2) == b"\x80\x03"  # pickle protocol 3


def test_export_all_variations_numbers_episodes_in_order(tmp_path, demos, rlbench_classes):
    demo_dir, files = demos
    result = run("export", "--format", "rlbench", "--all-variations", "--demos", *map(str, reversed(files)), "--out",
                 str(tmp_path))
    assert result.returncode == 0, result.stderr
    episodes = tmp_path / "reach_target" / "all_variations" / "episodes"
    assert sorted(os.listdir(episodes)) == ["episode0", "episode1"]
    for k, h5_path in enumerate(files):  # episodeK.h5 -> episodeK, whatever order they were given in
        check_episode(episodes / f"episode{k}", h5_path)

