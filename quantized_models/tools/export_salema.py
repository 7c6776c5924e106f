#!/usr/bin/env python3
"""Export a SalEMA checkpoint (e.g. SalEMA30.pt) to an attslam f32 model file (quantized_models/README.md).

    /usr/bin/python3 quantized_models/tools/export_salema.py SalEMA30.pt --out salnavnet_f32.safetensors
    build/release/bin/attslam model quantize salnavnet_f32.safetensors --calib IMAGE_DIR --out salnavnet_int8.safetensors

The checkpoint is a torch.save file (legacy pickle or zip) holding {"state_dict": ...} or a bare state_dict with
keys salgan.{p}.weight|bias, with or without DataParallel's "module." prefix. The width multiplier is read off the
conv shapes. SalEMA learns `alpha` when it was trained with a free alpha and stores it in the state_dict; otherwise
pass the alpha it was trained with (--alpha; SalEMA's EMA weight is sigmoid(alpha)). Needs Debian's python3-torch.
"""

import argparse
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import salnavnet_torch as snn  # noqa: E402


def main():
    ap = argparse.ArgumentParser(description="Export a SalEMA checkpoint to an attslam f32 model file.")
    ap.add_argument("checkpoint")
    ap.add_argument("--out", required=True)
    ap.add_argument("--height", type=int, default=192, help="network input height (multiple of 16)")
    ap.add_argument("--width", type=int, default=256, help="network input width (multiple of 16)")
    ap.add_argument("--max-displacement", type=int, default=2, help="frame-correlation radius at 1/16 scale")
    ap.add_argument("--alpha", type=float, default=None,
                    help="EMA parameter when the checkpoint has none (SalEMA's command-line alpha)")
    args = ap.parse_args()
    if args.height % 16 or args.width % 16 or args.height < 16 or args.width < 16:
        sys.exit(f"export_salema.py: --height/--width must be positive multiples of 16, got {args.height}x{args.width}")
    try:
        sd = snn.salema_state_dict(args.checkpoint)
        m = snn.infer_width_multiplier(sd, args.checkpoint)
    except ValueError as e:
        sys.exit(f"export_salema.py: {e}")
    if "alpha" in sd:
        alpha = float(sd["alpha"].reshape(-1)[0])
        if args.alpha is not None and abs(args.alpha - alpha) > 0:
            print(f"export_salema.py: the checkpoint's learned alpha {alpha:g} overrides --alpha {args.alpha:g}",
                  file=sys.stderr)
    elif args.alpha is not None:
        alpha = args.alpha
    else:
        sys.exit(f"export_salema.py: {args.checkpoint} has no 'alpha' tensor; pass --alpha with the value it was "
                 f"trained with (SalEMA's EMA weight is sigmoid(alpha))")
    snn.save_model_f32(args.out, sd, alpha, args.height, args.width, m, args.max_displacement)
    print(f"wrote {args.out}: width multiplier {m:g}, {args.height}x{args.width}, alpha {alpha:g}")


if __name__ == "__main__":
    main()
