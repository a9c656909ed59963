#!/usr/bin/python3
"""Trains a rotorguard model's architecture in PyTorch on the windows that
rotorguard-train --dump-windows wrote, with the same batch, epochs, optimiser
and class weights, and prints the time per epoch (bench/train_vs_pytorch.sh).

  /usr/bin/python3 bench/torch_train.py MODEL.rgm PREFIX [--epochs N] [--threads T]

The architecture is read from the model file's JSON header (common/model/
model_file.hpp), so both frameworks train the same layers: causal dilated
conv1d (left padding (k-1) d), relu, tanh, max/avg pooling, global average
pooling, last step, flatten and dense.
"""
import argparse
import json
import struct
import sys
import time

import numpy as np
import torch
import torch.nn as nn


def read_header(path):
    with open(path, "rb") as f:
        head = f.read(20)
        if head[:8] != b"RGMODEL\0":
            sys.exit(f"{path}: not a rotorguard model file")
        (version,) = struct.unpack("<I", head[8:12])
        (length,) = struct.unpack("<Q", head[12:20])
        return version, json.loads(f.read(length))


class CausalConv(nn.Module):
    def __init__(self, cin, cout, kernel, dilation, causal):
        super().__init__()
        self.pad = (kernel - 1) * dilation
        self.causal = causal
        self.conv = nn.Conv1d(cin, cout, kernel, dilation=dilation,
                              padding=0 if causal else self.pad // 2)

    def forward(self, x):
        if self.causal:
            x = nn.functional.pad(x, (self.pad, 0))
        return self.conv(x)


class Lambda(nn.Module):
    def __init__(self, f):
        super().__init__()
        self.f = f

    def forward(self, x):
        return self.f(x)


def build(arch, channels, window, classes):
    layers, c, t, flat = [], channels, window, None
    for spec in arch:
        kind = spec["kind"]
        if kind == "conv1d":
            layers.append(CausalConv(c, spec["filters"], spec["kernel"], spec.get("dilation", 1),
                                     spec.get("causal", True)))
            c = spec["filters"]
            if not spec.get("causal", True):
                t = t + 2 * (((spec["kernel"] - 1) * spec.get("dilation", 1)) // 2) \
                    - (spec["kernel"] - 1) * spec.get("dilation", 1)
        elif kind == "relu":
            layers.append(nn.ReLU())
        elif kind == "tanh":
            layers.append(nn.Tanh())
        elif kind in ("max_pool1d", "avg_pool1d"):
            size = spec["size"]
            stride = spec.get("stride", 0) or size
            layers.append((nn.MaxPool1d if kind == "max_pool1d" else nn.AvgPool1d)(size, stride))
            t = (t - size) // stride + 1
        elif kind == "multiply":
            half = c // 2
            layers.append(Lambda(lambda x, h=half: x[:, :h] * x[:, h:]))
            c = half
        elif kind == "global_avg_pool":
            layers.append(Lambda(lambda x: x.mean(dim=2)))
            flat = c
        elif kind == "last_step":
            layers.append(Lambda(lambda x: x[:, :, -1]))
            flat = c
        elif kind == "flatten":
            layers.append(nn.Flatten())
            flat = c * t
        elif kind == "dense":
            n_in = flat if flat is not None else c * t
            if flat is None:
                layers.append(nn.Flatten())
            units = spec.get("units", 0) or classes
            layers.append(nn.Linear(n_in, units))
            flat = units
        else:
            sys.exit(f"layer kind {kind!r} is not known to this bench")
    return nn.Sequential(*layers)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("model")
    ap.add_argument("prefix")
    ap.add_argument("--epochs", type=int, default=0, help="default: the dump's")
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--seed", type=int, default=1)
    a = ap.parse_args()
    torch.set_num_threads(a.threads)
    torch.manual_seed(a.seed)
    _, header = read_header(a.model)
    meta = json.load(open(a.prefix + ".json"))
    n, c, w, k = meta["windows"], meta["channels"], meta["window"], meta["classes"]
    x = torch.from_numpy(np.fromfile(a.prefix + ".x.f32", dtype="<f4").reshape(n, c, w))
    y = torch.from_numpy(np.fromfile(a.prefix + ".y.i32", dtype="<i4").astype(np.int64))
    net = build(header["architecture"], c, w, k)
    weights = meta["class_weights"]
    loss_fn = nn.CrossEntropyLoss(weight=torch.tensor(weights, dtype=torch.float32) if weights else None)
    o = meta["optimizer"]
    if o["kind"] == "adam":
        opt = torch.optim.Adam(net.parameters(), lr=o["learning_rate"], betas=(o["beta1"], o["beta2"]),
                               eps=o["epsilon"], weight_decay=o["weight_decay"])
    else:
        opt = torch.optim.SGD(net.parameters(), lr=o["learning_rate"], momentum=o["momentum"],
                              weight_decay=o["weight_decay"])
    epochs = a.epochs or meta["epochs"]
    batch = meta["batch"]
    params = sum(p.numel() for p in net.parameters())
    print(f"pytorch {torch.__version__}, {a.threads} threads: {n} windows of {c} x {w}, {k} classes, "
          f"{params} parameters, batch {batch}, {epochs} epochs", flush=True)
    total = 0.0
    for e in range(1, epochs + 1):
        t0 = time.perf_counter()
        perm = torch.randperm(n)
        net.train()
        loss_sum, right = 0.0, 0
        for i in range(0, n, batch):
            idx = perm[i:i + batch]
            xb, yb = x[idx], y[idx]
            opt.zero_grad(set_to_none=True)
            out = net(xb)
            loss = loss_fn(out, yb)
            loss.backward()
            opt.step()
            loss_sum += loss.item() * len(idx)
            right += (out.argmax(1) == yb).sum().item()
        dt = time.perf_counter() - t0
        total += dt
        print(f"epoch {e:3d}/{epochs}  loss {loss_sum / n:.4f}  acc {right / n:.4f} | {dt:.1f} s", flush=True)
        for g in opt.param_groups:  # rotorguard-train's lr_decay: epoch e runs at lr x decay^(e-1)
            g["lr"] = o["learning_rate"] * o.get("lr_decay", 1.0) ** e
    print(f"pytorch_seconds_per_epoch {total / epochs:.3f}")


if __name__ == "__main__":
    main()
