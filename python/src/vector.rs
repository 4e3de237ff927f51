//! `VecCore`: N environments stepped in one call, in parallel on rayon's threads with the GIL
//! released, with Gymnasium 1.x's next-step autoreset: an environment that ended in one step is
//! reset by the next (its action ignored; reward 0, neither flag set, the reset's info).

use crate::errors::{poisoned, runtime, value_error};
use crate::layout::{ObsData, batch_to_py};
use crate::settings::{Settings, Shared, StartChoice};
use crate::single::action_index;
use crate::slot::{Slot, StepData, outcome_name, outcome_py};
use pyo3::exceptions::PyRuntimeError;
use pyo3::intern;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString, PyTuple};
use rayon::prelude::*;
use std::sync::{Arc, Mutex};

/// What the environments hold between calls.
struct Batch {
    slots: Vec<Slot>,
    /// Ended in the last step: the next step resets it.
    autoreset: Vec<bool>,
    /// The last observation of each (a masked reset returns every environment's).
    last: Vec<ObsData>,
}

/// N environments.
#[pyclass(module = "qnav._native")]
pub struct VecCore {
    shared: Arc<Shared>,
    batch: Mutex<Batch>,
    pool: Option<rayon::ThreadPool>,
}

/// The infos of a batch, as Gymnasium's vector environments merge them: one array per key and a
/// `_key` mask (every environment reports every key).
fn infos<'py>(py: Python<'py>, data: &[&StepData]) -> PyResult<Bound<'py, PyDict>> {
    let n = data.len();
    let d = PyDict::new(py);
    let object_array = crate::ndarray::objects(
        py,
        data.iter()
            .map(|s| outcome_py(py, s.info.outcome).clone().into_any())
            .collect(),
    )?;
    let ints = |f: &dyn Fn(&StepData) -> i64| -> PyResult<Bound<'py, PyAny>> {
        crate::ndarray::vector(py, &data.iter().map(|s| f(s)).collect::<Vec<i64>>())
    };
    let poses: Vec<f64> = data.iter().flat_map(|s| s.info.pose).collect();
    let entries = [
        (
            intern!(py, "outcome"),
            intern!(py, "_outcome"),
            object_array,
        ),
        (
            intern!(py, "basic_actions"),
            intern!(py, "_basic_actions"),
            ints(&|s| s.info.basic_actions as i64)?,
        ),
        (
            intern!(py, "episode_basic_actions"),
            intern!(py, "_episode_basic_actions"),
            ints(&|s| s.info.episode_basic_actions as i64)?,
        ),
        (
            intern!(py, "pose"),
            intern!(py, "_pose"),
            crate::ndarray::array(py, &[n, 3], &poses)?,
        ),
        (
            intern!(py, "episode_index"),
            intern!(py, "_episode_index"),
            ints(&|s| s.info.episode as i64)?,
        ),
    ];
    let all = vec![true; n];
    for (key, mask_key, value) in entries {
        d.set_item(key, value)?;
        // A mask of its own per key, as Gymnasium's vector environments make them.
        d.set_item(mask_key, crate::ndarray::vector(py, &all)?)?;
    }
    Ok(d)
}

impl VecCore {
    fn lock(&self) -> PyResult<std::sync::MutexGuard<'_, Batch>> {
        self.batch.lock().map_err(|_| poisoned())
    }

    /// Runs `work` on every slot with its index, in parallel when there are several.
    fn each<R: Send>(
        &self,
        py: Python<'_>,
        slots: &mut [Slot],
        work: impl Fn(usize, &mut Slot) -> R + Sync,
    ) -> Vec<R> {
        if slots.len() == 1 {
            return vec![work(0, &mut slots[0])];
        }
        py.detach(|| {
            let mut run = || {
                slots
                    .par_iter_mut()
                    .enumerate()
                    .map(|(i, s)| work(i, s))
                    .collect()
            };
            match &self.pool {
                Some(pool) => pool.install(run),
                None => run(),
            }
        })
    }
}

