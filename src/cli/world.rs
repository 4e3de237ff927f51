//! `qnav world check | transform | render`.

use super::{parse_pose, write_output};
use crate::error::{Error, Result};
use crate::run::observe::{ObserveConfig, Observed, observe_at};
use crate::sim::BackendKind;
use crate::world::transform::WorldTransform;
use crate::world::{Goal, World};
use clap::{Args, Subcommand};
use std::path::PathBuf;

/// World subcommands.
#[derive(Debug, Subcommand)]
pub enum WorldCommand {
    /// Validate a world file and print a summary.
    ///
    /// Example: qnav world check worlds/office.toml --json
    Check {
        /// World file, or the name of a bundled world (office, corridors, ...).
        world: String,
        /// Print the summary as JSON.
        #[arg(long)]
        json: bool,
    },
    /// Write a transformed copy of a world (starts and goal transformed too).
    ///
    /// The linear parts apply in the order scale, shear, mirror, rotate.
    ///
    /// Example: qnav world transform office --rotate-deg 90 --strip-landmarks -o office-rot.toml
    Transform(TransformArgs),
    /// Draw a world as SVG (and a PNG beside an .svg): walls in their landmark colours with ids,
    /// starts, goal, the world's named regions (light fills by kind, with their names), over the
    /// occupancy-grid map an imported world came from; with --pose,
    /// the robot, its landmark rays, lidar hits, the RLPR regions R1..R13 shaded by their bits
    /// and the segments RLPR sees (with --segments extracted, the extracted lines and their ends
    /// in teal over the true walls).
    ///
    /// Example: qnav world render office -o office.svg --pose 1.5,0.6,0
    Render {
        /// World file or bundled name.
        world: String,
        /// Output SVG.
        #[arg(short, long)]
        output: PathBuf,
        /// Draw the robot at x_m,y_m,heading_deg.
        #[arg(long, allow_hyphen_values = true)]
        pose: Option<String>,
        /// Robot URDF or bundled name, for --pose.
        #[arg(long, default_value = "diffbot")]
        robot: String,
        /// Values for the robot description's xacro arguments, for --pose.
        #[command(flatten)]
        xacro: super::XacroArgFlags,
        /// Where RLPR's segments come from, for --pose.
        #[arg(long, value_enum, default_value_t = crate::repr::SegmentSource::default())]
        segments: crate::repr::SegmentSource,
        /// Draw the world over this occupancy-grid map (its YAML file); by default the map an
        /// imported world records, if any.
        #[arg(long)]
        map: Option<PathBuf>,
        /// Draw no map underneath, even if the world records one.
        #[arg(long, conflicts_with = "map")]
        no_map: bool,
    },
    /// Make a world from an occupancy-grid map as ROS map_server and nav2's map_saver write it
    /// (a YAML file and its PGM or PNG image): wall segments fitted to the boundary of the free
    /// space, starts and a goal placed in it.
    ///
    /// The map is read as map_server reads it (negate, occupied_thresh, free_thresh, mode
    /// trinary/scale/raw). Occupied specks smaller than --min-obstacle are dropped, and so are
    /// free cells outside the largest free region (the robot's). The region's boundary is traced
    /// along the cells' edges and cut into walls by the project's split-and-merge line fitting:
    /// every boundary point within --tolerance of its wall's line, walls shorter than --min-wall
    /// merged into their neighbours. Unknown cells are neither free space nor walls: where the
    /// free space meets them, walls close it off (--unknown close) or it stays open (--unknown
    /// open). Starts keep the robot's radius plus 5 cm from every wall and are reachable from
    /// each other and from the goal. Prints what was kept and dropped and the fit error.
    ///
    /// Example: qnav world import worlds/maps/tb3_world/tb3_world.yaml -o tb3.toml
    Import(ImportArgs),
    /// Generate procedural worlds, each a pure function of its kind and seed: corridors (blocks
    /// with corridors round and between them, no dead ends), office (rooms off a corridor, one
    /// door each) or maze (a perfect maze). Corridors, doors and maze cells are at least
    /// --min-width robot sizes wide; every world is connected, its walls are unique landmarks
    /// (or none), its starts keep the robot's clearance and reach the goal, and it passes
    /// `world check`. With --count K, writes K worlds (seeds N to N+K-1) into the directory -o,
    /// as KIND-SEED.toml, or none if one cannot be made.
    ///
    /// Example: qnav world generate --kind office --seed 3 -o office-3.toml
    Generate(GenerateArgs),
}

