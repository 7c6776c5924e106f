#!/usr/bin/env python3
"""Golden data for the C++ fp32 SalNavNet, made with PyTorch (tests/kernels/cnn/torch_golden_test.cc reads it).

    /usr/bin/python3 quantized_models/tools/make_golden.py --out tests/kernels/cnn/golden

Writes into --out:
  salema_random.pt         a random-weight checkpoint in SalEMA's format: legacy torch pickle, {"state_dict": ...}
                           with DataParallel's "module." prefix and a learned "alpha" (width x0.125, ~2 MB)
  model_f32.safetensors    that checkpoint exported by export_salema.py's code path, at 48x64
  golden.safetensors       a 5-frame 48x64 clip and what torch computes for it:
                             frames    U8  [5, 48, 64, 3]  BGR input
                             saliency  F32 [5, 48, 64]     sigmoid map at network size
                             lambda    F32 [5]             frame similarity (0 for the first frame)
                             beta      F32 [5]             adaptive EMA weight
                             ema_state F32 [5, 3, 4, C]    EMA state S_t, HWC as the C++ tensors
The clip pans slowly for three frames, repeats frame 3 (lambda = 1) and then cuts to another scene.
Deterministic for a given torch build. Needs Debian's python3-torch.
"""

import argparse
import math
import os
import sys

import torch

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import salnavnet_torch as snn  # noqa: E402

HEIGHT, WIDTH = 48, 64
WIDTH_MULTIPLIER = 0.125
MAX_DISPLACEMENT = 2


def scene(gen, h, w, shift):
    """A smooth random BGR texture (bilinearly upsampled noise plus a bright disc), panned by `shift` pixels."""
    base = torch.rand(3, h // 4 + 4, w // 4 + 4, generator=gen)
    big = torch.nn.functional.interpolate(base[None], scale_factor=4, mode="bilinear", align_corners=False)[0]
    ys, xs = torch.meshgrid(torch.arange(big.shape[1]).float(), torch.arange(big.shape[2]).float(), indexing="ij")
    disc = ((ys - 0.45 * h) ** 2 + (xs - 0.6 * w) ** 2 < (0.15 * w) ** 2).float()
    img = 40 + 170 * big + 45 * disc
    return img[:, :h, shift:shift + w].clamp(0, 255).round().to(torch.uint8).permute(1, 2, 0).contiguous()


def main():
    ap = argparse.ArgumentParser(description="Make the PyTorch golden data of the C++ fp32 SalNavNet.")
    ap.add_argument("--out", required=True)
    args = ap.parse_args()
    os.makedirs(args.out, exist_ok=True)
    torch.manual_seed(20260)
    torch.set_num_threads(1)

    net = snn.SalNavNet(width_multiplier=WIDTH_MULTIPLIER, max_displacement=MAX_DISPLACEMENT, alpha=-1.3)
    for m in net.salgan:
        if isinstance(m, torch.nn.Conv2d):
            fan_in = m.in_channels * m.kernel_size[0] * m.kernel_size[1]
            torch.nn.init.uniform_(m.weight, -math.sqrt(6.0 / fan_in), math.sqrt(6.0 / fan_in))
            torch.nn.init.uniform_(m.bias, -0.05, 0.05)
    net.eval()

    # The checkpoint as SalEMA's training script saves it (DataParallel names, legacy pickle serialisation).
    state = {"module." + k: v for k, v in net.state_dict().items()}
    ckpt = os.path.join(args.out, "salema_random.pt")
    torch.save({"epoch": 0, "state_dict": state}, ckpt, _use_new_zipfile_serialization=False)

    # Export through the same code as export_salema.py, from the file just written.
    sd = snn.salema_state_dict(ckpt)
    m = snn.infer_width_multiplier(sd, ckpt)
    assert m == WIDTH_MULTIPLIER
    snn.save_model_f32(os.path.join(args.out, "model_f32.safetensors"), sd, float(sd["alpha"][0]), HEIGHT, WIDTH, m,
                       MAX_DISPLACEMENT)

    gen = torch.Generator().manual_seed(7)
    pan = [scene(gen, HEIGHT, WIDTH, s) for s in (0, 1, 3)]
    gen2 = torch.Generator().manual_seed(99)
    frames = pan + [pan[2].clone(), 255 - scene(gen2, HEIGHT, WIDTH, 2)]
    res = net.forward_clip(frames)
    golden = {
        "frames": torch.stack(frames),
        "saliency": torch.stack([r["saliency"] for r in res]).float(),
        "lambda": torch.tensor([r["lambda"] for r in res], dtype=torch.float32),
        "beta": torch.tensor([r["beta"] for r in res], dtype=torch.float32),
        "ema_state": torch.stack([r["ema_state"].permute(1, 2, 0) for r in res]).float().contiguous(),
    }
    snn.write_safetensors(os.path.join(args.out, "golden.safetensors"), golden,
                          {"made_by": "quantized_models/tools/make_golden.py", "torch": torch.__version__})
    print("lambda", [round(r["lambda"], 6) for r in res])
    print("beta  ", [round(r["beta"], 6) for r in res])
    print(f"wrote {args.out}/salema_random.pt, model_f32.safetensors, golden.safetensors")


if __name__ == "__main__":
    main()
