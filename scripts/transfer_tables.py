#!/usr/bin/env python3
"""Tables of a `qnav transfer` study with the training seed as the unit: each policy's share over
its cell's runs (every noise seed and world pooled), then the mean and 95 % t interval over the
policies of a representation.

  sweep STUDY/transfer.csv...     representations (and training profiles, backends) by the swept
                                  field's values or the test profiles: success [95 % t] and
                                  colliding share; the first value where the best representation
                                  a field reaches is under 50 % is named
  families STUDY/transfer.csv...  a goal-free study over many worlds, by world family (each
                                  generated kind, every other world "imported maps"): colliding
                                  and explored shares, the median world, worlds under 5 %
  compare OLD.csv NEW.csv...      the same study measured twice (pairs of files: before and after
                                  a change that moves results): per cell, whether the two 95 % t
                                  intervals over policies overlap; the cells unchanged, the mean
                                  change over all cells and the largest

usage: python3 scripts/transfer_tables.py sweep|families|compare CSV..."""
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


def row_columns(rows, cols, always=()):
    """What tells a study's policies apart beside the test: the representation, and the training
    profile (a study that trains its policies, the train-under/test-under matrix) and the backend
    where they vary or are named in `always`."""
    return ['repr'] + [c for c in ('trained_under', 'backend')
                       if c in cols and (c in always or len({r[c] for r in rows}) > 1)]


def sweep(path):
    rows = list(csv.DictReader(open(path)))
    cols = list(rows[0].keys())
    fields = cols[cols.index(BEFORE_SWEEP) + 1:cols.index(AFTER_SWEEP)]
    varies = lambda c: len({r[c] for r in rows}) > 1
    col_keys = ([BEFORE_SWEEP] if varies(BEFORE_SWEEP) else []) + fields
    row_keys = row_columns(rows, cols)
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


def cells(path):
    """{(repr[, trained under, backend], profile, swept values...): (mean, low, high)} of success over policies,
    the policy named by its path from `runs/` on (so that two checkouts' studies compare)."""
    rows = list(csv.DictReader(open(path)))
    cols = list(rows[0].keys())
    keys = row_columns(rows, cols, always=('backend',)) + [BEFORE_SWEEP] + cols[cols.index(BEFORE_SWEEP) + 1:cols.index(AFTER_SWEEP)]
    for r in rows:
        r['policy'] = re.sub(r'^.*?(?=runs/)', '', r['policy'])
    d = per_policy(rows, lambda r: tuple(r[c] for c in keys))
    return {k: mean_ci([s / n for s, _, n in v.values()]) for k, v in d.items()}


def compare(pairs):
    changes, overlaps = [], 0
    for old, new in pairs:
        a, b = cells(old), cells(new)
        if a.keys() != b.keys():
            sys.exit(f'{old} and {new} do not hold the same cells')
        moved = [(b[k][0] - a[k][0], k) for k in a]
        overlap = sum(1 for k in a if b[k][1] <= a[k][2] + 1e-12 and a[k][1] <= b[k][2] + 1e-12)
        same = sum(1 for k in a if a[k] == b[k])
        changes += [d for d, _ in moved]
        overlaps += overlap
        d, k = max(moved, key=lambda x: abs(x[0]))
        (m0, l0, h0), (m1, l1, h1) = a[k], b[k]
        print(f'{new}: {len(a)} cells, {same} unchanged, intervals overlapping in {overlap}; mean change '
              f'{100 * sum(x for x, _ in moved) / len(moved):+.2f} points, largest {100 * d:+.1f} at {" ".join(k)}: '
              f'{100*m0:.1f} [{100*l0:.1f}, {100*h0:.1f}] -> {100*m1:.1f} [{100*l1:.1f}, {100*h1:.1f}]')
    print(f'all: {len(changes)} cells, intervals overlapping in {overlaps}, mean change {100 * sum(changes) / len(changes):+.2f} points')


if __name__ == '__main__':
    if len(sys.argv) < 3 or sys.argv[1] not in ('sweep', 'families', 'compare'):
        sys.exit(__doc__)
    if sys.argv[1] == 'compare':
        if len(sys.argv) % 2:
            sys.exit('compare takes pairs of files: OLD.csv NEW.csv ...')
        compare(list(zip(sys.argv[2::2], sys.argv[3::2])))
    else:
        for p in sys.argv[2:]:
            (sweep if sys.argv[1] == 'sweep' else families)(p)
