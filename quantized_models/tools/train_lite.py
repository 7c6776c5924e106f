#!/usr/bin/env python3
"""Train the lite SalNavNet (width x0.25, 96x128 input) on still images with human fixations, with SalGAN's BCE
content loss, and write its fp32 model file.

    /usr/bin/python3 quantized_models/tools/train_lite.py --data ../shared/data/saliency \
        --out quantized_models/salnavnet

Data: scene500 (500 SUN2012 images, density maps) and mit1003_60 (60 MIT1003 images, fixation-density maps). Every
5th image of each set in sorted order (index % 5 == 4) is held out ("val"); the split is written to split.csv so the
C++ evaluation (`attslam model eval`) scores exactly the held-out images. Of the rest, every 10th (index % 10 == 0)
is a "tune" image: it is not trained on, and the epoch with the best tune CC is the model. The held-out CC is logged
for the record but decides nothing. Augmentation: horizontal flips, shifts of up to 4 px and brightness/contrast
jitter.

Pre-processing is the runtime's: the image is resized (area) to 128x96 ignoring its aspect ratio, as SalEMA
resizes to 256x192, and fed as BGR minus the mean, unscaled. During training the network sees that input divided
by 64 (activations near unit scale suit Adam); the factor is folded into the first conv's weights at export, so
the saved model takes the unscaled input. Training sees still images only, so the EMA is the identity (S = x);
alpha is set to logit(0.1), the beta SalEMA reports as best.

Needs Debian's python3-torch and python3-pil (toolchains/install-deps.sh --torch). Deterministic for a given seed
and thread count.
"""

import argparse
import csv
import math
import os
import sys
import time

import numpy as np
import torch
import torch.nn as nn
import torch.nn.functional as F
from PIL import Image

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import salnavnet_torch as snn  # noqa: E402

INPUT_SCALE = 64.0


def load_rgb(path, w, h):
    img = Image.open(path)
    img.draft("RGB", (w * 2, h * 2))  # JPEG: decode at a reduced scale when the file is much larger
    img = img.convert("RGB").resize((w, h), Image.BOX)
    return np.asarray(img, dtype=np.uint8)


def load_map(path, w, h):
    img = Image.open(path).convert("L")
    img = img.resize((w, h), Image.BOX)
    m = np.asarray(img, dtype=np.float32)
    mx = m.max()
    return m / mx if mx > 0 else m


def read_sets(data_dir):
    """[(dataset, image_rel, map_rel, fixations_rel or "")] for scene500 and mit1003_60, sorted by image name within each set."""
    sets = []
    # mit1003_60 has continuous fixation-density maps only, no fixation points (no NSS / AUC-Judd there).
    for name, map_col, fix_col in (("scene500", "density_png", "fixations_png"), ("mit1003_60", "fixation_map", None)):
        manifest = os.path.join(data_dir, name, "manifest.csv")
        if not os.path.exists(manifest):
            raise SystemExit(f"{manifest}: missing (expected the saliency data of ../shared/data/saliency)")
        with open(manifest, newline="") as f:
            rows = sorted(csv.DictReader(f), key=lambda r: r["image"])
        for r in rows:
            sets.append((name, r["image"], r[map_col], r[fix_col] if fix_col else ""))
    return sets


def split_of(index_in_set):
    """val: held out, never used for any choice; tune: part of the training images, used only to pick the epoch."""
    if index_in_set % 5 == 4:
        return "val"
    return "tune" if index_in_set % 10 == 0 else "train"


def init_weights(model, mean_target):
    convs = [m for m in model.salgan if isinstance(m, nn.Conv2d)]
    for c in convs[:-1]:
        nn.init.kaiming_normal_(c.weight, mode="fan_in", nonlinearity="relu")
        nn.init.zeros_(c.bias)
    last = convs[-1]
    nn.init.normal_(last.weight, std=0.01)
    nn.init.constant_(last.bias, math.log(mean_target / (1.0 - mean_target)))


