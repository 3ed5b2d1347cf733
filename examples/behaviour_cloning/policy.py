"""The trained behaviour-cloning model (train.py) as a policy for `mjbench eval|sweep`:

    MJBENCH_BC_CHECKPOINT=model.pt build/cli/mjbench sweep --protocol P \
        --policy python:examples/behaviour_cloning/policy.py:BehaviourCloningPolicy --out OUT

The runner makes the class with no arguments (docs/python.md), so the checkpoint comes from the
environment: MJBENCH_BC_CHECKPOINT, where '{seed}' stands for the episode's seed index, as in
--checkpoint. The protocol must render rgb and point_cloud for the checkpoint's cameras.
"""
import os

import numpy as np
import torch

import bc_model

CHECKPOINT_VARIABLE = "MJBENCH_BC_CHECKPOINT"


def load(path):
    """The checkpoint at `path` as (model in eval mode, the checkpoint's dict)."""
    if not os.path.isfile(path):
        raise FileNotFoundError(f"{CHECKPOINT_VARIABLE}={path} is not a file; write it with train.py")
    checkpoint = torch.load(path, map_location="cpu")
    if not isinstance(checkpoint, dict) or checkpoint.get("format") != bc_model.CHECKPOINT_FORMAT:
        raise ValueError(f"{path} is not a checkpoint of train.py (expected format {bc_model.CHECKPOINT_FORMAT})")
    model = bc_model.KeyframePolicyNet(len(checkpoint["vocab"]) + 1, checkpoint["width"], checkpoint["bounds"])
    model.load_state_dict(checkpoint["state_dict"])
    model.eval()
    return model, checkpoint


class BehaviourCloningPolicy:
    def __init__(self):
        self.path_template = os.environ.get(CHECKPOINT_VARIABLE)
        if not self.path_template:
            raise RuntimeError(f"set {CHECKPOINT_VARIABLE} to the checkpoint train.py wrote ('{{seed}}' in it is "
                               "replaced by the seed index)")
        torch.set_num_threads(1)  # one worker process per core: the sweep's --workers is the parallelism
        self.loaded_path, self.model, self.checkpoint = None, None, None

    def reset(self, description):
        path = self.path_template.replace("{seed}", str(description["seed_index"]))
        if path != self.loaded_path:
            self.model, self.checkpoint = load(path)
            self.loaded_path = path
        missing = [c for c in self.checkpoint["cameras"] if c not in description["cameras"]]
        if missing:
            raise ValueError(f"the checkpoint reads cameras {missing}, which the protocol does not render "
                             f"(it renders {description['cameras']})")
        self.words = bc_model.word_ids(description["instruction"], self.checkpoint["vocab"])
        # The points drawn from each observation: seeded by the episode, so a rerun acts the same.
        self.rng = np.random.default_rng(description["episode_seed"])
        self.step = 0

    def act(self, obs):
        clouds, colours = [], []
        for camera in self.checkpoint["cameras"]:
            cloud, rgb = getattr(obs, f"{camera}_point_cloud"), getattr(obs, f"{camera}_rgb")
            if cloud is None or rgb is None:
                raise ValueError(f"camera '{camera}' has no point_cloud or rgb: the protocol's 'observation' must "
                                 "include both")
            clouds.append(cloud)
            colours.append(rgb)
        xyz, rgb = bc_model.scene_points(clouds, colours, self.checkpoint["bounds"])
        xyz, rgb = bc_model.sample_points(xyz, rgb, self.checkpoint["points"], self.rng)
        proprio = [obs.gripper_open, *obs.gripper_joint_positions,
                   bc_model.timestep_feature(self.step, self.checkpoint["episode_length"])]
        ids, offsets = bc_model.batch_words([self.words])
        with torch.no_grad():
            position, quaternion, flags, _ = self.model(torch.from_numpy(xyz)[None], torch.from_numpy(rgb)[None], ids,
                                                        offsets, torch.tensor([proprio], dtype=torch.float32))
        self.step += 1
        return bc_model.to_action(position[0], quaternion[0], flags[0])
