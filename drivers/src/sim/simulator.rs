//! The simulated robot: physics, sensing and the SID cycle clock, behind the [`crate::hal`]
//! traits.
//!
//! **Sensing takes time.** Every sensor fired during a cycle adds its α + τ + λ to the cycle
//! (eq. 4.2): [`Sim::end_cycle`] adds Δ + κ, advances the physics by that μ and returns it, so
//! a tree that senses more moves less often — the trade-off the Adaptive Navigation Strategy
//! exploits is real in simulation. Readings are taken at the start of the cycle, at the pose the
//! robot has then.
//!
//! **Contact.** The robot is a disc of the profile's radius. When a physics step would make it
//! touch a wall or an obstacle (or a moving obstacle reaches it), the step is undone, the base
//! stops, the bumper on that side is pressed, and one contact event is counted (a new event
//! only after the robot has been free again).

use image::GrayImage;
use nalgebra::Isometry2;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use super::kinematics::{self, Motion};
use super::scene::Scene;
use crate::geometry::{P2, V2, wrap_angle};
use crate::hal::{
    BumperState, Bumpers, Camera, DriveBase, DriverError, DriverResult, Echo, InfraredArray, OdometryReading,
    PanUnit, Robot, SonarRing,
};
use crate::profile::{CameraModel, Profile};
use crate::world::World;

/// Longest physics step, seconds.
pub const PHYSICS_STEP_S: f64 = 0.01;

/// What a run did, for the run summary.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SimStats {
    /// Distance the true robot centre travelled, metres.
    pub distance_m: f64,
    /// Contact events with walls or obstacles.
    pub collisions: u32,
    /// Smallest gap between the robot's edge and any surface, metres.
    pub min_clearance_m: f64,
    /// Fastest true speed reached, m/s.
    pub top_speed_mps: f64,
    /// SID cycles ended.
    pub cycles: u64,
}

/// Sensor use in the current cycle.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct CycleUsage {
    pub sonar: u32,
    pub ir: u32,
    pub frames: u32,
}

/// The simulated robot in its world.
pub struct Sim {
    world: World,
    profile: Profile,
    rng: ChaCha8Rng,
    t: f64,
    pose: Isometry2<f64>,
    motion: Motion,
    command: (f64, f64),
    odometry: super::odometry::OdometryModel,
    estimate: super::odometry::DeadReckoning,
    pan: f64,
    pan_target: f64,
    usage: CycleUsage,
    stats: SimStats,
    bumpers: BumperState,
    in_contact: bool,
    scene: Scene,
}

impl Sim {
    /// A robot at the world's start pose. `seed` fixes every random draw of the run.
    pub fn new(world: World, mut profile: Profile, seed: u64) -> Self {
        if let Some(e) = world.robot.odometry_error {
            profile.odometry.error_fraction = e;
        }
        let start = world.robot.start;
        let scene = Scene::at(&world, 0.0);
        let odometry = super::odometry::OdometryModel::new(
            profile.odometry.error_fraction,
            profile.odometry.random_share,
            seed ^ 0x0D0D_0D0D,
        );
        let clearance = scene.clearance(P2::from(start.translation.vector)) - profile.drive.robot_radius_m;
        Self {
            estimate: super::odometry::DeadReckoning::new(start),
            odometry,
            rng: ChaCha8Rng::seed_from_u64(seed),
            t: 0.0,
            pose: start,
            motion: Motion::default(),
            command: (0.0, 0.0),
            pan: 0.0,
            pan_target: 0.0,
            usage: CycleUsage::default(),
            stats: SimStats {
                distance_m: 0.0,
                collisions: 0,
                min_clearance_m: clearance,
                top_speed_mps: 0.0,
                cycles: 0,
            },
            bumpers: BumperState::default(),
            in_contact: false,
            scene,
            world,
            profile,
        }
    }

    /// Simulated time, seconds.
    pub fn time(&self) -> f64 {
        self.t
    }

    /// The robot's true pose (what the odometry estimates).
    pub fn true_pose(&self) -> Isometry2<f64> {
        self.pose
    }

