//! Action values as sums of weights over active features: Q(s, a) = sum over i in F(s) of
//! w\[i\]\[a\]. A tabular value function has one feature per distinct state, a tile-coded one one per
//! distinct tile; both number their features in order of first appearance (tiles3's index hash
//! table), so a state or tile never trained has no feature and its values are exactly 0, unless a
//! tile-coded function holds a prior ([`ValueFunction::with_prior`]: background knowledge, values
//! every tile of a group starts from). Both share the update, so Watkins Q(lambda) is written once.

use super::hash::{TileMap, WordMap};
use crate::repr::{Encoded, ObsKey};
use crate::tiles::Tile;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

type TileIndex = TileMap<u32>;

/// The active features of a state: indices into the weight table, each with weight 1; and the
/// active tiles not in the table, which a function with a prior values at its group's row.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub struct Features(pub Vec<u32>, pub Unseen);

/// The action values of one state ([`ValueFunction::q_values`]), read as a slice.
#[derive(Debug, Clone)]
pub enum QValues {
    /// Up to [`QValues::STACK`] values, the first `.1` of the array.
    Stack([f64; QValues::STACK], usize),
    /// More actions than that.
    Heap(Vec<f64>),
}

impl QValues {
    /// The most actions held without a heap allocation.
    pub const STACK: usize = 8;
}

impl std::ops::Deref for QValues {
    type Target = [f64];
    fn deref(&self) -> &[f64] {
        match self {
            QValues::Stack(q, n) => &q[..*n],
            QValues::Heap(q) => q,
        }
    }
}

/// Active tiles a read-only lookup found no feature for, counted only where a prior values them.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Hash)]
pub struct Unseen {
    /// How many.
    pub tiles: u32,
    /// Their group (the prior's row).
    pub group: u32,
}

/// Values that tiles start from before any update, by group (an integer the caller names every
/// tile's group by; GRLPR's RLPR pattern): a tile of group g is added with `rows[g]`, and read
/// as `rows[g]` while it is not in the table. Groups without a row start at 0.
pub type Prior = BTreeMap<u32, Vec<f64>>;

/// Tabular (observation -> feature) or tile-coded (tile -> feature) action values.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(into = "ValueFile", try_from = "ValueFile")]
pub struct ValueFunction {
    actions: usize,
    kind: Storage,
    /// w[feature * actions + action].
    weights: Vec<f64>,
}

#[derive(Debug, Clone)]
enum Storage {
    Tabular {
        index: WordMap<ObsKey, u32>,
    },
    TileCoded {
        index: TileIndex,
        tilings: usize,
        /// The most tiles it may hold.
        capacity: usize,
        /// A tile was refused because the index was full.
        overflowed: bool,
        /// Per-tile starting values by group (background knowledge), empty without.
        prior: Prior,
    },
}

impl PartialEq for Storage {
    fn eq(&self, other: &Self) -> bool {
        match (self, other) {
            (Storage::Tabular { index: a }, Storage::Tabular { index: b }) => a == b,
            (
                Storage::TileCoded {
                    index: a,
                    tilings: ta,
                    capacity: ca,
                    prior: pa,
                    ..
                },
                Storage::TileCoded {
                    index: b,
                    tilings: tb,
                    capacity: cb,
                    prior: pb,
                    ..
                },
            ) => a == b && ta == tb && ca == cb && pa == pb,
            _ => false,
        }
    }
}

impl ValueFunction {
    /// An empty table for discrete keys.
    pub fn tabular(actions: usize) -> Self {
        Self {
            actions,
            kind: Storage::Tabular {
                index: WordMap::default(),
            },
            weights: Vec::new(),
        }
    }

    /// An empty tile index for `tilings` active tiles per state, holding at most `capacity` tiles.
    pub fn tile_coded(actions: usize, capacity: usize, tilings: usize) -> Self {
        Self {
            actions,
            kind: Storage::TileCoded {
                index: TileIndex::default(),
                tilings,
                capacity,
                overflowed: false,
                prior: Prior::new(),
            },
            weights: Vec::new(),
        }
    }

    /// This tile-coded function with `prior`: every tile of group g not yet in the table starts
    /// from (and reads as) `prior[g]`. Refused for a tabular function, a row of another length
    /// than the actions, or a value that is not finite.
    pub fn with_prior(mut self, prior: Prior) -> Result<Self, String> {
        let actions = self.actions;
        let Storage::TileCoded { prior: p, .. } = &mut self.kind else {
            return Err("a prior is for tile-coded value functions".into());
        };
        check_prior(&prior, actions)?;
        *p = prior;
        Ok(self)
    }

    /// The prior (empty without one, and for tabular functions).
    pub fn prior(&self) -> &Prior {
        static NONE: Prior = Prior::new();
        match &self.kind {
            Storage::TileCoded { prior, .. } => prior,
            Storage::Tabular { .. } => &NONE,
        }
    }

