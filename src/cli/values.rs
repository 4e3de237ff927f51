//! The library's named enums as clap values: the names are the library's own (`name()`, the
//! same as in its files), the help beside each is the command line's. The library knows nothing
//! of clap.

use clap::ValueEnum;
use clap::builder::PossibleValue;

/// `impl ValueEnum for $ty` over `$ty::ALL`, each value named by `$ty::name` with its help.
macro_rules! value_enum {
    ($ty:ty { $($variant:ident: $help:literal,)+ }) => {
        impl ValueEnum for $ty {
            fn value_variants<'a>() -> &'a [Self] {
                &<$ty>::ALL
            }

            fn to_possible_value(&self) -> Option<PossibleValue> {
                Some(PossibleValue::new(self.name()).help(match self {
                    $(<$ty>::$variant => $help,)+
                }))
            }
        }
    };
}

value_enum!(crate::repr::ReprKind {
    Coordinates: "(x, y, heading), tile-coded",
    ColorOnly: "psi_a: the landmark readings",
    ColorDistance: "psi_a and tile-coded ray distances",
    ColorRlpr: "(psi_a, psi'_b)",
    ColorGrlpr: "psi_a tile-coded (GRLPR) with psi'_b exact",
    NearRlpr: "psi_a with only the near regions R9..R13",
    NearGrlpr: "psi_a tile-coded as in GRLPR, with only the near regions R9..R13: the ablation's generalising form, which can act without landmarks as GRLPR does",
});

value_enum!(crate::repr::SegmentSource {
    Lidar: "Consecutive lidar hits on one wall, their ends moved to where the wall most likely ends (the corner two walls meet in, or the middle of the gap to the next ray)",
    LidarHits: "Consecutive lidar hits on one wall, from the first hit to the last",
    Exact: "The walls' visible parts within sensor range, by exact geometry",
    Extracted: "Lines extracted from the lidar's points alone, without wall identity (split-and-merge with least-squares fits; settings in the sensor config's `line_extraction`). The default: what a robot without the simulator's wall identities can know",
});

value_enum!(crate::tiles::Displacement {
    Asymmetric: "The offsets of Sutton's tile-coding software (tiles.C, tiles3): tiling t shifts dimension k by t (2k + 1) / n of a tile (displacement vector 1, 3, 5, ...; Sutton & Barto 2nd ed., Sec. 9.5.4)",
    Uniform: "Every dimension shifted by t / n of a tile in tiling t, so that all dimensions share their tile boundaries (qnav's GRLPR before the offsets were a setting). A vector of one colour then shares tiles with every vector whose colours all lie above a common threshold",
});

value_enum!(crate::learn::policy::TieBreak {
    Random: "Uniformly at random among the best, from the episode's policy stream (Sutton & Barto's convention). Deterministic per seed: a draw is made only when there is a tie",
    Lowest: "The lowest action index among the best: `forward` wins every tie. The rule of policies written before tie-breaking was a parameter",
});

value_enum!(crate::run::config::TestNoise {
    Fresh: "Every test draws noise of its own: a curve shows the policy, not one lucky or unlucky draw repeated at every point",
    Repeated: "Every test repeats the noise of the first (qnav before this setting)",
});

value_enum!(crate::sim::BackendKind {
    Planar: "rapier2d: the robot as a rigid body among static wall colliders",
    Reference: "Analytic unicycle and exact geometry: the test oracle",
    Full: "rapier3d: the URDF robot on its wheels, with gravity, friction and motors",
});

value_enum!(crate::plot::curves::Metric {
    Successes: "Test successes out of the starts",
    TestCollisions: "Test collisions",
    TrainCollisions: "Training collisions so far",
    BasicActions: "Mean basic actions per test run",
});

value_enum!(crate::run::drive::DrivePolicy {
    Random: "Uniformly random basic actions",
    Forward: "Always forward",
});

value_enum!(crate::run::drive::OnContact {
    Continue: "Keep going from where the robot stopped (it may stay pinned: turns include a forward move)",
    Stop: "End the drive",
    Restart: "Start a new episode from the next start pose, as a learning episode would",
});

value_enum!(crate::studies::reproduce::Part {
    Table1: "Table 1 and Fig. 5/6: five representations in `office`",
    Baselines: "The metric baselines over a sweep of their tilings, and from random start poses",
    Table2: "Table 2 and Fig. 7: transfer to worlds with other dimensions and angles",
    Fig8: "Fig. 8: landmarks off, no goal, in the training world `corridors`",
    Fig9: "Fig. 9: the same policies in the unknown world",
    Ablation: "Sec. 5.2's last paragraph: only the immediate surroundings (R9..R13) against full RLPR",
    Long: "Sec. 5.1: color-RLPR and color-GRLPR in `office` over 250,000 episodes",
});

#[cfg(test)]
mod tests {
    use super::*;

    /// The names the command line takes are the ones the library's files hold.
    fn serde_names<T: ValueEnum + serde::Serialize>() {
        for v in T::value_variants() {
            let name = v.to_possible_value().map(|p| p.get_name().to_owned());
            let file = serde_json::to_value(v)
                .ok()
                .and_then(|j| j.as_str().map(str::to_owned));
            assert_eq!(name, file);
        }
    }

    #[test]
    fn values_are_named_as_in_files() {
        serde_names::<crate::repr::ReprKind>();
        serde_names::<crate::repr::SegmentSource>();
        serde_names::<crate::tiles::Displacement>();
        serde_names::<crate::learn::policy::TieBreak>();
        serde_names::<crate::run::config::TestNoise>();
        serde_names::<crate::sim::BackendKind>();
        serde_names::<crate::studies::reproduce::Part>();
    }
}
