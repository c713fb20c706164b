#!/usr/bin/python3
"""PyTorch reference for nn_bench: the same networks and training step, on CPU.

Run with Debian's interpreter and python3-torch (libopenblas0-openmp installed):
    /usr/bin/python3 benchmarks/torch_nn_bench.py [threads]
"""
import sys
import time

import torch
from torch import nn


def bench(net, in_dim, batch, seconds=3.0):
    opt = torch.optim.Adam(net.parameters(), lr=1e-3, weight_decay=1e-5)
    x = torch.rand(batch, in_dim) * 2 - 1

    def step():
        opt.zero_grad()
        y = net(x)
        (y.square().mean()).backward()
        opt.step()

    for _ in range(10):
        step()
    n, start = 0, time.perf_counter()
    while time.perf_counter() - start < seconds:
        step()
        n += 1
    return n * batch / (time.perf_counter() - start)


def main():
    threads = int(sys.argv[1]) if len(sys.argv) > 1 else 2
    torch.set_num_threads(threads)
    torch.manual_seed(0)
    encoder = nn.Sequential(
        nn.Linear(3, 64), nn.BatchNorm1d(64), nn.Tanh(),
        nn.Linear(64, 64), nn.BatchNorm1d(64), nn.Tanh(),
        nn.Linear(64, 16))
    trunk = nn.Sequential(
        nn.Linear(38, 256), nn.ReLU(), nn.Linear(256, 256), nn.ReLU(), nn.Linear(256, 1))
    print(f"torch {torch.__version__}, threads {threads}")
    print(f"RNetEncoderTrainStep batch 512: {bench(encoder, 3, 512) / 1e6:.3f} M samples/s")
    print(f"MLP256TrainStep batch 2048:    {bench(trunk, 38, 2048) / 1e3:.1f} k samples/s")


if __name__ == "__main__":
    main()
