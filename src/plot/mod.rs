//! Figures as standalone SVG: learning curves (the paper's Fig. 5/6) and trajectories on worlds
//! (Fig. 7-9). Written directly, with no font or rendering library, so they look the same on every
//! machine.

pub mod curves;
pub mod trajectories;
