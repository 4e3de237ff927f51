//! [`Sensors`]: the landmark rays and the lidar of one robot in one world, read into
//! [`Observation`]s.

use super::{
    ExtractedLine, Extractor, LidarHit, LidarScan, Observation, SensorConfig, extract_lines,
};
use crate::geom::{Fan, P2, Pose2, RayHit, V2};
use crate::robot::DiffDrive;
use crate::sim::{Backend, SensorNoise};
use crate::world::{LandmarkId, World};
use rand::Rng;
use std::sync::Arc;

thread_local! {
    /// A scan's ray directions in the world and first hits before noise, reused from scan to
    /// scan.
    static SCAN_BUFFERS: std::cell::RefCell<(Vec<V2>, Vec<Option<RayHit>>)> =
        const { std::cell::RefCell::new((Vec::new(), Vec::new())) };
}

/// `u` turned by the rotation (cos, sin).
fn rotate(rot: &(f64, f64), u: &V2) -> V2 {
    V2::new(rot.0 * u.x - rot.1 * u.y, rot.1 * u.x + rot.0 * u.y)
}

/// The sensors of one robot in one world, resolved to metres and radians.
#[derive(Debug, Clone)]
pub struct Sensors {
    landmark_angles_rad: Vec<f64>,
    landmark_range_m: f64,
    lidar_range_m: f64,
    /// Unit vectors of the landmark and lidar rays in the sensor frame: a scan rotates them by
    /// the sensor's heading (one sine and cosine per scan, not per ray).
    landmark_units: Vec<V2>,
    lidar_units: Vec<V2>,
    /// The lidar ray each landmark ray coincides with (same direction and range), if any: a
    /// coinciding landmark ray reads the lidar's hit instead of being cast again.
    landmark_lidar_ray: Vec<Option<usize>>,
    /// Lidar ray angles in the robot frame (the mount's yaw added), as every scan reports them,
    /// and their unit vectors.
    lidar_angles_in_robot: Arc<[f64]>,
    lidar_dirs_in_robot: Arc<[V2]>,
    /// The sensor frame in the robot frame.
    mount: Pose2,
    /// Landmark of each wall, by wall index.
    wall_landmarks: Vec<Option<LandmarkId>>,
    /// The world's landmarks, for misreadings.
    landmark_ids: Vec<LandmarkId>,
    noise: SensorNoise,
    /// Line extraction from the lidar's points, in metres.
    extractor: Extractor,
}

impl Sensors {
    /// Sensors for `robot` in `world`.
    pub fn new(
        config: &SensorConfig,
        robot: &DiffDrive,
        world: &World,
        noise: SensorNoise,
    ) -> Self {
        let d = robot.size_m();
        let n = config.lidar_rays;
        let unit = |a: f64| V2::new(a.cos(), a.sin());
        let lidar_angles_rad: Vec<f64> = (0..n)
            .map(|i| crate::geom::wrap_angle(2.0 * std::f64::consts::PI * i as f64 / n as f64))
            .collect();
        let mount = Pose2::new(robot.sensor.x_m, robot.sensor.y_m, robot.sensor.yaw_rad);
        let same_range = config.landmark_range_d == config.lidar_range_d;
        let landmark_lidar_ray = config
            .landmark_angles_deg
            .iter()
            .map(|deg| {
                let a = deg.to_radians();
                lidar_angles_rad
                    .iter()
                    .position(|l| crate::geom::wrap_angle(a - l).abs() < 1e-9)
                    .filter(|_| same_range)
            })
            .collect();
        let lidar_angles_in_robot: Arc<[f64]> = lidar_angles_rad
            .iter()
            .map(|a| crate::geom::wrap_angle(a + mount.heading_rad))
            .collect();
        Self {
            landmark_lidar_ray,
            lidar_dirs_in_robot: lidar_angles_in_robot.iter().map(|a| unit(*a)).collect(),
            lidar_angles_in_robot,
            landmark_units: config
                .landmark_angles_deg
                .iter()
                .map(|a| unit(a.to_radians()))
                .collect(),
            lidar_units: crate::geom::circle_dirs(0.0, n),
            landmark_angles_rad: config
                .landmark_angles_deg
                .iter()
                .map(|a| a.to_radians())
                .collect(),
            landmark_range_m: config.landmark_range_d * d,
            lidar_range_m: config.lidar_range_d * d,
            mount,
            wall_landmarks: world.walls.iter().map(|w| w.landmark).collect(),
            landmark_ids: world.landmarks(),
            extractor: config.line_extraction.resolve(
                d,
                n,
                config.lidar_range_d * d,
                noise.range_sigma_m,
            ),
            noise,
        }
    }