    /// The world being simulated.
    pub fn world(&self) -> &World {
        &self.world
    }

    /// What the run did so far.
    pub fn stats(&self) -> SimStats {
        self.stats
    }

    /// Sensors used in the current cycle.
    pub fn usage(&self) -> CycleUsage {
        self.usage
    }

    /// The scene at the current time.
    pub fn scene(&self) -> &Scene {
        &self.scene
    }

    /// μ of the current cycle so far (eq. 4.2): Σ over the sensors used of α + τ + λ, plus Δ + κ.
    pub fn cycle_cost(&self) -> f64 {
        let p = &self.profile;
        self.usage.sonar as f64 * p.sonar.timing.total()
            + self.usage.ir as f64 * p.ir.timing.total()
            + self.usage.frames as f64 * p.camera.timing.total()
            + p.timing.decision_s
            + p.timing.odf_s
    }

    /// End the SID cycle: advance the physics by the cycle's μ and return it.
    pub fn end_cycle(&mut self) -> f64 {
        let mu = self.cycle_cost();
        self.advance(mu);
        self.usage = CycleUsage::default();
        self.stats.cycles += 1;
        mu
    }

    /// Run the physics for `dt` seconds in steps of at most [`PHYSICS_STEP_S`].
    pub fn advance(&mut self, dt: f64) {
        if !(dt.is_finite() && dt > 0.0) {
            return;
        }
        let steps = (dt / PHYSICS_STEP_S).ceil().max(1.0) as usize;
        let h = dt / steps as f64;
        let moving = !self.world.moving_obstacles.is_empty();
        for _ in 0..steps {
            self.t += h;
            if moving {
                self.scene.move_to(&self.world, self.t);
            }
            self.physics_step(h);
            let rate = self.profile.pan.max_rate_radps * h;
            let err = wrap_angle(self.pan_target - self.pan);
            self.pan = wrap_angle(self.pan + err.clamp(-rate, rate));
        }
    }

    fn physics_step(&mut self, h: f64) {
        let r = self.profile.drive.robot_radius_m;
        let (motion, pose, ds, dth) =
            kinematics::step(&self.profile.drive, self.pose, self.motion, self.command, h);
        let centre = P2::from(pose.translation.vector);
        let gap = self.scene.clearance(centre) - r;
        if gap < 0.0 {
            // Contact: undo the step, stop, press the bumper on the side of the contact.
            let here = P2::from(self.pose.translation.vector);
            let heading = V2::new(self.pose.rotation.angle().cos(), self.pose.rotation.angle().sin());
            let moving_forward = (centre - here).dot(&heading) >= 0.0 && motion.v >= 0.0;
            self.bumpers = BumperState { front: moving_forward, back: !moving_forward };
            self.motion = Motion::default();
            self.command = (0.0, 0.0);
            if !self.in_contact {
                self.stats.collisions += 1;
                self.in_contact = true;
            }
            let now_gap = self.scene.clearance(here) - r;
            self.stats.min_clearance_m = self.stats.min_clearance_m.min(now_gap.min(0.0));
            return;
        }
        if gap > 0.01 {
            self.in_contact = false;
            self.bumpers = BumperState::default();
        }
        self.stats.min_clearance_m = self.stats.min_clearance_m.min(gap);
        let (mds, mdth) = self.odometry.step(ds, dth);
        self.estimate.integrate(mds, mdth);
        self.pose = pose;
        self.motion = motion;
        self.stats.distance_m += ds.abs();
        self.stats.top_speed_mps = self.stats.top_speed_mps.max(motion.v.abs());
    }

    /// Where sensor `angle` (on the turntable) sits and looks, in the world frame.
    fn mount(&self, angle: f64, ring_radius: f64) -> (P2, f64) {
        let heading = self.pose.rotation.angle() + self.pan + angle;
        let centre = P2::from(self.pose.translation.vector);
        (centre + V2::new(heading.cos(), heading.sin()) * ring_radius, heading)
    }

