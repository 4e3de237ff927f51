"""Tabular Watkins Q(lambda) in pure Python on qnav's office world with color-RLPR, until the greedy
policy reaches the goal from all 20 starts (the paper's Sec. 5 set-up, as `qnav train` runs it).

    python python/examples/qlambda_office.py [--seed 0] [--episodes 20000] [--test-every 100]

The algorithm is the one in qnav's src/learn/qlambda.rs, line for line (Sutton & Barto 2nd ed.,
Sec. 12.10): replacing traces, cut after an exploratory action; epsilon 0.15, alpha 0.2,
gamma 0.98, lambda 0.9; ties between equal values broken at random. Observations are
``obs="key"``: one integer per (psi_a, psi'_b), so the table is a dict. Qualitative actions are the
environment's (``qualitative=True``): an action repeats until the observation changes.
Training episodes start as `qnav train`'s do (``reset()`` after one seeded reset); each greedy
test runs once from every world start in an environment of its own.
"""

from __future__ import annotations

import argparse
import time
from collections import defaultdict

import gymnasium as gym
import numpy as np

import qnav  # noqa: F401  (registers qnav/Office-v0)

ALPHA, GAMMA, LAMBDA, EPSILON, TRACE_MIN = 0.2, 0.98, 0.9, 0.15, 1e-4
ACTIONS = 3


def greedy(q: np.ndarray, rng: np.random.Generator) -> int:
    """An action of the largest value, ties at random."""
    best = np.flatnonzero(q == q.max())
    return int(best[0] if len(best) == 1 else rng.choice(best))


def choose(q: np.ndarray, rng: np.random.Generator) -> tuple[int, bool]:
    """Epsilon-greedy: (action, whether it is greedy)."""
    if rng.random() < EPSILON:
        a = int(rng.integers(ACTIONS))
        return a, bool(q[a] == q.max())
    return greedy(q, rng), True


def train_episode(env, table, rng, seed: int | None) -> str:
    """One episode of Watkins Q(lambda) (the run's first one with its seed); returns its outcome."""
    s, _ = env.reset(seed=seed)
    traces: dict[tuple[int, int], float] = {}
    a, _ = choose(table[s], rng)
    while True:
        s2, r, terminated, truncated, info = env.step(a)
        delta = r - table[s][a]
        traces[(s, a)] = 1.0  # replacing trace
        if not terminated:  # bootstrap unless the task ended (a truncation still bootstraps)
            delta += GAMMA * table[s2].max()
        step = ALPHA * delta
        for (ts, ta), z in traces.items():
            table[ts][ta] += step * z
        if terminated or truncated:
            return info["outcome"]
        a2, was_greedy = choose(table[s2], rng)
        if was_greedy:
            decay = GAMMA * LAMBDA
            traces = {k: z * decay for k, z in traces.items() if z * decay >= TRACE_MIN}
        else:
            traces.clear()  # Watkins: an exploratory action cuts every trace
        s, a = s2, a2


def test_all(env, table, rng, n_starts: int, seed: int | None) -> tuple[int, float]:
    """Greedy runs from every start: (successes, mean basic actions)."""
    successes, basic = 0, []
    for i in range(n_starts):
        s, _ = env.reset(seed=seed if i == 0 else None, options={"start": i})
        while True:
            q = table[s] if s in table else np.zeros(ACTIONS)
            s, _, terminated, truncated, info = env.step(greedy(q, rng))
            if terminated or truncated:
                successes += info["outcome"] == "goal"
                basic.append(info["episode_basic_actions"])
                break
    return successes, float(np.mean(basic))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--episodes", type=int, default=20000)
    ap.add_argument("--test-every", type=int, default=100)
    args = ap.parse_args()
    kw = dict(repr="color-rlpr", obs="key", backend="planar", dynamics="paper")
    env = gym.make("qnav/Office-v0", **kw)
    tester = gym.make("qnav/Office-v0", **kw)
    n_starts = len(env.unwrapped.settings.starts)
    rng = np.random.default_rng(args.seed)
    table: defaultdict[int, np.ndarray] = defaultdict(lambda: np.zeros(ACTIONS))
    t0 = time.perf_counter()
    goals = 0
    for episode in range(1, args.episodes + 1):
        goals += train_episode(env, table, rng, args.seed if episode == 1 else None) == "goal"
        if episode % args.test_every == 0:
            first_test = episode == args.test_every
            ok, mean_basic = test_all(tester, table, rng, n_starts, args.seed + 1 if first_test else None)
            print(
                f"episode {episode:6d}: test {ok:2d}/{n_starts}, mean {mean_basic:6.1f} basic actions; "
                f"{goals} training goals, {len(table)} states, {time.perf_counter() - t0:6.1f} s",
                flush=True,
            )
            if ok == n_starts:
                print(f"reached {n_starts}/{n_starts} after {episode} episodes in {time.perf_counter() - t0:.1f} s")
                return
    print(f"did not reach {n_starts}/{n_starts} in {args.episodes} episodes")


if __name__ == "__main__":
    main()