/// Arguments of `world generate`.
#[derive(Debug, Args)]
pub struct GenerateArgs {
    /// The kind of world.
    #[arg(long, value_enum)]
    kind: KindArg,
    /// The seed (with --count, the first of K).
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Width and height, metres: W,H (default corridors 12,8, office 16,8, maze 8,8).
    #[arg(long)]
    size: Option<String>,
    /// Write this many worlds into the directory -o.
    #[arg(long)]
    count: Option<usize>,
    /// Output world file, or directory with --count.
    #[arg(short, long)]
    output: PathBuf,
    /// The narrowest corridor, door or maze cell, in robot sizes d.
    #[arg(long, default_value_t = crate::worldgen::generate::MIN_WIDTH_D)]
    min_width: f64,
    #[command(flatten)]
    made: MadeWorldFlags,
}

/// What `world import` and `world generate` share: landmarks, starts and the robot.
#[derive(Debug, Args)]
pub struct MadeWorldFlags {
    /// Landmarks: every wall its own (per-wall) or none.
    #[arg(long, value_enum, default_value_t = LandmarksArg::PerWall)]
    landmarks: LandmarksArg,
    /// How many starts.
    #[arg(long, default_value_t = crate::worldgen::place::DEFAULT_STARTS)]
    starts: usize,
    /// Robot URDF or bundled name, whose size and radius the corridors and starts are made for.
    #[arg(long, default_value = "diffbot")]
    robot: String,
    /// Values for the robot description's xacro arguments.
    #[command(flatten)]
    xacro: super::XacroArgFlags,
}

impl MadeWorldFlags {
    /// The robot, and the number of starts checked.
    fn robot_and_starts(&self) -> Result<(crate::robot::DiffDrive, usize)> {
        if self.starts == 0 {
            return Err(Error::usage("--starts", "0; expected at least one start"));
        }
        let robot = crate::bundled::robot_with_args(&self.robot, &self.xacro.args()?)?;
        Ok((robot, self.starts))
    }
}

/// `--kind`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum KindArg {
    /// Blocks with corridors round and between them.
    Corridors,
    /// Rooms off a corridor.
    Office,
    /// A perfect maze.
    Maze,
}

/// Arguments of `world import`.
#[derive(Debug, Args)]
pub struct ImportArgs {
    /// The map's YAML file.
    map: PathBuf,
    /// Output world file (TOML).
    #[arg(short, long)]
    output: PathBuf,
    /// The goal as a disc X_M,Y_M,RADIUS_M (default: far from everything, radius 4 robot radii).
    #[arg(long, allow_hyphen_values = true)]
    goal: Option<String>,
    #[command(flatten)]
    made: MadeWorldFlags,
    /// Fit tolerance, metres (default 1.5 cells).
    #[arg(long)]
    tolerance: Option<f64>,
    /// Shortest wall, metres (default 3 cells).
    #[arg(long)]
    min_wall: Option<f64>,
    /// Occupied regions smaller than this on both sides are specks and dropped, metres (default 3
    /// cells).
    #[arg(long)]
    min_obstacle: Option<f64>,
    /// Where the free space meets unknown cells: closed off with walls, or left open.
    #[arg(long, value_enum, default_value_t = UnknownArg::Close)]
    unknown: UnknownArg,
    /// The world's name (default: the map file's name).
    #[arg(long)]
    name: Option<String>,
    /// Print the import report as JSON.
    #[arg(long)]
    json: bool,
}

