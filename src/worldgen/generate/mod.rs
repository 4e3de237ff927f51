//! Procedural worlds (`qnav world generate`), each a pure function of its kind, its seed and the
//! settings: the layout is drawn from the seed's own random stream ([`crate::rng::Stream::Worlds`]),
//! the starts and goal placed on it without randomness ([`super::place`]).
//!
//! - `corridors`: the paper's Fig. 8 kind, a grid of blocks with corridors round and between
//!   them, some corridor pieces filled in; no dead ends (every junction keeps two ways or more).
//! - `office`: the paper's Fig. 1 kind, a corridor along the world with rooms on both sides, each
//!   room with one door to the corridor: every room a dead end.
//! - `maze`: a perfect maze (randomised depth-first search) of square-ish cells.
//!
//! Every corridor, door and maze cell is at least [`GenerateConfig::min_width_d`] robot sizes
//! wide; every world is connected, has unique landmarks (or none) and passes the world file's
//! checks. A size too small for the kind is an error naming `generate.size_m`.

mod layout;

use super::place::{Cells, GOAL_RADII, Landmarks, PlaceConfig, START_MARGIN_M, place};
use crate::error::{Error, Result};
use crate::world::{Wall, World};
use layout::{Layout, SOLID};
use rand::Rng as _;
use rand::seq::SliceRandom;

/// The kinds of generated world.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Kind {
    /// Blocks with corridors round and between them, no dead ends.
    Corridors,
    /// Rooms off a corridor.
    Office,
    /// A perfect maze.
    Maze,
}

impl Kind {
    /// The kind's name.
    pub fn name(self) -> &'static str {
        match self {
            Kind::Corridors => "corridors",
            Kind::Office => "office",
            Kind::Maze => "maze",
        }
    }

    /// The default size, metres: the paper's corridors (12 x 8) and office (about 16 x 8) worlds,
    /// and an 8 x 8 maze.
    pub fn default_size_m(self) -> (f64, f64) {
        match self {
            Kind::Corridors => (12.0, 8.0),
            Kind::Office => (16.0, 8.0),
            Kind::Maze => (8.0, 8.0),
        }
    }
}

/// The prefix of a generated world's name: `generated-KIND-SEED` is the world `qnav world
/// generate --kind KIND --seed SEED` writes with its default settings.
pub const NAME_PREFIX: &str = "generated-";

/// The kinds, in the order the command line lists them.
pub const KINDS: [Kind; 3] = [Kind::Corridors, Kind::Office, Kind::Maze];

/// The name [`world`] resolves to the generated world of `kind` and `seed` (default settings).
pub fn name(kind: Kind, seed: u64) -> String {
    format!("{NAME_PREFIX}{}-{seed}", kind.name())
}

/// A world file, a bundled world, or a generated one by [`name`] (`generated-corridors-17`):
/// what a study over generated worlds loads its worlds with.
pub fn world(name_or_path: &str) -> Result<World> {
    Ok(world_annotated(name_or_path)?.0)
}

/// [`world`] with the regions its file names (a generated world names none).
pub fn world_annotated(name_or_path: &str) -> Result<(World, Vec<crate::world::regions::Region>)> {
    if std::path::Path::new(name_or_path).is_file() || !name_or_path.starts_with(NAME_PREFIX) {
        return crate::bundled::world_annotated(name_or_path);
    }
    let parsed = (name_or_path.strip_prefix(NAME_PREFIX))
        .and_then(|rest| rest.rsplit_once('-'))
        .and_then(|(kind, seed)| {
            let kind = KINDS.into_iter().find(|k| k.name() == kind)?;
            Some((kind, seed.parse::<u64>().ok()?))
        });
    let Some((kind, seed)) = parsed else {
        return Err(Error::config(
            "world",
            format!(
                "{name_or_path:?}; a generated world is named {NAME_PREFIX}KIND-SEED with KIND \
                 one of {} and SEED a whole number",
                KINDS.map(Kind::name).join(", ")
            ),
        ));
    };
    Ok((generate(&GenerateConfig::new(kind), seed)?, Vec::new()))
}

/// The default narrowest corridor, robot sizes: the paper's office has its narrowest dead end at
/// 0.8 m, 4 d for the 0.2 m robot.
pub const MIN_WIDTH_D: f64 = 4.0;

/// How to generate worlds.
#[derive(Debug, Clone, PartialEq)]
pub struct GenerateConfig {
    /// The kind.
    pub kind: Kind,
    /// Width and height, metres (default [`Kind::default_size_m`]).
    pub size_m: Option<(f64, f64)>,
    /// The narrowest corridor, door or maze cell, robot sizes d.
    pub min_width_d: f64,
    /// The robot's size d, metres.
    pub robot_size_m: f64,
    /// The robot's radius, metres.
    pub robot_radius_m: f64,
    /// Which walls are landmarks.
    pub landmarks: Landmarks,
    /// How many starts.
    pub starts: usize,
}

