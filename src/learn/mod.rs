//! Learning: value functions over features, Watkins Q(lambda) with replacing traces, and the
//! epsilon-greedy policy. This module knows nothing about physics or worlds: it sees feature
//! indices (one per tabular state, one per tiling for tile codes) and action indices.

pub mod hash;
pub mod policy;
pub mod qlambda;
pub mod value;

pub use qlambda::{QLambda, QLambdaParams};
pub use value::{Features, ValueFunction};
