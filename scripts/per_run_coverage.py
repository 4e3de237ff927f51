#!/usr/bin/env python3
"""Exploratory (not pre-registered): the share of a world's corridor regions that ONE run visits,
averaged over a policy's runs, then mean and 95 % t interval over training seeds. The
pre-registered coverage (the union over a policy's 20 runs) is near-trivial because the starts
already lie in almost every region; a single run's share says whether a run explores.
usage: python3 scripts/per_run_coverage.py REPRO_DIR WORLD_TOML... (a finished `qnav reproduce`
directory and the world files of its landmark-free evaluations, e.g. worlds/corridors.toml
worlds/unknown.toml); needs Python 3.11 (tomllib)."""
import json, sys, glob, os, math, tomllib

T975 = {1: 12.706, 2: 4.303, 3: 3.182, 4: 2.776, 5: 2.571, 6: 2.447, 7: 2.365, 8: 2.306, 9: 2.262}

def corridors(world_toml):
    w = tomllib.load(open(world_toml, 'rb'))
    return {r['name'] for r in w.get('regions', []) if r['kind'] == 'corridor'}

def ci(xs):
    n = len(xs); m = sum(xs) / n
    if n < 2: return m, m, m
    sd = math.sqrt(sum((x - m) ** 2 for x in xs) / (n - 1))
    h = T975.get(n - 1, 1.96) * sd / math.sqrt(n)
    return m, m - h, m + h

repro = sys.argv[1]
worlds = {os.path.basename(p)[:-5]: corridors(p) for p in sys.argv[2:]}
rows = {}
for f in sorted(glob.glob(f'{repro}/evals/*/*/seed-*/*.json')):
    exp, repr_, seed = f.split('/')[-4:-1]
    cell = os.path.basename(f)[:-5]
    world = cell.split('-')[0]
    if world not in worlds or '-off-nogoal-' not in cell:
        continue
    runs = json.load(open(f))['runs']
    share = [len(set(r['regions']) & worlds[world]) / len(worlds[world]) for r in runs]
    # one policy: its noise cells pooled
    key = (exp, repr_, world, cell.split('-off-nogoal-')[1].split('-noise')[0])
    rows.setdefault(key, {}).setdefault(seed, []).extend(share)
print('| experiment | representation | world | policy | seeds | corridor regions per run, mean [95 % t over seeds] | runs visiting every corridor |')
print('|---|---|---|---|---|---|---|')
for (exp, repr_, world, which), seeds in sorted(rows.items()):
    per_seed = [sum(v) / len(v) for v in seeds.values()]
    m, lo, hi = ci(per_seed)
    full = sum(1 for v in seeds.values() for x in v if x >= 1.0)
    total = sum(len(v) for v in seeds.values())
    print(f'| {exp} | {repr_} | {world} | {which} | {len(per_seed)} | {m:.2f} [{lo:.2f}, {hi:.2f}] | {full} of {total} |')
