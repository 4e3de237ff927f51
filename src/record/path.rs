//! The episode's path as `/trajectory` shows it: thinned, so that a message stays small however
//! long the episode runs.

use crate::geom::Pose2;

/// The published path holds at most this many poses; a longer one keeps every other pose.
pub const TRAJECTORY_MAX_POSES: usize = 128;

/// The path so far, thinned to at most [`TRAJECTORY_MAX_POSES`]: when full, every other pose
/// goes and only every `stride`-th new one is kept, so the picture keeps its shape at any length.
#[derive(Debug, Default)]
pub(super) struct Path {
    kept: Vec<Pose2>,
    stride: u64,
    seen: u64,
    last: Option<Pose2>,
}

impl Path {
    pub(super) fn restart(&mut self, start: Pose2) {
        self.kept.clear();
        self.kept.push(start);
        self.stride = 1;
        self.seen = 0;
        self.last = None;
    }

    pub(super) fn push(&mut self, p: Pose2) {
        self.seen += 1;
        self.last = Some(p);
        if self.seen.is_multiple_of(self.stride) {
            self.kept.push(p);
            self.last = None;
            if self.kept.len() > TRAJECTORY_MAX_POSES {
                let mut i = 0;
                self.kept.retain(|_| {
                    i += 1;
                    i % 2 == 1
                });
                self.stride *= 2;
            }
        }
    }

    /// The kept poses and the latest one.
    pub(super) fn poses(&self) -> impl Iterator<Item = Pose2> + '_ {
        self.kept.iter().copied().chain(self.last)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_long_path_is_thinned_but_keeps_its_ends() {
        let mut path = Path::default();
        path.restart(Pose2::new(0.0, 0.0, 0.0));
        for i in 1..=1000 {
            path.push(Pose2::new(f64::from(i), 0.0, 0.0));
            let poses: Vec<Pose2> = path.poses().collect();
            assert!(poses.len() <= TRAJECTORY_MAX_POSES + 1, "{}", poses.len());
            assert_eq!(poses[0].x_m, 0.0, "the start stays");
            assert_eq!(
                poses[poses.len() - 1].x_m,
                f64::from(i),
                "the latest is there"
            );
            assert!(poses.windows(2).all(|w| w[0].x_m < w[1].x_m), "in order");
        }
        assert!(path.poses().count() > TRAJECTORY_MAX_POSES / 2);
    }
}
