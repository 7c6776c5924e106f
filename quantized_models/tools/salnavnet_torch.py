"""SalNavNet in PyTorch: the reference our C++ fp32 network (kernels/cnn/salnavnet.h) is checked against, the model
the lite network is trained as, and the readers/writers for SalEMA checkpoints and our safetensors model files.

The layer list is SalEMA's (Linardos et al. 2019, `salgan` nn.Sequential): VGG-16 `features[:30]` (13 convs, no
pool5) followed by the decoder, 62 slots in all, so a SalEMA `state_dict` loads without renaming. The EMA sits on
the pre-activation output of slot 30 (the first decoder conv), as SalEMA's `ema_loc = 30`.

SalNavNet's additions, with the equations of kernels/cnn/cnn_f32.h:
  e_a(p)  = mean_c a(p,c)^2                       a = post-ReLU encoder output of frame t, b = of frame t-1
  m(p)    = max_{|dy|,|dx|<=d} mean_c a(p,c) b(p+d,c) / sqrt(e_a(p) e_b(p+d))     (0 where e_b(p+d) = 0)
  lambda  = sum_p e_a(p) min(m(p), 1) / sum_p e_a(p)
  beta    = 1 - lambda (1 - sigmoid(alpha)),   S_t = beta x_t + (1 - beta) S_{t-1},   S_1 = x_1

Only Debian's python3-torch (and python3-numpy, which it pulls in) is needed; no safetensors package.
"""

import json
import math
import struct
import sys
from collections import OrderedDict

import torch
import torch.nn as nn
import torch.nn.functional as F

BGR_MEAN = (103.939, 116.779, 123.68)
MODEL_FORMAT = "attslam-salnavnet"
MODEL_VERSION = "1"

# Output channels of the 27 convs (13 encoder, 13 decoder 3x3, final 1x1) at width multiplier 1.
CONV_WIDTHS = [64, 64, 128, 128, 256, 256, 256, 512, 512, 512, 512, 512, 512,
               512, 512, 512, 512, 512, 512, 256, 256, 256, 128, 128, 64, 64, 1]
# Slot of each conv in SalEMA's nn.Sequential (every conv, ReLU, pool and upsample takes one).
SALGAN_CONV_SLOTS = [0, 2, 5, 7, 10, 12, 14, 17, 19, 21, 24, 26, 28,
                     30, 32, 34, 37, 39, 41, 44, 46, 48, 51, 53, 56, 58, 60]
EMA_SLOT = 30


def scaled_width(c, width_multiplier):
    """Channel count of a conv of width c: max(1, round(c * m)), as NetworkConfig in C++ (std::lround)."""
    if c == 1:
        return 1
    return max(1, int(math.floor(c * width_multiplier + 0.5)))


class Upsample(nn.Module):
    """Nearest 2x upsampling as a Sequential slot (SalEMA wraps F.interpolate the same way)."""

    def forward(self, x):
        return F.interpolate(x, scale_factor=2, mode="nearest")


