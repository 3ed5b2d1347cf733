#!/usr/bin/env python3
"""Convert NVIDIA's RADIO checkpoint into the safetensors file mjbench's C++ RadioVit loads.

    policy/flow2act/radio.h   the model and its key names      docs/radio.md   the how-to

NOT RUN IN mjbench's OWN ENVIRONMENT. That machine has no network and no RADIO weights, and no
torch.hub, timm or safetensors package: this script was never run there against the official
checkpoint. It needs, on the user's machine:

    pip install torch timm einops safetensors

and either network access (torch.hub fetches the NVlabs/RADIO code from GitHub and the weights
from Hugging Face) or a local clone of NVlabs/RADIO plus the downloaded .pth.tar checkpoint.
RADIOv2.5 weights are under NVIDIA's non-commercial licence (C-RADIO weights allow commercial
use): converting them does not change that; see docs/radio.md.

What it does:
  1. builds the model exactly as RADIO's torch.hub entry point does (so spectral reparametrisation,
     key clean-up and the input conditioner are RADIO's own), in fp32, eval mode;
  2. checks that it is the architecture our C++ model implements (a timm ViT with RADIO's CPE patch
     generator, pre-norm blocks, exact GELU, no q/k norm) and that every tensor of it is accounted
     for; LayerScale gammas, if any, are folded into attn.proj / mlp.fc2;
  3. finds RADIO's CPE resize convention (align_corners) by comparing the patch generator's own
     position embedding at a non-native grid with both candidates;
  4. writes the tensors under OUR key names, with the options as "radio.*" metadata
     (RadioOptions; ReadRadioOptions() in C++ reads them back);
  5. re-implements our C++ forward in plain torch on the written tensors and checks it against
     RADIO's own outputs (so a wrong mapping fails here, not silently in the policy);
  6. with --reference (default on), writes OUT.reference.safetensors: random inputs and RADIO's
     summary / patch features for them, which tests/flow2act_radio_test.cc compares with the C++
     model when MJBENCH_RADIO_WEIGHTS=OUT is set.

Examples:
    python scripts/convert_radio.py --version radio_v2.5-b --out radio_v2.5-b.safetensors
    python scripts/convert_radio.py --repo ~/src/RADIO --version ~/ckpt/radio-v2.5-b_half.pth.tar \\
        --out radio_v2.5-b.safetensors
"""

import argparse
import itertools
import math
import os
import sys

FORMAT = "mjbench.radio/1"


def fail(message):
    sys.exit("convert_radio.py: " + message)


def load_hub_model(repo, version):
    import torch

    kwargs = dict(version=version, progress=True, adaptor_names=None)
    if os.path.isdir(os.path.expanduser(repo)):
        model = torch.hub.load(os.path.expanduser(repo), "radio_model", source="local", **kwargs)
    else:
        model = torch.hub.load(repo, "radio_model", skip_validation=True, **kwargs)
    return model.float().eval()


def is_identity(module):
    import torch.nn as nn

    return module is None or isinstance(module, nn.Identity)


def layer_norm_eps(module, name, eps_seen):
    import torch.nn as nn

    if not isinstance(module, nn.LayerNorm):
        fail(f"{name} is {type(module).__name__}, expected LayerNorm")
    if module.weight is None or module.bias is None:
        fail(f"{name} has no affine weight/bias")
    eps_seen.add(float(module.eps))