    /// The action values of `tile` if it is in the table.
    pub fn tile_values(&self, tile: Tile) -> Option<&[f64]> {
        match &self.kind {
            Storage::TileCoded { index, .. } => {
                let i = *index.get(&tile)? as usize * self.actions;
                self.weights.get(i..i + self.actions)
            }
            Storage::Tabular { .. } => None,
        }
    }

    /// Whether a tile had to be refused because the index held `capacity` tiles already: the
    /// learner could not learn it (training reports this as an error).
    pub fn overflowed(&self) -> bool {
        matches!(
            self.kind,
            Storage::TileCoded {
                overflowed: true,
                ..
            }
        )
    }

    /// The most tiles a tile-coded function may hold (none for tabular ones).
    pub fn capacity(&self) -> Option<usize> {
        match &self.kind {
            Storage::Tabular { .. } => None,
            Storage::TileCoded { capacity, .. } => Some(*capacity),
        }
    }

    /// Number of actions.
    pub fn actions(&self) -> usize {
        self.actions
    }

    /// Whether this is a tabular value function.
    pub fn is_tabular(&self) -> bool {
        matches!(self.kind, Storage::Tabular { .. })
    }

    /// Active features per state: 1 for tabular, the number of tilings for tile codes. The step
    /// size is divided by it, so that one update moves Q(s, a) by alpha * delta.
    pub fn features_per_state(&self) -> usize {
        match &self.kind {
            Storage::Tabular { .. } => 1,
            Storage::TileCoded { tilings, .. } => *tilings,
        }
    }

    /// The first key of a tabular function, in feature order, that does not have `len`
    /// numbers, with its number of them; `None` for a tile-coded one.
    pub fn key_of_other_length(&self, len: usize) -> Option<(usize, usize)> {
        let Storage::Tabular { index } = &self.kind else {
            return None;
        };
        (index.iter())
            .filter(|(k, _)| k.0.len() != len)
            .map(|(k, &i)| (i as usize, k.0.len()))
            .min()
    }

    /// Distinct states (tabular) or tiles (tile-coded) trained.
    pub fn states(&self) -> usize {
        match &self.kind {
            Storage::Tabular { index } => index.len(),
            Storage::TileCoded { index, .. } => index.len(),
        }
    }

    /// The features of an encoded observation, adding a new state to a tabular table and new
    /// tiles to a tile-coded one.
    pub fn features(&mut self, e: &Encoded) -> Features {
        self.features_in(e, None)
    }

    /// [`ValueFunction::features`] of an observation whose tiles are of `group`: a new tile
    /// starts from the prior's row of the group.
    pub fn features_in(&mut self, e: &Encoded, group: Option<u32>) -> Features {
        let actions = self.actions;
        match (&mut self.kind, e) {
            (Storage::Tabular { index }, Encoded::Key(k)) => {
                // Looked up before it is inserted: the key is copied only for a new state.
                let i = match index.get(k) {
                    Some(&i) => i,
                    None => {
                        let i = index.len() as u32;
                        index.insert(k.clone(), i);
                        self.weights.extend(std::iter::repeat_n(0.0, actions));
                        i
                    }
                };
                Features(vec![i], Unseen::default())
            }
            (
                Storage::TileCoded {
                    index,
                    capacity,
                    overflowed,
                    prior,
                    ..
                },
                Encoded::Tiles(tiles),
            ) => {
                let row = group.and_then(|g| prior.get(&g));
                let mut f = Vec::with_capacity(tiles.len());
                for tile in tiles {
                    if let Some(i) = index.get(tile) {
                        f.push(*i);
                    } else if index.len() < *capacity {
                        let i = index.len() as u32;
                        index.insert(*tile, i);
                        match row {
                            Some(r) => self.weights.extend_from_slice(r),
                            None => self.weights.extend(std::iter::repeat_n(0.0, actions)),
                        }
                        f.push(i);
                    } else {
                        *overflowed = true;
                    }
                }
                Features(f, Unseen::default())
            }
            // A representation and a value function that do not match is refused when a policy
            // is built or loaded (`AgentSpec::check_value`); reaching here is a bug.
            _ => {
                debug_assert!(false, "an encoding that is not this value function's kind");
                Features(Vec::new(), Unseen::default())
            }
        }
    }

    /// Features without adding anything: an unseen tabular state has none (its values are 0).
    pub fn features_readonly(&self, e: &Encoded) -> Features {
        self.features_readonly_in(e, None)
    }

