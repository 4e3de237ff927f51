//! Action values as sums of weights over active features: Q(s, a) = sum over i in F(s) of
//! w[i][a]. A tabular value function has one feature per distinct state (assigned in order of first
//! appearance); a tile-coded one has one per tiling, hashed into a fixed table. Both share the
//! update, so Watkins Q(lambda) is written once.

use crate::repr::{Encoded, ObsKey};
use serde::{Deserialize, Serialize};
use std::collections::HashMap;

/// The active features of a state: indices into the weight table, each with weight 1.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub struct Features(pub Vec<u32>);

/// Tabular (hash map from observation to a state index) or tile-coded (fixed table) action values.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(into = "ValueFile", try_from = "ValueFile")]
pub struct ValueFunction {
    actions: usize,
    kind: Storage,
    /// w[feature * actions + action].
    weights: Vec<f64>,
}

#[derive(Debug, Clone, PartialEq)]
enum Storage {
    Tabular { index: HashMap<ObsKey, u32> },
    TileCoded { table_size: usize, tilings: usize },
}

impl ValueFunction {
    /// An empty table for discrete keys.
    pub fn tabular(actions: usize) -> Self {
        Self {
            actions,
            kind: Storage::Tabular {
                index: HashMap::new(),
            },
            weights: Vec::new(),
        }
    }

    /// A zeroed weight table for `tilings` active tiles out of `table_size`.
    pub fn tile_coded(actions: usize, table_size: usize, tilings: usize) -> Self {
        Self {
            actions,
            kind: Storage::TileCoded {
                table_size,
                tilings,
            },
            weights: vec![0.0; table_size * actions],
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

    /// Distinct states seen (tabular) or weights that are non-zero for some action (tile-coded).
    pub fn states(&self) -> usize {
        match &self.kind {
            Storage::Tabular { index } => index.len(),
            Storage::TileCoded { .. } => self
                .weights
                .chunks(self.actions)
                .filter(|w| w.iter().any(|x| *x != 0.0))
                .count(),
        }
    }

    /// The features of an encoded observation, adding a new state to a tabular table.
    pub fn features(&mut self, e: &Encoded) -> Features {
        match (&mut self.kind, e) {
            (Storage::Tabular { index }, Encoded::Key(k)) => {
                let next = index.len() as u32;
                let i = *index.entry(k.clone()).or_insert(next);
                if i == next {
                    self.weights.extend(std::iter::repeat_n(0.0, self.actions));
                }
                Features(vec![i])
            }
            (Storage::TileCoded { .. }, Encoded::Tiles(t)) => Features(t.clone()),
            // A representation and a value function that do not match is a programming error
            // caught by construction (`Agent::new`); an unseen state has no features.
            _ => Features(Vec::new()),
        }
    }

    /// Features without adding anything: an unseen tabular state has none (its values are 0).
    pub fn features_readonly(&self, e: &Encoded) -> Features {
        match (&self.kind, e) {
            (Storage::Tabular { index }, Encoded::Key(k)) => {
                Features(index.get(k).map(|i| vec![*i]).unwrap_or_default())
            }
            (Storage::TileCoded { .. }, Encoded::Tiles(t)) => Features(t.clone()),
            _ => Features(Vec::new()),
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
            Storage::TileCoded { .. } => 0,
        };
        weights + index
    }

    /// Index of weight (feature, action).
    pub fn weight_index(&self, feature: u32, action: usize) -> usize {
        feature as usize * self.actions + action
    }

    /// Q(s, a).
    pub fn q(&self, f: &Features, action: usize) -> f64 {
        f.0.iter()
            .map(|i| {
                self.weights
                    .get(self.weight_index(*i, action))
                    .copied()
                    .unwrap_or(0.0)
            })
            .sum()
    }

    /// Q(s, .) for every action.
    pub fn q_all(&self, f: &Features) -> Vec<f64> {
        (0..self.actions).map(|a| self.q(f, a)).collect()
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
            Storage::TileCoded { table_size, .. } => *table_size,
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

/// A value function as stored in a policy file: tabular keys in index order (a `HashMap`'s order
/// never reaches a file) with dense values; tile-coded weights sparse, only the non-zero ones.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
enum ValueFile {
    Tabular {
        actions: usize,
        keys: Vec<ObsKey>,
        q: Vec<Vec<f64>>,
    },
    TileCoded {
        actions: usize,
        table_size: usize,
        tilings: usize,
        /// (weight index, value) for every non-zero weight, in index order.
        weights: Vec<(usize, f64)>,
    },
}

impl From<ValueFunction> for ValueFile {
    fn from(v: ValueFunction) -> Self {
        match v.kind {
            Storage::Tabular { index } => {
                let mut keys: Vec<(ObsKey, u32)> = index.into_iter().collect();
                keys.sort_by_key(|(_, i)| *i);
                ValueFile::Tabular {
                    actions: v.actions,
                    keys: keys.into_iter().map(|(k, _)| k).collect(),
                    q: v.weights
                        .chunks(v.actions.max(1))
                        .map(<[f64]>::to_vec)
                        .collect(),
                }
            }
            Storage::TileCoded {
                table_size,
                tilings,
            } => ValueFile::TileCoded {
                actions: v.actions,
                table_size,
                tilings,
                weights: v
                    .weights
                    .iter()
                    .enumerate()
                    .filter(|(_, w)| **w != 0.0)
                    .map(|(i, w)| (i, *w))
                    .collect(),
            },
        }
    }
}

impl TryFrom<ValueFile> for ValueFunction {
    type Error = String;
    fn try_from(f: ValueFile) -> Result<Self, String> {
        let v = match f {
            ValueFile::Tabular { actions, keys, q } => {
                if q.len() != keys.len() || q.iter().any(|r| r.len() != actions) {
                    return Err(format!(
                        "{} keys but {} rows of q; expected one row of {actions} values per key",
                        keys.len(),
                        q.len()
                    ));
                }
                let n = keys.len();
                let index: HashMap<ObsKey, u32> = keys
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
            ValueFile::TileCoded {
                actions,
                table_size,
                tilings,
                weights,
            } => {
                if table_size == 0 || table_size > 1 << 28 || actions == 0 {
                    return Err(format!(
                        "table_size {table_size} x {actions} actions is not a table"
                    ));
                }
                let mut v = ValueFunction::tile_coded(actions, table_size, tilings);
                for (i, w) in weights {
                    if i >= v.weights.len() {
                        return Err(format!("weight index {i} is beyond the table"));
                    }
                    v.weights[i] = w;
                }
                v
            }
        };
        v.validate()?;
        Ok(v)
    }
}
