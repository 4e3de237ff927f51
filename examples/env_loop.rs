//! Steps a paper-configured environment with a learner of your own: one-step tabular Q-learning
//! with epsilon-greedy exploration over color-RLPR's discrete keys in `office`, written here
//! rather than taken from qnav's Q(lambda). It prints the share of episodes that reach the goal
//! as it learns, then one greedy episode from every start:
//!
//! ```text
//! cargo run --release --example env_loop
//! ```

use qnav::rng::{Stream, stream};
use qnav::{BasicAction, Encoded, Encoding, NavEnv, ObsKey, Outcome, Pose2, ReprKind, draw_start};
use rand::Rng;
use std::collections::BTreeMap;

const EPISODES: u64 = 6000;
const ALPHA: f64 = 0.2;
const GAMMA: f64 = 0.98;
const EPSILON: f64 = 0.15;
const SEED: u64 = 0;

/// One row of action values per key seen (a `BTreeMap`, so nothing depends on hash order).
type Table = BTreeMap<ObsKey, [f64; BasicAction::ALL.len()]>;

fn key(encoding: &Encoding) -> ObsKey {
    match &encoding.encoded {
        Encoded::Key(k) => k.clone(),
        // Tile-coded kinds (GRLPR, metric) need function approximation, not a table.
        Encoded::Tiles(_) => unreachable!("color-RLPR gives discrete keys"),
    }
}

/// A best action, ties broken at random (from the seeded stream, so every run is the same):
/// an unseen key's actions are all tied, and always taking the first would never explore.
fn greedy(row: &[f64; BasicAction::ALL.len()], rng: &mut impl Rng) -> usize {
    let best = row.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let ties: Vec<usize> = (0..row.len()).filter(|&a| row[a] == best).collect();
    ties[rng.random_range(0..ties.len())]
}

/// Runs one episode with noise seed `ep_seed` from `start`; learns unless `epsilon` is `None`.
fn episode(
    env: &mut NavEnv,
    table: &mut Table,
    (ep_seed, start): (u64, Pose2),
    epsilon: Option<f64>,
    rng: &mut impl Rng,
) -> qnav::Result<Outcome> {
    let mut s = key(&env.reset(ep_seed, start)?);
    loop {
        let row = *table.entry(s.clone()).or_default();
        let a = match epsilon {
            Some(e) if rng.random::<f64>() < e => rng.random_range(0..row.len()),
            _ => greedy(&row, rng),
        };
        let step = env.step(a);
        let next = key(&step.encoding);
        if epsilon.is_some() {
            let bootstrap = if step.terminated {
                0.0
            } else {
                let r = table.entry(next.clone()).or_default();
                r.iter().copied().fold(f64::NEG_INFINITY, f64::max)
            };
            let q = &mut table.entry(s.clone()).or_default()[a];
            *q += ALPHA * (step.reward + GAMMA * bootstrap - *q);
        }
        if step.terminated || step.truncated {
            return Ok(step.outcome);
        }
        s = next;
    }
}

fn main() -> qnav::Result<()> {
    let mut env = NavEnv::paper("office", ReprKind::ColorRlpr)?;
    let mut table = Table::new();
    let mut rng = stream(SEED, Stream::Policy);
    let mut goals = 0;
    for ep in 0..EPISODES {
        // As `qnav train` does: each episode's noise and start from its own seed.
        let ep_seed = qnav::episode_seed(SEED, ep);
        let start = draw_start(env.world(), None, ep_seed);
        if episode(
            &mut env,
            &mut table,
            (ep_seed, start),
            Some(EPSILON),
            &mut rng,
        )? == Outcome::Goal
        {
            goals += 1;
        }
        if (ep + 1) % 1000 == 0 {
            println!(
                "episodes {:>4}-{:>4}: {goals:>3}/1000 reach the goal, {} keys seen",
                ep - 998,
                ep + 1,
                table.len()
            );
            goals = 0;
        }
    }
    let starts = env.world().starts.clone();
    let mut reached = 0;
    for (i, start) in starts.iter().enumerate() {
        let test = (qnav::episode_seed(SEED, EPISODES + i as u64), *start);
        if episode(&mut env, &mut table, test, None, &mut rng)? == Outcome::Goal {
            reached += 1;
        }
    }
    println!("greedy: {reached}/{} starts reach the goal", starts.len());
    Ok(())
}
