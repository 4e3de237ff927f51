//! The differential-drive robot as the simulator sees it: a [`DiffDrive`] spec read from a URDF.
//!
//! The robot frame is the ground projection of the midpoint between the two wheels, x forward and
//! y left (REP 103): the point a differential drive turns about. Every length in [`DiffDrive`] is
//! given in that frame.

pub mod urdf;

use crate::geom::{OrientedBox, P2, Pose2};
use serde::Serialize;

/// Axis-aligned rectangle in the robot frame that covers the robot's collision geometry seen from
/// above: the robot's box in RLPR. The robot's outline (its collider in the planar and reference
/// backends) is the rectangle itself, or for a round robot the disc inscribed in it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Footprint {
    /// Rearmost x, metres (negative behind the axle).
    pub min_x_m: f64,
    /// Foremost x, metres.
    pub max_x_m: f64,
    /// Rightmost y, metres (negative).
    pub min_y_m: f64,
    /// Leftmost y, metres.
    pub max_y_m: f64,
    /// Whether the robot is round: its outline is the disc inscribed in this rectangle (a square).
    pub round: bool,
}

impl Footprint {
    /// Length along x, metres.
    pub fn length_m(&self) -> f64 {
        self.max_x_m - self.min_x_m
    }

    /// Width along y, metres.
    pub fn width_m(&self) -> f64 {
        self.max_y_m - self.min_y_m
    }

    /// Centre of the rectangle in the robot frame.
    pub fn center_in_robot(&self) -> P2 {
        P2::new(
            0.5 * (self.min_x_m + self.max_x_m),
            0.5 * (self.min_y_m + self.max_y_m),
        )
    }

    /// Radius of a round robot's outline.
    pub fn disc_radius_m(&self) -> Option<f64> {
        self.round
            .then(|| 0.5 * self.length_m().min(self.width_m()))
    }

    /// Distance from the robot origin to the farthest point of the outline: the radius of the
    /// smallest circle about the turning point that holds the robot, whatever its heading.
    pub fn circumradius_m(&self) -> f64 {
        if let Some(r) = self.disc_radius_m() {
            return self.center_in_robot().coords.norm() + r;
        }
        let dx = self.min_x_m.abs().max(self.max_x_m.abs());
        let dy = self.min_y_m.abs().max(self.max_y_m.abs());
        dx.hypot(dy)
    }

    /// The footprint placed at a robot pose in the world.
    pub fn at(&self, pose: &Pose2) -> OrientedBox {
        let c = pose.transform_point(&self.center_in_robot());
        OrientedBox {
            pose: Pose2::new(c.x, c.y, pose.heading_rad),
            half_x_m: 0.5 * self.length_m(),
            half_y_m: 0.5 * self.width_m(),
        }
    }
}

/// A frame on the robot (a sensor), relative to the robot frame.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SensorFrame {
    /// The URDF link it came from, or `default` when the robot has none.
    pub link: String,
    /// Position forward of the robot origin, metres.
    pub x_m: f64,
    /// Position left of the robot origin, metres.
    pub y_m: f64,
    /// Height above the ground, metres.
    pub z_m: f64,
    /// Rotation about z relative to the robot's heading, radians.
    pub yaw_rad: f64,
}

/// What a backend needs to know about a differential-drive robot.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DiffDrive {
    /// The URDF's robot name.
    pub name: String,
    /// The link the chassis is built on (the URDF's body link, e.g. `base_link`).
    pub base_link: String,
    /// Joint of the left wheel.
    pub left_wheel_joint: String,
    /// Joint of the right wheel.
    pub right_wheel_joint: String,
    /// Wheel radius, metres.
    pub wheel_radius_m: f64,
    /// Distance between the wheels' contact points, metres.
    pub wheel_separation_m: f64,
    /// Height of the wheel axle above the ground, metres (equal to the wheel radius when the
    /// chassis stands level).
    pub axle_height_m: f64,
    /// The robot seen from above.
    pub footprint: Footprint,
    /// Height of the collision geometry's top above the ground, metres.
    pub height_m: f64,
    /// Sum of all `<inertial>` masses, kilograms.
    pub mass_kg: f64,
    /// Wheel speed limit from the joints' `<limit velocity>`, radians per second, if given.
    pub max_wheel_speed_radps: Option<f64>,
    /// The sensor frame (a link named like scan, laser or lidar), or a default on top of the
    /// chassis centre.
    pub sensor: SensorFrame,
    /// The URDF text it was read from (the full 3D backend builds the robot from it); empty for a
    /// spec built in code.
    #[serde(skip)]
    pub urdf: String,
}

impl DiffDrive {
    /// The paper's unit of length, "the robot's size" d: the larger side of the footprint.
    pub fn size_m(&self) -> f64 {
        self.footprint.length_m().max(self.footprint.width_m())
    }

    /// Radius of the circle about the robot origin that holds the whole footprint.
    pub fn radius_m(&self) -> f64 {
        self.footprint.circumradius_m()
    }

    /// Wheel angular speeds (left, right), rad/s, that give body speeds `v_mps` forward and
    /// `omega_radps` counter-clockwise: the inverse kinematics of a differential drive.
    pub fn wheel_speeds(&self, v_mps: f64, omega_radps: f64) -> (f64, f64) {
        let half = 0.5 * self.wheel_separation_m;
        (
            (v_mps - omega_radps * half) / self.wheel_radius_m,
            (v_mps + omega_radps * half) / self.wheel_radius_m,
        )
    }

    /// Body speeds (forward m/s, counter-clockwise rad/s) from wheel speeds: forward kinematics.
    pub fn body_speeds(&self, left_radps: f64, right_radps: f64) -> (f64, f64) {
        let r = self.wheel_radius_m;
        (
            0.5 * r * (left_radps + right_radps),
            r * (right_radps - left_radps) / self.wheel_separation_m,
        )
    }
}
