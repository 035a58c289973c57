#!/usr/bin/env python3
"""fisx's default networks in PyTorch, for timing side by side with `fisx bench`.

The predictor follows ../shared/reference/architecture.md as fisx builds it (src/models/predictor):
Enc (three 4x4 stride-2 conv blocks, then a 3x3 conv head to a 32 x 8 x 8 state, or a fourth block
and a 4x4 conv to a 128-vector), Act (an MLP from the 3-value action), Fuse (two 1x1 convs), Dec
(transposed convs with skips) and, for the stochastic models, a ConvLSTM / LSTM prior and
posterior. The critic is V_hat: four 4x4 stride-2 conv blocks to 4 x 4, Linear(2048, 256),
LeakyReLU, Linear(256, 1) (src/models/trunk.rs). Each prints one JSON line with the same keys as
`fisx bench --json` (params, iteration_s_median, iteration_s_min; images_per_s for the critic).
`matmul` times a 1024^3 fp32 matrix product instead, best of the iterations, as the first line of
`fisx bench --ops --json` does (gflops): the rate each program's products are read against.

    python3 bench/torch_models.py predictor --state conv --stochastic --batch 32 --frames 5 --threads 2
    python3 bench/torch_models.py critic --batch 128 --threads 2
    python3 bench/torch_models.py matmul --threads 2
"""
import argparse
import json
import statistics
import time

import torch
import torch.nn as nn
import torch.nn.functional as F


def down(i, o):
    return nn.Sequential(nn.Conv2d(i, o, 4, 2, 1), nn.BatchNorm2d(o), nn.LeakyReLU(0.2))


def up(i, o, last=False):
    if last:
        return nn.Sequential(nn.ConvTranspose2d(i, o, 4, 2, 1), nn.Sigmoid())
    return nn.Sequential(nn.ConvTranspose2d(i, o, 4, 2, 1), nn.BatchNorm2d(o), nn.LeakyReLU(0.2))


class Encoder(nn.Module):
    def __init__(self, nf, state, cs, g):
        super().__init__()
        self.e1, self.e2, self.e3 = down(3, nf), down(nf, 2 * nf), down(2 * nf, 4 * nf)
        if state == "conv":
            self.head = nn.Sequential(nn.Conv2d(4 * nf, cs, 3, 1, 1), nn.BatchNorm2d(cs), nn.Tanh())
        else:
            self.head = nn.Sequential(
                down(4 * nf, 8 * nf), nn.Conv2d(8 * nf, g, 4, 1, 0), nn.BatchNorm2d(g), nn.Tanh()
            )

    def forward(self, x):
        h1 = self.e1(x)
        h2 = self.e2(h1)
        h3 = self.e3(h2)
        return self.head(h3), (h1, h2, h3)


class Decoder(nn.Module):
    def __init__(self, nf, state, cs, g):
        super().__init__()
        if state == "conv":
            self.stem, c_in = nn.Identity(), cs
        else:
            self.stem = nn.Sequential(
                nn.ConvTranspose2d(g, 8 * nf, 4, 1, 0), nn.BatchNorm2d(8 * nf), nn.LeakyReLU(0.2), up(8 * nf, 4 * nf)
            )
            c_in = 4 * nf
        self.d3, self.d2, self.d1 = up(c_in + 4 * nf, 2 * nf), up(4 * nf, nf), up(2 * nf, 3, last=True)

    def forward(self, h, skips):
        h1, h2, h3 = skips
        d = self.d3(torch.cat([self.stem(h), h3], 1))
        d = self.d2(torch.cat([d, h2], 1))
        return self.d1(torch.cat([d, h1], 1))


class Cell(nn.Module):
    """An LSTM cell whose four gates come from one conv (conv state) or linear layer over
    [input, hidden], with a single bias, as fisx builds it."""

    def __init__(self, conv, i, h):
        super().__init__()
        self.gates = nn.Conv2d(i + h, 4 * h, 3, 1, 1) if conv else nn.Linear(i + h, 4 * h)

    def forward(self, x, state):
        hx, cx = state
        i, f, o, g = torch.chunk(self.gates(torch.cat([x, hx], 1)), 4, 1)
        cx = torch.sigmoid(f) * cx + torch.sigmoid(i) * torch.tanh(g)
        hx = torch.sigmoid(o) * torch.tanh(cx)
        return hx, (hx, cx)


class Gaussian(nn.Module):
    """The prior or the posterior: a recurrent cell, then mean and log-variance heads."""

    def __init__(self, conv, i, h, zc):
        super().__init__()
        self.conv = conv
        if conv:
            self.cell, self.mu, self.lv = Cell(True, i, h), nn.Conv2d(h, zc, 3, 1, 1), nn.Conv2d(h, zc, 3, 1, 1)
        else:
            self.emb, self.cell = nn.Linear(i, h), Cell(False, h, h)
            self.mu, self.lv = nn.Linear(h, zc), nn.Linear(h, zc)

    def forward(self, x, state):
        out, state = self.cell(x if self.conv else self.emb(x.flatten(1)), state)
        return self.mu(out), self.lv(out), state


