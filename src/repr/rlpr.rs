//! RLPR, the Relative Line Position Representation (the paper's Sec. 4.2).
//!
//! The robot's box R0 (its footprint) is extended along its sides into eight regions R1..R8,
//! counter-clockwise with R4 in front, R2 on the right, R6 on the left, R8 behind; they reach as far
//! as the sensors. R9..R13 are bounded subsets, `near_depth_m` deep, for the immediate surroundings
//! on the right, front-right, front, front-left and left. For detected segments B:
//!
//! - tau(B, Ri) = 1 if B cuts Ri (Eq. 2); tau-bar(Ri) counts the segments (Eq. 3);
//! - tau'(B, Ri) = tau(B, Ri) tau(B, Ri+1), R8 followed by R1 (Eq. 4);
//! - psi_b = (tau'-bar(R1..R6), tau-bar(R9..R13)) (Eq. 5), and psi'_b the same as 0/1: 11 bits.
//!
//! A segment through R0 lies in two non-adjacent regions; as in the paper's footnote this is not
//! regarded: only adjacent pairs make tau', so such a segment spans nothing across the robot.
//! Regions are closed: a segment touching a boundary line is in both regions it separates.

use crate::geom::{P2, Segment2};
use crate::robot::Footprint;
use serde::Serialize;

/// Region names in index order (R1 is index 0).
pub const REGION_NAMES: [&str; 13] = [
    "R1 back-right",
    "R2 right",
    "R3 front-right",
    "R4 front",
    "R5 front-left",
    "R6 left",
    "R7 back-left",
    "R8 back",
    "R9 near right",
    "R10 near front-right",
    "R11 near front",
    "R12 near front-left",
    "R13 near left",
];

/// Names of the 11 bits of psi'_b, in the paper's order.
pub const BIT_NAMES: [&str; 11] = [
    "tau'(R1)", "tau'(R2)", "tau'(R3)", "tau'(R4)", "tau'(R5)", "tau'(R6)", "tau(R9)", "tau(R10)",
    "tau(R11)", "tau(R12)", "tau(R13)",
];

/// A closed axis-aligned rectangle in the robot frame; infinite bounds are allowed.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Rect {
    /// Least x, metres.
    pub min_x: f64,
    /// Greatest x, metres.
    pub max_x: f64,
    /// Least y, metres.
    pub min_y: f64,
    /// Greatest y, metres.
    pub max_y: f64,
}

impl Rect {
    /// Whether a segment shares a point with the rectangle (Liang-Barsky clipping).
    pub fn intersects(&self, seg: &Segment2) -> bool {
        !self.misses_box(&SegmentBox::of(seg)) && self.clips(seg)
    }

    /// Whether a segment with bounding box `b` lies clearly outside: then it fails the clipping at
    /// the boundary it lies beyond (its parameter there is past 1 or below 0 by more than the
    /// clipping's tolerances), so [`Rect::clips`] would say no. Most segments miss most of the
    /// 13 regions, and this costs four comparisons instead of four divisions.
    fn misses_box(&self, b: &SegmentBox) -> bool {
        b.short
            && (b.hi_x < self.min_x - BOX_MARGIN_M
                || b.lo_x > self.max_x + BOX_MARGIN_M
                || b.hi_y < self.min_y - BOX_MARGIN_M
                || b.lo_y > self.max_y + BOX_MARGIN_M)
    }

    /// [`Rect::intersects`] by Liang-Barsky clipping alone.
    fn clips(&self, seg: &Segment2) -> bool {
        let (a, d) = (seg.a, seg.b - seg.a);
        let (mut t0, mut t1) = (0.0f64, 1.0f64);
        // Each boundary as p t <= q for the parameter t along the segment.
        for (p, q) in [
            (-d.x, a.x - self.min_x),
            (d.x, self.max_x - a.x),
            (-d.y, a.y - self.min_y),
            (d.y, self.max_y - a.y),
        ] {
            if p == 0.0 {
                if q < -crate::geom::EPS_M {
                    return false;
                }
            } else {
                let r = q / p;
                if p < 0.0 {
                    t0 = t0.max(r);
                } else {
                    t1 = t1.min(r);
                }
                if t0 > t1 + 1e-12 {
                    return false;
                }
            }
        }
        true
    }

    /// The rectangle's corners, with infinite bounds cut at `reach_m` from the origin, for drawing.
    pub fn corners(&self, reach_m: f64) -> [P2; 4] {
        let c = |v: f64| v.clamp(-reach_m, reach_m);
        let (x0, x1, y0, y1) = (c(self.min_x), c(self.max_x), c(self.min_y), c(self.max_y));
        [
            P2::new(x0, y0),
            P2::new(x1, y0),
            P2::new(x1, y1),
            P2::new(x0, y1),
        ]
    }
}

/// How clearly a bounding box must lie outside a rectangle for [`Rect::misses_box`], metres.
const BOX_MARGIN_M: f64 = 2.0 * crate::geom::EPS_M;

