"""Full-batch Rprop at NFQ's sizes: our compiled iRprop- against torch.optim.Rprop (also iRprop-) on one thread.

    python benchmarks/msl_rprop.py [--epochs 300]

Sizes: 3-10-10-1 on 9,100 and 26,900 patterns (rotate after 13 and 38
iterations, hints included), 8-20-20-1 on 17,500 (dribble after 34).
Prints microseconds per pattern-epoch.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from intertask.learners.nfq import MLP, irprop_minus


def torch_rprop(sizes, x, y, epochs):
    import torch

    torch.set_num_threads(1)  # the machine's 2 cores are shared
    layers = []
    for a, b in zip(sizes[:-1], sizes[1:]):
        layers += [torch.nn.Linear(a, b, dtype=torch.float64), torch.nn.Sigmoid()]
    net = torch.nn.Sequential(*layers)
    opt = torch.optim.Rprop(net.parameters(), lr=0.1, etas=(0.5, 1.2), step_sizes=(1e-6, 50.0))
    xt, yt = torch.from_numpy(x), torch.from_numpy(y)
    t0 = time.perf_counter()
    for _ in range(epochs):
        opt.zero_grad()
        loss = 0.5 * torch.mean((net(xt)[:, 0] - yt) ** 2)
        loss.backward()
        opt.step()
    return time.perf_counter() - t0


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--epochs", type=int, default=300)
    args = ap.parse_args()
    rng = np.random.default_rng(0)
    irprop_minus(MLP((3, 4, 4, 1), rng), rng.uniform(-1, 1, (5, 3)), rng.uniform(0, 1, 5), 1)  # compile
    for sizes, n in (((3, 10, 10, 1), 9100), ((3, 10, 10, 1), 26900), ((8, 20, 20, 1), 17500)):
        x, y = rng.uniform(-1, 1, (n, sizes[0])), rng.uniform(0, 1, n)
        t0 = time.perf_counter()
        irprop_minus(MLP(sizes, rng), x, y, args.epochs)
        ours = time.perf_counter() - t0
        theirs = torch_rprop(sizes, x, y, args.epochs)
        per = 1e6 / (n * args.epochs)
        print(f"{'-'.join(map(str, sizes)):>9} {n:>6} patterns: numba iRprop- {ours * per:.3f} us/pattern-epoch ({ours:.2f} s), "
              f"torch.optim.Rprop {theirs * per:.3f} us ({theirs:.2f} s)")


if __name__ == "__main__":
    main()
