//! Tile coding in the manner of Sutton's `tiles3`: each of `n` tilings quantises the (pre-scaled)
//! inputs into tiles, offset from the others. A tile is named by a 64-bit hash of its coordinates
//! (tiling index included), and the value function keeps an exact index of the tiles it has
//! trained (tiles3's index hash table, `IHT`), so a tile never trained has no weight. A table of
//! hashes reduced modulo its size, the other tiles3 mode, would let untrained tiles read other
//! tiles' weights; where a policy runs on observations it never saw (landmarks off, another world)
//! most of its tiles are untrained, and those borrowed weights would decide. The hash is a fixed
//! function of the coordinates (no per-process seed), so the same inputs give the same tiles on
//! every run and in every saved policy; two different tiles share a hash with probability about
//! 2^-64 per pair.
//!
//! It lives beside `geom` rather than in `learn`: the representations (`repr`) produce active
//! tiles, and `learn` indexes them.

/// How the tilings are displaced against each other.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Displacement {
    /// The offsets of Sutton's tile-coding software (tiles.C, tiles3): tiling t shifts dimension k
    /// by t (2k + 1) / n of a tile (displacement vector 1, 3, 5, ...; Sutton & Barto 2nd ed.,
    /// Sec. 9.5.4).
    Asymmetric,
    /// Every dimension shifted by t / n of a tile in tiling t, so that all dimensions share their
    /// tile boundaries (qnav's GRLPR before the offsets were a setting). A vector of one colour
    /// then shares tiles with every vector whose colours all lie above a common threshold.
    Uniform,
}

impl Displacement {
    /// Both displacements.
    pub const ALL: [Displacement; 2] = [Displacement::Asymmetric, Displacement::Uniform];

    /// Lower-case name.
    pub fn name(self) -> &'static str {
        match self {
            Displacement::Asymmetric => "asymmetric",
            Displacement::Uniform => "uniform",
        }
    }
}

/// A tile coder for inputs already scaled so that one unit is one tile width.
#[derive(Debug, Clone, PartialEq)]
pub struct TileCoder {
    tilings: usize,
    displacement: Displacement,
}

/// A tile: the hash of its coordinates (see [`hash_coords`]).
pub type Tile = u64;

impl TileCoder {
    /// `tilings` tilings displaced by `displacement`.
    pub fn new(tilings: usize, displacement: Displacement) -> Self {
        Self {
            tilings: tilings.max(1),
            displacement,
        }
    }

    /// Number of tilings (active tiles per input).
    pub fn tilings(&self) -> usize {
        self.tilings
    }

    /// The tile coordinates of every tiling, as tiles3 computes them before hashing:
    /// `[tiling, q_0, q_1, ..., ints...]`. `wrap[k]` > 0 makes dimension k cyclic with that many
    /// tiles (tiles3's `tileswrap`).
    pub fn coords(&self, floats: &[f64], wrap: &[i64], ints: &[i64]) -> Vec<Vec<i64>> {
        let n = self.tilings as i64;
        let q: Vec<i64> = floats
            .iter()
            .map(|f| (f * n as f64).floor() as i64)
            .collect();
        (0..n)
            .map(|t| {
                let mut c = Vec::with_capacity(1 + q.len() + ints.len());
                c.push(t);
                for (k, qk) in q.iter().enumerate() {
                    c.push(self.coordinate(t, k, *qk, wrap));
                }
                c.extend_from_slice(ints);
                c
            })
            .collect()
    }

    /// The active tile of each tiling, in tiling order.
    pub fn tiles(&self, floats: &[f64], wrap: &[i64], ints: &[i64]) -> Vec<Tile> {
        let mut out = Vec::with_capacity(self.tilings);
        self.tiles_into(floats, wrap, ints, &mut out);
        out
    }

    /// [`TileCoder::tiles`] into `out` (cleared first).
    pub fn tiles_into(&self, floats: &[f64], wrap: &[i64], ints: &[i64], out: &mut Vec<Tile>) {
        // `coords` hashed, without building them: one tile per tiling, no allocation besides the
        // result (GRLPR encodes 24 tilings at every basic action).
        let n = self.tilings as i64;
        // Each input quantised once, not once per tiling (`floor` is a library call here).
        let mut q = [0i64; 16];
        let q: &[i64] = if floats.len() <= q.len() {
            for (qk, f) in q.iter_mut().zip(floats) {
                *qk = (f * n as f64).floor() as i64;
            }
            &q[..floats.len()]
        } else {
            &floats
                .iter()
                .map(|f| (f * n as f64).floor() as i64)
                .collect::<Vec<_>>()
        };
        out.clear();
        if wrap.is_empty() && q.len() <= 16 {
            // Without wrapping, coordinate k of tiling t is floor((q_k + t s_k) / n) with the
            // dimension's displacement step s_k: kept as quotient and remainder and stepped from
            // tiling to tiling, the same integers without a division each.
            let mut quot = [0i64; 16];
            let mut rem = [0i64; 16];
            let mut step = [0i64; 16];
            for (k, qk) in q.iter().enumerate() {
                (quot[k], rem[k]) = (qk.div_euclid(n), qk.rem_euclid(n));
                step[k] = self.displacement_step(k);
            }
            let dims = q.len();
            out.extend((0..n).map(|t| {
                let mut h = CoordHash::new();
                h.add(t);
                for k in 0..dims {
                    h.add(quot[k]);
                    rem[k] += step[k];
                    while rem[k] >= n {
                        rem[k] -= n;
                        quot[k] += 1;
                    }
                }
                for i in ints {
                    h.add(*i);
                }
                h.finish()
            }));
            return;
        }
        out.extend((0..n).map(|t| {
            let mut h = CoordHash::new();
            h.add(t);
            for (k, qk) in q.iter().enumerate() {
                h.add(self.coordinate(t, k, *qk, wrap));
            }
            for i in ints {
                h.add(*i);
            }
            h.finish()
        }));
    }

