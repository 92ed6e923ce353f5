#!/usr/bin/env python3
"""The work of `tsl bench` in PyTorch, for a side-by-side comparison on the same machine.

Each measurement mirrors one of `app/src/bench.rs` (same layer sizes, batch,
activations, losses and Adam settings); times are medians after 5 warm-up steps:

- cvae_step_ms: one optimiser step of the teacher cVAE at batch 4096 (encoder 10 -> 64, mean
  and log-std heads 64 -> 64 -> 2, decoder 2 + 5 -> 64 -> 64 -> 5, tanh), the loss of Eq. 3-4
  (mean Euclidean reconstruction error + 0.1 KL), Adam lr 1e-3 with L2 weight decay 1e-3.
- tsl_step_ms: one 1-step TSL step at batch 4096: a 4R student decoder 2 + 4 -> 64 -> 64 -> 4
  moves q' = q + dt a (dt 0.05), its FK gives the effector, and the loss is
  mean(exp(-10 d0) |d1 - d0|) against a precomputed teacher path (Eq. 8-10).
- infer64_us: one forward of a 9 -> 64 -> 64 -> 4 policy at batch 64, under no_grad.
- ppo_update_ms: the PPO update of one rollout of 8192 steps (64 games x 128 steps) of the
  Tennis 4R: actor 9 -> 64 -> 64 -> 4 with a state-independent log-std, critic
  9 -> 64 -> 64 -> 1, 4 epochs of 4 minibatches, the clipped surrogate and clipped value loss
  (value weight 0.5), normalised advantages, global gradient norm clipped to 0.5, Adam lr 3e-4.
- spatial_fk_ms: one forward and backward of the Panda's spatial FK (robots/panda.urdf,
  panda_link0 to panda_hand_tcp, 7 dof) at batch 4096 with pytorch-kinematics, float32: random q
  within the joint limits, loss sum(p) + sum(R) of the tool frame, q's gradient. The library's
  default backward (its analytical Jacobian) is what is timed.
- spatial_fk_check: the pose [p | R row-major] and that gradient at the same fixed
  configurations as tsl's, to show that both compute the same thing.

Prints one JSON object. `--threads N` sets torch's intra-op threads (2 by default, the
machine's cores).
"""

import argparse
import json
import math
import pathlib
import statistics
import time

import torch
from torch import nn

WARMUP = 5


def mlp(widths):
    layers = []
    for i in range(len(widths) - 1):
        layers.append(nn.Linear(widths[i], widths[i + 1]))
        if i < len(widths) - 2:
            layers.append(nn.Tanh())
    return nn.Sequential(*layers)


def median_ms(step, steps):
    times = []
    for i in range(WARMUP + steps):
        start = time.perf_counter()
        step()
        if i >= WARMUP:
            times.append((time.perf_counter() - start) * 1e3)
    return statistics.median(times)


class Cvae(nn.Module):
    def __init__(self, state=5, action=5, latent=2):
        super().__init__()
        self.encoder = nn.Linear(state + action, 64)
        self.mean_head = mlp([64, 64, latent])
        self.log_std_head = mlp([64, 64, latent])
        self.decoder = mlp([latent + state, 64, 64, action])

    def forward(self, s, a, noise):
        h = torch.tanh(self.encoder(torch.cat([s, a], 1)))
        mean, log_std = self.mean_head(h), self.log_std_head(h)
        z = mean + log_std.exp() * noise
        return self.decoder(torch.cat([z, s], 1)), mean, log_std


def bench_cvae(steps, batch=4096):
    model = Cvae()
    opt = torch.optim.Adam(model.parameters(), lr=1e-3, weight_decay=1e-3)
    s, a = torch.rand(batch, 5) * 2 - 1, torch.rand(batch, 5) * 2 - 1

    def step():
        noise = torch.randn(batch, 2)
        rebuilt, mean, log_std = model(s, a, noise)
        reconstruction = ((rebuilt - a).square().sum(1) + 1e-12).sqrt().mean()
        log_var = 2 * log_std
        kl = 0.5 * (log_var.exp() + mean.square() - log_var - 1).sum(1).mean()
        loss = reconstruction + 0.1 * kl
        opt.zero_grad(set_to_none=True)
        loss.backward()
        opt.step()

    return median_ms(step, steps)


def effector(q, links):
    theta = torch.cumsum(q, 1)
    return torch.stack([(links * theta.cos()).sum(1), (links * theta.sin()).sum(1)], 1)


def bench_tsl(steps, batch=4096):
    links = torch.full((4,), 0.25)
    student = mlp([2 + 4, 64, 64, 4])
    opt = torch.optim.Adam(student.parameters(), lr=1e-3, weight_decay=1e-3)
    q0 = torch.rand(batch, 4) * 2 - 1
    z = torch.randn(batch, 2)
    teacher0 = effector(q0, links) + 0.01 * torch.randn(batch, 2)
    teacher1 = teacher0 + 0.02 * torch.randn(batch, 2)

    def step():
        d0 = ((effector(q0, links) - teacher0).square().sum(1, keepdim=True) + 1e-12).sqrt()
        q1 = q0 + 0.05 * student(torch.cat([z, q0], 1))
        d1 = ((effector(q1, links) - teacher1).square().sum(1, keepdim=True) + 1e-12).sqrt()
        loss = (torch.exp(-10.0 * d0.detach()) * (d1 - d0).abs()).mean()
        opt.zero_grad(set_to_none=True)
        loss.backward()
        opt.step()

    return median_ms(step, steps)