def collect(model):
    """-> (tensors under our key names, metadata, list of ignored RADIO tensors)"""
    import torch
    import torch.nn as nn

    vit = getattr(model, "model", None)
    pg = getattr(vit, "patch_generator", None)
    if pg is None:
        fail("the hub model has no model.patch_generator: not a CPE ViT (E-RADIO is not supported)")
    if getattr(model, "adaptors", None):
        fail("adaptors are loaded; convert the backbone only (adaptor_names=None)")

    p = int(pg.patch_size)
    dim = int(pg.embed_dim)
    if pg.embedder.weight.shape != (dim, 3 * p * p):
        fail(f"patch embedder weight {tuple(pg.embedder.weight.shape)}, expected ({dim}, {3 * p * p})")
    if getattr(pg.embedder, "bias", None) is not None:
        fail("the patch embedder has a bias; our model has none")
    if not is_identity(getattr(pg, "patch_normalizer", None)):
        fail("the patch generator normalizes patches; our model does not")
    if not getattr(pg, "abs_pos", True):
        fail("the patch generator has no absolute position embedding")
    if not getattr(pg, "cpe_mode", True):
        fail("the patch generator is not in CPE mode")
    if int(pg.num_rows) != int(pg.num_cols):
        fail(f"non-square CPE grid {pg.num_rows}x{pg.num_cols}")
    max_grid = int(pg.num_rows)
    num_cls = int(pg.num_cls_tokens)
    num_reg = int(pg.num_registers)
    token = pg.cls_token.token
    if token is None or tuple(token.shape) != (num_cls + num_reg, dim):
        fail(f"cls token shape {None if token is None else tuple(token.shape)}, "
             f"expected ({num_cls + num_reg}, {dim})")

    cond = model.input_conditioner
    if not hasattr(cond, "norm_mean"):
        fail("the input conditioner was made external; load a fresh model")
    summary_idxs = getattr(model, "summary_idxs", None)
    if summary_idxs is None:
        summary_idxs = torch.arange(num_cls)

    out = {}
    handled = []  # RADIO name prefixes (under model.model) whose tensors we export
    eps_seen = set()

    def put(key, tensor):
        out[key] = tensor.detach().to(torch.float32).contiguous().clone()

    out["input_conditioner.norm_mean"] = cond.norm_mean.detach().float().reshape(3, 1, 1).clone()
    out["input_conditioner.norm_std"] = cond.norm_std.detach().float().reshape(3, 1, 1).clone()
    put("patch_generator.embedder.weight", pg.embedder.weight)
    put("patch_generator.pos_embed", pg.pos_embed.reshape(1, max_grid * max_grid, dim))
    put("patch_generator.cls_token.token", token)
    handled += ["patch_generator.embedder", "patch_generator.pos_embed", "patch_generator.cls_token"]

    heads = None
    mlp_hidden = None
    blocks = list(vit.blocks)
    for i, blk in enumerate(blocks):
        b = f"blocks.{i}"
        layer_norm_eps(blk.norm1, b + ".norm1", eps_seen)
        layer_norm_eps(blk.norm2, b + ".norm2", eps_seen)
        attn, mlp = blk.attn, blk.mlp
        for extra in ("q_norm", "k_norm", "norm"):
            if not is_identity(getattr(attn, extra, None)):
                fail(f"{b}.attn.{extra} is {type(getattr(attn, extra)).__name__}; our model has none")
        if not is_identity(getattr(mlp, "norm", None)):
            fail(f"{b}.mlp.norm is {type(mlp.norm).__name__}; our model has none")
        act = getattr(mlp, "act", None)
        if not isinstance(act, nn.GELU) or getattr(act, "approximate", "none") != "none":
            fail(f"{b}.mlp.act is {act!r}, expected exact nn.GELU")
        h = int(attn.num_heads)
        if heads is None:
            heads = h
        if h != heads or dim % h != 0:
            fail(f"{b}.attn has {h} heads (block 0: {heads}, dim {dim})")
        if abs(float(attn.scale) - (dim // h) ** -0.5) > 1e-9:
            fail(f"{b}.attn.scale {attn.scale} != head_dim^-0.5")
        if mlp_hidden is None:
            mlp_hidden = mlp.fc1.out_features
        if mlp.fc1.out_features != mlp_hidden or mlp_hidden % dim != 0:
            fail(f"{b}.mlp.fc1 has {mlp.fc1.out_features} outputs (dim {dim})")

        def gamma(name):
            ls = getattr(blk, name, None)
            if is_identity(ls):
                return None
            g = getattr(ls, "gamma", None)
            if g is None:
                fail(f"{b}.{name} is {type(ls).__name__} without gamma")
            return g.detach().float()

        g1, g2 = gamma("ls1"), gamma("ls2")
        put(b + ".norm1.weight", blk.norm1.weight)
        put(b + ".norm1.bias", blk.norm1.bias)
        put(b + ".norm2.weight", blk.norm2.weight)
        put(b + ".norm2.bias", blk.norm2.bias)
        put(b + ".attn.qkv.weight", attn.qkv.weight)
        qkv_bias = attn.qkv.bias if attn.qkv.bias is not None else torch.zeros(3 * dim)
        put(b + ".attn.qkv.bias", qkv_bias)
        # LayerScale: x + g * (W y + c) = x + (g W) y + g c
        w, c = attn.proj.weight.detach().float(), attn.proj.bias.detach().float()
        if g1 is not None:
            w, c = g1[:, None] * w, g1 * c
        put(b + ".attn.proj.weight", w)
        put(b + ".attn.proj.bias", c)
        put(b + ".mlp.fc1.weight", mlp.fc1.weight)
        put(b + ".mlp.fc1.bias", mlp.fc1.bias)
        w, c = mlp.fc2.weight.detach().float(), mlp.fc2.bias.detach().float()
        if g2 is not None:
            w, c = g2[:, None] * w, g2 * c
        put(b + ".mlp.fc2.weight", w)
        put(b + ".mlp.fc2.bias", c)
        handled += [b + s for s in (".norm1", ".norm2", ".attn.qkv", ".attn.proj", ".mlp.fc1",
                                    ".mlp.fc2", ".ls1", ".ls2")]

    final_norm = not is_identity(getattr(vit, "norm", None))
    if final_norm:
        layer_norm_eps(vit.norm, "norm", eps_seen)
        put("norm.weight", vit.norm.weight)
        put("norm.bias", vit.norm.bias)
        handled.append("norm")
    if len(eps_seen) != 1:
        fail(f"LayerNorm eps differ across layers: {sorted(eps_seen)}")

    # RADIO's output feature normalizer (PHI-S), when the checkpoint has a non-identity one.
    feature_normalizer = False
    fn = getattr(model, "feature_normalizer", None)
    if fn is not None and hasattr(fn, "mean") and hasattr(fn, "tx"):
        mean, tx = fn.mean.detach().float(), fn.tx.detach().float()
        if not (torch.all(mean == 0) and torch.equal(tx, torch.eye(dim))):
            feature_normalizer = True
            put("feature_normalizer.mean", mean.reshape(dim))
            put("feature_normalizer.tx", tx.reshape(dim, dim))

    out["summary_idxs"] = summary_idxs.detach().to(torch.int64).reshape(-1).clone()

    # Every tensor of the ViT must be one we exported, or one forward_features never reads.
    unused_by_radio = ("head", "fc_norm", "attn_pool", "patch_generator.video_embedder")
    ignored = []
    for name, _ in itertools.chain(vit.named_parameters(), vit.named_buffers()):
        if any(name == h or name.startswith(h + ".") for h in handled):
            continue
        if any(name == u or name.startswith(u + ".") for u in unused_by_radio):
            ignored.append(name)
            continue
        fail(f"RADIO tensor model.{name} has no place in our model (unknown architecture variant)")

    meta = {
        "format": FORMAT,
        "radio.patch_size": str(p),
        "radio.dim": str(dim),
        "radio.depth": str(len(blocks)),
        "radio.heads": str(heads),
        "radio.mlp_ratio": str(mlp_hidden // dim),
        "radio.num_cls_tokens": str(num_cls),
        "radio.num_registers": str(num_reg),
        "radio.max_grid": str(max_grid),
        "radio.summary_idxs": ",".join(str(int(i)) for i in out["summary_idxs"]),
        "radio.final_norm": "true" if final_norm else "false",
        "radio.layer_norm_eps": repr(eps_seen.pop()),
        "radio.feature_normalizer": "true" if feature_normalizer else "false",
    }
    return out, meta, ignored


def our_pos_embed(pos_embed, max_grid, rows, cols, align_corners):
    """The C++ PatchGenerator::PositionEmbedding: [1, rows*cols, dim]."""
    import torch.nn.functional as F

    if rows == max_grid and cols == max_grid:
        return pos_embed
    g = pos_embed.reshape(1, max_grid, max_grid, -1).permute(0, 3, 1, 2)
    side = max(rows, cols)
    if side != max_grid:
        g = F.interpolate(g, size=(side, side), mode="bilinear", align_corners=align_corners)
    return g[:, :, :rows, :cols].flatten(2).permute(0, 2, 1)


def detect_align_corners(model, tensors, meta):
    """RADIO's eval-time CPE resize convention, read off its own patch generator."""
    import torch

    pg = model.model.patch_generator
    p, m = int(meta["radio.patch_size"]), int(meta["radio.max_grid"])
    rows, cols = 5, 7
    with torch.no_grad():
        try:
            theirs = pg.get_pos_enc(1, input_size=(rows * p, cols * p))
        except TypeError:
            theirs = pg.get_pos_enc(1, None, (rows * p, cols * p))
    theirs = theirs.float().reshape(1, rows * cols, -1)
    pe = tensors["patch_generator.pos_embed"]
    errors = {}
    for align in (False, True):
        ours = our_pos_embed(pe, m, rows, cols, align)
        errors[align] = float((ours - theirs).abs().max())
    scale = float(pe.abs().max())
    best = min(errors, key=errors.get)
    if errors[best] > 1e-5 * max(scale, 1.0):
        fail(f"RADIO's CPE position embedding matches neither bilinear convention "
             f"(max error {errors}); this RADIO version is not supported")
    return best


def emulate(tensors, meta, x):
    """Our C++ RadioVit forward in plain torch: x [B,3,H,W] in [0,1] -> (summary, features NCHW)."""
    import torch
    import torch.nn.functional as F

    p, dim = int(meta["radio.patch_size"]), int(meta["radio.dim"])
    heads, depth = int(meta["radio.heads"]), int(meta["radio.depth"])
    m = int(meta["radio.max_grid"])
    skip = int(meta["radio.num_cls_tokens"]) + int(meta["radio.num_registers"])
    eps = float(meta["radio.layer_norm_eps"])
    align = meta["radio.cpe_align_corners"] == "true"
    t = {k: v.float() if v.is_floating_point() else v for k, v in tensors.items()}
    b, _, hgt, wid = x.shape
    rows, cols = hgt // p, wid // p
    x = (x - t["input_conditioner.norm_mean"]) / t["input_conditioner.norm_std"]
    patches = x.reshape(b, 3, rows, p, cols, p).permute(0, 2, 4, 1, 3, 5).reshape(b, rows * cols, 3 * p * p)
    y = patches @ t["patch_generator.embedder.weight"].T
    y = y + our_pos_embed(t["patch_generator.pos_embed"], m, rows, cols, align)
    y = torch.cat([t["patch_generator.cls_token.token"].unsqueeze(0).expand(b, -1, -1), y], dim=1)
    for i in range(depth):
        k = f"blocks.{i}."
        h = F.layer_norm(y, (dim,), t[k + "norm1.weight"], t[k + "norm1.bias"], eps)
        qkv = F.linear(h, t[k + "attn.qkv.weight"], t[k + "attn.qkv.bias"])
        n = qkv.shape[1]
        q, kk, v = qkv.reshape(b, n, 3, heads, dim // heads).permute(2, 0, 3, 1, 4)
        a = torch.softmax((q * (dim // heads) ** -0.5) @ kk.transpose(-2, -1), dim=-1)
        o = (a @ v).transpose(1, 2).reshape(b, n, dim)
        y = y + F.linear(o, t[k + "attn.proj.weight"], t[k + "attn.proj.bias"])
        h = F.layer_norm(y, (dim,), t[k + "norm2.weight"], t[k + "norm2.bias"], eps)
        h = F.linear(F.gelu(F.linear(h, t[k + "mlp.fc1.weight"], t[k + "mlp.fc1.bias"])),
                     t[k + "mlp.fc2.weight"], t[k + "mlp.fc2.bias"])
        y = y + h
    if meta["radio.final_norm"] == "true":
        y = F.layer_norm(y, (dim,), t["norm.weight"], t["norm.bias"], eps)
    summary = y[:, t["summary_idxs"]].reshape(b, -1)
    feats = y[:, skip:]
    if meta["radio.feature_normalizer"] == "true":
        feats = (feats - t["feature_normalizer.mean"]) @ t["feature_normalizer.tx"].T
    feats = feats.reshape(b, rows, cols, dim).permute(0, 3, 1, 2)
    return summary, feats


def radio_outputs(model, x, patch_size):
    """RADIO's own (summary, features NCHW) for x."""
    import torch

    with torch.no_grad():
        out = model(x)
    if isinstance(out, dict):
        out = out["backbone"]
    summary, feats = (out.summary, out.features) if hasattr(out, "summary") else (out[0], out[1])
    b, _, hgt, wid = x.shape
    if feats.ndim == 3:  # NLC
        feats = feats.reshape(b, hgt // patch_size, wid // patch_size, -1).permute(0, 3, 1, 2)
    return summary.float(), feats.float()


def parse_size(text):
    try:
        h, w = (int(v) for v in text.lower().split("x"))
    except ValueError:
        raise argparse.ArgumentTypeError(f"size '{text}' is not HxW")
    return h, w


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--repo", default="NVlabs/RADIO",
                    help="torch.hub repo (default NVlabs/RADIO) or a local clone of it")
    ap.add_argument("--version", default="radio_v2.5-b",
                    help="hub version name (radio_v2.5-b, c-radio_v3-b, ...) or a checkpoint file")
    ap.add_argument("--out", required=True, help="output .safetensors")
    ap.add_argument("--dtype", choices=("float32", "float16", "bfloat16"), default="float32",
                    help="storage precision (the C++ loader converts to fp32); default float32")
    ap.add_argument("--no-reference", action="store_true",
                    help="do not write OUT.reference.safetensors")
    ap.add_argument("--reference-sizes", type=parse_size, nargs="+",
                    default=[(128, 128), (224, 224), (64, 96)], help="HxW inputs for the reference")
    args = ap.parse_args()

    try:
        import torch
        from safetensors.torch import save_file
    except ImportError as e:
        fail(f"{e}; install: pip install torch timm einops safetensors")

    torch.manual_seed(0)
    model = load_hub_model(args.repo, args.version)
    tensors, meta, ignored = collect(model)
    meta["radio.cpe_align_corners"] = "true" if detect_align_corners(model, tensors, meta) else "false"
    meta["source"] = f"{args.repo}:{os.path.basename(str(args.version))}"
    meta["converter"] = "scripts/convert_radio.py (mjbench)"
    meta["license"] = ("as the source weights: RADIOv2.5 under NVIDIA's non-commercial licence, "
                       "C-RADIO under NVIDIA's open model licence (commercial use allowed)")

    # Check the mapping: our forward (emulated) against RADIO's own, before writing anything.
    p = int(meta["radio.patch_size"])
    stored = {k: (v.to(getattr(torch, args.dtype)) if v.is_floating_point() and k != "summary_idxs" else v)
              for k, v in tensors.items()}
    reference = {}
    worst = 0.0
    for hgt, wid in args.reference_sizes:
        if hgt % p or wid % p:
            fail(f"reference size {hgt}x{wid} is not a multiple of {p}")
        x = torch.rand(1, 3, hgt, wid)
        want_s, want_f = radio_outputs(model, x, p)
        with torch.no_grad():
            got_s, got_f = emulate(stored, meta, x)
        err = max(float((got_s - want_s).abs().max() / want_s.abs().max()),
                  float((got_f - want_f).abs().max() / want_f.abs().max()))
        worst = max(worst, err)
        print(f"  {hgt}x{wid}: summary {tuple(want_s.shape)}, features {tuple(want_f.shape)}, "
              f"max relative error of our forward {err:.1e}")
        tag = f"_{hgt}x{wid}"
        reference["input" + tag] = x.contiguous()
        reference["summary" + tag] = want_s.contiguous()
        reference["features" + tag] = want_f.contiguous()
    limit = 1e-3 if args.dtype == "float32" else 5e-2
    if worst > limit:
        fail(f"our forward differs from RADIO's by {worst:.1e} (> {limit}): mapping or architecture "
             f"mismatch; nothing written")

    save_file(stored, args.out, metadata=meta)
    print(f"wrote {args.out}: {len(stored)} tensors, "
          f"{sum(v.numel() for v in stored.values()) / 1e6:.1f}M values, {args.dtype}")
    for k in ("radio.dim", "radio.depth", "radio.heads", "radio.num_cls_tokens", "radio.num_registers",
              "radio.max_grid", "radio.summary_idxs", "radio.final_norm", "radio.cpe_align_corners",
              "radio.feature_normalizer"):
        print(f"  {k} = {meta[k]}")
    if ignored:
        print(f"  not exported (RADIO's forward_features does not read them): {', '.join(ignored)}")
    if not args.no_reference:
        ref_path = args.out + ".reference.safetensors"
        save_file(reference, ref_path, metadata={"format": FORMAT + "-reference", "source": meta["source"],
                                                 "tolerance": repr(limit)})
        print(f"wrote {ref_path}: RADIO's outputs for {len(args.reference_sizes)} random inputs")
    print("check in C++: MJBENCH_RADIO_WEIGHTS=" + args.out + " build/tests/flow2act_radio_test")


if __name__ == "__main__":
    main()
