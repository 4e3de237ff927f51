#!/usr/bin/env python3
"""A goal-free `qnav transfer` study over many worlds, by world family (each generated kind, and
every other world as "imported maps"): per policy (training seed) its colliding share and its
explored share (the `explored` column: free cells a cell's runs explored) over the family's
worlds, then the mean and 95 % t interval over policies; the median world's colliding share
(every policy pooled) and how many worlds stay under 5 %.
usage: python3 scripts/transfer_families.py STUDY/transfer.csv..."""
import csv, sys, math, re, collections
T = {1: 12.706, 2: 4.303, 3: 3.182, 4: 2.776, 5: 2.571, 6: 2.447, 7: 2.365, 8: 2.306, 9: 2.262}
def fam(w):
    m = re.match(r'(.*)-(\d+)$', w)
    return m.group(1) if m and w.startswith('generated-') else 'imported maps'
def ci(xs):
    n = len(xs); m = sum(xs)/n
    sd = math.sqrt(sum((x-m)**2 for x in xs)/(n-1)); h = T.get(n - 1, 1.96)*sd/math.sqrt(n)
    return f'{100*m:.1f} % [{100*(m-h):.1f}, {100*(m+h):.1f}]'
for path in sys.argv[1:]:
    rows = list(csv.DictReader(open(path)))
    cols = rows[0].keys()
    d = collections.defaultdict(lambda: collections.defaultdict(list))
    for r in rows:
        n = int(r['runs']) if 'runs' in r else 20
        d[fam(r['world'])][r['training_seed']].append((float(r['collisions'])/n, float(r['explored'])))
    print(path)
    print('| worlds | n | colliding share, per policy [95 % t over 10 policies] | explored share | median world | worlds where under 5 % of runs collide |')
    print('|---|---|---|---|---|---|')
    for f in ['generated-corridors', 'generated-office', 'generated-maze', 'imported maps']:
        if f not in d: continue
        per = d[f]
        coll = [sum(c for c, _ in v)/len(v) for v in per.values()]
        expl = [sum(e for _, e in v)/len(v) for v in per.values()]
        nworlds = len({r['world'] for r in rows if fam(r['world']) == f})
        clean_pol = sum(1 for v in per.values() if all(c == 0 for c, _ in v))
        byworld = collections.defaultdict(lambda: [0.0, 0.0])
        for r in rows:
            if fam(r['world']) == f:
                byworld[r['world']][0] += float(r['collisions']); byworld[r['world']][1] += float(r['runs'])
        shares = sorted(c / n for c, n in byworld.values())
        below = sum(1 for x in shares if x < 0.05)
        med = shares[len(shares) // 2]
        print(f'| {f} | {nworlds} | {ci(coll)} | {ci(expl)} | {100*med:.1f} % | {below} of {len(shares)} |')
