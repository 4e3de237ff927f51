//! The trajectory measures of the landmark-free runs in REPORT.md: one table per figure (and
//! per world of the ablation), per-seed means with their t intervals, and how each is measured.

use crate::studies::reproduce::claims::show;
use crate::studies::reproduce::paths::{Paths, SeedPaths};
use crate::sweep::measures::MeasureSettings;
use std::fmt::Write as _;

/// The mean over seeds of `f` with its t interval, or the one seed's value.
fn cell(p: &Paths, digits: usize, f: impl Fn(&SeedPaths) -> Option<f64>) -> String {
    let xs = p.per_seed(&f);
    match xs.as_slice() {
        [] => "-".to_owned(),
        [x] => format!("{x:.digits$}"),
        _ => show(p.interval(f), digits),
    }
}

/// One table: a row per labelled set of policies.
pub(super) fn table(s: &mut String, rows: &[(String, &Paths)]) {
    let _ = writeln!(
        s,
        "| policies | world | colliding share | corridor regions visited | basic actions following a wall | basic actions in spins | runs ending in a spin | curve passes per seed | path per curve pass, m |\n|---|---|---|---|---|---|---|---|---|"
    );
    for (label, p) in rows {
        let passes = p.seeds.iter().map(|x| x.curve_passes).sum::<u64>() as f64
            / p.seeds.len().max(1) as f64;
        let _ = writeln!(
            s,
            "| {label} | {} | {} | {} (of {}) | {} | {} | {} | {passes:.1} | {} |",
            p.world,
            cell(p, 3, |x| Some(x.colliding_share())),
            cell(p, 3, |x| x.corridor_coverage),
            p.corridor_regions,
            cell(p, 3, |x| Some(x.wall_following_share())),
            cell(p, 3, |x| Some(x.spin_share())),
            cell(p, 3, |x| Some(x.ending_in_spin_share())),
            cell(p, 3, |x| x.curve_path_m),
        );
    }
    let _ = writeln!(
        s,
        "\nEach figure is one number per training seed (over its noise seeds x starts), then the mean over seeds with \
         the 95 % t interval; the per-seed numbers are in `results.json`.\n"
    );
}

/// How every trajectory measure is computed, from `m` (the protocol's settings).
pub(super) fn definitions(s: &mut String, m: &MeasureSettings) {
    let _ = writeln!(
        s,
        "## How the trajectories are measured\n\n\
         A run's trajectory is its pose after every basic action (and the start pose). The worlds name their regions \
         (`[[regions]]` in `worlds/corridors.toml` and `worlds/unknown.toml`, drawn by `qnav world render`): every \
         straight corridor between curves or junctions, every curve, every junction, the hall. Nothing a training run \
         does reads them.\n\n\
         - **Corridor regions visited**: a region is visited by a run when a point of its path (sampled every 5 cm) lies \
         in it; per noise seed, the share of the world's corridor regions that at least one of the policy's runs visited, \
         then the mean over noise seeds.\n\
         - **Following a wall**: after each basic action, two exact ray casts against the world's walls from the robot's \
         centre, perpendicular to its heading, to the left and to the right; the corridor width there is their sum. The \
         action follows a wall when the nearer of the two is closer than {} of that width and on the same side (left or \
         right of the heading) as the nearer wall at the pose before the action. The share is over every basic action \
         of the seed's runs.\n\
         - **Spins**: a window of {} consecutive basic actions whose net displacement (the straight distance from the \
         pose before its first action to the pose after its last) is under {} robot sizes is a spin; a basic action is \
         in a spin when some such window holds it; a run ends in a spin when its last {} basic actions are one.\n\
         - **Path per curve pass**: a pass enters a curve region from outside and leaves it again (a run that starts or \
         ends inside one does not count there); its length runs along the path from the point where it crossed in to \
         where it crossed out (the crossing steps cut at the region's edge); a seed's figure is the mean over all its \
         passes, and a seed without a pass has none.\n",
        m.wall_width_frac, m.spin_basic_actions, m.spin_displacement_d, m.spin_basic_actions
    );
}