#[pymethods]
impl VecCore {
    #[new]
    #[pyo3(signature = (settings, num_envs, num_threads=None))]
    fn new(settings: &Settings, num_envs: i64, num_threads: Option<i64>) -> PyResult<Self> {
        if num_envs < 1 {
            return Err(value_error(
                "num_envs",
                format!("{num_envs}; expected at least 1"),
            ));
        }
        let pool = match num_threads {
            None => None,
            Some(t) if t < 1 => {
                return Err(value_error(
                    "num_threads",
                    format!("{t}; expected at least 1 (or None: one per core)"),
                ));
            }
            Some(t) => Some(
                rayon::ThreadPoolBuilder::new()
                    .num_threads(t as usize)
                    .build()
                    .map_err(|e| PyRuntimeError::new_err(format!("num_threads: {e}")))?,
            ),
        };
        let shared = settings.shared.clone();
        let slots = (0..num_envs)
            .map(|_| Slot::new(shared.clone()))
            .collect::<qnav::Result<Vec<_>>>()
            .map_err(runtime)?;
        let n = slots.len();
        Ok(VecCore {
            shared,
            batch: Mutex::new(Batch {
                slots,
                autoreset: vec![false; n],
                last: vec![ObsData::default(); n],
            }),
            pool,
        })
    }

    /// Resets the environments `mask` selects (all without one), each with its seed (None: its
    /// next episode) and the start `options` names. Returns (obs, infos) for all environments,
    /// the infos of the reset ones.
    #[pyo3(signature = (seeds, mask=None, options=None))]
    fn reset<'py>(
        &self,
        py: Python<'py>,
        seeds: Vec<Option<u64>>,
        mask: Option<Vec<bool>>,
        options: Option<&Bound<'py, PyDict>>,
    ) -> PyResult<Bound<'py, PyTuple>> {
        let mut guard = self.lock()?;
        let batch = &mut *guard;
        let n = batch.slots.len();
        if seeds.len() != n {
            return Err(value_error(
                "seed",
                format!("{} seeds for {n} environments", seeds.len()),
            ));
        }
        let mask = mask.unwrap_or_else(|| vec![true; n]);
        let start = StartChoice::from_options(&self.shared, options)?;
        let results = self.each(py, &mut batch.slots, |i, slot| {
            mask[i].then(|| slot.reset(seeds[i], start))
        });
        let mut reset = Vec::new();
        for (i, r) in results.into_iter().enumerate() {
            if let Some(r) = r {
                let data = r.map_err(runtime)?;
                batch.autoreset[i] = false;
                batch.last[i] = data.obs.clone();
                reset.push(data);
            }
        }
        let all: Vec<&ObsData> = batch.last.iter().collect();
        let obs = batch_to_py(py, &self.shared.layout, &all)?;
        let info = if reset.len() == n {
            infos(py, &reset.iter().collect::<Vec<_>>())?
        } else {
            masked_infos(py, &reset, &mask)?
        };
        PyTuple::new(py, [obs, info.into_any()])
    }

    /// One action per environment: (obs, rewards, terminations, truncations, infos).
    fn step<'py>(
        &self,
        py: Python<'py>,
        actions: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyTuple>> {
        let mut guard = self.lock()?;
        let batch = &mut *guard;
        let n = batch.slots.len();
        let items: Vec<Bound<'py, PyAny>> = actions
            .try_iter()
            .map_err(|_| value_error("actions", format!("expected {n} integers")))?
            .collect::<PyResult<_>>()?;
        if items.len() != n {
            return Err(value_error(
                "actions",
                format!("{} actions for {n} environments", items.len()),
            ));
        }
        let actions: Vec<usize> = items.iter().map(action_index).collect::<PyResult<_>>()?;
        let autoreset = batch.autoreset.clone();
        let results = self.each(py, &mut batch.slots, |i, slot| {
            if autoreset[i] {
                slot.reset(None, None).map_err(|e| Err(e.to_string()))
            } else {
                slot.step(actions[i]).map_err(Ok)
            }
        });
        let mut data = Vec::with_capacity(n);
        for (i, r) in results.into_iter().enumerate() {
            let d = match r {
                Ok(d) => d,
                Err(Ok(refused)) => return Err(crate::errors::reset_needed(py, refused.message())),
                Err(Err(message)) => return Err(PyRuntimeError::new_err(message)),
            };
            batch.autoreset[i] = d.terminated || d.truncated;
            batch.last[i] = d.obs.clone();
            data.push(d);
        }
        let refs: Vec<&StepData> = data.iter().collect();
        let obs = batch_to_py(
            py,
            &self.shared.layout,
            &refs.iter().map(|d| &d.obs).collect::<Vec<_>>(),
        )?;
        let rewards: Vec<f64> = data.iter().map(|d| d.reward).collect();
        let terms: Vec<bool> = data.iter().map(|d| d.terminated).collect();
        let truncs: Vec<bool> = data.iter().map(|d| d.truncated).collect();
        PyTuple::new(
            py,
            [
                obs,
                crate::ndarray::vector(py, &rewards)?,
                crate::ndarray::vector(py, &terms)?,
                crate::ndarray::vector(py, &truncs)?,
                infos(py, &refs)?.into_any(),
            ],
        )
    }

    /// Number of environments.
    #[getter]
    fn num_envs(&self) -> PyResult<usize> {
        Ok(self.lock()?.slots.len())
    }

    /// Environment `index` drawn as an RGB image (height, width, 3), uint8.
    fn render<'py>(
        &self,
        py: Python<'py>,
        index: usize,
        width_px: usize,
    ) -> PyResult<Bound<'py, PyAny>> {
        let batch = self.lock()?;
        let slot = batch.slots.get(index).ok_or_else(|| {
            value_error(
                "index",
                format!("{index}; expected below {}", batch.slots.len()),
            )
        })?;
        let image = crate::render::draw(&self.shared, slot.env(), width_px)?;
        crate::ndarray::array(py, &[image.height, image.width, 3], &image.rgb)
    }
}

