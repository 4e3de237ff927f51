"""PPO (clipped, GAE) with PyTorch on qnav's office world, through the Rust vector environment.
For users who have PyTorch (``pip install torch``); not needed by the package or its tests.

    python python/examples/ppo_office.py [--num-envs 8] [--steps 2000000] [--seed 0]

Observations are ``obs="flat"``: the 7 landmark colours and the 11 RLPR bits, one-hot encoded
here; actions are qualitative (an action repeats until the observation changes), so each
decision is one of the paper's qualitative actions. The vector environment resets an
environment the step after it ended (Gymnasium's next-step autoreset): that step's transition
belongs to no episode and is masked out of the loss, and an ended step does not bootstrap.
"""

from __future__ import annotations

import argparse
import time

import gymnasium as gym
import numpy as np
import torch
from torch import nn

import qnav  # noqa: F401  (registers qnav/Office-v0)


def one_hot(obs: np.ndarray, nvec: np.ndarray) -> torch.Tensor:
    """Each MultiDiscrete component as a one-hot block, concatenated."""
    offsets = np.concatenate([[0], np.cumsum(nvec)[:-1]])
    x = torch.zeros(obs.shape[0], int(nvec.sum()))
    x.scatter_(1, torch.as_tensor(obs + offsets, dtype=torch.long), 1.0)
    return x


class Agent(nn.Module):
    """Separate policy and value MLPs."""

    def __init__(self, n_in: int, n_actions: int) -> None:
        super().__init__()

        def mlp(n_out: int, gain: float) -> nn.Sequential:
            layers = [nn.Linear(n_in, 128), nn.Tanh(), nn.Linear(128, 128), nn.Tanh(), nn.Linear(128, n_out)]
            for layer in layers:
                if isinstance(layer, nn.Linear):
                    nn.init.orthogonal_(layer.weight, np.sqrt(2))
                    nn.init.zeros_(layer.bias)
            nn.init.orthogonal_(layers[-1].weight, gain)
            return nn.Sequential(*layers)

        self.actor, self.critic = mlp(n_actions, 0.01), mlp(1, 1.0)

    def value(self, x: torch.Tensor) -> torch.Tensor:
        return self.critic(x).squeeze(-1)

    def act(self, x: torch.Tensor, action: torch.Tensor | None = None):
        dist = torch.distributions.Categorical(logits=self.actor(x))
        if action is None:
            action = dist.sample()
        return action, dist.log_prob(action), dist.entropy(), self.value(x)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--num-envs", type=int, default=8)
    ap.add_argument("--rollout", type=int, default=256, help="steps per environment per update")
    ap.add_argument("--steps", type=int, default=2_000_000, help="total environment steps")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--lr", type=float, default=2.5e-4)
    a = ap.parse_args()
    gamma, lam, clip, epochs, minibatches, ent_coef, vf_coef = 0.98, 0.95, 0.2, 4, 4, 0.01, 0.5
    torch.manual_seed(a.seed)

    envs = gym.make_vec("qnav/Office-v0", num_envs=a.num_envs, obs="flat", repr="color-rlpr")
    nvec = envs.single_observation_space.nvec
    agent = Agent(int(nvec.sum()), envs.single_action_space.n)
    opt = torch.optim.Adam(agent.parameters(), lr=a.lr, eps=1e-5)

    T, N = a.rollout, a.num_envs
    obs_buf = torch.zeros(T, N, int(nvec.sum()))
    act_buf, logp_buf, rew_buf, val_buf = (torch.zeros(T, N) for _ in range(4))
    done_buf = torch.zeros(T, N)  # the step ended its episode
    valid_buf = torch.zeros(T, N)  # the step was a real transition, not an autoreset

    obs, _ = envs.reset(seed=a.seed)
    x = one_hot(obs, nvec)
    was_done = np.zeros(N, dtype=bool)
    episodes, goals, t0 = 0, 0, time.time()
    for update in range(a.steps // (T * N)):
        for t in range(T):
            with torch.no_grad():
                action, logp, _, value = agent.act(x)
            obs_buf[t], act_buf[t], logp_buf[t], val_buf[t] = x, action, logp, value
            obs, reward, term, trunc, info = envs.step(action.numpy())
            valid_buf[t] = torch.as_tensor(~was_done, dtype=torch.float32)
            rew_buf[t] = torch.as_tensor(reward, dtype=torch.float32)
            # Truncation is treated as an end here too (a simplification: it is rare, 1,500
            # basic actions, and bootstrapping it would need the value of the final observation).
            done = np.logical_or(term, trunc)
            done_buf[t] = torch.as_tensor(done, dtype=torch.float32)
            episodes += int(done.sum())
            goals += int((info["outcome"] == "goal").sum())
            was_done = done
            x = one_hot(obs, nvec)

        with torch.no_grad():
            next_value = agent.value(x)
            adv = torch.zeros(T, N)
            last = torch.zeros(N)
            for t in reversed(range(T)):
                nv = next_value if t == T - 1 else val_buf[t + 1]
                # The step after an end is an autoreset: it is no transition and does not link the
                # ended step to the next episode's value.
                if t < T - 1:
                    last = last * valid_buf[t + 1]
                    nv = nv * valid_buf[t + 1]
                not_done = 1.0 - done_buf[t]
                delta = rew_buf[t] + gamma * nv * not_done - val_buf[t]
                last = delta + gamma * lam * not_done * last
                adv[t] = last
            ret = adv + val_buf

        mask = valid_buf.reshape(-1).bool()
        b_obs, b_act = obs_buf.reshape(T * N, -1)[mask], act_buf.reshape(-1)[mask]
        b_logp, b_adv, b_ret = logp_buf.reshape(-1)[mask], adv.reshape(-1)[mask], ret.reshape(-1)[mask]
        for _ in range(epochs):
            perm = torch.randperm(len(b_act))
            for mb in perm.chunk(minibatches):
                _, logp, ent, value = agent.act(b_obs[mb], b_act[mb].long())
                ratio = (logp - b_logp[mb]).exp()
                mb_adv = (b_adv[mb] - b_adv[mb].mean()) / (b_adv[mb].std() + 1e-8)
                pg = torch.max(-mb_adv * ratio, -mb_adv * ratio.clamp(1 - clip, 1 + clip)).mean()
                loss = pg + vf_coef * ((value - b_ret[mb]) ** 2).mean() - ent_coef * ent.mean()
                opt.zero_grad()
                loss.backward()
                nn.utils.clip_grad_norm_(agent.parameters(), 0.5)
                opt.step()
        steps = (update + 1) * T * N
        print(f"{steps:9d} steps: {episodes} episodes, {goals} goals, {steps / (time.time() - t0):,.0f} steps/s", flush=True)


if __name__ == "__main__":
    main()
