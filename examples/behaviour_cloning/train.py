"""Trains the behaviour-cloning keyframe policy (bc_model.py) on demos written by `mjbench demos`.

    /usr/bin/python3 examples/behaviour_cloning/train.py --demos DEMOS_DIR [DIR ...] --out model.pt

Every expert keyframe of every demo is one sample: the observation at keyframe k (the cameras'
point clouds and colours, gripper open, finger joints, PerAct's time step, one of the episode's
instructions) and the expert's action k. The HDF5 layout is the one tasks/demo.h documents:
/actions [K, 9], /keyframes/low_dim/{gripper_open [K+1], finger_positions [K+1, 2]},
/keyframes/<camera>/{points [K+1, H, W, 3] float32, rgb [K+1, H, W, 3] uint8}, the file's
`instructions` attribute.
"""
import argparse
import glob
import json
import os
import sys
import time

import h5py
import numpy as np
import torch

import bc_model

DEFAULT_BOUNDS = [-0.3, -0.5, 0.6, 0.7, 0.5, 1.6]  # PerAct's scene bounds, as the protocols have them
ATTENTION_SIGMA = 0.03  # metres


def as_text(value):
    return value.decode() if isinstance(value, bytes) else str(value)


def read_demo(path, cameras, bounds):
    """The samples of one demo file: a list of dicts (xyz, rgb, gripper, step, instructions, action)."""
    with h5py.File(path, "r") as f:
        if "actions" not in f or f["actions"].ndim != 2 or f["actions"].shape[1] != 9:
            raise ValueError(f"{path}: no /actions [K, 9]; is it a file of `mjbench demos`?")
        actions = f["actions"][:]
        k = actions.shape[0]
        recorded = [as_text(c) for c in f["keyframes"].attrs.get("cameras", [])]
        for camera in cameras:
            group = f"keyframes/{camera}"
            if camera not in recorded or "points" not in f[group] or "rgb" not in f[group]:
                raise ValueError(f"{path}: camera '{camera}' has no points and rgb (recorded: {recorded}); "
                                 f"record the demos with --cameras {','.join(cameras)}")
        clouds = [f[f"keyframes/{c}/points"][:] for c in cameras]
        colours = [f[f"keyframes/{c}/rgb"][:] for c in cameras]
        gripper_open = f["keyframes/low_dim/gripper_open"][:]
        fingers = f["keyframes/low_dim/finger_positions"][:]
        instructions = [as_text(s) for s in f.attrs["instructions"]]
        task = as_text(f.attrs["task"])
    if clouds[0].shape[0] != k + 1:
        raise ValueError(f"{path}: {clouds[0].shape[0]} keyframe observations for {k} actions; expected {k + 1}")
    samples = []
    for step in range(k):
        xyz, rgb = bc_model.scene_points([c[step] for c in clouds], [c[step] for c in colours], bounds)
        samples.append({"xyz": xyz, "rgb": rgb, "gripper": [gripper_open[step], *fingers[step]], "step": step,
                        "instructions": instructions, "action": actions[step], "task": task})
    return samples


def demo_files(paths):
    files = []
    for p in paths:
        files += sorted(glob.glob(os.path.join(p, "**", "*.h5"), recursive=True)) if os.path.isdir(p) else [p]
    if not files:
        raise SystemExit(f"train.py: no .h5 demo files under {' '.join(paths)}; write them with `mjbench demos`")
    return files


def make_batch(samples, vocab, args, episode_length, rng, augment):
    xyz, rgb, words, proprio, targets = [], [], [], [], []
    for s in samples:
        p, c = bc_model.sample_points(s["xyz"], s["rgb"], args.points, rng)
        target = s["action"][:3].copy()
        if augment:  # PerAct's translation augmentation: the scene and the target moved together
            shift = rng.uniform(-args.translate, args.translate, size=3).astype(np.float32)
            p, target = p + shift, target + shift
        xyz.append(p)
        rgb.append(c)
        words.append(bc_model.word_ids(s["instructions"][rng.integers(len(s["instructions"]))], vocab))
        proprio.append([*s["gripper"], bc_model.timestep_feature(s["step"], episode_length)])
        targets.append(np.concatenate([target, s["action"][3:]]))
    ids, offsets = bc_model.batch_words(words)
    return (torch.from_numpy(np.stack(xyz)), torch.from_numpy(np.stack(rgb)), ids, offsets,
            torch.tensor(np.array(proprio), dtype=torch.float32), torch.tensor(np.array(targets), dtype=torch.float32))