/// The infos of a masked reset: the reset environments' values, zeros elsewhere, masks saying
/// which (Gymnasium's `_add_info` layout).
fn masked_infos<'py>(
    py: Python<'py>,
    reset: &[StepData],
    mask: &[bool],
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    if reset.is_empty() {
        return Ok(d);
    }
    let n = mask.len();
    let mut rows = reset.iter();
    let mut outcome = Vec::with_capacity(n);
    let (mut basic, mut episode_basic, mut episode) = (vec![0i64; n], vec![0i64; n], vec![0i64; n]);
    let mut pose = vec![0f64; 3 * n];
    for i in 0..n {
        match mask[i].then(|| rows.next()).flatten() {
            Some(s) => {
                outcome.push(Some(outcome_name(s.info.outcome)));
                basic[i] = s.info.basic_actions as i64;
                episode_basic[i] = s.info.episode_basic_actions as i64;
                episode[i] = s.info.episode as i64;
                pose[3 * i..3 * i + 3].copy_from_slice(&s.info.pose);
            }
            None => outcome.push(None),
        }
    }
    let object_array = crate::ndarray::objects(
        py,
        outcome
            .into_iter()
            .map(|o| {
                o.map_or_else(
                    || py.None().into_bound(py),
                    |o| PyString::intern(py, o).into_any(),
                )
            })
            .collect(),
    )?;
    let entries: [(&str, Bound<'py, PyAny>); 5] = [
        ("outcome", object_array),
        ("basic_actions", crate::ndarray::vector(py, &basic)?),
        (
            "episode_basic_actions",
            crate::ndarray::vector(py, &episode_basic)?,
        ),
        ("pose", crate::ndarray::array(py, &[n, 3], &pose)?),
        ("episode_index", crate::ndarray::vector(py, &episode)?),
    ];
    for (key, value) in entries {
        d.set_item(key, value)?;
        d.set_item(format!("_{key}"), crate::ndarray::vector(py, mask)?)?;
    }
    Ok(d)
}
