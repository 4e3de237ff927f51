//! Figures as standalone SVG: learning curves (the paper's Fig. 5/6), trajectories on worlds
//! (Fig. 7-9), and worlds with what the robot senses and the RLPR regions drawn on them. Written
//! directly, with no font or rendering library, so they look the same on every machine.

pub mod curves;
pub mod heatmap;
pub mod intervals;
pub mod map;
pub mod png;
pub mod rlpr_overlay;
pub mod sensor_overlay;
pub mod trajectories;
pub mod world;

pub use world::{Shape, render_svg, render_svg_over_map};