    /// [`ValueFunction::features_readonly`] of an observation whose tiles are of `group`: tiles
    /// not in the table are counted, and read at the prior's row of the group, the values they
    /// would start from.
    pub fn features_readonly_in(&self, e: &Encoded, group: Option<u32>) -> Features {
        match (&self.kind, e) {
            (Storage::Tabular { index }, Encoded::Key(k)) => Features(
                index.get(k).map(|i| vec![*i]).unwrap_or_default(),
                Unseen::default(),
            ),
            (Storage::TileCoded { index, prior, .. }, Encoded::Tiles(tiles)) => {
                let f: Vec<u32> = tiles.iter().filter_map(|t| index.get(t).copied()).collect();
                let unseen = match group {
                    Some(g) if prior.contains_key(&g) => Unseen {
                        tiles: (tiles.len() - f.len()) as u32,
                        group: g,
                    },
                    _ => Unseen::default(),
                };
                Features(f, unseen)
            }
            _ => {
                debug_assert!(false, "an encoding that is not this value function's kind");
                Features(Vec::new(), Unseen::default())
            }
        }
    }

    /// Heap memory held, bytes: the weights, and for a tabular function its state index (hash
    /// table slots, one control byte each, and the keys' own storage).
    pub fn heap_bytes(&self) -> usize {
        let weights = self.weights.capacity() * std::mem::size_of::<f64>();
        let index = match &self.kind {
            Storage::Tabular { index } => {
                index.capacity() * (std::mem::size_of::<(ObsKey, u32)>() + 1)
                    + index
                        .keys()
                        .map(|k| k.0.capacity() * std::mem::size_of::<u32>())
                        .sum::<usize>()
            }
            Storage::TileCoded { index, .. } => {
                index.capacity() * (std::mem::size_of::<(Tile, u32)>() + 1)
            }
        };
        weights + index
    }

    /// Index of weight (feature, action).
    pub fn weight_index(&self, feature: u32, action: usize) -> usize {
        feature as usize * self.actions + action
    }

    /// Q(s, a).
    pub fn q(&self, f: &Features, action: usize) -> f64 {
        let trained: f64 =
            f.0.iter()
                .map(|i| {
                    self.weights
                        .get(self.weight_index(*i, action))
                        .copied()
                        .unwrap_or(0.0)
                })
                .sum();
        if f.1.tiles == 0 {
            return trained;
        }
        let start = self
            .prior()
            .get(&f.1.group)
            .and_then(|r| r.get(action))
            .copied()
            .unwrap_or(0.0);
        trained + f64::from(f.1.tiles) * start
    }

    /// Q(s, .) for every action.
    pub fn q_all(&self, f: &Features) -> Vec<f64> {
        (0..self.actions).map(|a| self.q(f, a)).collect()
    }

    /// [`ValueFunction::q_all`] without a heap allocation for up to [`QValues::STACK`] actions:
    /// the learner asks for them two or three times per step.
    pub fn q_values(&self, f: &Features) -> QValues {
        if self.actions > QValues::STACK {
            return QValues::Heap(self.q_all(f));
        }
        let mut q = [0.0; QValues::STACK];
        for (a, v) in q.iter_mut().enumerate().take(self.actions) {
            *v = self.q(f, a);
        }
        QValues::Stack(q, self.actions)
    }

    /// Adds `delta` to weight `index`.
    pub fn add(&mut self, index: usize, delta: f64) {
        if let Some(w) = self.weights.get_mut(index) {
            *w += delta;
        }
    }

    /// The weights (for tests and files).
    pub fn weights(&self) -> &[f64] {
        &self.weights
    }

    /// Checks a loaded table: sizes agree, all weights finite.
    pub fn validate(&self) -> Result<(), String> {
        let features = match &self.kind {
            Storage::Tabular { index } => {
                if index.values().any(|i| *i as usize >= index.len()) {
                    return Err("a state index is out of range".into());
                }
                index.len()
            }
            Storage::TileCoded {
                index,
                capacity,
                prior,
                ..
            } => {
                check_prior(prior, self.actions)?;
                if index.values().any(|i| *i as usize >= index.len()) {
                    return Err("a tile index is out of range".into());
                }
                if index.len() > *capacity {
                    return Err(format!(
                        "{} tiles, more than its capacity of {capacity}",
                        index.len()
                    ));
                }
                index.len()
            }
        };
        if self.weights.len() != features * self.actions {
            return Err(format!(
                "{} weights for {features} features x {} actions",
                self.weights.len(),
                self.actions
            ));
        }
        if self.weights.iter().any(|w| !w.is_finite()) {
            return Err("a weight is not finite".into());
        }
        Ok(())
    }
}

/// Checks a prior's rows: one finite value per action each.
fn check_prior(prior: &Prior, actions: usize) -> Result<(), String> {
    for (g, row) in prior {
        if row.len() != actions {
            return Err(format!(
                "prior row of group {g} has {} values; expected {actions}",
                row.len()
            ));
        }
        if row.iter().any(|v| !v.is_finite()) {
            return Err(format!("a prior value of group {g} is not finite"));
        }
    }
    Ok(())
}