def losses(model, batch):
    xyz, rgb, ids, offsets, proprio, target = batch
    position, quaternion, flags, log_attention = model(xyz, rgb, ids, offsets, proprio)
    position_error = (position - target[:, :3]).norm(dim=-1)  # metres
    # The attention is trained to point at the points nearest the expert's position (a Gaussian of
    # ATTENTION_SIGMA over their distances), as PerAct's translation is a classification over voxels:
    # trained through the anchor alone it stayed spread over the table (11 cm off after 1,500 steps).
    distance2 = ((xyz - target[:, None, :3]) ** 2).sum(-1)
    wanted = torch.softmax(-distance2 / (2 * ATTENTION_SIGMA**2), dim=1)
    attention_loss = -(wanted * log_attention).sum(-1)
    # 1 - |<q, q*>|: zero for the same rotation whatever the quaternion's sign.
    rotation = 1 - (quaternion * target[:, 3:7]).sum(-1).abs()
    flag = torch.nn.functional.binary_cross_entropy_with_logits(flags, (target[:, 7:9] > 0.5).float(),
                                                                reduction="none").sum(-1)
    return position_error, attention_loss, rotation, flag


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--demos", nargs="+", required=True, help="demo .h5 files or folders (searched recursively)")
    parser.add_argument("--out", required=True, help="checkpoint to write (.pt)")
    parser.add_argument("--cameras", default="front", help="comma-separated cameras whose points are the input")
    parser.add_argument("--steps", type=int, default=3000)
    parser.add_argument("--batch", type=int, default=16)
    parser.add_argument("--points", type=int, default=1024, help="points drawn from each observation")
    parser.add_argument("--width", type=int, default=64, help="feature width of the network")
    parser.add_argument("--lr", type=float, default=1e-3)
    parser.add_argument("--translate", type=float, default=0.05, help="translation augmentation, metres per axis")
    parser.add_argument("--episode-length", type=int, default=25, help="keyframe actions per episode (time feature)")
    parser.add_argument("--bounds", type=float, nargs=6, default=DEFAULT_BOUNDS, help="scene bounds: x y z min, max")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--threads", type=int, default=1, help="torch CPU threads")
    parser.add_argument("--log-every", type=int, default=100)
    args = parser.parse_args()
    if args.steps < 1 or args.batch < 1 or args.points < 1:
        raise SystemExit(f"train.py: --steps, --batch and --points must be positive (got {args.steps}, "
                         f"{args.batch}, {args.points})")
    cameras = [c for c in args.cameras.split(",") if c]

    torch.manual_seed(args.seed)
    torch.set_num_threads(args.threads)
    rng = np.random.default_rng(args.seed)
    start = time.time()
    files = demo_files(args.demos)
    samples = [s for f in files for s in read_demo(f, cameras, args.bounds)]
    words = sorted({w for s in samples for text in s["instructions"] for w in bc_model.tokens(text)})
    vocab = {w: i + 1 for i, w in enumerate(words)}  # 0: no known word
    tasks = sorted({s["task"] for s in samples})
    print(f"train.py: {len(samples)} keyframes from {len(files)} demos of {', '.join(tasks)}, "
          f"{len(vocab)} words, read in {time.time() - start:.1f} s", flush=True)

    model = bc_model.KeyframePolicyNet(len(vocab) + 1, args.width, args.bounds)
    optimiser = torch.optim.AdamW(model.parameters(), lr=args.lr, weight_decay=1e-4)
    schedule = torch.optim.lr_scheduler.CosineAnnealingLR(optimiser, args.steps)
    start = time.time()
    for step in range(1, args.steps + 1):
        chosen = [samples[i] for i in rng.integers(len(samples), size=args.batch)]
        position_error, attention_loss, rotation, flag = losses(
            model, make_batch(chosen, vocab, args, args.episode_length, rng, True))
        loss = (position_error + 0.1 * attention_loss + rotation + 0.1 * flag).mean()
        optimiser.zero_grad()
        loss.backward()
        optimiser.step()
        schedule.step()
        if step % args.log_every == 0 or step == args.steps:
            print(f"step {step}: loss {loss.item():.4f}, position error {position_error.mean().item() * 100:.1f} cm, "
                  f"{(time.time() - start) / step * 1000:.0f} ms/step", flush=True)

    # The fit on the training keyframes, without augmentation (not a measure of generalisation).
    model.eval()
    with torch.no_grad():
        position_error, _, rotation, flag = losses(model, make_batch(samples, vocab, args, args.episode_length, rng,
                                                                     False))
    fit = {"position_error_cm_mean": round(position_error.mean().item() * 100, 2),
           "rotation_error_deg_mean": round(float(np.degrees(2 * np.arccos(np.clip(
               1 - rotation.numpy(), -1, 1))).mean()), 2)}
    print(f"train.py: on the training keyframes {json.dumps(fit)}; {time.time() - start:.0f} s of training")
    os.makedirs(os.path.dirname(os.path.abspath(args.out)), exist_ok=True)
    torch.save({"format": bc_model.CHECKPOINT_FORMAT, "state_dict": model.state_dict(), "vocab": vocab,
                "cameras": cameras, "bounds": list(args.bounds), "points": args.points, "width": args.width,
                "episode_length": args.episode_length, "tasks": tasks,
                "training": {"demos": len(files), "keyframes": len(samples), "steps": args.steps, "batch": args.batch,
                             "seed": args.seed, "fit": fit}}, args.out)
    print(f"train.py: wrote {args.out}")


if __name__ == "__main__":
    sys.exit(main())