/// `--landmarks`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum LandmarksArg {
    /// Every wall its own landmark.
    PerWall,
    /// No landmarks.
    None,
}

impl From<LandmarksArg> for crate::worldgen::place::Landmarks {
    fn from(a: LandmarksArg) -> Self {
        match a {
            LandmarksArg::PerWall => Self::PerWall,
            LandmarksArg::None => Self::None,
        }
    }
}

/// `--unknown`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum UnknownArg {
    /// Walls close the free space off at unknown cells.
    Close,
    /// The free space stays open at unknown cells.
    Open,
}

/// Arguments of `world transform`.
#[derive(Debug, Args)]
pub struct TransformArgs {
    /// World file or bundled name.
    world: String,
    /// Output world file (TOML).
    #[arg(short, long)]
    output: PathBuf,
    /// Rotate about the origin, degrees counter-clockwise.
    #[arg(long, allow_hyphen_values = true)]
    rotate_deg: Option<f64>,
    /// Scale x and y: SX,SY.
    #[arg(long, allow_hyphen_values = true)]
    scale: Option<String>,
    /// Mirror about the y axis (x -> -x).
    #[arg(long)]
    mirror: bool,
    /// Shear x' = x + K y.
    #[arg(long, allow_hyphen_values = true)]
    shear: Option<f64>,
    /// Remove all landmarks.
    #[arg(long)]
    strip_landmarks: bool,
    /// Add OFFSET to every landmark id.
    #[arg(long)]
    relabel_landmarks: Option<u32>,
    /// New name for the world (default: the old name with a suffix).
    #[arg(long)]
    name: Option<String>,
}

/// Runs a world subcommand.
pub fn run(cmd: WorldCommand) -> Result<()> {
    match cmd {
        WorldCommand::Check { world, json } => check(&world, json),
        WorldCommand::Transform(args) => transform(args),
        WorldCommand::Render {
            world,
            output,
            pose,
            robot,
            xacro,
            segments,
            map,
            no_map,
        } => {
            let map = if no_map {
                MapChoice::None
            } else {
                map.map_or(MapChoice::Recorded, MapChoice::Given)
            };
            render(
                &world,
                &output,
                pose.as_deref(),
                &robot,
                &xacro,
                segments,
                &map,
            )
        }
        WorldCommand::Import(args) => import(args),
        WorldCommand::Generate(args) => generate(args),
    }
}

fn generate(a: GenerateArgs) -> Result<()> {
    use crate::worldgen::generate::{GenerateConfig, Kind, generated};
    let size_m = match a.size.as_deref() {
        None => None,
        Some(s) => {
            let v: Vec<Option<f64>> = s.split(',').map(|p| p.trim().parse().ok()).collect();
            match v.as_slice() {
                [Some(w), Some(h)] if w.is_finite() && h.is_finite() && *w > 0.0 && *h > 0.0 => {
                    Some((*w, *h))
                }
                _ => {
                    return Err(Error::usage(
                        "--size",
                        format!("{s:?}; expected W,H in metres, like 12,8"),
                    ));
                }
            }
        }
    };
    let (robot, starts) = a.made.robot_and_starts()?;
    let config = GenerateConfig {
        kind: match a.kind {
            KindArg::Corridors => Kind::Corridors,
            KindArg::Office => Kind::Office,
            KindArg::Maze => Kind::Maze,
        },
        size_m,
        min_width_d: a.min_width,
        robot_size_m: robot.size_m(),
        robot_radius_m: robot.radius_m(),
        landmarks: a.made.landmarks.into(),
        starts,
    };
    let Some(count) = a.count else {
        let world = made_by(
            crate::worldgen::generate::generate(&config, a.seed)?,
            &config,
            a.seed,
        );
        crate::world::file::save(&world, &a.output)?;
        outln!(
            "{}: {} walls, {} starts",
            world.name,
            world.walls.len(),
            world.starts.len()
        )?;
        crate::error::note!("wrote {}", a.output.display());
        return Ok(());
    };
    if count == 0 {
        return Err(Error::usage("--count", "0; expected at least one world"));
    }
    // Every world first, then the files: a world that cannot be made writes none.
    let worlds: Vec<_> = generated(&config, a.seed, count)?
        .into_iter()
        .zip(0u64..)
        .map(|(w, i)| made_by(w, &config, a.seed.wrapping_add(i)))
        .collect();
    std::fs::create_dir_all(&a.output).map_err(|e| Error::io(&a.output, e))?;
    for w in &worlds {
        crate::world::file::save(w, &a.output.join(format!("{}.toml", w.name)))?;
    }
    outln!(
        "{} {} worlds (seeds {}..{}) in {}",
        worlds.len(),
        config.kind.name(),
        a.seed,
        a.seed + count as u64 - 1,
        a.output.display()
    )
}