    /// How far dimension `k` is displaced from one tiling to the next, in 1/n of a tile.
    #[inline]
    fn displacement_step(&self, k: usize) -> i64 {
        match self.displacement {
            Displacement::Asymmetric => 1 + 2 * k as i64,
            Displacement::Uniform => 1,
        }
    }

    /// Coordinate `k` (quantised to `qk`) of tiling `t`.
    #[inline]
    fn coordinate(&self, t: i64, k: usize, qk: i64, wrap: &[i64]) -> i64 {
        let n = self.tilings as i64;
        let b = t * self.displacement_step(k);
        let width = wrap.get(k).copied().unwrap_or(0);
        if width > 0 {
            let v = (qk + b.rem_euclid(n)).div_euclid(n);
            v.rem_euclid(width)
        } else {
            let x = qk + b;
            // The same quotient, by a plain division in the usual non-negative case.
            if x >= 0 { x / n } else { x.div_euclid(n) }
        }
    }
}

/// The name of a tile from its coordinates: FNV-1a over their little-endian bytes, then a
/// SplitMix64 finaliser (every saved policy names its tiles by it: pinned by a test).
pub fn hash_coords(coords: &[i64]) -> u64 {
    hash_coord_iter(coords.iter().copied())
}

/// [`hash_coords`] of coordinates as they come, without collecting them first.
pub fn hash_coord_iter(coords: impl IntoIterator<Item = i64>) -> u64 {
    let mut h = CoordHash::new();
    for c in coords {
        h.add(c);
    }
    h.finish()
}

const FNV_PRIME: u64 = 0x0000_0100_0000_01b3;

/// FNV_PRIME^k (wrapping) for k = 0..=8.
const FNV_PRIME_POWERS: [u64; 9] = {
    let mut p = [1u64; 9];
    let mut k = 1;
    while k < 9 {
        p[k] = p[k - 1].wrapping_mul(FNV_PRIME);
        k += 1;
    }
    p
};

/// [`hash_coords`] one coordinate at a time.
struct CoordHash(u64);

impl CoordHash {
    fn new() -> Self {
        Self(0xcbf2_9ce4_8422_2325)
    }

    /// FNV-1a over the 8 bytes of `c`, low byte first. A zero byte leaves the xor as it is, so
    /// the high zero bytes of a small coordinate (most are) are one multiply by a power of the
    /// prime: the same value in wrapping arithmetic, for a fraction of the work.
    #[inline]
    fn add(&mut self, c: i64) {
        let mut v = c as u64;
        let mut bytes = 0;
        while v != 0 {
            self.0 ^= v & 0xff;
            self.0 = self.0.wrapping_mul(FNV_PRIME);
            v >>= 8;
            bytes += 1;
        }
        self.0 = self.0.wrapping_mul(FNV_PRIME_POWERS[8 - bytes]);
    }