/// A segment's bounding box, for [`Rect::misses_box`].
struct SegmentBox {
    lo_x: f64,
    hi_x: f64,
    lo_y: f64,
    hi_y: f64,
    /// Short enough (under 1 km) that the margin is far above the clipping's tolerance of 1e-12
    /// in the segment's parameter.
    short: bool,
}

impl SegmentBox {
    fn of(seg: &Segment2) -> Self {
        let (lo_x, hi_x) = (seg.a.x.min(seg.b.x), seg.a.x.max(seg.b.x));
        let (lo_y, hi_y) = (seg.a.y.min(seg.b.y), seg.a.y.max(seg.b.y));
        Self {
            lo_x,
            hi_x,
            lo_y,
            hi_y,
            short: (hi_x - lo_x).max(hi_y - lo_y) < 1e3,
        }
    }
}

/// The 13 regions around a robot's box, in the robot frame.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Regions {
    /// R1..R13 (index 0 is R1).
    pub rects: [Rect; 13],
}

impl Regions {
    /// Regions around `footprint`; R9..R13 reach `near_depth_m` beyond the box.
    pub fn new(footprint: &Footprint, near_depth_m: f64) -> Self {
        let inf = f64::INFINITY;
        let (x0, x1, y0, y1) = (
            footprint.min_x_m,
            footprint.max_x_m,
            footprint.min_y_m,
            footprint.max_y_m,
        );
        let d = near_depth_m;
        let r = |min_x, max_x, min_y, max_y| Rect {
            min_x,
            max_x,
            min_y,
            max_y,
        };
        Self {
            rects: [
                r(-inf, x0, -inf, y0),     // R1 back-right
                r(x0, x1, -inf, y0),       // R2 right
                r(x1, inf, -inf, y0),      // R3 front-right
                r(x1, inf, y0, y1),        // R4 front
                r(x1, inf, y1, inf),       // R5 front-left
                r(x0, x1, y1, inf),        // R6 left
                r(-inf, x0, y1, inf),      // R7 back-left
                r(-inf, x0, y0, y1),       // R8 back
                r(x0, x1, y0 - d, y0),     // R9 near right
                r(x1, x1 + d, y0 - d, y0), // R10 near front-right
                r(x1, x1 + d, y0, y1),     // R11 near front
                r(x1, x1 + d, y1, y1 + d), // R12 near front-left
                r(x0, x1, y1, y1 + d),     // R13 near left
            ],
        }
    }
}

/// The counts of Eq. 3 and their tau' analogues.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct RlprCounts {
    /// tau-bar(R1..R13): segments cutting each region.
    pub tau: [u32; 13],
    /// tau'-bar(R1..R8): segments spanning Ri and Ri+1 (R8 with R1).
    pub tau_prime: [u32; 8],
}

impl RlprCounts {
    /// psi_b (Eq. 5): tau'-bar(R1..R6) then tau-bar(R9..R13).
    pub fn psi_b(&self) -> [u32; 11] {
        let mut v = [0; 11];
        v[..6].copy_from_slice(&self.tau_prime[..6]);
        v[6..].copy_from_slice(&self.tau[8..13]);
        v
    }

    /// psi'_b: psi_b as bits.
    pub fn bits(&self) -> RlprBits {
        let mut b = 0u16;
        for (i, v) in self.psi_b().iter().enumerate() {
            if *v > 0 {
                b |= 1 << i;
            }
        }
        RlprBits(b)
    }
}

/// psi'_b: 11 bits, bit i set when entry i of psi_b is non-zero (2048 values).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize)]
pub struct RlprBits(pub u16);

impl RlprBits {
    /// Bit `i` (0 = tau'(R1), 10 = tau(R13)).
    pub fn bit(self, i: usize) -> bool {
        self.0 >> i & 1 == 1
    }

    /// The bits as 0/1 in the paper's order.
    pub fn to_array(self) -> [u8; 11] {
        std::array::from_fn(|i| u8::from(self.bit(i)))
    }

    /// Parses "110011 00000" (spaces ignored, paper order).
    pub fn parse(s: &str) -> Option<Self> {
        let digits: Vec<char> = s.chars().filter(|c| !c.is_whitespace()).collect();
        if digits.len() != 11 {
            return None;
        }
        let mut b = 0u16;
        for (i, c) in digits.iter().enumerate() {
            match c {
                '1' => b |= 1 << i,
                '0' => {}
                _ => return None,
            }
        }
        Some(RlprBits(b))
    }

    /// The left-right mirror image: tau'(R1..R6) reversed, tau(R9..R13) reversed.
    pub fn mirrored(self) -> Self {
        let a = self.to_array();
        let mut b = 0u16;
        for i in 0..6 {
            if a[5 - i] == 1 {
                b |= 1 << i;
            }
        }
        for i in 0..5 {
            if a[10 - i] == 1 {
                b |= 1 << (6 + i);
            }
        }
        RlprBits(b)
    }
}