def bench_infer(steps=200):
    policy = mlp([9, 64, 64, 4])
    x = torch.rand(64, 9) * 2 - 1

    def step():
        with torch.no_grad():
            policy(x).numpy()

    return median_ms(step, steps) * 1e3


def bench_ppo_update(steps, games=64, horizon=128, epochs=4, minibatches=4):
    obs_dim, act_dim = 9, 4
    actor, critic = mlp([obs_dim, 64, 64, act_dim]), mlp([obs_dim, 64, 64, 1])
    log_std = nn.Parameter(torch.full((act_dim,), -0.5))
    params = list(actor.parameters()) + list(critic.parameters()) + [log_std]
    opt = torch.optim.Adam(params, lr=3e-4, eps=1e-5)
    n = games * horizon
    obs, actions = torch.randn(n, obs_dim), torch.randn(n, act_dim)
    old_logp, advantages = torch.randn(n), torch.randn(n)
    returns, old_values = torch.randn(n), torch.randn(n)
    size = n // minibatches

    def update():
        for _ in range(epochs):
            order = torch.randperm(n)
            for m in range(minibatches):
                idx = order[m * size:(m + 1) * size]
                mean = actor(obs[idx])
                logp = (-0.5 * ((actions[idx] - mean) / log_std.exp()).square() - log_std
                        - 0.5 * math.log(2 * math.pi)).sum(1)
                ratio = (logp - old_logp[idx]).exp()
                adv = advantages[idx]
                adv = (adv - adv.mean()) / (adv.std() + 1e-8)
                policy_loss = torch.max(-adv * ratio, -adv * ratio.clamp(0.8, 1.2)).mean()
                value = critic(obs[idx]).squeeze(1)
                clipped = old_values[idx] + (value - old_values[idx]).clamp(-0.2, 0.2)
                value_loss = 0.5 * torch.max((value - returns[idx]).square(),
                                             (clipped - returns[idx]).square()).mean()
                loss = policy_loss + 0.5 * value_loss
                opt.zero_grad(set_to_none=True)
                loss.backward()
                nn.utils.clip_grad_norm_(params, 0.5)
                opt.step()

    return median_ms(update, steps)


PANDA = pathlib.Path(__file__).resolve().parent.parent / "robots" / "panda.urdf"


def panda_chain():
    import pytorch_kinematics as pk

    chain = pk.build_serial_chain_from_urdf(PANDA.read_bytes(), end_link_name="panda_hand_tcp",
                                            root_link_name="panda_link0")
    return chain.to(dtype=torch.float32, device="cpu")


def fk_forward_backward(chain, q):
    q = q.clone().requires_grad_(True)
    m = chain.forward_kinematics(q).get_matrix()
    p, r = m[:, :3, 3], m[:, :3, :3]
    (p.sum() + r.sum()).backward()
    return torch.cat([p, r.reshape(-1, 9)], 1).detach(), q.grad


def bench_spatial_fk(steps, batch=4096):
    chain = panda_chain()
    lo, hi = (torch.tensor(v, dtype=torch.float32) for v in chain.get_joint_limits())
    q = lo + (hi - lo) * torch.rand(batch, len(lo))
    return median_ms(lambda: fk_forward_backward(chain, q), steps)


def spatial_fk_check(rows=4):
    """Joint j of row k at fraction (0.13 + 0.37 k + 0.61 j) mod 1 of its span, as in tsl."""
    chain = panda_chain()
    lo, hi = chain.get_joint_limits()
    q = [[lo[j] + (hi[j] - lo[j]) * ((0.13 + 0.37 * k + 0.61 * j) % 1.0) for j in range(len(lo))]
         for k in range(rows)]
    pose, grad = fk_forward_backward(chain, torch.tensor(q, dtype=torch.float32))
    return {"q": q, "pose": pose.tolist(), "grad": grad.tolist()}


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=30)
    parser.add_argument("--threads", type=int, default=2)
    args = parser.parse_args()
    torch.set_num_threads(args.threads)
    torch.manual_seed(0)
    result = {
        "device": f"torch {torch.__version__} cpu, {args.threads} threads",
        "cvae_step_ms": bench_cvae(args.steps),
        "tsl_step_ms": bench_tsl(args.steps),
        "infer64_us": bench_infer(),
        "ppo_update_ms": bench_ppo_update(max(3, args.steps // 10)),
        "spatial_fk_ms": bench_spatial_fk(args.steps),
        "spatial_fk_check": spatial_fk_check(),
        "steps": args.steps,
    }
    print(json.dumps(result))


if __name__ == "__main__":
    main()
