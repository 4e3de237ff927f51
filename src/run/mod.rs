//! One run: a training run into its directory (config, protocol, curve, summary, policy files,
//! figures, lock) and the runs of one policy (evaluation, inspection, observation, open-loop
//! drives).

pub mod background;
pub mod commit;
pub mod config;
pub mod curve;
pub mod drive;
pub mod eval;
pub mod figures;
pub mod inspect;
pub mod lock;
pub mod observe;
pub mod policy_file;
pub mod record_every;
pub mod run_dir;
pub mod stop;
pub mod summary;
pub mod timing;
pub mod train;
