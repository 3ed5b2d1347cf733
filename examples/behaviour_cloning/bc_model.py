"""The behaviour-cloning model and its input features, shared by train.py and policy.py.

A keyframe policy in PerAct's action space: from one observation (the point clouds of the
checkpoint's cameras with their colours, PerAct's proprioception and the instruction) to the next
keyframe action [x, y, z, qx, qy, qz, qw, gripper_open, ignore_collisions].

The position is read off the scene rather than regressed from nothing: a query made from the
instruction and proprioception attends over the points (one dot-product attention head), the
attention-weighted mean of the points is an anchor, and a bounded offset is added to it. Training
also supervises the attention itself with the points near the expert's position (train.py), as
PerAct classifies the voxel the gripper goes to. It is a toy: no voxels, no rotation
discretisation, no pre-trained language model, one attention head.
"""
import re

import numpy as np
import torch
from torch import nn

CHECKPOINT_FORMAT = "mjbench_behaviour_cloning_v1"
# PerAct's proprioception: gripper open, the two finger joints, and the time step.
PROPRIO_SIZE = 4
# The offset added to the attention anchor is at most this, in the [-1, 1] coordinates of the
# scene bounds (0.2 there is 0.1 m for bounds 1 m wide).
MAX_OFFSET = 0.2


def tokens(text):
    """Lower-case words of an instruction."""
    return re.findall(r"[a-z0-9]+", text.lower())


def word_ids(text, vocab):
    """The vocabulary ids of an instruction's words; words not in it are dropped (id 0 if none is)."""
    ids = [vocab[w] for w in tokens(text) if w in vocab]
    return ids or [0]


def timestep_feature(step, episode_length):
    """PerAct's time feature: 1 at the first keyframe, falling linearly to -1 at the last allowed."""
    return 1.0 - 2.0 * step / max(episode_length - 1, 1)


def scene_points(clouds, colours, bounds):
    """The points of one observation inside the scene bounds, as normalised xyz and rgb.

    clouds: list of [H, W, 3] float arrays (world frame, NaN where nothing was hit), one per camera;
    colours: the matching [H, W, 3] uint8 images; bounds: 6 numbers (x, y, z min, then max).
    Returns (xyz [M, 3] in metres, rgb [M, 3] in [0, 1]) as float32 arrays.
    """
    lo, hi = np.asarray(bounds[:3], np.float32), np.asarray(bounds[3:], np.float32)
    xyz = np.concatenate([np.asarray(c, np.float32).reshape(-1, 3) for c in clouds])
    rgb = np.concatenate([np.asarray(c).reshape(-1, 3) for c in colours])
    inside = np.all(np.isfinite(xyz), axis=1)
    inside[inside] = np.all((xyz[inside] >= lo) & (xyz[inside] <= hi), axis=1)
    return xyz[inside], rgb[inside].astype(np.float32) / 255.0


def sample_points(xyz, rgb, count, rng):
    """`count` points drawn from (xyz, rgb) with the generator `rng` (with replacement when fewer)."""
    if len(xyz) == 0:
        raise ValueError("no point of the observation lies inside the scene bounds")
    idx = rng.choice(len(xyz), size=count, replace=len(xyz) < count)
    return xyz[idx], rgb[idx]


class KeyframePolicyNet(nn.Module):
    def __init__(self, vocab_size, width=64, bounds=(-0.3, -0.5, 0.6, 0.7, 0.5, 1.6)):
        super().__init__()
        lo, hi = torch.tensor(bounds[:3], dtype=torch.float32), torch.tensor(bounds[3:], dtype=torch.float32)
        self.register_buffer("centre", (lo + hi) / 2)
        self.register_buffer("half_extent", (hi - lo) / 2)
        self.width = width
        self.point_encoder = nn.Sequential(nn.Linear(6, width), nn.ReLU(), nn.Linear(width, width), nn.ReLU(),
                                           nn.Linear(width, width))
        self.words = nn.EmbeddingBag(vocab_size, width, mode="mean")
        self.context = nn.Sequential(nn.Linear(width + PROPRIO_SIZE, width), nn.ReLU(), nn.Linear(width, width))
        self.query = nn.Linear(width, width)
        self.head = nn.Sequential(nn.Linear(3 * width, 2 * width), nn.ReLU(), nn.Linear(2 * width, 2 * width),
                                  nn.ReLU(), nn.Linear(2 * width, 3 + 4 + 2))

    def forward(self, xyz, rgb, word_ids, word_offsets, proprio):
        """xyz [B, N, 3] metres, rgb [B, N, 3], word_ids/word_offsets as nn.EmbeddingBag takes them,
        proprio [B, 4]. Returns (position [B, 3] metres, quaternion xyzw [B, 4] unit, flag logits
        [B, 2] (gripper open, ignore collisions), log of the attention over the points [B, N])."""
        local = (xyz - self.centre) / self.half_extent
        features = self.point_encoder(torch.cat([local, rgb], dim=-1))
        context = self.context(torch.cat([self.words(word_ids, word_offsets), proprio], dim=-1))
        scores = torch.einsum("bnc,bc->bn", features, self.query(context)) / self.width**0.5
        log_attention = torch.log_softmax(scores, dim=1)
        attention = log_attention.exp()
        anchor = torch.einsum("bn,bnc->bc", attention, local)
        attended = torch.einsum("bn,bnc->bc", attention, features)
        pooled = features.max(dim=1).values
        out = self.head(torch.cat([attended, pooled, context], dim=-1))
        position = (anchor + MAX_OFFSET * torch.tanh(out[:, :3])) * self.half_extent + self.centre
        quaternion = nn.functional.normalize(out[:, 3:7], dim=-1)
        return position, quaternion, out[:, 7:9], log_attention


def batch_words(id_lists):
    """nn.EmbeddingBag's flat ids and offsets for a list of id lists."""
    offsets = np.cumsum([0] + [len(ids) for ids in id_lists[:-1]])
    flat = [i for ids in id_lists for i in ids]
    return torch.tensor(flat, dtype=torch.long), torch.tensor(offsets, dtype=torch.long)


def to_action(position, quaternion, flag_logits):
    """One predicted action as PerAct's 9 values (float64, the quaternion renormalised, w >= 0)."""
    q = quaternion.double().numpy()
    q = q / np.linalg.norm(q)
    if q[3] < 0:
        q = -q
    flags = (flag_logits.numpy() > 0).astype(np.float64)
    return np.concatenate([position.double().numpy(), q, flags])
