//! Worlds qnav makes rather than reads: imported from an occupancy-grid map (a ROS map_server
//! YAML and its image: [`import`], tracing the free space's boundary in `trace.rs` and cutting it
//! into walls with the sensors' own split-and-merge in `wall_fit.rs`) and generated (corridors,
//! offices, mazes: [`generate`]), both with their starts and goal placed by [`place`]. It sits
//! above `sensors` because the walls are fitted as a scan's lines are; the maps themselves are
//! plain data in [`crate::world`].

pub mod generate;
pub mod import;
pub mod place;
mod trace;
mod wall_fit;