    fn finish(self) -> u64 {
        let mut h = self.0;
        h ^= h >> 30;
        h = h.wrapping_mul(0xbf58_476d_1ce4_e5b9);
        h ^= h >> 27;
        h = h.wrapping_mul(0x94d0_49bb_1331_11eb);
        h ^ (h >> 31)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// tiles3 by hand: numtilings 4, floats [1.3, 0.6] -> q = [5, 2];
    /// tiling t: b = t, then b += 2t: coords [t, (5 + t) // 4, (2 + 3t) // 4].
    #[test]
    fn coords_match_tiles3() {
        let tc = TileCoder::new(4, Displacement::Asymmetric);
        let c = tc.coords(&[1.3, 0.6], &[], &[7]);
        assert_eq!(
            c,
            vec![
                vec![0, 1, 0, 7],
                vec![1, 1, 1, 7],
                vec![2, 1, 2, 7],
                vec![3, 2, 2, 7]
            ]
        );
    }

    /// Negative inputs floor like Python's `//`: q = floor(-0.3 * 4) = -2;
    /// tiling t: (-2 + t) // 4 = -1, -1, 0, 0.
    #[test]
    fn negative_inputs_floor() {
        let tc = TileCoder::new(4, Displacement::Asymmetric);
        let c: Vec<i64> = tc.coords(&[-0.3], &[], &[]).iter().map(|v| v[1]).collect();
        assert_eq!(c, vec![-1, -1, 0, 0]);
    }

    /// tileswrap by hand: numtilings 2, float 3.9 with wrap width 4: q = 7;
    /// t = 0: (7 + 0) // 2 = 3 -> 3 mod 4 = 3; t = 1: (7 + 1) // 2 = 4 -> 0 (wrapped).
    #[test]
    fn wrap_matches_tileswrap() {
        let tc = TileCoder::new(2, Displacement::Asymmetric);
        let c: Vec<i64> = tc.coords(&[3.9], &[4], &[]).iter().map(|v| v[1]).collect();
        assert_eq!(c, vec![3, 0]);
    }

    /// GRLPR's uniform offsets with N = 4 colours: colour i -> (i - 1) / 4; tiling t puts it in
    /// tile floor(((i - 1) + t) / 4): tiling 0 has every colour in tile 0.
    #[test]
    fn uniform_displacement_for_grlpr() {
        let tc = TileCoder::new(4, Displacement::Uniform);
        let per_colour: Vec<Vec<i64>> = (0..4)
            .map(|i| {
                tc.coords(&[f64::from(i) / 4.0], &[], &[])
                    .iter()
                    .map(|v| v[1])
                    .collect()
            })
            .collect();
        assert_eq!(per_colour[0], vec![0, 0, 0, 0]);
        assert_eq!(per_colour[1], vec![0, 0, 0, 1]);
        assert_eq!(per_colour[2], vec![0, 0, 1, 1]);
        assert_eq!(per_colour[3], vec![0, 1, 1, 1]);
    }

    /// The hash is pinned (values from an independent Python implementation of the same
    /// FNV-1a + SplitMix64 steps): changing it would silently break every saved policy.
    #[test]
    fn tiles_are_the_hashed_coords() {
        // Negative inputs take div_euclid's path; more than 16 inputs the allocating one;
        // without wrapping, the stepped quotients (with steps above the tiling count for 2).
        let long: Vec<f64> = (0..20).map(|i| 0.37 * f64::from(i) - 3.1).collect();
        let grlpr: Vec<f64> = (0..7).map(|i| f64::from(i * 3 % 24) / 24.0).collect();
        for d in [Displacement::Asymmetric, Displacement::Uniform] {
            for tilings in [2, 5, 24] {
                let tc = TileCoder::new(tilings, d);
                for floats in [&[1.3, -0.6, 7.25][..], &long, &grlpr] {
                    for (wrap, ints) in [(&[0, 3][..], &[7, -2][..]), (&[], &[2047])] {
                        let want: Vec<Tile> = tc
                            .coords(floats, wrap, ints)
                            .iter()
                            .map(|c| hash_coords(c))
                            .collect();
                        assert_eq!(tc.tiles(floats, wrap, ints), want);
                    }
                }
            }
        }
    }

    #[test]
    fn the_hash_is_fnv1a_over_the_bytes() {
        let bytewise = |coords: &[i64]| {
            let mut h: u64 = 0xcbf2_9ce4_8422_2325;
            for c in coords {
                for byte in c.to_le_bytes() {
                    h ^= u64::from(byte);
                    h = h.wrapping_mul(0x0000_0100_0000_01b3);
                }
            }
            h
        };
        for coords in [
            vec![],
            vec![0],
            vec![1, 255, 256, 65_535, -1, i64::MIN, i64::MAX, 1 << 56],
            vec![24, 7, 0, 2047, -300],
        ] {
            let mut h = CoordHash::new();
            coords.iter().for_each(|c| h.add(*c));
            assert_eq!(h.0, bytewise(&coords), "{coords:?}");
        }
    }

    #[test]
    fn hash_is_pinned() {
        assert_eq!(hash_coords(&[]), 0xf52a_15e9_a9b5_e89b);
        assert_eq!(hash_coords(&[0, 1, 0, 7]), 0x1bba_0da9_4545_365b);
        assert_eq!(hash_coords(&[-1, 5]), 0x6677_a4f5_aa4c_b21e);
        assert_eq!(hash_coords(&[0, 1, 0, 7]), hash_coords(&[0, 1, 0, 7]));
        assert_ne!(hash_coords(&[0, 1, 0, 7]), hash_coords(&[0, 1, 7, 0]));
    }

    #[test]
    fn tiles_are_the_hashes_of_their_coordinates_and_deterministic() {
        let tc = TileCoder::new(8, Displacement::Asymmetric);
        let a = tc.tiles(&[0.3, 4.2, -1.0], &[0, 0, 8], &[2]);
        assert_eq!(a.len(), 8);
        let coords = tc.coords(&[0.3, 4.2, -1.0], &[0, 0, 8], &[2]);
        assert!(a.iter().zip(&coords).all(|(t, c)| *t == hash_coords(c)));
        assert_eq!(a, tc.tiles(&[0.3, 4.2, -1.0], &[0, 0, 8], &[2]));
        let distinct: std::collections::BTreeSet<_> = a.iter().collect();
        assert_eq!(distinct.len(), 8, "every tiling has its own tile");
    }
}