class Predictor(nn.Module):
    def __init__(self, nf, state, stochastic, cs=32, g=128, ac=8, zc=8, hid=None):
        super().__init__()
        self.conv, self.stochastic, self.ac, self.zc = state == "conv", stochastic, ac, zc
        self.hid = hid or (32 if self.conv else 128)
        self.hw = 8 if self.conv else 1
        self.enc, self.dec = Encoder(nf, state, cs, g), Decoder(nf, state, cs, g)
        sdim = cs if self.conv else g
        self.act = nn.Sequential(
            nn.Linear(3, 32), nn.Tanh(), nn.Linear(32, 32), nn.Tanh(), nn.Linear(32, ac * self.hw * self.hw), nn.Tanh()
        )
        if stochastic:
            self.prior = Gaussian(self.conv, sdim, self.hid, zc)
            self.post = Gaussian(self.conv, sdim, self.hid, zc)
        zin = zc if stochastic else 0
        self.fuse = nn.Sequential(nn.Conv2d(sdim + ac + zin, sdim, 1), nn.Tanh(), nn.Conv2d(sdim, sdim, 1), nn.Tanh())

    def zero_state(self, b):
        shape = (b, self.hid, self.hw, self.hw) if self.conv else (b, self.hid)
        return torch.zeros(shape), torch.zeros(shape)

    def loss(self, frames, actions, beta):
        steps, b = frames.shape[0], frames.shape[1]
        if self.stochastic:
            sp, sq = self.zero_state(b), self.zero_state(b)
        total = 0.0
        for t in range(1, steps):
            h, skips = self.enc(frames[t - 1])
            parts = [h, self.act(actions[t - 1]).view(b, self.ac, self.hw, self.hw)]
            if self.stochastic:
                ht, _ = self.enc(frames[t])
                mu, lv, sq = self.post(ht, sq)
                mup, lvp, sp = self.prior(h, sp)
                z = mu + torch.randn_like(mu) * torch.exp(0.5 * lv)
                parts.append(z.view(b, self.zc, self.hw, self.hw))
                kl = (lvp - lv) / 2 + (torch.exp(lv) + (mu - mup) ** 2) / (2 * torch.exp(lvp)) - 0.5
                total = total + beta * kl.sum() / b
            pred = self.dec(self.fuse(torch.cat(parts, 1)), skips)
            total = total + F.l1_loss(pred, frames[t])
        return total


class Critic(nn.Module):
    def __init__(self, nf=16, hidden=256):
        super().__init__()
        self.trunk = nn.Sequential(down(3, nf), down(nf, 2 * nf), down(2 * nf, 4 * nf), down(4 * nf, 8 * nf))
        self.fc1, self.fc2 = nn.Linear(8 * nf * 16, hidden), nn.Linear(hidden, 1)

    def forward(self, x):
        return self.fc2(F.leaky_relu(self.fc1(self.trunk(x).flatten(1)), 0.2))


def timed(iters, step):
    times = []
    for it in range(iters + 1):
        t0 = time.perf_counter()
        step()
        if it > 0:
            times.append(time.perf_counter() - t0)
    return statistics.median(times), min(times)


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("net", choices=["predictor", "critic", "matmul"])
    p.add_argument("--state", choices=["conv", "linear"], default="conv")
    p.add_argument("--stochastic", action="store_true")
    p.add_argument("--nf", type=int, default=16)
    p.add_argument("--batch", type=int, default=32)
    p.add_argument("--frames", type=int, default=5)
    p.add_argument("--threads", type=int, default=2)
    p.add_argument("--iters", type=int, default=5)
    a = p.parse_args()
    torch.set_num_threads(a.threads)
    torch.manual_seed(0)
    out = {"nf": a.nf, "batch": a.batch, "threads": a.threads, "torch": torch.__version__}
    if a.net == "matmul":
        side = 1024
        x, y = torch.rand(side, side), torch.rand(side, side)
        _, fastest = timed(max(a.iters, 3), lambda: torch.mm(x, y))
        print(json.dumps({"layer": "matmul", "m": side, "n": side, "k": side, "threads": a.threads,
                          "torch": torch.__version__, "gflops": 2 * side ** 3 / fastest / 1e9}))
        return
    if a.net == "predictor":
        m = Predictor(a.nf, a.state, a.stochastic)
        frames, actions = torch.rand(a.frames, a.batch, 3, 64, 64), torch.randn(a.frames, a.batch, 3) * 0.1
        opt = torch.optim.Adam(m.parameters(), 1e-3)

        def step():
            opt.zero_grad()
            m.loss(frames, actions, 1e-4).backward()
            opt.step()

        out.update(model=f"{'stoch' if a.stochastic else 'det'}-{a.state}", frames=a.frames)
    else:
        m = Critic(a.nf)
        images, target = torch.rand(a.batch, 3, 64, 64), torch.rand(a.batch, 1)
        opt = torch.optim.Adam(m.parameters(), 1e-3)

        def step():
            opt.zero_grad()
            F.l1_loss(m(images), target).backward()
            opt.step()

        out.update(model="critic")
    median, fastest = timed(a.iters, step)
    # Trainable parameters only: BatchNorm's running statistics are buffers.
    out.update(params=sum(t.numel() for t in m.parameters()), iteration_s_median=median, iteration_s_min=fastest)
    if a.net == "critic":
        out["images_per_s"] = a.batch / median
    print(json.dumps(out))


if __name__ == "__main__":
    main()