/// A generated world's description with the command that makes it again in front.
fn made_by(
    mut world: crate::world::World,
    config: &crate::worldgen::generate::GenerateConfig,
    seed: u64,
) -> crate::world::World {
    world.description = format!(
        "Generated by qnav world generate --kind {} --seed {seed}: {}",
        config.kind.name(),
        world.description
    );
    world
}

/// Parses `X,Y,R` into a disc goal.
fn parse_goal(option: &str, s: &str) -> Result<Goal> {
    let nums: Option<Vec<f64>> = s.split(',').map(|p| p.trim().parse().ok()).collect();
    match nums.as_deref() {
        Some(&[x, y, r]) if x.is_finite() && y.is_finite() && r.is_finite() && r > 0.0 => {
            Ok(Goal::Circle {
                center: crate::geom::P2::new(x, y),
                radius_m: r,
            })
        }
        _ => Err(Error::usage(
            option,
            format!("{s:?}; expected X_M,Y_M,RADIUS_M with a positive radius, like 3.5,-1,0.4"),
        )),
    }
}

fn import(a: ImportArgs) -> Result<()> {
    let started = std::time::Instant::now();
    let (robot, starts) = a.made.robot_and_starts()?;
    let config = crate::worldgen::import::ImportConfig {
        tolerance_m: a.tolerance,
        min_wall_m: a.min_wall,
        min_obstacle_m: a.min_obstacle,
        unknown: match a.unknown {
            UnknownArg::Close => crate::worldgen::import::UnknownCells::Close,
            UnknownArg::Open => crate::worldgen::import::UnknownCells::Open,
        },
        landmarks: a.made.landmarks.into(),
        starts,
        goal: a
            .goal
            .as_deref()
            .map(|g| parse_goal("--goal", g))
            .transpose()?,
        goal_radius_m: None,
        robot_radius_m: robot.radius_m(),
        name: a.name,
    };
    let (world, report) = crate::worldgen::import::import(&a.map, &config)?;
    let map_ref = relative_path(&a.map, &a.output);
    crate::world::file::save_with_map(&world, Some(&map_ref), &a.output)?;
    let took_s = started.elapsed().as_secs_f64();
    if a.json {
        let mut v = serde_json::to_value(&report)
            .map_err(|e| Error::invalid(&a.output, "-", e.to_string()))?;
        v["seconds"] = serde_json::json!(took_s);
        v["world"] = serde_json::json!(a.output.display().to_string());
        outln!("{}", serde_json::to_string_pretty(&v).unwrap_or_default())?;
    } else {
        print_report(&report, took_s)?;
    }
    crate::error::note!("wrote {}", a.output.display());
    Ok(())
}

