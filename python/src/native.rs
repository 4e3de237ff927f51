//! Rust-side references for the tests and the benchmark: `rollout` drives qnav's `NavEnv`
//! directly, the way `qnav train` starts an episode, without any of this crate's bookkeeping;
//! `loop_steps` is the native loop the Python environments are timed against.

use crate::errors::{runtime, value_error};
use crate::settings::Settings;
use crate::slot::{SendEnv, outcome_name};
use pyo3::prelude::*;
use qnav::episode_seed;
use std::time::Instant;

/// One transition of a rollout: (outcome, reward, terminated, truncated, basic actions, pose).
type Transition = (&'static str, f64, bool, bool, usize, (f64, f64, f64));

/// Episode `episode` of run seed `seed` in a freshly built `NavEnv`, started as `qnav train`
/// starts it (the start drawn from the episode's Starts stream), then `actions` until it ends.
/// Each action is checked first.
#[pyfunction]
pub fn rollout(
    settings: &Settings,
    seed: u64,
    episode: u64,
    actions: Vec<usize>,
) -> PyResult<Vec<Transition>> {
    let shared = &settings.shared;
    let mut env = shared.build_env().map_err(runtime)?;
    let ep_seed = episode_seed(seed, episode);
    let start = shared.draw_start(ep_seed);
    env.reset(ep_seed, start).map_err(runtime)?;
    let mut out = Vec::new();
    for a in actions {
        if a >= qnav::BasicAction::ALL.len() {
            return Err(value_error("actions", format!("{a}; expected 0, 1 or 2")));
        }
        let s = env.step(a);
        let p = env.sim().pose();
        out.push((
            outcome_name(s.outcome),
            s.reward,
            s.terminated,
            s.truncated,
            s.basic_actions,
            (p.x_m, p.y_m, qnav::geom::wrap_angle(p.heading_rad)),
        ));
        if s.terminated || s.truncated {
            break;
        }
    }
    Ok(out)
}

/// The native loop: one environment per seed, each taking its column of `actions` (rows are
/// time steps). `next_step`: an environment that ended resets at its next row instead of
/// stepping (a vector environment's autoreset); otherwise it resets at once and steps the next
/// row (a single environment's loop). Returns (steps taken, resets, seconds), steps without the
/// autoreset rows, so the work is exactly that of the same loop from Python.
#[pyfunction]
pub fn loop_steps(
    py: Python<'_>,
    settings: &Settings,
    seeds: Vec<u64>,
    actions: Vec<Vec<usize>>,
    next_step: bool,
) -> PyResult<(u64, u64, f64)> {
    let shared = settings.shared.clone();
    if actions.iter().any(|row| row.len() != seeds.len()) {
        return Err(value_error(
            "actions",
            format!("every row must hold {} actions, one per seed", seeds.len()),
        ));
    }
    if actions.iter().flatten().any(|a| *a >= 3) {
        return Err(value_error("actions", "expected 0, 1 or 2"));
    }
    let mut envs = Vec::new();
    for _ in &seeds {
        envs.push(crate::slot::SendEnv(shared.build_env().map_err(runtime)?));
    }
    py.detach(move || -> qnav::Result<(u64, u64, f64)> {
        let start_of = |ep_seed: u64| shared.draw_start(ep_seed);
        let (mut steps, mut resets) = (0u64, 0u64);
        let t0 = Instant::now();
        for (j, (SendEnv(env), seed)) in envs.iter_mut().zip(&seeds).enumerate() {
            let mut episode = 0u64;
            let ep = episode_seed(*seed, episode);
            env.reset(ep, start_of(ep))?;
            let mut ended = false;
            for row in &actions {
                if ended && next_step {
                    episode += 1;
                    let ep = episode_seed(*seed, episode);
                    env.reset(ep, start_of(ep))?;
                    resets += 1;
                    ended = false;
                    continue;
                }
                let s = env.step(row[j]);
                steps += 1;
                ended = s.terminated || s.truncated;
                if ended && !next_step {
                    episode += 1;
                    let ep = episode_seed(*seed, episode);
                    env.reset(ep, start_of(ep))?;
                    resets += 1;
                    ended = false;
                }
            }
        }
        Ok((steps, resets, t0.elapsed().as_secs_f64()))
    })
    .map_err(runtime)
}