    /// Landmark ray directions relative to the heading, radians.
    pub fn landmark_angles_rad(&self) -> &[f64] {
        &self.landmark_angles_rad
    }

    /// Landmark ray range, metres.
    pub fn landmark_range_m(&self) -> f64 {
        self.landmark_range_m
    }

    /// Lidar ray directions relative to the robot's heading, radians, in ray order.
    pub fn lidar_angles_rad(&self) -> &[f64] {
        &self.lidar_angles_in_robot
    }

    /// Lidar range, metres.
    pub fn lidar_range_m(&self) -> f64 {
        self.lidar_range_m
    }

    /// The line extraction settings in metres.
    pub fn extractor(&self) -> &Extractor {
        &self.extractor
    }

    /// The wall lines in a scan's points (`--segments extracted`), robot frame.
    pub fn extract_lines(&self, scan: &LidarScan) -> Vec<ExtractedLine> {
        extract_lines(scan, &self.extractor)
    }

    /// Where the rays start, in the world, for a robot at `pose`.
    pub fn origin_in_world(&self, pose: &Pose2) -> P2 {
        pose.transform_point(&self.mount.position())
    }

    /// The sensor's heading in the world as (cos, sin).
    fn sensor_rotation(&self, pose: &Pose2) -> (f64, f64) {
        let (s, c) = (pose.heading_rad + self.mount.heading_rad).sin_cos();
        (c, s)
    }

    /// Casts the landmark rays: (landmark or none, distance or none) per ray.
    pub fn landmark_scan<R: Rng + ?Sized>(
        &self,
        backend: &dyn Backend,
        pose: &Pose2,
        rng: &mut R,
    ) -> (Vec<Option<LandmarkId>>, Vec<Option<f64>>) {
        let (mut ids, mut dists) = (Vec::new(), Vec::new());
        self.landmark_scan_into(backend, pose, rng, &mut ids, &mut dists);
        (ids, dists)
    }

    /// [`Sensors::landmark_scan`] into `ids` and `dists` (cleared first).
    fn landmark_scan_into<R: Rng + ?Sized>(
        &self,
        backend: &dyn Backend,
        pose: &Pose2,
        rng: &mut R,
        ids: &mut Vec<Option<LandmarkId>>,
        dists: &mut Vec<Option<f64>>,
    ) {
        let origin = self.origin_in_world(pose);
        let rot = self.sensor_rotation(pose);
        let hits = self
            .landmark_units
            .iter()
            .map(|u| backend.cast_ray(&origin, &rotate(&rot, u), self.landmark_range_m));
        self.read_landmarks(hits, rng, ids, dists);
    }

    /// What the landmark rays report for their first hits: the wall's landmark (sometimes
    /// misread) and the distance, into `ids` and `dists` (cleared first). The hits are taken one
    /// by one, each before its noise is drawn, as the rays are cast.
    fn read_landmarks<R: Rng + ?Sized>(
        &self,
        hits: impl Iterator<Item = Option<RayHit>>,
        rng: &mut R,
        ids: &mut Vec<Option<LandmarkId>>,
        dists: &mut Vec<Option<f64>>,
    ) {
        ids.clear();
        dists.clear();
        for hit in hits {
            let mut id = hit.and_then(|h| self.wall_landmarks.get(h.wall).copied().flatten());
            if id.is_some()
                && self.noise.misread_prob > 0.0
                && rng.random_bool(self.noise.misread_prob)
                && !self.landmark_ids.is_empty()
            {
                id = Some(self.landmark_ids[rng.random_range(0..self.landmark_ids.len())]);
            }
            ids.push(id);
            dists.push(hit.map(|h| h.distance_m));
        }
    }