def to_input(bgr_u8_batch):
    """[N, H, W, 3] uint8 BGR -> [N, 3, H, W] float, mean subtracted, divided by INPUT_SCALE."""
    x = bgr_u8_batch.permute(0, 3, 1, 2).float()
    x = x - torch.tensor(snn.BGR_MEAN).view(1, 3, 1, 1)
    return x / INPUT_SCALE


def cc(pred, target):
    p = pred - pred.mean(dim=(1, 2), keepdim=True)
    t = target - target.mean(dim=(1, 2), keepdim=True)
    num = (p * t).sum(dim=(1, 2))
    den = torch.sqrt((p * p).sum(dim=(1, 2)) * (t * t).sum(dim=(1, 2))).clamp_min(1e-12)
    return num / den


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--data", required=True, help="folder with scene500/ and mit1003_60/")
    ap.add_argument("--out", required=True, help="output folder (model, split.csv, train_log.txt)")
    ap.add_argument("--epochs", type=int, default=40)
    ap.add_argument("--batch", type=int, default=16)
    ap.add_argument("--lr", type=float, default=3e-4)
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--width-multiplier", type=float, default=0.25)
    ap.add_argument("--height", type=int, default=96)
    ap.add_argument("--width", type=int, default=128)
    ap.add_argument("--split-only", action="store_true", help="write split.csv and stop")
    args = ap.parse_args()

    torch.manual_seed(args.seed)
    torch.set_num_threads(args.threads)
    os.makedirs(args.out, exist_ok=True)
    log = None if args.split_only else open(os.path.join(args.out, "train_log.txt"), "w")

    def say(msg):
        print(msg, flush=True)
        if log:
            log.write(msg + "\n")
            log.flush()

    say(f"train_lite.py {' '.join(sys.argv[1:])}")
    say(f"torch {torch.__version__}, threads {args.threads}, seed {args.seed}")
    t0 = time.time()
    sets = read_sets(args.data)
    images, maps, splits = [], [], []
    counters = {}
    with open(os.path.join(args.out, "split.csv"), "w", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(["dataset", "image", "map", "fixations", "split"])
        for name, img_rel, map_rel, fix_rel in sets:
            i = counters.get(name, 0)
            counters[name] = i + 1
            s = split_of(i)
            w.writerow([name, img_rel, map_rel, fix_rel, s])
            if args.split_only:
                continue
            rgb = load_rgb(os.path.join(args.data, name, img_rel), args.width, args.height)
            images.append(rgb[:, :, ::-1].copy())  # BGR
            maps.append(load_map(os.path.join(args.data, name, map_rel), args.width, args.height))
            splits.append(s)
    if args.split_only:
        say(f"wrote {os.path.join(args.out, 'split.csv')}")
        return
    x_all = torch.from_numpy(np.stack(images))
    y_all = torch.from_numpy(np.stack(maps))
    train_idx = torch.tensor([i for i, s in enumerate(splits) if s == "train"])
    tune_idx = torch.tensor([i for i, s in enumerate(splits) if s == "tune"])
    val_idx = torch.tensor([i for i, s in enumerate(splits) if s == "val"])
    say(f"loaded {len(splits)} images ({len(train_idx)} train, {len(tune_idx)} tune, {len(val_idx)} val) "
        f"in {time.time() - t0:.1f} s")

    model = snn.SalNavNet(width_multiplier=args.width_multiplier, max_displacement=2,
                          alpha=math.log(0.1 / 0.9))
    model.alpha.requires_grad_(False)
    init_weights(model, float(y_all[train_idx].mean()))
    params = [p for p in model.salgan.parameters()]
    opt = torch.optim.AdamW(params, lr=args.lr, weight_decay=1e-4)
    steps_per_epoch = math.ceil(len(train_idx) / args.batch)
    total_steps = args.epochs * steps_per_epoch
    sched = torch.optim.lr_scheduler.OneCycleLR(opt, max_lr=args.lr, total_steps=total_steps, pct_start=0.1,
                                                anneal_strategy="cos", div_factor=10.0, final_div_factor=100.0)
    say(f"lite net: width x{args.width_multiplier}, {args.height}x{args.width}, "
        f"{sum(p.numel() for p in params)} parameters; {args.epochs} epochs x {steps_per_epoch} steps")

    def evaluate(subset):
        model.eval()
        with torch.no_grad():
            losses, ccs = [], []
            for b in range(0, len(subset), 32):
                idx = subset[b:b + 32]
                pred = model.forward_static(to_input(x_all[idx]))[:, 0]
                losses.append(F.binary_cross_entropy(pred, y_all[idx], reduction="sum").item())
                ccs.append(cc(pred, y_all[idx]))
        model.train()
        n = len(subset) * args.height * args.width
        return sum(losses) / n, float(torch.cat(ccs).mean())

    def shift(x, y):
        """The same random shift of up to 4 px for image and target of each sample (edge pixels repeated)."""
        dx, dy = (int(v) for v in torch.randint(-4, 5, (2,)))
        if dx == 0 and dy == 0:
            return x, y
        xp = F.pad(x.permute(0, 3, 1, 2).float(), (4, 4, 4, 4), mode="replicate")
        yp = F.pad(y[:, None], (4, 4, 4, 4), mode="replicate")
        h, w = y.shape[1], y.shape[2]
        xs = xp[:, :, 4 + dy:4 + dy + h, 4 + dx:4 + dx + w].permute(0, 2, 3, 1).to(torch.uint8)
        return xs, yp[:, 0, 4 + dy:4 + dy + h, 4 + dx:4 + dx + w]

    best_tune_cc, best_epoch, best_state = -1.0, 0, None
    for epoch in range(args.epochs):
        te = time.time()
        perm = train_idx[torch.randperm(len(train_idx))]
        total = 0.0
        for b in range(0, len(perm), args.batch):
            idx = perm[b:b + args.batch]
            x = x_all[idx]
            y = y_all[idx]
            flip = torch.rand(len(idx)) < 0.5
            x = torch.where(flip.view(-1, 1, 1, 1), x.flip(2), x)
            y = torch.where(flip.view(-1, 1, 1), y.flip(2), y)
            x, y = shift(x, y)
            xin = to_input(x)
            gain = 1.0 + 0.2 * (torch.rand(len(idx), 1, 1, 1) - 0.5) * 2
            offset = (torch.rand(len(idx), 1, 1, 1) - 0.5) * 2 * 20.0 / INPUT_SCALE
            pred = model.forward_static(xin * gain + offset)[:, 0]
            loss = F.binary_cross_entropy(pred, y)
            opt.zero_grad()
            loss.backward()
            # Plain VGG-depth nets without normalisation spike now and then; clipping keeps one bad batch from
            # killing the ReLUs (a run at lr 1e-3 without it collapsed to a constant map at epoch 8).
            torch.nn.utils.clip_grad_norm_(params, 1.0)
            opt.step()
            sched.step()
            total += loss.item() * len(idx)
        tloss, tcc = evaluate(tune_idx)
        vloss, vcc = evaluate(val_idx)
        mark = ""
        if tcc > best_tune_cc:
            best_tune_cc, best_epoch = tcc, epoch + 1
            best_state = {k: v.detach().clone() for k, v in model.salgan.state_dict().items()}
            mark = "  *"
        say(f"epoch {epoch + 1:3d}  lr {sched.get_last_lr()[0]:.2e}  train bce {total / len(train_idx):.5f}  "
            f"tune bce {tloss:.5f} cc {tcc:.4f}  val bce {vloss:.5f} cc {vcc:.4f}  {time.time() - te:.1f} s{mark}")

    say(f"model: epoch {best_epoch} (best tune CC {best_tune_cc:.4f})")
    # Export: fold the input scale into the first conv, so the file takes BGR - mean unscaled.
    sd = {f"salgan.{k}": v for k, v in best_state.items()}
    sd["salgan.0.weight"] /= INPUT_SCALE
    path = os.path.join(args.out, "salnavnet_lite_f32.safetensors")
    snn.save_model_f32(path, sd, float(model.alpha), args.height, args.width, args.width_multiplier, 2)
    say(f"wrote {path}; total {time.time() - t0:.0f} s")


if __name__ == "__main__":
    main()
