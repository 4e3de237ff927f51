//! Errors as Python exceptions: bad input is a `ValueError` (or `TypeError`) that names the
//! parameter and says what was expected; a step out of order is Gymnasium's `ResetNeeded`. Nothing
//! the caller passes may panic across the FFI boundary.

use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use std::fmt::Display;

/// `ValueError("{param}: {message}")`.
pub fn value_error(param: &str, message: impl Display) -> PyErr {
    PyValueError::new_err(format!("{param}: {message}"))
}

/// A qnav error about the value of `param`, as a `ValueError` naming it. A config error's own
/// field (`repr.kind`) is qnav's name for it, not the Python one, so only its message is kept;
/// file errors keep their path and location (`worlds/x.toml: walls[3].b: ...`).
pub fn from_qnav(param: &str, e: qnav::Error) -> PyErr {
    match e {
        qnav::Error::Config { message, .. } => value_error(param, message),
        e => value_error(param, e),
    }
}

/// A qnav error while running (building a backend again, resetting): not the caller's input.
pub fn runtime(e: qnav::Error) -> PyErr {
    PyRuntimeError::new_err(e.to_string())
}

/// Gymnasium's `ResetNeeded` (what its `OrderEnforcing` wrapper raises), so callers catch one
/// exception type whether or not the environment is wrapped.
pub fn reset_needed(py: Python<'_>, message: &str) -> PyErr {
    let made = py
        .import("gymnasium.error")
        .and_then(|m| m.getattr("ResetNeeded"))
        .and_then(|class| class.call1((message,)));
    match made {
        Ok(instance) => PyErr::from_value(instance),
        Err(_) => PyRuntimeError::new_err(message.to_owned()),
    }
}

/// A poisoned lock: a panic inside an earlier call (a bug), reported instead of propagated.
pub fn poisoned() -> PyErr {
    PyRuntimeError::new_err(
        "the environment is unusable after an internal error in an earlier call; create a new one",
    )
}