impl GenerateConfig {
    /// The settings for `kind` and the bundled diffbot (d = 0.2 m, radius 0.1 m).
    pub fn new(kind: Kind) -> Self {
        Self {
            kind,
            size_m: None,
            min_width_d: MIN_WIDTH_D,
            robot_size_m: 0.2,
            robot_radius_m: 0.1,
            landmarks: Landmarks::PerWall,
            starts: super::place::DEFAULT_STARTS,
        }
    }
}

/// The world of `seed`.
pub fn generate(config: &GenerateConfig, seed: u64) -> Result<World> {
    let (w_m, h_m) = config.size_m.unwrap_or(config.kind.default_size_m());
    for (v, what) in [(w_m, "width"), (h_m, "height")] {
        if !(v.is_finite() && v > 0.0 && v <= 1000.0) {
            return Err(Error::config(
                "generate.size_m",
                format!("{v} m {what}; expected a positive size of at most 1000 m"),
            ));
        }
    }
    let d = config.robot_size_m;
    if !(config.min_width_d.is_finite() && config.min_width_d * d > 2.0 * config.robot_radius_m) {
        return Err(Error::config(
            "generate.min_width_d",
            format!(
                "{} robot sizes ({:.3} m); expected corridors wider than the robot ({:.3} m)",
                config.min_width_d,
                config.min_width_d * d,
                2.0 * config.robot_radius_m
            ),
        ));
    }
    let cm = |m: f64| (m * 100.0).round() as u32;
    let size = (cm(w_m), cm(h_m));
    let min_cm = (config.min_width_d * d * 100.0).ceil() as u32;
    let mut rng = crate::rng::stream(seed, crate::rng::Stream::Worlds);
    let layout = match config.kind {
        Kind::Maze => maze(size, min_cm, &mut rng)?,
        Kind::Corridors => corridors(size, min_cm, &mut rng)?,
        Kind::Office => office(size, min_cm, &mut rng)?,
    };
    let mut walls: Vec<Wall> = layout
        .walls()
        .into_iter()
        .map(|segment| Wall {
            segment,
            landmark: None,
            color: None,
        })
        .collect();
    config.landmarks.apply(&mut walls);
    let (lw, lh) = layout.size_m();
    let cells = Cells::from_walls(
        &walls,
        (crate::geom::P2::origin(), crate::geom::P2::new(lw, lh)),
        0.1,
        config.robot_radius_m + START_MARGIN_M,
        |p| layout.is_free(p),
    );
    let place_config = PlaceConfig {
        starts: config.starts,
        goal: None,
        goal_radius_m: GOAL_RADII * config.robot_radius_m,
        robot_radius_m: config.robot_radius_m,
    };
    let (starts, goal) = place(&walls, &cells, &place_config, "generate.kind")?;
    let name = format!("{}-{seed}", config.kind.name());
    let world = World {
        // What it is; the command that made it is its caller's to add (`qnav world generate`
        // puts its own command line in front).
        description: format!(
            "{lw} x {lh} m, corridors at least {:.2} m ({} robot sizes) wide, {} walls.",
            f64::from(min_cm) / 100.0,
            config.min_width_d,
            walls.len()
        ),
        name,
        wall_height_m: crate::world::file::DEFAULT_WALL_HEIGHT_M,
        wall_thickness_m: crate::world::file::DEFAULT_WALL_THICKNESS_M,
        robot_radius_m: config.robot_radius_m,
        walls,
        starts,
        goal,
    };
    // The world file's own checks, as `world check` runs them.
    crate::world::file::parse(
        &crate::world::file::to_toml(&world),
        std::path::Path::new(&world.name),
    )?;
    Ok(world)
}

/// The worlds of seeds `first_seed`, `first_seed + 1`, ... (`count` of them): world `i` is the
/// same whatever `count` is.
pub fn generated(config: &GenerateConfig, first_seed: u64, count: usize) -> Result<Vec<World>> {
    (0..count as u64)
        .map(|i| generate(config, first_seed.wrapping_add(i)))
        .collect()
}

fn too_small(kind: &str, size: (u32, u32), need: String) -> Error {
    Error::config(
        "generate.size_m",
        format!(
            "{} x {} m is too small for a {kind} world; expected at least {need}",
            f64::from(size.0) / 100.0,
            f64::from(size.1) / 100.0
        ),
    )
}

/// `n` sizes of at least `min` that add up to `total`, the rest shared out at random.
fn split(total: u32, n: usize, min: u32, rng: &mut crate::rng::Rng) -> Vec<u32> {
    let mut out = vec![min; n];
    let mut rest = total - min * n as u32;
    // Whole centimetres, dealt in random order a few at a time, so that sizes vary.
    while rest > 0 {
        let k = rng.random_range(0..n);
        let step = rest.min(rng.random_range(1..=10));
        out[k] += step;
        rest -= step;
    }
    out
}