impl std::fmt::Display for RlprBits {
    /// As "110011 00000": the six tau' bits, a space, the five near bits.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let a = self.to_array();
        for (i, v) in a.iter().enumerate() {
            if i == 6 {
                f.write_str(" ")?;
            }
            write!(f, "{v}")?;
        }
        Ok(())
    }
}

/// tau and tau' counted over segments given in the robot frame.
pub fn rlpr(segments: &[Segment2], regions: &Regions) -> RlprCounts {
    let mut counts = RlprCounts {
        tau: [0; 13],
        tau_prime: [0; 8],
    };
    for seg in segments {
        let b = SegmentBox::of(seg);
        let cut: [bool; 13] = std::array::from_fn(|i| {
            let r = &regions.rects[i];
            !r.misses_box(&b) && r.clips(seg)
        });
        for (i, c) in cut.iter().enumerate() {
            counts.tau[i] += u32::from(*c);
        }
        for i in 0..8 {
            counts.tau_prime[i] += u32::from(cut[i] && cut[(i + 1) % 8]);
        }
    }
    counts
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fp() -> Footprint {
        Footprint {
            min_x_m: -0.1,
            max_x_m: 0.1,
            min_y_m: -0.1,
            max_y_m: 0.1,
            round: false,
        }
    }

    fn seg(ax: f64, ay: f64, bx: f64, by: f64) -> Segment2 {
        Segment2::new(P2::new(ax, ay), P2::new(bx, by))
    }

    #[test]
    fn rect_clipping() {
        let r = Rect {
            min_x: 0.0,
            max_x: 1.0,
            min_y: 0.0,
            max_y: f64::INFINITY,
        };
        assert!(r.intersects(&seg(-1.0, 5.0, 2.0, 5.0)));
        assert!(r.intersects(&seg(0.5, 100.0, 0.5, 100.0)));
        assert!(!r.intersects(&seg(1.5, -1.0, 1.5, 5.0)));
        assert!(r.intersects(&seg(1.0, -1.0, 1.0, 5.0)), "boundary counts");
        assert!(!r.intersects(&seg(-1.0, -0.5, 2.0, -0.1)));
        assert!(
            r.intersects(&seg(-1.0, -1.0, 2.0, 2.0)),
            "diagonal through the corner"
        );
    }

    #[test]
    fn the_bounding_box_shortcut_gives_the_clipping_answer() {
        // Segments around the boundaries of every region, many within round-off of touching one.
        use rand::{Rng, SeedableRng};
        let regions = Regions::new(&fp(), 0.2);
        let mut rng = rand::rngs::StdRng::seed_from_u64(7);
        let edges = [-0.3, -0.1, 0.1, 0.3];
        let coord = |rng: &mut rand::rngs::StdRng| {
            let e = edges[rng.random_range(0..edges.len())];
            match rng.random_range(0..3) {
                0 => e + rng.random_range(-1e-8..1e-8),
                1 => e + rng.random_range(-0.5..0.5),
                _ => e,
            }
        };
        let (mut cut, mut missed) = (0, 0);
        for _ in 0..200_000 {
            let s = seg(
                coord(&mut rng),
                coord(&mut rng),
                coord(&mut rng),
                coord(&mut rng),
            );
            for r in &regions.rects {
                let want = r.clips(&s);
                assert_eq!(r.intersects(&s), want, "{r:?} {s:?}");
                if want { cut += 1 } else { missed += 1 }
            }
        }
        assert!(cut > 100_000 && missed > 100_000, "{cut} {missed}");
    }

    #[test]
    fn a_wall_along_the_right_spans_r1_r2_r3() {
        let regions = Regions::new(&fp(), 0.2);
        let c = rlpr(&[seg(-5.0, -0.5, 5.0, -0.5)], &regions);
        assert_eq!(&c.tau[..8], &[1, 1, 1, 0, 0, 0, 0, 0]);
        assert_eq!(c.tau_prime, [1, 1, 0, 0, 0, 0, 0, 0]);
        assert_eq!(c.bits().to_string(), "110000 00000");
    }

    #[test]
    fn a_segment_through_the_robot_spans_nothing_across_it() {
        // From the right (R2) through R0 to the left (R6): non-adjacent, so no tau' (footnote a).
        let regions = Regions::new(&fp(), 0.2);
        let c = rlpr(&[seg(0.0, -1.0, 0.0, 1.0)], &regions);
        assert_eq!(c.tau[1], 1);
        assert_eq!(c.tau[5], 1);
        assert_eq!(c.tau_prime, [0; 8]);
    }

    #[test]
    fn bits_parse_print_and_mirror() {
        let b = RlprBits::parse("110001 10010").unwrap();
        assert_eq!(b.to_string(), "110001 10010");
        assert_eq!(b.mirrored().to_string(), "100011 01001");
        assert_eq!(b.mirrored().mirrored(), b);
        assert!(RlprBits::parse("1100").is_none());
    }
}