    /// The camera's pose in the world (on the turntable axis, looking along the pan angle).
    pub fn camera_pose(&self) -> Isometry2<f64> {
        Isometry2::new(self.pose.translation.vector, self.pose.rotation.angle() + self.pan)
    }
}

impl DriveBase for Sim {
    fn command(&mut self, v_mps: f64, omega_radps: f64) -> DriverResult<()> {
        let (v, w) = kinematics::clamp_command(&self.profile.drive, v_mps, omega_radps);
        if self.bumpers.front && v > 0.0 {
            return Err(DriverError::Busy("front bumper pressed".into()));
        }
        if self.bumpers.back && v < 0.0 {
            return Err(DriverError::Busy("back bumper pressed".into()));
        }
        self.command = (v, w);
        Ok(())
    }

    fn stop(&mut self) -> DriverResult<()> {
        self.command = (0.0, 0.0);
        Ok(())
    }

    fn odometry(&mut self) -> DriverResult<OdometryReading> {
        Ok(self.estimate.reading(self.motion.v, self.motion.omega))
    }
}

impl SonarRing for Sim {
    fn count(&self) -> usize {
        self.profile.sonar.count
    }

    fn fire(&mut self, mask: u32) -> DriverResult<Vec<Echo>> {
        let n = self.profile.sonar.count.min(32);
        let mut out = Vec::with_capacity(n);
        for i in 0..n {
            if mask & (1 << i) == 0 {
                out.push(Echo::NotFired);
                continue;
            }
            let (origin, heading) = self.mount(self.profile.sonar_angle(i), self.profile.sonar.ring_radius_m);
            out.push(super::sonar::sonar_range(
                &self.scene,
                origin,
                heading,
                &self.profile.sonar,
                Some(&mut self.rng),
            ));
            self.usage.sonar += 1;
        }
        Ok(out)
    }
}

impl InfraredArray for Sim {
    fn count(&self) -> usize {
        self.profile.ir.count
    }

    fn fire(&mut self, mask: u32) -> DriverResult<Vec<Option<bool>>> {
        let n = self.profile.ir.count.min(32);
        let mut out = Vec::with_capacity(n);
        for i in 0..n {
            if mask & (1 << i) == 0 {
                out.push(None);
                continue;
            }
            let (origin, heading) = self.mount(self.profile.ir_angle(i), self.profile.ir.ring_radius_m);
            out.push(Some(super::infrared::ir_detect(&self.scene, origin, heading, &self.profile.ir)));
            self.usage.ir += 1;
        }
        Ok(out)
    }
}

impl Bumpers for Sim {
    fn pressed(&mut self) -> DriverResult<BumperState> {
        Ok(self.bumpers)
    }
}

impl PanUnit for Sim {
    fn command(&mut self, angle_rad: f64) -> DriverResult<()> {
        if !angle_rad.is_finite() {
            return Err(DriverError::Busy("pan angle must be finite".into()));
        }
        self.pan_target = angle_rad.clamp(self.profile.pan.min_angle, self.profile.pan.max_angle);
        Ok(())
    }

    fn angle(&mut self) -> DriverResult<f64> {
        Ok(self.pan)
    }
}

impl Camera for Sim {
    fn grab(&mut self) -> DriverResult<GrayImage> {
        self.usage.frames += 1;
        let pose = self.camera_pose();
        Ok(super::camera::render(
            &self.scene,
            &self.world.landmarks,
            pose,
            &self.profile.camera,
            Some(&mut self.rng),
        ))
    }

    fn model(&self) -> &CameraModel {
        &self.profile.camera
    }
}

impl Robot for Sim {
    fn profile(&self) -> &Profile {
        &self.profile
    }
    fn drive(&mut self) -> &mut dyn DriveBase {
        self
    }
    fn sonar(&mut self) -> &mut dyn SonarRing {
        self
    }
    fn ir(&mut self) -> &mut dyn InfraredArray {
        self
    }
    fn bumpers(&mut self) -> &mut dyn Bumpers {
        self
    }
    fn pan(&mut self) -> &mut dyn PanUnit {
        self
    }
    fn camera(&mut self) -> &mut dyn Camera {
        self
    }
}
