//! `Core`: one environment as the Python `qnav.QnavEnv` drives it. Steps return Gymnasium's
//! five-tuple built here, so that the Python layer adds no work per step.

use crate::errors::{poisoned, reset_needed, runtime, value_error};
use crate::settings::{Settings, StartChoice};
use crate::slot::{InfoData, Slot, StepData, outcome_py};
use pyo3::exceptions::PyTypeError;
use pyo3::intern;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};
use std::sync::Mutex;

/// One environment.
#[pyclass(module = "qnav._native")]
pub struct Core {
    slot: Mutex<Slot>,
}

/// The action index an `action` argument holds: 0 forward, 1 left, 2 right.
pub fn action_index(action: &Bound<'_, PyAny>) -> PyResult<usize> {
    let a: i64 = action.extract().map_err(|_| {
        PyTypeError::new_err(format!(
            "action: expected an integer 0 (forward), 1 (left) or 2 (right), got {}",
            action
                .repr()
                .map_or_else(|_| "a non-integer".to_owned(), |r| r.to_string())
        ))
    })?;
    let n = qnav::BasicAction::ALL.len() as i64;
    if !(0..n).contains(&a) {
        return Err(value_error(
            "action",
            format!("{a}; expected 0 (forward), 1 (left) or 2 (right)"),
        ));
    }
    Ok(a as usize)
}

/// `info` of one environment: fresh objects on every call.
pub fn info_dict<'py>(py: Python<'py>, info: &InfoData) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item(intern!(py, "outcome"), outcome_py(py, info.outcome))?;
    d.set_item(intern!(py, "basic_actions"), info.basic_actions)?;
    d.set_item(
        intern!(py, "episode_basic_actions"),
        info.episode_basic_actions,
    )?;
    d.set_item(intern!(py, "pose"), crate::ndarray::vector(py, &info.pose)?)?;
    d.set_item(intern!(py, "episode_index"), info.episode)?;
    Ok(d)
}

impl Core {
    fn lock(&self) -> PyResult<std::sync::MutexGuard<'_, Slot>> {
        self.slot.lock().map_err(|_| poisoned())
    }
}

#[pymethods]
impl Core {
    #[new]
    fn new(settings: &Settings) -> PyResult<Self> {
        Ok(Core {
            slot: Mutex::new(Slot::new(settings.shared.clone()).map_err(runtime)?),
        })
    }

    /// Starts an episode: `seed` (episode 0 of that seed) or the next episode; `options` may
    /// hold `"start"` (a world start's index) or `"pose"` (x_m, y_m, heading_rad). Returns
    /// (obs, info).
    #[pyo3(signature = (seed, options=None))]
    fn reset<'py>(
        &self,
        py: Python<'py>,
        seed: Option<u64>,
        options: Option<&Bound<'py, PyDict>>,
    ) -> PyResult<Bound<'py, PyTuple>> {
        let mut slot = self.lock()?;
        let start = StartChoice::from_options(slot.shared(), options)?;
        let data = slot.reset(seed, start).map_err(runtime)?;
        let obs = data.obs.to_py(py, &slot.shared().layout)?;
        PyTuple::new(py, [obs, info_dict(py, &data.info)?.into_any()])
    }

    /// One action: (obs, reward, terminated, truncated, info).
    fn step<'py>(
        &self,
        py: Python<'py>,
        action: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyTuple>> {
        let a = action_index(action)?;
        let mut slot = self.lock()?;
        let data: StepData = slot.step(a).map_err(|r| reset_needed(py, r.message()))?;
        let obs = data.obs.to_py(py, &slot.shared().layout)?;
        (
            obs,
            data.reward,
            data.terminated,
            data.truncated,
            info_dict(py, &data.info)?,
        )
            .into_pyobject(py)
    }

    /// Whether a seeded reset has happened (the Python layer seeds the first reset itself).
    #[getter]
    fn seeded(&self) -> PyResult<bool> {
        Ok(self.lock()?.seeded())
    }

    /// The current state drawn as an RGB image, shape (height, width, 3), uint8.
    fn render<'py>(&self, py: Python<'py>, width_px: usize) -> PyResult<Bound<'py, PyAny>> {
        let slot = self.lock()?;
        let image = crate::render::draw(slot.shared(), slot.env(), width_px)?;
        crate::ndarray::array(py, &[image.height, image.width, 3], &image.rgb)
    }
}