    /// Casts the lidar rays.
    pub fn lidar_scan<R: Rng + ?Sized>(
        &self,
        backend: &dyn Backend,
        pose: &Pose2,
        rng: &mut R,
    ) -> LidarScan {
        SCAN_BUFFERS.with_borrow_mut(|(dirs, raw)| {
            self.cast_lidar_into(backend, pose, dirs, raw);
            self.read_lidar(raw, rng)
        })
    }

    /// The first wall on each lidar ray, before sensor noise, into `raw`, with `dirs` for the
    /// rays' world directions.
    fn cast_lidar_into(
        &self,
        backend: &dyn Backend,
        pose: &Pose2,
        dirs: &mut Vec<V2>,
        raw: &mut Vec<Option<RayHit>>,
    ) {
        let origin = self.origin_in_world(pose);
        let rot = self.sensor_rotation(pose);
        dirs.clear();
        dirs.extend(self.lidar_units.iter().map(|u| rotate(&rot, u)));
        let fan = Fan {
            first_rad: pose.heading_rad + self.mount.heading_rad,
            dirs,
        };
        backend.cast_fan(&origin, &fan, self.lidar_range_m, raw);
    }

    /// The scan the lidar reports for its rays' first hits (with dropouts and range noise).
    fn read_lidar<R: Rng + ?Sized>(&self, raw: &[Option<RayHit>], rng: &mut R) -> LidarScan {
        let mut scan = self.scan_with(Vec::new());
        self.read_lidar_into(raw, rng, &mut scan);
        scan
    }

    /// [`Sensors::read_lidar`] into `scan`, reusing its buffer.
    fn read_lidar_into<R: Rng + ?Sized>(
        &self,
        raw: &[Option<RayHit>],
        rng: &mut R,
        scan: &mut LidarScan,
    ) {
        self.reset_scan(scan);
        // Without lidar noise no draw is made, and each hit is read as it is: a loop without the
        // two noise tests per ray.
        if self.lidar_draws_nothing() {
            scan.hits.extend(raw.iter().map(|hit| {
                hit.map(|h| LidarHit {
                    distance_m: h.distance_m,
                    wall: h.wall,
                })
            }));
            return;
        }
        scan.hits.extend(raw.iter().map(|hit| {
            let hit = (*hit)?;
            if self.noise.dropout_prob > 0.0 && rng.random_bool(self.noise.dropout_prob) {
                return None;
            }
            let mut d = hit.distance_m;
            if self.noise.range_sigma_m > 0.0 {
                d = (d + self.noise.range_sigma_m * crate::rng::standard_normal(rng))
                    .clamp(0.0, self.lidar_range_m);
            }
            Some(LidarHit {
                distance_m: d,
                wall: hit.wall,
            })
        }));
    }

    /// A scan of this lidar with `hits`.
    fn scan_with(&self, hits: Vec<Option<LidarHit>>) -> LidarScan {
        LidarScan {
            angles_rad: Arc::clone(&self.lidar_angles_in_robot),
            dirs_in_robot: Arc::clone(&self.lidar_dirs_in_robot),
            hits,
            origin_in_robot: [self.mount.x_m, self.mount.y_m],
            range_m: self.lidar_range_m,
        }
    }

    /// Makes `scan` a scan of this lidar without hits, keeping its buffer (and its shared ray
    /// tables when they are this lidar's already).
    fn reset_scan(&self, scan: &mut LidarScan) {
        if !Arc::ptr_eq(&scan.angles_rad, &self.lidar_angles_in_robot) {
            scan.angles_rad = Arc::clone(&self.lidar_angles_in_robot);
        }
        if !Arc::ptr_eq(&scan.dirs_in_robot, &self.lidar_dirs_in_robot) {
            scan.dirs_in_robot = Arc::clone(&self.lidar_dirs_in_robot);
        }
        scan.hits.clear();
        scan.origin_in_robot = [self.mount.x_m, self.mount.y_m];
        scan.range_m = self.lidar_range_m;
    }

