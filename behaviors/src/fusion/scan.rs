//! One scan's readings in the world frame, and the sensor parameters the inverse models need.

use sparta_drivers::Echo;
use sparta_drivers::geometry::P2;
use sparta_drivers::profile::Profile;

/// One sonar reading: where the transducer was, where its axis pointed, what it heard.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SonarReading {
    pub origin: P2,
    /// Axis heading, radians, world frame.
    pub heading: f64,
    pub echo: Echo,
}

/// One infrared reading (O_j ∈ {0, 1}).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IrReading {
    pub origin: P2,
    pub heading: f64,
    pub seen: bool,
}

/// Everything one SID cycle sensed.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Scan {
    pub sonar: Vec<SonarReading>,
    pub ir: Vec<IrReading>,
}

impl Scan {
    /// The readings of one firing as a world-frame scan: sensor `i` sits where the profile
    /// mounts it on a robot at `pose_world_robot` with the turntable at `pan`. Sensors that were
    /// not fired are left out.
    pub fn from_readings(
        profile: &Profile,
        pose_world_robot: &nalgebra::Isometry2<f64>,
        pan: f64,
        echoes: &[Echo],
        seen: &[Option<bool>],
    ) -> Self {
        let sonar = echoes
            .iter()
            .enumerate()
            .filter(|(_, e)| !matches!(e, Echo::NotFired))
            .map(|(i, &echo)| {
                let (origin, heading) = profile.sonar_mount(pose_world_robot, pan, i);
                SonarReading { origin, heading, echo }
            })
            .collect();
        let ir = seen
            .iter()
            .enumerate()
            .filter_map(|(i, s)| {
                s.map(|seen| {
                    let (origin, heading) = profile.ir_mount(pose_world_robot, pan, i);
                    IrReading { origin, heading, seen }
                })
            })
            .collect();
        Self { sonar, ir }
    }
}

/// Parameters of the inverse sensor models (SPEC §2).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SensorModels {
    /// ω/2: half the sonar beam angle, radians.
    pub sonar_half_angle: f64,
    /// R_ut: sonar range limit, metres.
    pub sonar_max_range: f64,
    /// δ: half-width of ZONE1 (the arc at the reading), metres.
    pub zone_delta: f64,
    /// λ: length scale of the radial profile of eq. 3.1, metres.
    pub lambda: f64,
    /// R_ir: infrared range, metres.
    pub ir_range: f64,
    /// δφ: half-width of the infrared envelope, radians.
    pub ir_half_angle: f64,
}

impl SensorModels {
    /// The models for a robot profile; δ is one grid cell and a sonar's range noise (3 σ),
    /// λ = 0.01 m as SPEC fixes.
    pub fn from_profile(p: &Profile, resolution: f64) -> Self {
        Self {
            sonar_half_angle: p.sonar.beam_half_angle,
            sonar_max_range: p.sonar.max_range_m,
            zone_delta: resolution.max(3.0 * p.sonar.range_noise_sd_m),
            lambda: 0.01,
            ir_range: p.ir.range_m,
            ir_half_angle: p.ir.envelope_half_angle,
        }
    }
}
