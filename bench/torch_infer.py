#!/usr/bin/python3
"""Times a rotorguard model's forward pass in PyTorch, batch 1, one window per
IMU sample, with the model file's own weights (bench/inference_vs_pytorch.sh).

  /usr/bin/python3 bench/torch_infer.py MODEL.rgm [--windows N] [--threads T]

Prints the microseconds per window (every network of an ensemble) and the
first network's top output on the all-zero window (the training mean), which
rotorguard-bench-stream prints too.
"""
import argparse
import struct
import time

import numpy as np
import torch

from torch_train import build, read_header


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("model")
    ap.add_argument("--windows", type=int, default=2000)
    ap.add_argument("--threads", type=int, default=1)
    a = ap.parse_args()
    torch.set_num_threads(a.threads)
    _, header = read_header(a.model)
    with open(a.model, "rb") as f:
        f.seek(12)
        (length,) = struct.unpack("<Q", f.read(8))
        f.seek(20 + length)
        (count,) = struct.unpack("<Q", f.read(8))
        flat = np.frombuffer(f.read(4 * count), dtype="<f4")
    c, w = header["input"]["channels"], header["input"]["window"]
    # The outputs: the classes, then 7 per rotor head (a condition of 6 and an
    # effectiveness per rotor), as the model file says (common/model/model_file.hpp).
    k = len(header["classes"]) + 7 * header.get("heads", {}).get("rotors", 0)
    # An ensemble (format 2): the first network's parameters, then each
    # member's, each with its own architecture; every one runs on each window.
    archs = [header["architecture"]] + [m["architecture"] for m in header.get("members", [])]
    nets, at = [], 0
    with torch.no_grad():
        for arch in archs:
            net = build(arch, c, w, k).eval()
            for p in net.parameters():
                n = p.numel()
                if at + n > count:
                    raise SystemExit(f"{a.model}: {count} parameters, the architectures take more")
                p.copy_(torch.from_numpy(flat[at:at + n].copy()).reshape(p.shape))
                at += n
            nets.append(net)
    if at != count:
        raise SystemExit(f"{a.model}: {count} parameters, the architectures take {at}")
    rng = np.random.default_rng(1)
    x = torch.from_numpy(rng.standard_normal((a.windows, 1, c, w)).astype(np.float32))
    with torch.no_grad():
        zero = torch.softmax(nets[0](torch.zeros(1, c, w)), 1)[0]  # the first network's, as rotorguard prints
        for i in range(min(50, a.windows)):  # warm-up
            for net in nets:
                net(x[i])
        best = 1e30
        for _ in range(3):
            t0 = time.perf_counter()
            for i in range(a.windows):
                for net in nets:
                    net(x[i])
            best = min(best, time.perf_counter() - t0)
    top = int(zero.argmax())
    print(f"pytorch {torch.__version__}, {a.threads} thread(s), batch 1: {c} x {w} window, {count} parameters, "
          f"{len(nets)} network(s)")
    print(f"zero_window_top_class {top} p {float(zero[top]):.6f}")
    print(f"pytorch_us_per_window {1e6 * best / a.windows:.3f}")


if __name__ == "__main__":
    main()