fn print_report(r: &crate::worldgen::import::ImportReport, took_s: f64) -> Result<()> {
    let c = &r.cells;
    outln!(
        "{}: {} x {} cells of {} m (free {}, occupied {}, unknown {})",
        r.map,
        r.size_cells[0],
        r.size_cells[1],
        r.resolution_m,
        c.free,
        c.occupied,
        c.unknown
    )?;
    outln!(
        "  dropped: {} specks ({} cells) smaller than {:.4} m; {} free regions ({} cells) outside \
         the robot's region of {} cells",
        r.specks_dropped,
        r.speck_cells_dropped,
        r.min_obstacle_m,
        r.free_regions_dropped,
        r.free_cells_dropped,
        r.region_cells
    )?;
    let unknown = match r.unknown {
        crate::worldgen::import::UnknownCells::Close => "closed off by walls",
        crate::worldgen::import::UnknownCells::Open => "left open",
    };
    outln!(
        "  unknown cells: {} (neither free nor walls); {} of {} boundary edges face them or the \
         map's edge, {unknown}",
        r.unknown_cells,
        r.boundary_edges_facing_unknown,
        r.boundary_edges
    )?;
    outln!(
        "  walls: {} ({} closing the map at unknown cells), fitted within {:.4} m, shortest {:.4} m",
        r.walls,
        r.walls_facing_unknown,
        r.tolerance_m,
        r.min_wall_m
    )?;
    outln!(
        "  fit error: max {:.4} m, RMS {:.4} m ({:.2} / {:.2} cells)",
        r.fit_max_m,
        r.fit_rms_m,
        r.fit_max_m / r.resolution_m,
        r.fit_rms_m / r.resolution_m
    )?;
    if r.boundary_points_without_wall > 0 {
        outln!(
            "  boundary edges too short for a wall, left open: {}",
            r.boundary_points_without_wall
        )?;
    }
    if !r.ignored_keys.is_empty() {
        outln!("  ignored YAML keys: {}", r.ignored_keys.join(", "))?;
    }
    outln!("  starts: {}; {:.2} s", r.starts, took_s)
}

/// `target` as a path relative to the directory of the file `from` (absolute if they share no
/// root), with `/` between components, for a world file that records its map.
fn relative_path(target: &std::path::Path, from: &std::path::Path) -> String {
    use std::path::Component;
    let abs = |p: &std::path::Path| {
        let p = std::path::absolute(p).unwrap_or_else(|_| p.to_path_buf());
        let mut out: Vec<Component> = Vec::new();
        for c in p.components() {
            match c {
                Component::CurDir => {}
                Component::ParentDir if matches!(out.last(), Some(Component::Normal(_))) => {
                    out.pop();
                }
                c => out.push(c),
            }
        }
        out.iter()
            .map(|c| c.as_os_str().to_owned())
            .collect::<Vec<_>>()
    };
    let t = abs(target);
    let dir = abs(from.parent().unwrap_or(std::path::Path::new(".")));
    let common = t.iter().zip(&dir).take_while(|(a, b)| a == b).count();
    if common == 0 {
        return target.display().to_string();
    }
    let mut parts: Vec<String> = vec!["..".to_owned(); dir.len() - common];
    parts.extend(t[common..].iter().map(|c| c.to_string_lossy().into_owned()));
    parts.join("/")
}

