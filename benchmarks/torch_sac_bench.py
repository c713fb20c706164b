#!/usr/bin/python3
"""PyTorch reference for sac_bench: the same networks and SAC update, on CPU.

Networks as the reference (go_fresh/model.py): obs and goal heads 7-64-64-16 with Tanh, a
Gaussian actor trunk 32-256-256 with mean and log-std layers, a twin critic with shared heads
and trunks 34-256-256-1; the update of go_fresh/sac.py (critic step, actor step on the updated
critic, Polyak update), fixed alpha.

Run with Debian's interpreter and python3-torch (libopenblas0-openmp installed):
    /usr/bin/python3 benchmarks/torch_sac_bench.py [threads]
"""
import math
import sys
import time

import torch
from torch import nn
import torch.nn.functional as F


def head(n_in):
    return nn.Sequential(nn.Linear(n_in, 64), nn.Tanh(), nn.Linear(64, 64), nn.Tanh(),
                         nn.Linear(64, 16))


class Actor(nn.Module):
    def __init__(self, obs, act):
        super().__init__()
        self.obs_head, self.goal_head = head(obs), head(obs)
        self.trunk = nn.Sequential(nn.Linear(32, 256), nn.ReLU(), nn.Linear(256, 256), nn.ReLU())
        self.mean, self.log_std = nn.Linear(256, act), nn.Linear(256, act)

    def sample(self, o, g):
        h = self.trunk(torch.cat([self.obs_head(o), self.goal_head(g)], 1))
        mean, log_std = self.mean(h), self.log_std(h).clamp(-20, 2)
        std = log_std.exp()
        normal = torch.distributions.Normal(mean, std)
        u = normal.rsample()
        a = torch.tanh(u)
        log_prob = (normal.log_prob(u) - torch.log(1 - a.pow(2) + 1e-6)).sum(1, keepdim=True)
        return a, log_prob


class Critic(nn.Module):
    def __init__(self, obs, act):
        super().__init__()
        self.obs_head, self.goal_head = head(obs), head(obs)
        def trunk():
            return nn.Sequential(nn.Linear(32 + act, 256), nn.ReLU(), nn.Linear(256, 256),
                                 nn.ReLU(), nn.Linear(256, 1))
        self.q1, self.q2 = trunk(), trunk()

    def forward(self, o, a, g):
        x = torch.cat([self.obs_head(o), self.goal_head(g), a], 1)
        return self.q1(x), self.q2(x)


def init(m):
    if isinstance(m, nn.Linear):
        nn.init.xavier_uniform_(m.weight, gain=1)
        nn.init.constant_(m.bias, 0)


def bench(batch, seconds=5.0):
    torch.manual_seed(0)
    obs, act = 7, 2
    actor, critic, target = Actor(obs, act), Critic(obs, act), Critic(obs, act)
    for net in (actor, critic):
        net.apply(init)
    target.load_state_dict(critic.state_dict())
    actor_opt = torch.optim.Adam(actor.parameters(), lr=3e-4)
    critic_opt = torch.optim.Adam(critic.parameters(), lr=3e-4)
    o, o2, g = (torch.rand(batch, obs) * 2 - 1 for _ in range(3))
    a = torch.rand(batch, act) * 2 - 1
    r, not_done = -torch.rand(batch, 1), torch.ones(batch, 1)
    gamma, alpha, tau = 0.9, 0.05, 0.005

    def update():
        with torch.no_grad():
            a2, lp2 = actor.sample(o2, g)
            q1t, q2t = target(o2, a2, g)
            y = r + not_done * gamma * (torch.min(q1t, q2t) - alpha * lp2)
        q1, q2 = critic(o, a, g)
        critic_loss = F.mse_loss(q1, y) + F.mse_loss(q2, y)
        critic_opt.zero_grad()
        critic_loss.backward()
        critic_opt.step()
        pi, lp = actor.sample(o, g)
        q1p, q2p = critic(o, pi, g)
        actor_loss = (alpha * lp - torch.min(q1p, q2p)).mean()
        actor_opt.zero_grad()
        actor_loss.backward()
        actor_opt.step()
        with torch.no_grad():
            for tp, p in zip(target.parameters(), critic.parameters()):
                tp.data.copy_(tp.data * (1 - tau) + p.data * tau)

    for _ in range(5):
        update()
    n, start = 0, time.perf_counter()
    while time.perf_counter() - start < seconds:
        update()
        n += 1
    return n / (time.perf_counter() - start)


def main():
    threads = int(sys.argv[1]) if len(sys.argv) > 1 else 2
    torch.set_num_threads(threads)
    for batch in (256, 2048):
        print(f"torch SAC update batch {batch} threads {threads}: {bench(batch):.1f} updates/s")


if __name__ == "__main__":
    main()
