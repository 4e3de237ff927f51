#!/usr/bin/env python3
"""Tables of a `qnav transfer` study with the training seed as the unit: each policy's share over
its cell's runs (every noise seed and world pooled), then the mean and 95 % t interval over the
policies of a representation.

  sweep STUDY/transfer.csv...     representations (and backends) by the swept field's values or
                                  the test profiles: success [95 % t] and colliding share; the
                                  first value where the best representation a field reaches is
                                  under 50 % is named
  families STUDY/transfer.csv...  a goal-free study over many worlds, by world family (each
                                  generated kind, every other world "imported maps"): colliding
                                  and explored shares, the median world, worlds under 5 %

usage: python3 scripts/transfer_tables.py sweep|families CSV..."""
import collections, csv, math, re, sys

T = {1: 12.706, 2: 4.303, 3: 3.182, 4: 2.776, 5: 2.571, 6: 2.447, 7: 2.365, 8: 2.306, 9: 2.262}
BEFORE_SWEEP, AFTER_SWEEP = 'profile', 'noise_seed'


def mean_ci(xs):
    n = len(xs)
    m = sum(xs) / n
    if n < 2:
        return m, m, m
    sd = math.sqrt(sum((x - m) ** 2 for x in xs) / (n - 1))
    h = T.get(n - 1, 1.96) * sd / math.sqrt(n)
    return m, m - h, m + h


def pct(xs, unit=' %'):
    m, lo, hi = mean_ci(xs)
    return f'{100*m:.1f}{unit} [{100*lo:.1f}, {100*hi:.1f}]'


def per_policy(rows, key):
    """{key(row): {training policy: (successes, collisions, runs)}}, noise seeds pooled."""
    d = collections.defaultdict(lambda: collections.defaultdict(lambda: [0, 0, 0]))
    for r in rows:
        c = d[key(r)][r['policy']]
        c[0] += int(r['successes']); c[1] += int(r['collisions']); c[2] += int(r['runs'])
    return d


def sweep(path):
    rows = list(csv.DictReader(open(path)))
    cols = list(rows[0].keys())
    fields = cols[cols.index(BEFORE_SWEEP) + 1:cols.index(AFTER_SWEEP)]
    varies = lambda c: len({r[c] for r in rows}) > 1
    col_keys = ([BEFORE_SWEEP] if varies(BEFORE_SWEEP) else []) + fields
    row_keys = ['repr'] + (['backend'] if varies('backend') else [])
    values = list(dict.fromkeys(tuple(r[c] for c in col_keys) for r in rows))
    reprs = list(dict.fromkeys(tuple(r[c] for c in row_keys) for r in rows))
    d = per_policy(rows, lambda r: (tuple(r[c] for c in row_keys), tuple(r[c] for c in col_keys)))
    npol = {len(d[(k, v)]) for k in reprs for v in values if (k, v) in d}
    print(f'{path}: {", ".join(col_keys)}: success, % [95 % t over {"/".join(map(str, sorted(npol)))} policies] (colliding share, %)')
    print('| ' + ' | '.join(row_keys) + ' | ' + ' | '.join(','.join(v) for v in values) + ' |')
    print('|' + '---|' * (len(row_keys) + len(values)))
    # A representation a field does not reach (coordinates read no lidar) has the same cells at
    # every value; the 50 % mark is about the best of those it reaches.
    reached = {k for k in reprs if len({tuple(sorted((p, tuple(c)) for p, c in d[(k, v)].items())) for v in values if (k, v) in d}) > 1}
    best = collections.defaultdict(float)
    for k in reprs:
        cells = []
        for v in values:
            pol = d.get((k, v))
            if not pol:
                cells.append('')
                continue
            succ = [s / n for s, _, n in pol.values()]
            coll = sum(c for _, c, _ in pol.values()) / sum(n for _, _, n in pol.values())
            if k in reached:
                best[v] = max(best[v], sum(succ) / len(succ))
            cells.append(f'{pct(succ, "")} ({100*coll:.1f})')
        print('| ' + ' | '.join(k) + ' | ' + ' | '.join(cells) + ' |')
    under = [v for v in values if best[v] < 0.5 - 1e-9]
    unreached = [' '.join(k) for k in reprs if k not in reached]
    print('not reached by the field: ' + (', '.join(unreached) or 'none'))
    print('best representation it reaches under 50 % from: ' + (','.join(under[0]) if under else 'never (the sweep reached its end)'))
    print()


def family(world):
    m = re.match(r'(.*)-(\d+)$', world)
    return m.group(1) if m and world.startswith('generated-') else 'imported maps'


def families(path):
    rows = list(csv.DictReader(open(path)))
    d = collections.defaultdict(lambda: collections.defaultdict(list))
    for r in rows:
        d[family(r['world'])][r['training_seed']].append((float(r['collisions']) / int(r['runs']), float(r['explored'])))
    print(path)
    print('| worlds | n | colliding share, per policy [95 % t over 10 policies] | explored share | median world | worlds where under 5 % of runs collide |')
    print('|---|---|---|---|---|---|')
    for f in ['generated-corridors', 'generated-office', 'generated-maze', 'imported maps']:
        if f not in d:
            continue
        per = d[f]
        coll = [sum(c for c, _ in v) / len(v) for v in per.values()]
        expl = [sum(e for _, e in v) / len(v) for v in per.values()]
        byworld = collections.defaultdict(lambda: [0.0, 0.0])
        for r in rows:
            if family(r['world']) == f:
                byworld[r['world']][0] += float(r['collisions']); byworld[r['world']][1] += float(r['runs'])
        shares = sorted(c / n for c, n in byworld.values())
        below = sum(1 for x in shares if x < 0.05)
        print(f'| {f} | {len(shares)} | {pct(coll)} | {pct(expl)} | {100*shares[len(shares)//2]:.1f} % | {below} of {len(shares)} |')


if __name__ == '__main__':
    if len(sys.argv) < 3 or sys.argv[1] not in ('sweep', 'families'):
        sys.exit(__doc__)
    for p in sys.argv[2:]:
        (sweep if sys.argv[1] == 'sweep' else families)(p)