fn check(name: &str, json: bool) -> Result<()> {
    let w = crate::bundled::world(name)?;
    let (lo, hi) = w.bounds();
    let goal = match &w.goal {
        Goal::Circle { center, radius_m } => serde_json::json!({
            "kind": "circle", "center": [center.x, center.y], "radius_m": radius_m
        }),
        Goal::Polygon { points } => serde_json::json!({
            "kind": "polygon",
            "points": points.iter().map(|p| [p.x, p.y]).collect::<Vec<_>>()
        }),
    };
    if json {
        let v = serde_json::json!({
            "name": w.name,
            "description": w.description,
            "walls": w.walls.len(),
            "landmarks": w.landmarks(),
            "starts": w.starts.len(),
            "goal": goal,
            "bounds": {"min": [lo.x, lo.y], "max": [hi.x, hi.y]},
            "wall_height_m": w.wall_height_m,
            "wall_thickness_m": w.wall_thickness_m,
            "robot_radius_m": w.robot_radius_m,
        });
        outln!("{}", serde_json::to_string_pretty(&v).unwrap_or_default())?;
    } else {
        outln!("{}: ok", w.name)?;
        if !w.description.is_empty() {
            outln!("  {}", w.description)?;
        }
        outln!(
            "  walls {}, landmarks {}, starts {}",
            w.walls.len(),
            w.landmarks().len(),
            w.starts.len()
        )?;
        match &w.goal {
            Goal::Circle { center, radius_m } => outln!(
                "  goal: disc at ({:.3}, {:.3}), radius {radius_m:.3} m",
                center.x,
                center.y
            )?,
            Goal::Polygon { points } => {
                let c = w.goal.center();
                outln!(
                    "  goal: polygon of {} points around ({:.3}, {:.3})",
                    points.len(),
                    c.x,
                    c.y
                )?;
            }
        }
        outln!(
            "  bounds: x {:.3} .. {:.3} m, y {:.3} .. {:.3} m",
            lo.x,
            hi.x,
            lo.y,
            hi.y
        )?;
    }
    Ok(())
}

fn transform(a: TransformArgs) -> Result<()> {
    let w = crate::bundled::world(&a.world)?;
    let scale = match a.scale.as_deref() {
        None => None,
        Some(s) => {
            let v: Vec<Option<f64>> = s.split(',').map(|p| p.trim().parse().ok()).collect();
            match v.as_slice() {
                [Some(sx), Some(sy)]
                    if sx.is_finite() && sy.is_finite() && *sx != 0.0 && *sy != 0.0 =>
                {
                    Some((*sx, *sy))
                }
                _ => {
                    return Err(Error::usage(
                        "--scale",
                        format!("{s:?}; expected SX,SY with non-zero numbers, like 1,0.7"),
                    ));
                }
            }
        }
    };
    for (opt, v) in [("--rotate-deg", a.rotate_deg), ("--shear", a.shear)] {
        if v.is_some_and(|x| !x.is_finite()) {
            return Err(Error::usage(opt, "expected a finite number"));
        }
    }
    let t = WorldTransform {
        scale,
        shear: a.shear,
        mirror: a.mirror,
        rotate_rad: a.rotate_deg.map(f64::to_radians),
        strip_landmarks: a.strip_landmarks,
        relabel_offset: a.relabel_landmarks,
    };
    let mut out: World = t.apply(&w)?;
    out.name = a.name.unwrap_or_else(|| format!("{}-transformed", w.name));
    crate::world::file::save(&out, &a.output)?;
    crate::error::note!("wrote {}", a.output.display());
    Ok(())
}

/// Which map `world render` draws underneath.
pub(super) enum MapChoice {
    /// The one the world file records, if any.
    Recorded,
    /// This YAML file's.
    Given(PathBuf),
    /// None.
    None,
}

/// The map to draw under `world` (read from `name`), cropped to what the picture shows.
pub(super) fn backdrop(
    name: &str,
    world: &World,
    choice: &MapChoice,
) -> Result<Option<crate::plot::map::Backdrop>> {
    let yaml = match choice {
        MapChoice::None => return Ok(None),
        MapChoice::Given(p) => p.clone(),
        MapChoice::Recorded => {
            let path = std::path::Path::new(name);
            if !path.is_file() {
                return Ok(None);
            }
            match crate::world::file::recorded_map(path)? {
                None => return Ok(None),
                Some(p) if !p.is_file() => {
                    return Err(Error::invalid(
                        path,
                        "map.yaml",
                        format!(
                            "records the map {}, which is not a file; expected the map's YAML                              there (or pass --map MAP.yaml, or --no-map)",
                            p.display()
                        ),
                    ));
                }
                Some(p) => p,
            }
        }
    };
    let (_, grid) = crate::world::occupancy::load(&yaml)?;
    let (lo, hi) = world.bounds();
    let pad = crate::geom::V2::new(1.0, 1.0);
    Ok(crate::plot::map::Backdrop::from_grid(
        &grid,
        lo - pad,
        hi + pad,
    ))
}

