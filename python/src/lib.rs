//! `qnav._native`: qnav's navigation environment for Python. The Python package `qnav` wraps these
//! classes as a Gymnasium `Env` and `VectorEnv`; everything per step (the physics, the encoding,
//! the numpy observations, the vector's parallel steps and autoresets) happens here.

mod errors;
mod layout;
mod native;
mod ndarray;
mod render;
mod settings;
mod single;
mod slot;
mod vector;

use pyo3::prelude::*;

/// The module.
#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<settings::Settings>()?;
    m.add_class::<single::Core>()?;
    m.add_class::<vector::VecCore>()?;
    m.add_function(wrap_pyfunction!(native::rollout, m)?)?;
    m.add_function(wrap_pyfunction!(native::loop_steps, m)?)?;
    let worlds: Vec<&str> = qnav::WORLDS.iter().map(|w| w.0).collect();
    m.add("BUNDLED_WORLDS", worlds)?;
    let robots: Vec<&str> = qnav::ROBOTS.iter().map(|r| r.0).collect();
    m.add("BUNDLED_ROBOTS", robots)?;
    let reprs: Vec<&str> = qnav::ReprKind::ALL.iter().map(|k| k.name()).collect();
    m.add("REPRESENTATIONS", reprs)?;
    m.add("DYNAMICS_PROFILES", qnav::DynamicsProfile::names())?;
    m.add("RLPR_BIT_NAMES", qnav::repr::BIT_NAMES.to_vec())?;
    m.add(
        "ACTIONS",
        qnav::BasicAction::ALL.map(qnav::BasicAction::name).to_vec(),
    )?;
    m.add("VERSION", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