/// A value function as stored in a policy file: keys or tiles in feature order (a `HashMap`'s order
/// never reaches a file), each with its row of action values.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
enum ValueFile {
    Tabular {
        actions: usize,
        keys: Vec<ObsKey>,
        q: Vec<Vec<f64>>,
    },
    /// Tiles as their 64-bit names, in feature order.
    TileIndex {
        actions: usize,
        tilings: usize,
        capacity: usize,
        tiles: Vec<Tile>,
        q: Vec<Vec<f64>>,
        /// The prior's rows by group, in group order (files without one have none).
        #[serde(default, skip_serializing_if = "Vec::is_empty")]
        prior: Vec<(u32, Vec<f64>)>,
    },
    /// The hashed tile table of qnav before tiles were indexed exactly: read only to say so.
    TileCoded {
        actions: usize,
        table_size: usize,
        tilings: usize,
        weights: Vec<(usize, f64)>,
    },
}

/// Keys in feature order from an index of feature numbers.
fn in_feature_order<K: Clone>(index: impl Iterator<Item = (K, u32)>) -> Vec<K> {
    let mut keys: Vec<(K, u32)> = index.collect();
    keys.sort_by_key(|(_, i)| *i);
    keys.into_iter().map(|(k, _)| k).collect()
}

impl From<ValueFunction> for ValueFile {
    fn from(v: ValueFunction) -> Self {
        let q = v
            .weights
            .chunks(v.actions.max(1))
            .map(<[f64]>::to_vec)
            .collect();
        match v.kind {
            Storage::Tabular { index } => ValueFile::Tabular {
                actions: v.actions,
                keys: in_feature_order(index.into_iter()),
                q,
            },
            Storage::TileCoded {
                index,
                tilings,
                capacity,
                prior,
                ..
            } => ValueFile::TileIndex {
                actions: v.actions,
                tilings,
                capacity,
                tiles: in_feature_order(index.into_iter()),
                q,
                prior: prior.into_iter().collect(),
            },
        }
    }
}

/// Checks that there is one row of `actions` values per key.
fn check_rows(keys: usize, q: &[Vec<f64>], actions: usize) -> Result<(), String> {
    if actions == 0 {
        return Err("0 actions".into());
    }
    if q.len() != keys || q.iter().any(|r| r.len() != actions) {
        return Err(format!(
            "{keys} keys but {} rows of q; expected one row of {actions} values per key",
            q.len()
        ));
    }
    Ok(())
}

impl TryFrom<ValueFile> for ValueFunction {
    type Error = String;
    fn try_from(f: ValueFile) -> Result<Self, String> {
        let v = match f {
            ValueFile::Tabular { actions, keys, q } => {
                check_rows(keys.len(), &q, actions)?;
                let n = keys.len();
                let index: WordMap<ObsKey, u32> = keys
                    .into_iter()
                    .enumerate()
                    .map(|(i, k)| (k, i as u32))
                    .collect();
                if index.len() != n {
                    return Err("a key appears twice".into());
                }
                ValueFunction {
                    actions,
                    kind: Storage::Tabular { index },
                    weights: q.into_iter().flatten().collect(),
                }
            }
            ValueFile::TileIndex {
                actions,
                tilings,
                capacity,
                tiles,
                q,
                prior,
            } => {
                check_rows(tiles.len(), &q, actions)?;
                if tilings == 0 {
                    return Err("0 tilings; expected at least 1 active tile per state".into());
                }
                if tiles.len() > capacity {
                    return Err(format!(
                        "{} tiles in an index of capacity {capacity}",
                        tiles.len()
                    ));
                }
                let groups = prior.len();
                let prior: Prior = prior.into_iter().collect();
                if prior.len() != groups {
                    return Err("a prior group appears twice".into());
                }
                let n = tiles.len();
                let index: TileIndex = tiles
                    .into_iter()
                    .enumerate()
                    .map(|(i, t)| (t, i as u32))
                    .collect();
                if index.len() != n {
                    return Err("a tile appears twice".into());
                }
                ValueFunction {
                    actions,
                    kind: Storage::TileCoded {
                        index,
                        tilings,
                        capacity,
                        overflowed: false,
                        prior,
                    },
                    weights: q.into_iter().flatten().collect(),
                }
            }
            ValueFile::TileCoded { .. } => {
                return Err(
                    "a hashed tile table (kind \"tile-coded\") from an older qnav, which \
                            cannot be read exactly; train the policy again"
                        .into(),
                );
            }
        };
        v.validate()?;
        Ok(v)
    }
}