/// Cells of the same size along a side of `total` centimetres: as many of at least `min` as fit,
/// the remainder spread over them.
fn even(total: u32, n: usize) -> Vec<u32> {
    let base = total / n as u32;
    let extra = (total % n as u32) as usize;
    (0..n).map(|k| base + u32::from(k < extra)).collect()
}

fn maze(size: (u32, u32), min_cm: u32, rng: &mut crate::rng::Rng) -> Result<Layout> {
    // Maze cells between the minimum and a quarter more.
    let cell = rng.random_range(min_cm..=min_cm + min_cm / 4);
    let (nx, ny) = ((size.0 / cell) as usize, (size.1 / cell) as usize);
    if nx < 2 || ny < 2 {
        let m = f64::from(2 * min_cm) / 100.0;
        return Err(too_small(
            "maze",
            size,
            format!("{m} x {m} m (2 x 2 cells)"),
        ));
    }
    let mut lay = Layout::new(even(size.0, nx), even(size.1, ny));
    for (k, c) in lay.cells.iter_mut().enumerate() {
        *c = k as u32;
    }
    // Randomised depth-first search: a spanning tree of the cells, every cell reachable.
    let mut seen = vec![false; nx * ny];
    let mut stack = vec![0usize];
    seen[0] = true;
    while let Some(&k) = stack.last() {
        let mut next = neighbours(k, nx, ny);
        next.retain(|&n| !seen[n]);
        match next.as_slice() {
            [] => {
                stack.pop();
            }
            _ => {
                let n = next[rng.random_range(0..next.len())];
                seen[n] = true;
                lay.open_between(k, n);
                stack.push(n);
            }
        }
    }
    Ok(lay)
}

fn corridors(size: (u32, u32), min_cm: u32, rng: &mut crate::rng::Rng) -> Result<Layout> {
    let min_block = 2 * min_cm;
    // Bands corridor, block, corridor, ..., corridor along each side.
    let bands = |total: u32, rng: &mut crate::rng::Rng| -> Option<Vec<u32>> {
        let most = total.saturating_sub(min_cm) / (min_cm + min_block);
        if most == 0 {
            return None;
        }
        let blocks = rng.random_range(most.div_ceil(2)..=most) as usize;
        // As wide as a half more than the minimum, or as the blocks leave room for.
        let widest =
            (min_cm + min_cm / 2).min((total - min_block * blocks as u32) / (blocks as u32 + 1));
        let corridors: Vec<u32> = (0..=blocks)
            .map(|_| rng.random_range(min_cm..=widest))
            .collect();
        let left = total - corridors.iter().sum::<u32>();
        let blocks = split(left, blocks, min_block, rng);
        let mut out = Vec::with_capacity(2 * blocks.len() + 1);
        for (k, c) in corridors.iter().enumerate() {
            out.push(*c);
            if let Some(b) = blocks.get(k) {
                out.push(*b);
            }
        }
        Some(out)
    };
    let need = || {
        let m = f64::from(2 * min_cm + min_block) / 100.0;
        format!("{m} x {m} m (two corridors and a block each way)")
    };
    let cols = bands(size.0, rng).ok_or_else(|| too_small("corridors", size, need()))?;
    let rows = bands(size.1, rng).ok_or_else(|| too_small("corridors", size, need()))?;
    let mut lay = Layout::new(cols, rows);
    let (nx, ny) = (lay.nx(), lay.ny());
    for j in 0..ny {
        for i in 0..nx {
            if i % 2 == 1 && j % 2 == 1 {
                let k = lay.at(i, j);
                lay.cells[k] = SOLID;
            }
        }
    }
    // Corridor pieces (cells between two junctions), filled in at random where the rest stays
    // connected; a junction left with one way on is filled in too (no dead ends).
    let mut pieces: Vec<usize> = (0..nx * ny)
        .filter(|&k| (k % nx).is_multiple_of(2) != (k / nx).is_multiple_of(2))
        .collect();
    pieces.shuffle(rng);
    for k in pieces {
        if lay.cells[k] == SOLID || !rng.random_bool(0.35) {
            continue;
        }
        let mut trial = lay.cells.clone();
        trial[k] = SOLID;
        prune_dead_ends(&mut trial, nx, ny);
        if connected(&trial, nx, ny) {
            lay.cells = trial;
        }
    }
    Ok(lay)
}

