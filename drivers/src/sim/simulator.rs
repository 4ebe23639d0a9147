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

use super::scene::{Scene, Surface};
use crate::geometry::{P2, V2, wrap_angle};
use crate::hal::{
    BumperState, Bumpers, Camera, DriveBase, DriverError, DriverResult, Echo, InfraredArray, OdometryReading,
    PanUnit, Robot, SonarRing,
};
use crate::kinematics::{self, Motion};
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
    /// The first contact event, if there was one: what was touched, where and when.
    pub first_contact: Option<Contact>,
}

/// One contact event, as the run summary reports it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Contact {
    /// Mission time, seconds.
    pub time_s: f64,
    /// The robot's true centre, metres.
    pub position: P2,
    /// The robot's true forward speed just before, m/s (0: something reached a standing robot).
    pub robot_speed_mps: f64,
    /// What it touched.
    pub with: Touched,
}

/// What a contact touched, by its place in the world file.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Touched {
    Wall,
    /// `obstacles[i]`: on the prior map.
    Known(usize),
    /// `unknown_obstacles[i]`.
    Unknown(usize),
    /// `moving_obstacles[i]`.
    Moving(usize),
}

impl Touched {
    /// What `surface` of a scene made by [`Scene::at`] of `world` is.
    fn of(surface: Surface, world: &World) -> Self {
        let (known, unknown) = (world.obstacles.len(), world.unknown_obstacles.len());
        match surface {
            Surface::Wall => Touched::Wall,
            Surface::Obstacle(i) if i < known => Touched::Known(i),
            Surface::Obstacle(i) if i < known + unknown => Touched::Unknown(i - known),
            Surface::Obstacle(i) => Touched::Moving(i - known - unknown),
        }
    }
}

