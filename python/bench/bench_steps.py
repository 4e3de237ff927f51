"""Steps per second of qnav's Gymnasium environments against the native Rust loop, in one run.

Every Python loop has a native twin doing exactly the same work: the same settings, seeds and
action sequence give the same trajectories (qnav is deterministic), so the difference in time is
what the Python layer costs. Medians over repeats; ratios are within one run (the machine's load
moves single figures, much less their ratios).

    pip install ./python            # a release build: the figures mean nothing for a debug one
    python python/bench/bench_steps.py [--repeats 5] [--steps 3000] [--json out.json]

Reported: the single environment (``QnavEnv`` itself and through ``gymnasium.make``'s wrappers),
qualitative and one-basic-action steps, with its Python overhead per step; the vector
environment at N = 1, 2, 8 against the native loop stepping the same N environments one after
another on one thread (per environment step; below 1x the vector is faster than native, as it
steps on several cores). Wall-clock medians, and for the single environment's overhead also
the calling thread's CPU time, which a loaded machine moves less (waiting for a core is not
counted). Neither is repeatable to better than a few microseconds on a shared machine; the
instruction count under callgrind is (python/README.md).
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import time

# numpy's BLAS threads would otherwise spin on the same cores (and count in the CPU times).
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import gymnasium as gym  # noqa: E402
import numpy as np  # noqa: E402

import qnav  # noqa: E402
from qnav import _native  # noqa: E402

SEED = 0


def single_python(env, actions) -> tuple[float, float]:
    """The single-environment loop: step; reset as soon as an episode ends. (wall s, CPU s)"""
    env.reset(seed=SEED)
    step, reset = env.step, env.reset
    t0, c0 = time.perf_counter(), time.thread_time()
    for a in actions:
        _, _, term, trunc, _ = step(a)
        if term or trunc:
            reset()
    return time.perf_counter() - t0, time.thread_time() - c0


def native(settings, seeds, actions, next_step) -> tuple[int, float, float]:
    """The native loop: (steps, wall s, CPU s). The CPU time includes building the environments
    (about a millisecond each, against seconds of stepping)."""
    c0 = time.thread_time()
    steps, _, wall = _native.loop_steps(settings, seeds, actions, next_step)
    return steps, wall, time.thread_time() - c0


def vector_python(vec, actions) -> float:
    """The vector loop: one row of actions per call (next-step autoreset inside)."""
    vec.reset(seed=SEED)
    t0 = time.perf_counter()
    for row in actions:
        vec.step(row)
    return time.perf_counter() - t0


def median(xs):
    return statistics.median(xs)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--steps", type=int, default=3000, help="steps per single-environment repeat")
    ap.add_argument("--world", default="office")
    ap.add_argument("--json", help="also write the figures here")
    args = ap.parse_args()
    rng = np.random.default_rng(1)
    results: dict[str, dict] = {}

    for qualitative in (True, False):
        kw = dict(world=args.world, qualitative=qualitative)
        raw = qnav.QnavEnv(**kw)
        made = gym.make("qnav/Nav-v0", **kw)
        actions = [int(a) for a in rng.integers(0, 3, size=args.steps)]
        column = [[a] for a in actions]
        t = {k: [] for k in ("native", "raw", "made", "native_cpu", "raw_cpu", "made_cpu")}
        for _ in range(args.repeats):
            steps, wall, cpu = native(raw.settings, [SEED], column, False)
            t["native"].append(wall / steps)
            t["native_cpu"].append(cpu / steps)
            for key, env in (("raw", raw), ("made", made)):
                wall, cpu = single_python(env, actions)
                t[key].append(wall / steps)
                t[key + "_cpu"].append(cpu / steps)
        name = "single, qualitative" if qualitative else "single, one basic action per step"
        m = {k: median(v) for k, v in t.items()}
        results[name] = {
            "native_steps_per_s": 1 / m["native"],
            "python_steps_per_s": 1 / m["raw"],
            "gym_make_steps_per_s": 1 / m["made"],
            "ratio_python_to_native": m["raw"] / m["native"],
            "python_overhead_us_per_step": (m["raw"] - m["native"]) * 1e6,
            "python_overhead_cpu_us_per_step": (m["raw_cpu"] - m["native_cpu"]) * 1e6,
            "gym_make_overhead_cpu_us_per_step": (m["made_cpu"] - m["native_cpu"]) * 1e6,
        }

    for n_envs in (1, 2, 8):
        rows = max(args.steps // n_envs, 200)
        actions = rng.integers(0, 3, size=(rows, n_envs))
        vec = qnav.QnavVectorEnv(world=args.world, num_envs=n_envs)
        settings = vec.settings
        seeds = [SEED + i for i in range(n_envs)]
        listed = actions.tolist()
        t_native, t_vec = [], []
        for _ in range(args.repeats):
            steps, wall, _ = native(settings, seeds, listed, True)
            t_native.append(wall / steps)
            t_vec.append(vector_python(vec, actions) / steps)
        nat, v = median(t_native), median(t_vec)
        results[f"vector, N = {n_envs}"] = {
            "native_steps_per_s": 1 / nat,
            "vector_env_steps_per_s": 1 / v,
            "ratio_vector_to_native_per_step": v / nat,
        }

    print(f"qnav {qnav.__version__}, {args.world}, color-rlpr, planar, paper dynamics; "
          f"medians of {args.repeats} repeats; {platform.processor() or platform.machine()}")
    for name, r in results.items():
        cells = ", ".join(
            f"{k} {v:,.3g}" if not k.endswith("per_s") else f"{k} {v:,.0f}" for k, v in r.items()
        )
        print(f"{name}: {cells}")
    if args.json:
        with open(args.json, "w") as f:
            json.dump(results, f, indent=2)


if __name__ == "__main__":
    main()