/// Fills in junctions with one way on, and the corridor piece leading to them, until none is left.
fn prune_dead_ends(cells: &mut [u32], nx: usize, ny: usize) {
    loop {
        let mut changed = false;
        for j in (0..ny).step_by(2) {
            for i in (0..nx).step_by(2) {
                let k = j * nx + i;
                if cells[k] == SOLID {
                    continue;
                }
                let ways: Vec<usize> = neighbours(k, nx, ny)
                    .into_iter()
                    .filter(|&n| cells[n] != SOLID)
                    .collect();
                if ways.len() < 2 {
                    cells[k] = SOLID;
                    ways.iter().for_each(|&n| cells[n] = SOLID);
                    changed = true;
                }
            }
        }
        if !changed {
            return;
        }
    }
}

fn neighbours(k: usize, nx: usize, ny: usize) -> Vec<usize> {
    let (i, j) = (k % nx, k / nx);
    let mut out = Vec::with_capacity(4);
    if i > 0 {
        out.push(k - 1);
    }
    if i + 1 < nx {
        out.push(k + 1);
    }
    if j > 0 {
        out.push(k - nx);
    }
    if j + 1 < ny {
        out.push(k + nx);
    }
    out
}

/// Whether the free cells are one connected region, and more than half the grid's corridors.
fn connected(cells: &[u32], nx: usize, ny: usize) -> bool {
    let free: Vec<usize> = (0..cells.len()).filter(|&k| cells[k] != SOLID).collect();
    let corridor_cells = (0..cells.len())
        .filter(|&k| (k % nx).is_multiple_of(2) || (k / nx).is_multiple_of(2))
        .count();
    let Some(&start) = free.first() else {
        return false;
    };
    if 2 * free.len() < corridor_cells {
        return false;
    }
    let mut seen = vec![false; cells.len()];
    let mut stack = vec![start];
    seen[start] = true;
    let mut count = 0;
    while let Some(k) = stack.pop() {
        count += 1;
        for n in neighbours(k, nx, ny) {
            if cells[n] != SOLID && !seen[n] {
                seen[n] = true;
                stack.push(n);
            }
        }
    }
    count == free.len()
}

fn office(size: (u32, u32), min_cm: u32, rng: &mut crate::rng::Rng) -> Result<Layout> {
    let (min_room, max_room) = (2 * min_cm, 4 * min_cm);
    let corridor = rng.random_range(min_cm..=min_cm + min_cm / 2);
    if size.1 < corridor + 2 * min_room || size.0 < min_room {
        let (w, h) = (
            f64::from(min_room) / 100.0,
            f64::from(min_cm + 2 * min_room) / 100.0,
        );
        return Err(too_small(
            "office",
            size,
            format!("{w} x {h} m (a corridor with a room on each side)"),
        ));
    }
    let below = rng.random_range(min_room..=size.1 - corridor - min_room);
    let above = size.1 - corridor - below;
    // Rooms side by side along each row, each with a door somewhere along its corridor side.
    let rooms = |rng: &mut crate::rng::Rng| -> Vec<(u32, u32, u32)> {
        let n = (size.0 / ((min_room + max_room) / 2)).max(1) as usize;
        let n = n.min((size.0 / min_room) as usize).max(1);
        let mut x = 0;
        split(size.0, n, min_room, rng)
            .into_iter()
            .map(|w| {
                let door = rng.random_range(min_cm..=(min_cm + min_cm / 4).min(w - 20));
                let at = x + rng.random_range(10..=w - door - 10);
                x += w;
                (x - w, at, door)
            })
            .collect()
    };
    let (south, north) = (rooms(rng), rooms(rng));
    // Columns at every room edge and door edge of both rows.
    let mut cuts: Vec<u32> = vec![0, size.0];
    for &(start, at, door) in south.iter().chain(&north) {
        cuts.extend([start, at, at + door]);
    }
    cuts.sort_unstable();
    cuts.dedup();
    let cols: Vec<u32> = cuts.windows(2).map(|w| w[1] - w[0]).collect();
    let mut lay = Layout::new(cols, vec![below, corridor, above]);
    let room_of = |rooms: &[(u32, u32, u32)], x: u32| {
        rooms
            .iter()
            .rposition(|&(start, _, _)| start <= x)
            .unwrap_or(0)
    };
    for (i, w) in cuts.windows(2).enumerate() {
        let (x, xe) = (w[0], w[1]);
        let (s, n) = (room_of(&south, x), room_of(&north, x));
        let (k0, k1, k2) = (lay.at(i, 0), lay.at(i, 1), lay.at(i, 2));
        lay.cells[k0] = 1 + s as u32;
        lay.cells[k1] = 0;
        lay.cells[k2] = 1 + (south.len() + n) as u32;
        let door = |(_, at, door): (u32, u32, u32)| x >= at && xe <= at + door;
        if door(south[s]) {
            lay.open_between(k0, k1);
        }
        if door(north[n]) {
            lay.open_between(k1, k2);
        }
    }
    Ok(lay)
}