fn render(
    name: &str,
    output: &std::path::Path,
    pose: Option<&str>,
    robot: &str,
    xacro: &super::XacroArgFlags,
    segments: crate::repr::SegmentSource,
    map: &MapChoice,
) -> Result<()> {
    let (w, regions) = crate::bundled::world_annotated(name)?;
    let under = backdrop(name, &w, map)?;
    let mut shapes = crate::plot::world::region_shapes(&regions);
    let mut caption = format!(
        "{}: {} walls, {} starts",
        w.name,
        w.walls.len(),
        w.starts.len()
    );
    if !regions.is_empty() {
        caption.push_str(&format!(", {} regions", regions.len()));
    }
    if let Some(p) = pose {
        let pose = parse_pose("--pose", p)?;
        let robot = crate::bundled::robot_with_args(robot, &xacro.args()?)?;
        let mut config = ObserveConfig {
            backend: BackendKind::Reference,
            ..ObserveConfig::default()
        };
        config.repr.segments = segments;
        let Observed {
            observation: obs,
            encoding: enc,
            segments: seen,
            sensors,
            encoder,
            ..
        } = observe_at(&w, &robot, pose, &config)?;
        shapes.extend(crate::plot::rlpr_overlay::region_shapes(
            encoder.regions(),
            &pose,
            &enc,
            sensors.lidar_range_m(),
        ));
        shapes.extend(crate::plot::sensor_overlay::robot_overlay(
            &robot, &sensors, &obs, &w, segments,
        ));
        shapes.extend(crate::plot::rlpr_overlay::segment_shapes(&seen, &pose));
        let _ = std::fmt::Write::write_fmt(
            &mut caption,
            format_args!(
                "; robot at ({:.2}, {:.2}, {:.0} deg), landmarks {}, rlpr {} ({})",
                pose.x_m,
                pose.y_m,
                pose.heading_rad.to_degrees(),
                fmt_landmarks(&obs.landmarks),
                enc.rlpr,
                segments.name()
            ),
        );
    }
    write_picture(output, &w, under.as_ref(), &shapes, caption)
}

/// Writes `shapes` on `w` as an SVG at `output`, over `under` if given, and a PNG beside an
/// `.svg`, as the figures have it (not for a device like /dev/stdout).
pub(super) fn write_picture(
    output: &std::path::Path,
    w: &crate::world::World,
    under: Option<&crate::plot::map::Backdrop>,
    shapes: &[crate::plot::world::Shape],
    mut caption: String,
) -> Result<()> {
    let png_path = output
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("svg"))
        .then(|| output.with_extension("png"));
    let (svg, png) = match under {
        None => {
            let svg = crate::plot::render_svg(w, shapes, &caption);
            let png = png_path.is_some().then(|| crate::plot::png::render(&svg));
            (svg, png)
        }
        Some(map) => {
            caption.push_str("; over its map");
            let png = png_path
                .is_some()
                .then(|| crate::plot::world::render_png_over_map(w, map, shapes, &caption));
            (
                crate::plot::render_svg_over_map(w, map, shapes, &caption),
                png,
            )
        }
    };
    write_output(output, svg.as_bytes())?;
    if let (Some(path), Some(png)) = (png_path, png) {
        let png = png.map_err(|m| Error::invalid(output, "-", m))?;
        write_output(&path, &png)?;
    }
    Ok(())
}

/// Landmark readings as `[3 4 - 7 ...]`.
pub(crate) fn fmt_landmarks(l: &[Option<u32>]) -> String {
    let parts: Vec<String> = l
        .iter()
        .map(|x| x.map_or_else(|| "-".to_owned(), |i| i.to_string()))
        .collect();
    format!("[{}]", parts.join(" "))
}