impl Touched {
    /// The world file's list it is in: `wall`, `known`, `unknown` or `moving`.
    pub fn list(&self) -> &'static str {
        match self {
            Touched::Wall => "wall",
            Touched::Known(_) => "known",
            Touched::Unknown(_) => "unknown",
            Touched::Moving(_) => "moving",
        }
    }

    /// Its index in that list (none for the wall).
    pub fn index(&self) -> Option<usize> {
        match *self {
            Touched::Wall => None,
            Touched::Known(i) | Touched::Unknown(i) | Touched::Moving(i) => Some(i),
        }
    }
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
    /// What the wheel encoders counted, left and right, metres (the systematic odometry errors
    /// included, [`super::odometry::OdometryModel::systematic`]).
    wheels_m: (f64, f64),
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
                first_contact: None,
            },
            bumpers: BumperState::default(),
            in_contact: false,
            scene,
            wheels_m: (0.0, 0.0),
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

    /// The robot's own (dead-reckoned) pose estimate.
    pub fn estimated_pose(&self) -> Isometry2<f64> {
        self.estimate.pose()
    }

    /// The robot's true forward speed, m/s.
    pub fn speed(&self) -> f64 {
        self.motion.v
    }

    /// How far the left and right wheel have rolled by their encoders, metres: what a drive
    /// board counts in ticks. They carry the run's systematic odometry errors (scale and heading
    /// drift, most of the error: `odometry.random_share` is the rest), not the per-step random
    /// slip, which would make the speed measured from them noise; so dead reckoning from them
    /// drifts like, but less than, [`Sim::estimated_pose`].
    pub fn wheel_travel_m(&self) -> (f64, f64) {
        self.wheels_m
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
        let (distance, surface) = self.scene.nearest(centre);
        let gap = distance - r;
        if gap < 0.0 {
            // Contact: undo the step, stop, press the bumper on the side of the contact — the half
            // of the disc nearer the surface (a moving obstacle can reach a standing robot from
            // behind, so the direction of motion does not tell).
            let here = P2::from(self.pose.translation.vector);
            let speed_before = self.motion.v;
            let heading = V2::new(pose.rotation.angle().cos(), pose.rotation.angle().sin());
            let front =
                self.scene.clearance(centre + heading * r) <= self.scene.clearance(centre - heading * r);
            self.bumpers = BumperState { front, back: !front };
            self.motion = Motion::default();
            self.command = (0.0, 0.0);
            if !self.in_contact {
                self.stats.collisions += 1;
                self.in_contact = true;
                if self.stats.first_contact.is_none() {
                    self.stats.first_contact = Some(Contact {
                        time_s: self.t,
                        position: here,
                        robot_speed_mps: speed_before,
                        with: Touched::of(surface, &self.world),
                    });
                }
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
        let (eds, edth) = self.odometry.systematic(ds, dth);
        let half_base = self.profile.drive.wheel_base_m / 2.0;
        self.wheels_m.0 += eds - edth * half_base;
        self.wheels_m.1 += eds + edth * half_base;
        self.pose = pose;
        self.motion = motion;
        self.stats.distance_m += ds.abs();
        self.stats.top_speed_mps = self.stats.top_speed_mps.max(motion.v.abs());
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
            let (origin, heading) = self.profile.sonar_mount(&self.pose, self.pan, i);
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
            let (origin, heading) = self.profile.ir_mount(&self.pose, self.pan, i);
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

#[cfg(test)]
mod tests {
    use std::f64::consts::{FRAC_PI_2, FRAC_PI_4, PI};

    use nalgebra::Vector2;

    use super::*;
    use crate::geometry::{Circle, Polygon, Shape};
    use crate::world::MovingObstacle;

    /// An empty `w` × `h` room with the robot at (`x`, `y`) heading `heading` (radians).
    fn room(w: f64, h: f64, x: f64, y: f64, heading: f64) -> World {
        World::room("test_room", w, h, Isometry2::new(Vector2::new(x, y), heading))
    }

    fn sim(world: World) -> Sim {
        Sim::new(world, Profile::sparta(), 7)
    }

    fn x(sim: &Sim) -> f64 {
        sim.true_pose().translation.vector.x
    }

    fn fire_all(sim: &mut Sim) {
        sim.sonar().fire(0xFF).unwrap();
        sim.ir().fire(0xFF).unwrap();
    }

    /// Advance in 0.1 s slices until `done` holds or `limit_s` more seconds have passed.
    fn advance_until(sim: &mut Sim, limit_s: f64, mut done: impl FnMut(&Sim) -> bool) {
        let end = sim.time() + limit_s;
        while !done(sim) && sim.time() < end {
            sim.advance(0.1);
        }
    }

    // Sparta profile, per use (α + τ + λ):
    //   sonar  0.025 + 0.001  + 0.002 = 0.028 s
    //   IR     0.002 + 0.0002 + 0.001 = 0.0032 s
    //   camera 0.1   + 0.1    + 0.005 = 0.205 s
    //   Δ + κ  0.005 + 0.001          = 0.006 s
    // All 8 sonars and 8 IR: 8·0.028 + 8·0.0032 + 0.006 = 0.224 + 0.0256 + 0.006 = 0.2556 s.
    const MU_FULL: f64 = 0.2556;
    const MU_BARE: f64 = 0.006;
    const CAMERA: f64 = 0.205;

    #[test]
    fn cycle_cost_is_eq_4_2_and_time_advances_by_it() {
        let mut s = sim(room(10.0, 8.0, 5.0, 4.0, 0.0));
        fire_all(&mut s);
        assert_eq!(s.usage(), CycleUsage { sonar: 8, ir: 8, frames: 0 });
        assert!((s.cycle_cost() - MU_FULL).abs() < 1e-12, "{}", s.cycle_cost());
        let t0 = s.time();
        let mu = s.end_cycle();
        assert!((mu - MU_FULL).abs() < 1e-12, "{mu}");
        assert!((s.time() - t0 - MU_FULL).abs() < 1e-12);
        // The usage is reset: a cycle without sensing costs Δ + κ only.
        assert_eq!(s.usage(), CycleUsage::default());
        let t1 = s.time();
        let mu = s.end_cycle();
        assert!((mu - MU_BARE).abs() < 1e-12, "{mu}");
        assert!((s.time() - t1 - MU_BARE).abs() < 1e-12);
        assert_eq!(s.stats().cycles, 2);
        // A partial mask costs only the sensors fired: 3 sonars, 1 IR → 0.084 + 0.0032 + 0.006.
        s.sonar().fire(0b0000_0111).unwrap();
        s.ir().fire(0b1000_0000).unwrap();
        assert!((s.end_cycle() - 0.0932).abs() < 1e-12);
    }

    #[test]
    fn sensing_takes_time_the_robot_moves_further_per_cycle() {
        let mut s = sim(room(20.0, 8.0, 2.0, 4.0, 0.0));
        s.drive().command(0.5, 0.0).unwrap();
        // 0.5 m/s at 0.5 m/s² takes 1 s; after 2 s it cruises.
        s.advance(2.0);
        assert!((s.drive().odometry().unwrap().v_mps - 0.5).abs() < 1e-12);
        let x0 = x(&s);
        fire_all(&mut s);
        s.end_cycle();
        // 0.5 m/s × 0.2556 s = 0.1278 m.
        let full = x(&s) - x0;
        assert!((full - 0.5 * MU_FULL).abs() < 1e-9, "{full}");
        let x1 = x(&s);
        s.end_cycle();
        // 0.5 m/s × 0.006 s = 0.003 m.
        let bare = x(&s) - x1;
        assert!((bare - 0.5 * MU_BARE).abs() < 1e-9, "{bare}");
    }

    #[test]
    fn driving_into_a_wall_is_one_contact_until_free_again() {
        let r = Profile::sparta().drive.robot_radius_m;
        let mut s = sim(room(10.0, 8.0, 1.0, 4.0, PI));
        s.drive().command(0.3, 0.0).unwrap();
        // 0.6 s to reach 0.3 m/s (0.09 m), then 0.53 m at 0.3 m/s: contact after ≈ 2.37 s.
        advance_until(&mut s, 10.0, |s| s.stats().collisions > 0);
        assert_eq!(s.stats().collisions, 1);
        assert!(s.time() > 2.3 && s.time() < 2.5, "{}", s.time());
        // The step into the wall was undone: the centre is at most one step's travel (0.3 m/s ×
        // 0.01 s = 3 mm) short of x = r.
        let stop_x = x(&s);
        assert!(stop_x >= r - 1e-12 && stop_x < r + 0.003 + 1e-9, "{stop_x}");
        assert_eq!(s.bumpers().pressed().unwrap(), BumperState { front: true, back: false });
        assert_eq!(s.stats().min_clearance_m, 0.0);
        let c = s.stats().first_contact.unwrap();
        assert_eq!(c.with, Touched::Wall);
        assert!((c.time_s - s.time()).abs() < 0.1 && (c.position.x - stop_x).abs() < 1e-12, "{c:?}");
        assert!((c.robot_speed_mps - 0.3).abs() < 1e-9, "driving in at 0.3 m/s: {c:?}");
        // Staying against the wall is still the same contact, and the base stays stopped.
        s.advance(1.0);
        assert_eq!(s.stats().collisions, 1);
        assert_eq!(x(&s), stop_x);
        assert_eq!(s.drive().odometry().unwrap().v_mps, 0.0);
        assert!(matches!(s.drive().command(0.3, 0.0), Err(DriverError::Busy(_))));
        assert!(matches!(s.drive().command(0.05, 0.2), Err(DriverError::Busy(_))));
        // Reversing is allowed; 1 cm from the wall the bumper is free.
        s.drive().command(-0.2, 0.0).unwrap();
        s.advance(0.5);
        assert!(x(&s) > r + 0.01, "{}", x(&s));
        assert!(!s.bumpers().pressed().unwrap().any());
        assert_eq!(s.stats().collisions, 1);
        // Driving in again is a second event.
        s.drive().command(0.3, 0.0).unwrap();
        advance_until(&mut s, 10.0, |s| s.stats().collisions > 1);
        assert_eq!(s.stats().collisions, 2);
        assert!(x(&s) >= r - 1e-12 && x(&s) < r + 0.003 + 1e-9, "{}", x(&s));
    }

    #[test]
    fn a_contact_names_what_was_touched_by_its_place_in_the_world_file() {
        // Known box ahead at x ∈ [6, 7]; unknown box at x ∈ [2, 2.5]: the robot at x = 1 driving
        // east meets the unknown one first, then (past it, by a walker) nothing else.
        let mut w = room(10.0, 8.0, 1.0, 4.0, 0.0);
        w.obstacles.push(Shape::Polygon(Polygon::rectangle(P2::new(6.0, 3.0), P2::new(7.0, 5.0))));
        w.unknown_obstacles.push(Shape::Polygon(Polygon::rectangle(P2::new(2.0, 3.0), P2::new(2.5, 5.0))));
        let mut s = sim(w.clone());
        assert_eq!(s.stats().first_contact, None);
        s.drive().command(0.3, 0.0).unwrap();
        advance_until(&mut s, 10.0, |s| s.stats().collisions > 0);
        assert_eq!(s.stats().first_contact.map(|c| c.with), Some(Touched::Unknown(0)));
        // Without the unknown box it is the known one.
        w.unknown_obstacles.clear();
        let mut s = sim(w);
        s.drive().command(0.5, 0.0).unwrap();
        advance_until(&mut s, 20.0, |s| s.stats().collisions > 0);
        assert_eq!(s.stats().first_contact.map(|c| c.with), Some(Touched::Known(0)));
        assert_eq!((Touched::Known(0).list(), Touched::Known(0).index()), ("known", Some(0)));
        assert_eq!((Touched::Moving(2).list(), Touched::Moving(2).index()), ("moving", Some(2)));
        assert_eq!((Touched::Wall.list(), Touched::Wall.index()), ("wall", None));
    }

    #[test]
    fn reversing_into_a_wall_presses_the_back_bumper() {
        // Heading east, 1 m from the west wall, reversing.
        let mut s = sim(room(10.0, 8.0, 1.0, 4.0, 0.0));
        s.drive().command(-0.3, 0.0).unwrap();
        advance_until(&mut s, 10.0, |s| s.stats().collisions > 0);
        assert_eq!(s.bumpers().pressed().unwrap(), BumperState { front: false, back: true });
        assert!(matches!(s.drive().command(-0.1, 0.0), Err(DriverError::Busy(_))));
        s.drive().command(0.1, 0.0).unwrap();
    }

    /// A 0.25 m disc walking along y = 4 from `from` to `to` (then back) at 0.5 m/s.
    fn walker(from: f64, to: f64) -> MovingObstacle {
        MovingObstacle {
            shape: Shape::Circle(Circle { center: P2::new(from, 4.0), radius: 0.25 }),
            waypoints: vec![P2::new(from, 4.0), P2::new(to, 4.0)],
            speed: 0.5,
            phase_s: 0.0,
        }
    }

    #[test]
    fn a_moving_obstacle_walking_into_a_standing_robot_is_a_contact() {
        // Robot at (3, 4) facing east; the walker comes from x = 6 to x = 3.4 and back. Centres
        // touch at 0.38 + 0.25 = 0.63 m, i.e. walker at x = 3.63: t = (6 − 3.63)/0.5 = 4.74 s.
        // It turns at x = 3.4 (t = 5.2 s) and is 1 cm clear again at x = 3.64: t = 5.68 s.
        // Period 2·2.6/0.5 = 10.4 s: the next contact starts at 10.4 + 4.74 = 15.14 s.
        let mut w = room(10.0, 8.0, 3.0, 4.0, 0.0);
        w.moving_obstacles.push(walker(6.0, 3.4));
        let mut s = sim(w);
        let start = s.true_pose();
        s.advance(4.7);
        assert_eq!(s.stats().collisions, 0);
        s.advance(0.1);
        assert_eq!(s.stats().collisions, 1, "contact at t = 4.74 s");
        let c = s.stats().first_contact.unwrap();
        assert_eq!(c.with, Touched::Moving(0));
        assert_eq!(
            (c.position, c.robot_speed_mps),
            (P2::new(3.0, 4.0), 0.0),
            "it walked into a standing robot"
        );
        assert!((c.time_s - 4.74).abs() < 0.01, "{c:?}");
        assert_eq!(s.bumpers().pressed().unwrap(), BumperState { front: true, back: false });
        // Still overlapping until 5.68 s: one event; the robot is not pushed.
        s.advance(0.8);
        assert_eq!(s.stats().collisions, 1);
        assert!(s.bumpers().pressed().unwrap().front);
        s.advance(0.2);
        assert!(!s.bumpers().pressed().unwrap().any(), "free at t = 5.8 s");
        assert_eq!(s.true_pose(), start);
        s.advance(15.1 - s.time());
        assert_eq!(s.stats().collisions, 1);
        s.advance(0.1);
        assert_eq!(s.stats().collisions, 2);
    }

    #[test]
    fn a_moving_obstacle_reaching_the_back_presses_the_back_bumper() {
        // The walker comes from behind (x = 0.5 → 2.6) to the robot at (3, 4) facing east:
        // contact when it passes x = 3 − 0.63 = 2.37, at t = 1.87/0.5 = 3.74 s.
        let mut w = room(10.0, 8.0, 3.0, 4.0, 0.0);
        w.moving_obstacles.push(walker(0.5, 2.6));
        let mut s = sim(w);
        s.advance(3.7);
        assert_eq!(s.stats().collisions, 0);
        s.advance(0.1);
        assert_eq!(s.stats().collisions, 1);
        assert_eq!(s.bumpers().pressed().unwrap(), BumperState { front: false, back: true });
        // Driving away (forward) is allowed, backing into it is not.
        assert!(matches!(s.drive().command(-0.2, 0.0), Err(DriverError::Busy(_))));
        s.drive().command(0.2, 0.0).unwrap();
    }

    #[test]
    fn min_clearance_is_the_closest_approach() {
        // A 4 m partition along y = 2.8…3.0 from x = 4 to 8 in a 12 × 6 room; the robot drives
        // east along y = 2 from (1, 2).
        //   start: west wall 1.0 − 0.38 = 0.62, south wall 2 − 0.38 = 1.62,
        //          partition corner √(3² + 0.8²) − 0.38 = 2.72  → 0.62
        //   beside the partition: 0.8 − 0.38 = 0.42
        let mut w = room(12.0, 6.0, 1.0, 2.0, 0.0);
        let v = P2::new;
        w.obstacles.push(Shape::Polygon(Polygon {
            vertices: vec![v(4.0, 2.8), v(8.0, 2.8), v(8.0, 3.0), v(4.0, 3.0)],
        }));
        let mut s = sim(w);
        assert!((s.stats().min_clearance_m - 0.62).abs() < 1e-12);
        s.drive().command(0.5, 0.0).unwrap();
        // Up to x = 3 the robot only moves away from the west wall and the corner is
        // √(1 + 0.64) − 0.38 = 0.90 away: the start is still the closest approach.
        advance_until(&mut s, 20.0, |s| x(s) >= 3.0);
        assert!((s.stats().min_clearance_m - 0.62).abs() < 1e-12, "{}", s.stats().min_clearance_m);
        advance_until(&mut s, 20.0, |s| x(s) >= 9.0);
        s.drive().stop().unwrap();
        s.advance(1.0);
        assert!((s.stats().min_clearance_m - 0.42).abs() < 1e-9, "{}", s.stats().min_clearance_m);
        assert_eq!(s.stats().collisions, 0);
        assert!((s.true_pose().translation.vector.y - 2.0).abs() < 1e-12, "drives straight");
    }

    #[test]
    fn the_pan_unit_turns_at_its_rate_and_never_overshoots() {
        let mut s = sim(room(10.0, 8.0, 5.0, 4.0, 0.0));
        s.pan().command(FRAC_PI_2).unwrap();
        // 90°/s for 0.5 s = 45°.
        s.advance(0.5);
        assert!((s.pan().angle().unwrap() - FRAC_PI_4).abs() < 1e-12, "{}", s.pan().angle().unwrap());
        let mut last = FRAC_PI_4;
        for _ in 0..100 {
            s.advance(0.01);
            let a = s.pan().angle().unwrap();
            assert!(a >= last - 1e-15 && a <= FRAC_PI_2 + 1e-12, "{a}");
            last = a;
        }
        assert!((last - FRAC_PI_2).abs() < 1e-12);
        // Beyond the limits the target is clamped (±180°).
        s.pan().command(4.0).unwrap();
        s.advance(3.0);
        assert!((s.pan().angle().unwrap().abs() - PI).abs() < 1e-9);
        assert!(s.pan().command(f64::NAN).is_err());
    }

    fn cluttered() -> World {
        let mut w = room(10.0, 8.0, 1.0, 1.0, 0.0);
        let v = P2::new;
        w.obstacles.push(Shape::Polygon(Polygon {
            vertices: vec![v(2.5, 1.5), v(3.5, 1.5), v(3.5, 2.5), v(2.5, 2.5)],
        }));
        w.obstacles.push(Shape::Circle(Circle { center: v(2.0, 6.0), radius: 0.3 }));
        w.moving_obstacles.push(MovingObstacle {
            shape: Shape::Circle(Circle { center: v(6.0, 1.0), radius: 0.25 }),
            waypoints: vec![v(6.0, 1.0), v(6.0, 7.0)],
            speed: 0.5,
            phase_s: 0.0,
        });
        w
    }

    /// Every echo and the final odometry of a fixed 40-cycle drive.
    fn replay(seed: u64) -> (Vec<Echo>, OdometryReading) {
        let mut w = cluttered();
        // A gentle left arc (radius 6 m) from (1, 4): about 2.8 m, clear of everything.
        w.robot.start = Isometry2::new(Vector2::new(1.0, 4.0), 0.0);
        let mut s = Sim::new(w, Profile::sparta(), seed);
        let mut echoes = vec![];
        for _ in 0..40 {
            echoes.extend(s.sonar().fire(0xFF).unwrap());
            s.ir().fire(0xFF).unwrap();
            s.drive().command(0.3, 0.05).unwrap();
            s.end_cycle();
        }
        assert_eq!(s.stats().collisions, 0);
        (echoes, s.drive().odometry().unwrap())
    }

    #[test]
    fn a_seed_fixes_the_run() {
        let (a, b, c) = (replay(3), replay(3), replay(4));
        assert_eq!(a, b);
        assert!(a.0.iter().any(|e| matches!(e, Echo::Range(_))));
        assert_ne!(a.0, c.0, "sonar noise differs");
        assert_ne!(a.1, c.1, "odometry differs");
    }

    #[test]
    fn a_frame_is_640_by_480_and_costs_the_camera_time() {
        let mut s = sim(cluttered());
        let frame = s.camera().grab().unwrap();
        assert_eq!(frame.dimensions(), (640, 480));
        assert_eq!(s.usage().frames, 1);
        // 0.205 + 0.006 = 0.211 s.
        assert!((s.cycle_cost() - (CAMERA + MU_BARE)).abs() < 1e-12);
        assert!((s.end_cycle() - 0.211).abs() < 1e-12);
    }

    /// Drive straight until the true centre has covered 5 m, stop, and return (odometry
    /// distance, true distance).
    fn five_metres(odometry_error: f64, seed: u64) -> (f64, f64) {
        let mut w = room(10.0, 8.0, 1.0, 4.0, 0.0);
        w.robot.odometry_error = Some(odometry_error);
        let mut s = Sim::new(w, Profile::sparta(), seed);
        s.drive().command(0.5, 0.0).unwrap();
        while s.stats().distance_m < 5.0 {
            s.end_cycle();
        }
        s.drive().stop().unwrap();
        s.advance(1.0);
        assert_eq!(s.stats().collisions, 0);
        (s.drive().odometry().unwrap().distance_m, s.stats().distance_m)
    }

    #[test]
    fn odometry_distance_follows_the_true_distance() {
        let (odo, truth) = five_metres(0.0, 1);
        // 5 m plus the braking distance 0.5²/(2·1.0) = 0.125 m (and < 3 mm of the last cycle).
        assert!(truth > 5.12 && truth < 5.13, "{truth}");
        assert!((odo - truth).abs() < 1e-9, "exact without error: {odo} vs {truth}");
        // e = 0.15, ρ = 0.2 (odometry.rs): along-track variance σ_k² L² + σ_s² L with
        // σ_k² = 0.95·0.8·0.15² = 0.0171 and σ_s² = 0.5·0.2·0.15²·10 = 0.0225 m:
        // at L = 5.125 m, 0.449 + 0.115 = 0.564 m², σ = 0.75 m. Each run within 3σ = 2.25 m.
        let errors: Vec<f64> = (0..10)
            .map(|seed| {
                let (odo, truth) = five_metres(0.15, seed);
                odo - truth
            })
            .collect();
        assert!(errors.iter().all(|e| e.abs() < 2.25), "{errors:?}");
        assert!(errors.iter().any(|e| e.abs() > 0.01), "the error is there: {errors:?}");
    }
}
