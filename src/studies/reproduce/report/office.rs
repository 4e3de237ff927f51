//! The office's sections: Table 1 with its claims, and the metric baselines' sweep.

use super::{ci, episodes, holds, mean_of};
use crate::repr::ReprKind;
use crate::studies::reproduce::results::RunSet;
use std::fmt::Write as _;

pub(super) fn table1(s: &mut String, sets: &[RunSet]) {
    let _ = writeln!(
        s,
        "| representation | first 20/20, per seed | 20/20 since, per seed | tests at 20/20 after the first | final, mean | training collisions per seed, mean [95 %] | test collisions per seed | seeds 0 + 1: training / test | paper (2 seeds): training / test |\n|---|---|---|---|---|---|---|---|---|"
    );
    for set in sets {
        let share: Vec<String> = set
            .runs
            .iter()
            .map(|r| {
                r.full_share_after_first
                    .map_or_else(|| "-".into(), |x| format!("{:.0} %", 100.0 * x))
            })
            .collect();
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {:.1} of {} | {} | {} | {} | {} |",
            set.name,
            episodes(set.runs.iter().map(|r| r.first_full_success)),
            episodes(set.runs.iter().map(|r| r.full_success_since)),
            share.join(", "),
            mean_of(set.final_successes),
            set.runs.first().map_or(0, |r| r.test_starts),
            ci(set.train_collisions),
            ci(set.test_collisions),
            set.seeds_0_1
                .map_or_else(|| "-".into(), |(a, b)| format!("{a} / {b}")),
            set.paper
                .map_or_else(|| "-".into(), |(a, b)| format!("{a} / {b}")),
        );
    }
}

fn find(sets: &[RunSet], k: ReprKind) -> Option<&RunSet> {
    sets.iter().find(|x| x.name == k.name())
}

pub(super) fn table1_claims(s: &mut String, sets: &[RunSet]) {
    let train = |k| find(sets, k).map_or(f64::NAN, |x| mean_of(x.train_collisions));
    let test = |k| find(sets, k).map_or(f64::NAN, |x| mean_of(x.test_collisions));
    use ReprKind::*;
    let rlpr_stable = find(sets, ColorRlpr)
        .is_some_and(|x| x.runs.iter().all(|r| r.final_successes == r.test_starts));
    let _ = writeln!(
        s,
        "What the paper claims, and whether it holds here (means over seeds):\n"
    );
    let _ = writeln!(
        s,
        "- color-RLPR learns the task and keeps it (every seed's final test at 20/20): {}.",
        holds(rlpr_stable)
    );
    let g = train(ColorGrlpr) / train(ColorRlpr);
    let _ = writeln!(
        s,
        "- color-GRLPR collides less than color-RLPR: training {:.0} % of color-RLPR's, tests {:.0} % (paper: 47 % and 39 %): {}.",
        100.0 * g,
        100.0 * test(ColorGrlpr) / test(ColorRlpr),
        holds(g < 1.0)
    );
    for k in [Coordinates, ColorDistance] {
        let (a, b) = (train(ColorRlpr) / train(k), test(ColorRlpr) / test(k));
        let _ = writeln!(
            s,
            "- color-RLPR collides less than {}: training {:.0} % of its collisions, tests {:.0} % (paper: below 90 % and about 50 %): {}.",
            k.name(),
            100.0 * a,
            100.0 * b,
            holds(a < 0.9 && b < 1.0)
        );
    }
    // Fig. 5: "both metrical approaches fail to show a stable behavior and even fail to reach 100%
    // success within the first 15,000 learning episodes"; Fig. 6 says color-only is as unstable.
    let unstable = |k| {
        find(sets, k).is_some_and(|x| {
            x.runs
                .iter()
                .any(|r| r.full_share_after_first.is_none_or(|f| f < 0.5))
        })
    };
    for (k, figure) in [
        (Coordinates, "Fig. 5; "),
        (ColorDistance, "Fig. 5; "),
        (ColorOnly, ""),
    ] {
        let _ = writeln!(
            s,
            "- {} learns no stable policy ({figure}some seed never at 20/20, or at it in fewer than half the tests after): {}.",
            k.name(),
            holds(unstable(k))
        );
    }
    let _ = writeln!(s);
    if train(Coordinates) < train(ColorRlpr) {
        let _ = writeln!(
            s,
            "The coordinate baseline collides less than color-RLPR here, unlike in the paper. With fixed start poses its \
             (x, y, heading) tiles fit the one task of one map, and a test that fails by turning until the action cap \
             is not a collision; the paper notes that its metric figures depend on the tile parameters, and the \
             baseline sweep below measures how much, and whether random start poses change the ranking.\n"
        );
    }
}

pub(super) fn baselines(s: &mut String, sets: &[RunSet]) {
    let _ = writeln!(
        s,
        "| set-up | seeds | final, mean | training collisions, mean [95 %] | test collisions, mean [95 %] |\n|---|---|---|---|---|"
    );
    for set in sets {
        let _ = writeln!(
            s,
            "| {} | {} | {:.1} | {} | {} |",
            set.name,
            set.runs.len(),
            mean_of(set.final_successes),
            ci(set.train_collisions),
            ci(set.test_collisions)
        );
    }
    let _ = writeln!(s);
    let fixed = |k: ReprKind| {
        sets.iter()
            .filter(move |x| x.repr == k && !x.name.ends_with("random-starts"))
    };
    let rlpr = mean_of(find(sets, ReprKind::ColorRlpr).and_then(|x| x.train_collisions));
    for k in [ReprKind::Coordinates, ReprKind::ColorDistance] {
        let means: Vec<(f64, &str)> = fixed(k)
            .map(|x| (mean_of(x.train_collisions), x.name.as_str()))
            .collect();
        let Some(best) = means.iter().copied().min_by(|a, b| a.0.total_cmp(&b.0)) else {
            continue;
        };
        let worst = means.iter().map(|m| m.0).fold(f64::MIN, f64::max);
        let _ = writeln!(
            s,
            "- {}: its best set-up ({}) collides {:.0} times in training, its worst {:.0}; color-RLPR {:.0}. The paper's \
             ranking (color-RLPR below the best metric set-up) {} with fixed starts.",
            k.name(),
            best.1,
            best.0,
            worst,
            rlpr,
            holds(rlpr < best.0)
        );
    }
    let random = |name: &str| {
        sets.iter()
            .find(|x| x.name == name)
            .map_or(f64::NAN, |x| mean_of(x.train_collisions))
    };
    let (rc, rd, rr) = (
        random("coordinates-random-starts"),
        random("color-distance-random-starts"),
        random("color-rlpr-random-starts"),
    );
    let _ = writeln!(
        s,
        "- From random start poses: coordinates {rc:.0}, color-distance {rd:.0}, color-RLPR {rr:.0} training collisions; \
         color-RLPR below both {}.\n",
        holds(rr < rc && rr < rd)
    );
}