def build_salgan(width_multiplier=1.0):
    """SalEMA's 62-slot `salgan` Sequential with channel widths scaled by width_multiplier."""
    w = [scaled_width(c, width_multiplier) for c in CONV_WIDTHS]
    slots = []
    cin = 3
    conv_index = 0
    # Encoder: VGG-16 features[:30]; pools after conv 1, 3, 6 and 9 (0-based conv numbers).
    # Decoder: upsamples after conv 15, 18, 21 and 23.
    pools_after = {1, 3, 6, 9}
    ups_after = {15, 18, 21, 23}
    while conv_index < len(w):
        cout = w[conv_index]
        k = 1 if conv_index == len(w) - 1 else 3
        slots.append(nn.Conv2d(cin, cout, kernel_size=k, stride=1, padding=(k - 1) // 2))
        slots.append(nn.Sigmoid() if conv_index == len(w) - 1 else nn.ReLU())
        if conv_index in pools_after:
            slots.append(nn.MaxPool2d(kernel_size=2, stride=2))
        if conv_index in ups_after:
            slots.append(Upsample())
        cin = cout
        conv_index += 1
    seq = nn.Sequential(*slots)
    assert len(seq) == 62, len(seq)
    assert [i for i, m in enumerate(seq) if isinstance(m, nn.Conv2d)] == SALGAN_CONV_SLOTS
    return seq


def similarity_lambda(a, b, max_displacement):
    """Frame similarity of post-ReLU features a (frame t) and b (frame t-1), each [C, H, W]; float64 throughout."""
    a = a.double()
    b = b.double()
    c, h, w = a.shape
    d = max_displacement
    ea = (a * a).mean(0)
    eb = (b * b).mean(0)
    bp = F.pad(b, (d, d, d, d))
    ebp = F.pad(eb, (d, d, d, d))
    m = torch.zeros_like(ea)
    for dy in range(-d, d + 1):
        for dx in range(-d, d + 1):
            bs = bp[:, d + dy:d + dy + h, d + dx:d + dx + w]
            ebs = ebp[d + dy:d + dy + h, d + dx:d + dx + w]
            corr = (a * bs).mean(0)
            valid = (ebs > 0) & (ea > 0)
            cos = torch.where(valid, corr / torch.sqrt(torch.where(valid, ea * ebs, torch.ones_like(ea))),
                              torch.zeros_like(ea))
            m = torch.maximum(m, cos)
    den = ea.sum()
    if den <= 0:
        return 1.0 if eb.sum() <= 0 else 0.0
    return float(torch.clamp((ea * torch.clamp(m, max=1.0)).sum() / den, 0.0, 1.0))


def adaptive_ema_beta(lam, alpha):
    return 1.0 - lam * (1.0 - 1.0 / (1.0 + math.exp(-alpha)))


class SalNavNet(nn.Module):
    """SalEMA's encoder-decoder with SalNavNet's correlation-driven adaptive EMA.

    forward_clip() runs frames one at a time and carries the encoder output of the previous frame and the EMA state,
    as the C++ NetworkF32 does; forward_static() is one frame with no temporal state (S = x), used for training on
    still images.
    """

    def __init__(self, width_multiplier=1.0, max_displacement=2, alpha=-2.0):
        super().__init__()
        self.salgan = build_salgan(width_multiplier)
        self.alpha = nn.Parameter(torch.tensor([float(alpha)]))
        self.width_multiplier = width_multiplier
        self.max_displacement = max_displacement

    def encoder(self, x):
        return self.salgan[:EMA_SLOT](x)

    def decoder_after_ema(self, s):
        return self.salgan[EMA_SLOT + 1:](s)

    def forward_static(self, x):
        """x: [N, 3, H, W] BGR with the mean subtracted. Returns the sigmoid map [N, 1, H, W]."""
        return self.decoder_after_ema(self.salgan[EMA_SLOT](self.encoder(x)))

    @torch.no_grad()
    def forward_clip(self, frames_bgr_u8):
        """frames_bgr_u8: list of [H, W, 3] uint8 tensors (BGR). Returns per-frame dicts with the sigmoid map
        [H, W], lambda, beta and the EMA state [C, H/16, W/16]."""
        prev_enc = None
        state = None
        out = []
        alpha = float(self.alpha)
        for frame in frames_bgr_u8:
            x = frame.permute(2, 0, 1).double() - torch.tensor(BGR_MEAN, dtype=torch.float64).view(3, 1, 1)
            x = x.float().unsqueeze(0)
            enc = self.encoder(x)
            pre = self.salgan[EMA_SLOT](enc)
            lam = 0.0 if prev_enc is None else similarity_lambda(enc[0], prev_enc[0], self.max_displacement)
            beta = adaptive_ema_beta(lam, alpha)
            state = pre.clone() if state is None else beta * pre + (1.0 - beta) * state
            sal = self.decoder_after_ema(state)
            out.append({"saliency": sal[0, 0].clone(), "lambda": lam, "beta": beta, "ema_state": state[0].clone()})
            prev_enc = enc
        return out


def salema_state_dict(path):
    """A SalEMA checkpoint's weights as {"salgan.{p}.weight|bias": tensor, maybe "alpha"}.

    Accepts torch.save files (legacy pickle or zip) holding {"state_dict": ...} or a bare state_dict, with or without
    DataParallel's "module." prefix. Raises ValueError naming the file and the problem.
    """
    try:
        obj = torch.load(path, map_location="cpu")
    except Exception as e:  # torch raises many types for a bad file
        raise ValueError(f"{path}: not a torch checkpoint ({type(e).__name__}: {e})") from None
    sd = obj.get("state_dict", obj) if isinstance(obj, dict) else None
    if not isinstance(sd, dict):
        raise ValueError(f"{path}: expected a dict with 'state_dict' or a state_dict, found {type(obj).__name__}")
    clean = OrderedDict()
    for k, v in sd.items():
        key = k[len("module."):] if k.startswith("module.") else k
        clean[key] = v
    for p in SALGAN_CONV_SLOTS:
        for part in ("weight", "bias"):
            name = f"salgan.{p}.{part}"
            if name not in clean:
                raise ValueError(f"{path}: missing tensor '{name}' (a SalEMA checkpoint has salgan.{{p}}.weight|bias "
                                 f"for p in {SALGAN_CONV_SLOTS})")
    return clean


def infer_width_multiplier(sd, source):
    """The width multiplier whose channel widths match the checkpoint's conv shapes."""
    c0 = int(sd["salgan.0.weight"].shape[0])
    m = c0 / 64.0
    for i, p in enumerate(SALGAN_CONV_SLOTS):
        expect = scaled_width(CONV_WIDTHS[i], m)
        got = int(sd[f"salgan.{p}.weight"].shape[0])
        if got != expect:
            raise ValueError(f"{source}: tensor 'salgan.{p}.weight' has {got} output channels; width multiplier "
                             f"{m:g} (from salgan.0) expects {expect}")
    return m


def write_safetensors(path, tensors, metadata):
    """tensors: {name: torch tensor}; written F32/I32/I8 little-endian, header padded to 8, largest dtype first,
    as kernels/cnn/safetensors.cc writes them."""
    assert sys.byteorder == "little", "safetensors data is little-endian"
    dtype_names = {torch.float32: ("F32", 4), torch.int32: ("I32", 4), torch.int8: ("I8", 1), torch.uint8: ("U8", 1)}
    items = sorted(tensors.items(), key=lambda kv: -dtype_names[kv[1].dtype][1])
    header = {"__metadata__": metadata}
    blobs = []
    offset = 0
    for name, t in items:
        t = t.contiguous()
        dname, size = dtype_names[t.dtype]
        raw = t.numpy().tobytes()  # the host is little-endian (asserted above), as the format requires
        assert len(raw) == t.numel() * size
        header[name] = {"dtype": dname, "shape": list(t.shape), "data_offsets": [offset, offset + len(raw)]}
        blobs.append(raw)
        offset += len(raw)
    hjson = json.dumps(header, separators=(",", ":")).encode()
    hjson += b" " * ((8 - len(hjson) % 8) % 8)
    with open(path, "wb") as f:
        f.write(struct.pack("<Q", len(hjson)))
        f.write(hjson)
        for b in blobs:
            f.write(b)


def model_metadata(height, width, width_multiplier, max_displacement, precision="f32"):
    return {"format": MODEL_FORMAT, "version": MODEL_VERSION, "precision": precision, "height": str(height),
            "width": str(width), "width_multiplier": "%.9g" % width_multiplier,
            "max_displacement": str(max_displacement)}


def save_model_f32(path, sd, alpha, height, width, width_multiplier, max_displacement):
    """Our f32 model file (quantized_models/README.md) from a salgan state_dict."""
    tensors = {}
    for p in SALGAN_CONV_SLOTS:
        tensors[f"salgan.{p}.weight"] = sd[f"salgan.{p}.weight"].detach().float().cpu()
        tensors[f"salgan.{p}.bias"] = sd[f"salgan.{p}.bias"].detach().float().cpu()
    tensors["alpha"] = torch.tensor([float(alpha)], dtype=torch.float32)
    write_safetensors(path, tensors, model_metadata(height, width, width_multiplier, max_displacement))


def read_safetensors(path):
    """(metadata, {name: torch tensor}) of a safetensors file."""
    with open(path, "rb") as f:
        (n,) = struct.unpack("<Q", f.read(8))
        header = json.loads(f.read(n))
        data = f.read()
    meta = header.pop("__metadata__", {})
    dtypes = {"F32": torch.float32, "I32": torch.int32, "I8": torch.int8, "U8": torch.uint8}
    out = {}
    for name, t in header.items():
        b, e = t["data_offsets"]
        out[name] = torch.frombuffer(bytearray(data[b:e]), dtype=dtypes[t["dtype"]]).reshape(t["shape"]).clone()
    return meta, out