    /// An observation with nothing read yet, to be filled by [`Sensors::observe_into`].
    pub fn blank_observation(&self) -> Observation {
        Observation {
            pose: Pose2::new(f64::NAN, f64::NAN, f64::NAN),
            landmarks: Vec::with_capacity(self.landmark_units.len()),
            landmark_distances_m: Vec::with_capacity(self.landmark_units.len()),
            scan: self.scan_with(Vec::with_capacity(self.lidar_units.len())),
            contact: false,
        }
    }

    /// Whether reading the lidar draws nothing from the sensor noise stream (no dropouts, no range
    /// noise): then a scan that nobody reads can be left out without changing any later draw.
    pub fn lidar_draws_nothing(&self) -> bool {
        !(self.noise.dropout_prob > 0.0 || self.noise.range_sigma_m > 0.0)
    }

    /// What [`Sensors::observe`] gives, without the lidar scan (its `hits` are empty): for
    /// representations that read only the landmark rays, when [`Sensors::lidar_draws_nothing`].
    /// The landmark readings are bit for bit [`Sensors::observe`]'s: a landmark ray that coincides
    /// with a lidar ray is cast alone along that lidar ray's direction, which a fan answers the
    /// same as a single ray.
    pub fn observe_landmarks<R: Rng + ?Sized>(
        &self,
        backend: &dyn Backend,
        rng: &mut R,
    ) -> Observation {
        let mut obs = self.blank_observation();
        self.observe_landmarks_into(backend, rng, &mut obs);
        obs
    }

    /// [`Sensors::observe_landmarks`] into `obs`, reusing its buffers.
    pub fn observe_landmarks_into<R: Rng + ?Sized>(
        &self,
        backend: &dyn Backend,
        rng: &mut R,
        obs: &mut Observation,
    ) {
        let pose = backend.pose();
        let (origin, rot) = (self.origin_in_world(&pose), self.sensor_rotation(&pose));
        self.landmark_readings(backend, &pose, rng, obs, |i| {
            let dir = rotate(&rot, &self.lidar_units[i]);
            backend.cast_ray(&origin, &dir, self.lidar_range_m)
        });
        self.reset_scan(&mut obs.scan);
        obs.pose = pose;
        obs.contact = backend.in_contact();
    }

    /// The landmark readings into `obs`: from `lidar_hit` (the first hit of a lidar ray) when
    /// every landmark ray coincides with a lidar ray, the same ray cast once; else from rays of
    /// their own.
    fn landmark_readings<R: Rng + ?Sized>(
        &self,
        backend: &dyn Backend,
        pose: &Pose2,
        rng: &mut R,
        obs: &mut Observation,
        lidar_hit: impl Fn(usize) -> Option<RayHit>,
    ) {
        let (ids, dists) = (&mut obs.landmarks, &mut obs.landmark_distances_m);
        if self.landmark_lidar_ray.iter().all(Option::is_some) {
            let hits = self
                .landmark_lidar_ray
                .iter()
                .map(|i| i.and_then(&lidar_hit));
            self.read_landmarks(hits, rng, ids, dists);
        } else {
            self.landmark_scan_into(backend, pose, rng, ids, dists);
        }
    }

    /// Everything the robot senses at its current pose.
    pub fn observe<R: Rng + ?Sized>(&self, backend: &dyn Backend, rng: &mut R) -> Observation {
        let mut obs = self.blank_observation();
        self.observe_into(backend, rng, &mut obs);
        obs
    }

    /// [`Sensors::observe`] into `obs`, reusing its buffers: what a run does at every basic
    /// action.
    pub fn observe_into<R: Rng + ?Sized>(
        &self,
        backend: &dyn Backend,
        rng: &mut R,
        obs: &mut Observation,
    ) {
        let pose = backend.pose();
        // The landmark rays that coincide with lidar rays read the lidar's hits: the same ray
        // cast once. Noise is drawn in the same order as scanning one sensor after the other.
        SCAN_BUFFERS.with_borrow_mut(|(dirs, raw)| {
            self.cast_lidar_into(backend, &pose, dirs, raw);
            self.landmark_readings(backend, &pose, rng, obs, |i| raw[i]);
            self.read_lidar_into(raw, rng, &mut obs.scan);
        });
        obs.pose = pose;
        obs.contact = backend.in_contact();
    }
}
