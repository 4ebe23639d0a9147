//! Robot profiles: every number that describes a robot, with its unit and where it came from.
//!
//! The built-in `sparta` profile follows SPEC.md §6 where the dissertation gives a value and uses
//! documented, realistic defaults for the rest. Every field is listed once in [`FIELDS`] (path,
//! unit, source, meaning); profile files and a world's `robot:` section set fields by path, and
//! `sparta profile show` prints them all. Paths ending in `_deg` are degrees in files and radians
//! in the code.

use crate::world::LandmarkGeometry;

/// Differential drive base (a Labmate: two drive wheels, four casters).
#[derive(Debug, Clone, PartialEq)]
pub struct Drive {
    pub wheel_base_m: f64,
    pub ticks_per_m: f64,
    pub top_speed_mps: f64,
    pub max_accel_mps2: f64,
    pub max_decel_mps2: f64,
    pub max_omega_radps: f64,
    pub max_alpha_radps2: f64,
    pub robot_radius_m: f64,
}

/// Per-sensor SID cycle costs (SPEC §3, eq. 4.2): acquisition α, processing τ, integration λ.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SensorTiming {
    pub acquisition_s: f64,
    pub processing_s: f64,
    pub integration_s: f64,
}

impl SensorTiming {
    /// α + τ + λ: what one use of the sensor adds to the cycle.
    pub fn total(&self) -> f64 {
        self.acquisition_s + self.processing_s + self.integration_s
    }
}

/// The ultrasonic ring.
#[derive(Debug, Clone, PartialEq)]
pub struct Sonar {
    pub count: usize,
    pub max_range_m: f64,
    pub min_range_m: f64,
    /// ω/2: half the beam's opening angle.
    pub beam_half_angle: f64,
    pub range_noise_sd_m: f64,
    /// Beyond this angle between the beam and the surface normal the echo is lost (specular).
    pub incidence_limit: f64,
    pub ring_radius_m: f64,
    /// Direction of sensor 0 relative to the turntable's zero; the others follow equiangularly.
    pub first_angle: f64,
    pub timing: SensorTiming,
}

/// The infrared detectors: binary, short range.
#[derive(Debug, Clone, PartialEq)]
pub struct Infrared {
    pub count: usize,
    pub range_m: f64,
    /// δφ: half-width of the detection envelope around the axis.
    pub envelope_half_angle: f64,
    pub ring_radius_m: f64,
    pub first_angle: f64,
    pub timing: SensorTiming,
}

/// The pan turntable carrying the camera (and the sensor ring).
#[derive(Debug, Clone, PartialEq)]
pub struct Pan {
    pub max_rate_radps: f64,
    pub min_angle: f64,
    pub max_angle: f64,
}

/// The camera: pinhole intrinsics (FORMATS.md camera file) plus noise and timing.
#[derive(Debug, Clone, PartialEq)]
pub struct CameraModel {
    pub width: usize,
    pub height: usize,
    pub fx: f64,
    pub fy: f64,
    pub cx: f64,
    pub cy: f64,
    /// Standard deviation of pixel noise, grey levels (0–255).
    pub noise_sd: f64,
    /// Cost of one frame in the SID cycle (grab; processing is measured by the vision code).
    pub timing: SensorTiming,
}

/// Decision-side SID costs (eq. 4.2): Δ and κ.
#[derive(Debug, Clone, PartialEq)]
pub struct Timing {
    pub decision_s: f64,
    pub odf_s: f64,
}

/// How dead reckoning drifts.
#[derive(Debug, Clone, PartialEq)]
pub struct Odometry {
    /// 1 σ position error as a fraction of distance travelled (SPARTA: 15–20 %).
    pub error_fraction: f64,
    /// Share of the error variance, at 10 m, that is random (the rest is systematic).
    pub random_share: f64,
}

/// The visual servo's gains and saturations (eq. 5.33).
#[derive(Debug, Clone, PartialEq)]
pub struct Servo {
    /// K_a: turn rate per radian of the landmark's bearing, 1/s.
    pub k_angle: f64,
    /// K_d: speed per metre of distance still to go, 1/s.
    pub k_distance: f64,
    pub max_speed_mps: f64,
    pub max_turn_radps: f64,
    /// Docked when the distance is within this of the target, metres.
    pub tolerance_m: f64,
}

/// Everything that describes one robot.
#[derive(Debug, Clone, PartialEq)]
pub struct Profile {
    pub name: String,
    pub drive: Drive,
    pub sonar: Sonar,
    pub ir: Infrared,
    pub bumpers: usize,
    pub pan: Pan,
    pub camera: CameraModel,
    pub timing: Timing,
    /// Fastest speed of any moving obstacle, m/s.
    pub v_obs_mps: f64,
    pub odometry: Odometry,
    pub landmark: LandmarkGeometry,
    /// Farthest distance at which the camera finds and measures a landmark, metres: what makes
    /// two landmark sites "visible" to each other for placement.
    pub landmark_range_m: f64,
    pub servo: Servo,
}

/// How a field's value is stored and shown.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FieldKind {
    /// A number in the unit shown.
    Number,
    /// An angle: degrees in files and listings, radians in the code.
    Degrees,
    /// A whole number.
    Count,
}

/// One documented field of a profile.
#[derive(Debug, Clone, Copy)]
pub struct FieldInfo {
    pub path: &'static str,
    pub kind: FieldKind,
    pub unit: &'static str,
    pub source: &'static str,
    pub doc: &'static str,
}

macro_rules! fields {
    ($( $path:literal => $($field:ident).+ : $kind:ident, $unit:literal, $source:expr, $doc:literal; )*) => {
        /// Every field of a profile, in listing order.
        pub const FIELDS: &[FieldInfo] = &[
            $( FieldInfo { path: $path, kind: FieldKind::$kind, unit: $unit, source: $source, doc: $doc }, )*
        ];

        impl Profile {
            /// The value at `path` as shown to people (degrees for angles).
            pub fn get(&self, path: &str) -> Option<f64> {
                match path {
                    $( $path => Some(fields!(@get $kind, self.$($field).+)), )*
                    _ => None,
                }
            }

            /// Set the value at `path` (degrees for angles). Errors name what is wrong.
            pub fn set(&mut self, path: &str, value: f64) -> Result<(), String> {
                if !value.is_finite() {
                    return Err(format!("`{path}` must be a finite number"));
                }
                match path {
                    $( $path => { fields!(@set $kind, self.$($field).+, value, path); Ok(()) } )*
                    _ => Err(format!("unknown profile field `{path}`")),
                }
            }
        }
    };
    (@get Number, $e:expr) => { $e };
    (@get Degrees, $e:expr) => { $e.to_degrees() };
    (@get Count, $e:expr) => { $e as f64 };
    (@set Number, $e:expr, $v:expr, $p:expr) => { $e = $v };
    (@set Degrees, $e:expr, $v:expr, $p:expr) => { $e = $v.to_radians() };
    (@set Count, $e:expr, $v:expr, $p:expr) => {{
        if $v < 0.0 || $v.fract() != 0.0 || $v > 1e6 {
            return Err(format!("`{}` must be a whole number ≥ 0", $p));
        }
        $e = $v as usize
    }};
}

const DISS: &str = "dissertation (SPEC §6)";
const SPEC_FIXED: &str = "SPEC §6 fixed default";

fields! {
    "drive.wheel_base_m" => drive.wheel_base_m: Number, "m", "default: Labmate-class base, 0.5 m between drive wheels", "distance between the drive wheels";
    "drive.ticks_per_m" => drive.ticks_per_m: Number, "ticks/m", "default: 2000-line encoder ×4 through the gearbox", "encoder ticks per metre of wheel travel";
    "drive.top_speed_mps" => drive.top_speed_mps: Number, "m/s", SPEC_FIXED, "v_top: the fastest commanded speed (runs at 0.45/0.55/0.85 m/s)";
    "drive.max_accel_mps2" => drive.max_accel_mps2: Number, "m/s²", "default: gentle start for a 100 kg base", "largest acceleration";
    "drive.max_decel_mps2" => drive.max_decel_mps2: Number, "m/s²", "default: braking limit a_max", "largest deceleration (braking-aware speed bound)";
    "drive.max_omega_deg" => drive.max_omega_radps: Degrees, "°/s", "default", "largest turn rate";
    "drive.max_alpha_deg" => drive.max_alpha_radps2: Degrees, "°/s²", "default", "largest angular acceleration";
    "drive.robot_radius_m" => drive.robot_radius_m: Number, "m", SPEC_FIXED, "radius of the robot's footprint (Labmate with its tower)";
    "sonar.count" => sonar.count: Count, "", DISS, "Polaroid sonars, equiangular on the turntable ring";
    "sonar.max_range_m" => sonar.max_range_m: Number, "m", DISS, "R_ut: no echo beyond this";
    "sonar.min_range_m" => sonar.min_range_m: Number, "m", "default: Polaroid 6500 blanking distance", "closer returns read as this";
    "sonar.beam_half_angle_deg" => sonar.beam_half_angle: Degrees, "°", "default: Polaroid 6500 main lobe (≈25° full)", "ω/2";
    "sonar.range_noise_sd_m" => sonar.range_noise_sd_m: Number, "m", "default: 1 % of a 1 m range", "Gaussian range noise (1 σ)";
    "sonar.incidence_limit_deg" => sonar.incidence_limit: Degrees, "°", "default: specular loss on smooth walls", "echo lost beyond this angle of incidence";
    "sonar.ring_radius_m" => sonar.ring_radius_m: Number, "m", "default", "distance of each transducer from the turntable axis";
    "sonar.first_angle_deg" => sonar.first_angle: Degrees, "°", "default", "direction of sonar 0 on the turntable";
    "sonar.acquisition_s" => sonar.timing.acquisition_s: Number, "s", "default: time of flight to 3.4 m and back plus ringdown", "α per sonar";
    "sonar.processing_s" => sonar.timing.processing_s: Number, "s", "default; measure with `sparta bench` on hardware", "τ per sonar";
    "sonar.integration_s" => sonar.timing.integration_s: Number, "s", "default; measure with `sparta bench` on hardware", "λ per sonar";
    "ir.count" => ir.count: Count, "", DISS, "Banner infrared detectors, binary";
    "ir.range_m" => ir.range_m: Number, "m", "default: Banner short-range diffuse detector", "R_ir: detection range";
    "ir.envelope_half_angle_deg" => ir.envelope_half_angle: Degrees, "°", "default", "δφ: half-width of the detection envelope";
    "ir.ring_radius_m" => ir.ring_radius_m: Number, "m", "default", "distance of each detector from the turntable axis";
    "ir.first_angle_deg" => ir.first_angle: Degrees, "°", "default: each detector rides on a sonar axis, so Table 3.1 can confirm or clear the arcs (at 22.5°, between the beams, it never meets one)", "direction of detector 0 on the turntable";
    "ir.acquisition_s" => ir.timing.acquisition_s: Number, "s", "default", "α per detector";
    "ir.processing_s" => ir.timing.processing_s: Number, "s", "default", "τ per detector";
    "ir.integration_s" => ir.timing.integration_s: Number, "s", "default", "λ per detector";
    "bumpers.count" => bumpers: Count, "", DISS, "front and back bumpers";
    "pan.max_rate_deg" => pan.max_rate_radps: Degrees, "°/s", "default: stepper turntable", "fastest pan rate";
    "pan.min_angle_deg" => pan.min_angle: Degrees, "°", "default", "pan limit";
    "pan.max_angle_deg" => pan.max_angle: Degrees, "°", "default", "pan limit";
    "camera.width" => camera.width: Count, "px", "default: VGA", "image width";
    "camera.height" => camera.height: Count, "px", "default: VGA", "image height";
    "camera.fx" => camera.fx: Number, "px", "default: the 0.5 m disk spans 300 px at 1 m (in frame from 0.65 m)", "focal length, x";
    "camera.fy" => camera.fy: Number, "px", "default: square pixels", "focal length, y";
    "camera.cx" => camera.cx: Number, "px", "default: image centre", "principal point, x";
    "camera.cy" => camera.cy: Number, "px", "default: image centre; the horizon row", "principal point, y";
    "camera.noise_sd" => camera.noise_sd: Number, "grey levels", "default", "pixel noise (1 σ)";
    "camera.acquisition_s" => camera.timing.acquisition_s: Number, "s", "default: one frame at 10 fps", "α of a frame";
    "camera.processing_s" => camera.timing.processing_s: Number, "s", "default; measured by `sparta bench` (meht_ms)", "τ of a frame";
    "camera.integration_s" => camera.timing.integration_s: Number, "s", "default", "λ of a frame";
    "timing.decision_s" => timing.decision_s: Number, "s", "default; measure on hardware", "Δ: decision time per cycle";
    "timing.odf_s" => timing.odf_s: Number, "s", "default; measured by `sparta bench` (wodf_us)", "κ: ODF time per cycle";
    "v_obs_mps" => v_obs_mps: Number, "m/s", SPEC_FIXED, "V_obs: fastest moving obstacle";
    "odometry.error_fraction" => odometry.error_fraction: Number, "", "dissertation: 15–20 % on SPARTA", "1 σ position error per metre travelled";
    "odometry.random_share" => odometry.random_share: Number, "", "default", "share of the error variance at 10 m that is random";
    "landmark.primary_radius_m" => landmark.primary_radius: Number, "m", DISS, "R: black disk radius";
    "landmark.strip_width_m" => landmark.strip_width: Number, "m", DISS, "white strip width";
    "landmark.secondary_radius_m" => landmark.secondary_radius: Number, "m", DISS, "white secondary disk radius";
    "landmark.secondary_offset_m" => landmark.secondary_offset: Number, "m", DISS, "secondary disk in front of the primary plane";
    "servo.k_angle" => servo.k_angle: Number, "1/s", "default: turns out an 8° bearing at 8°/s", "K_a (eq. 5.33): turn rate per radian of bearing";
    "servo.k_distance" => servo.k_distance: Number, "1/s", "default", "K_d (eq. 5.33): speed per metre still to go";
    "servo.max_speed_mps" => servo.max_speed_mps: Number, "m/s", "default: a frame every 0.3 s (3.2 frames/s, §5.7) moves the image little", "servo speed saturation";
    "servo.max_turn_deg" => servo.max_turn_radps: Degrees, "°/s", "default", "servo turn-rate saturation";
    "servo.tolerance_m" => servo.tolerance_m: Number, "m", "default", "docked when |D − D_T| is within this";
    "landmark.detect_range_m" => landmark_range_m: Number, "m", "default: the vision suite's farthest distance (D ≤ 4 m, where the strip is still 2fR/D = 75 px tall at f = 600 px)", "landmark detection range (placement's visibility edges)";
}

impl Profile {
    /// The built-in SPARTA profile.
    pub fn sparta() -> Self {
        let deg = f64::to_radians;
        Self {
            name: "sparta".into(),
            drive: Drive {
                wheel_base_m: 0.5,
                ticks_per_m: 40_000.0,
                top_speed_mps: 0.85,
                max_accel_mps2: 0.5,
                max_decel_mps2: 1.0,
                max_omega_radps: deg(90.0),
                max_alpha_radps2: deg(180.0),
                robot_radius_m: 0.38,
            },
            sonar: Sonar {
                count: 8,
                max_range_m: 3.4,
                min_range_m: 0.15,
                beam_half_angle: deg(12.5),
                range_noise_sd_m: 0.01,
                incidence_limit: deg(40.0),
                ring_radius_m: 0.2,
                first_angle: 0.0,
                timing: SensorTiming { acquisition_s: 0.025, processing_s: 0.001, integration_s: 0.002 },
            },
            ir: Infrared {
                count: 8,
                range_m: 0.8,
                envelope_half_angle: deg(5.0),
                ring_radius_m: 0.2,
                first_angle: deg(0.0),
                timing: SensorTiming { acquisition_s: 0.002, processing_s: 0.0002, integration_s: 0.001 },
            },
            bumpers: 2,
            pan: Pan { max_rate_radps: deg(90.0), min_angle: deg(-180.0), max_angle: deg(180.0) },
            camera: CameraModel {
                width: 640,
                height: 480,
                fx: 600.0,
                fy: 600.0,
                cx: 319.5,
                cy: 239.5,
                noise_sd: 2.0,
                timing: SensorTiming { acquisition_s: 0.1, processing_s: 0.1, integration_s: 0.005 },
            },
            timing: Timing { decision_s: 0.005, odf_s: 0.001 },
            v_obs_mps: 0.5,
            odometry: Odometry { error_fraction: 0.15, random_share: 0.2 },
            landmark: LandmarkGeometry::default(),
            landmark_range_m: 4.0,
            servo: Servo {
                k_angle: 1.0,
                k_distance: 0.5,
                max_speed_mps: 0.15,
                max_turn_radps: deg(15.0),
                tolerance_m: 0.005,
            },
        }
    }

    /// A built-in profile by name.
    pub fn builtin(name: &str) -> Option<Self> {
        (name == "sparta").then(Self::sparta)
    }

    /// Names of the built-in profiles.
    pub fn builtin_names() -> &'static [&'static str] {
        &["sparta"]
    }

    /// Whether the values make physical sense; the first problem found, by field path.
    pub fn problems(&self) -> Vec<(&'static str, String)> {
        let mut out = vec![];
        let positive = [
            ("drive.wheel_base_m", self.drive.wheel_base_m),
            ("drive.ticks_per_m", self.drive.ticks_per_m),
            ("drive.top_speed_mps", self.drive.top_speed_mps),
            ("drive.max_accel_mps2", self.drive.max_accel_mps2),
            ("drive.max_decel_mps2", self.drive.max_decel_mps2),
            ("drive.robot_radius_m", self.drive.robot_radius_m),
            ("sonar.max_range_m", self.sonar.max_range_m),
            ("camera.fx", self.camera.fx),
            ("camera.fy", self.camera.fy),
            ("landmark.detect_range_m", self.landmark_range_m),
            ("landmark.primary_radius_m", self.landmark.primary_radius),
            ("servo.k_angle", self.servo.k_angle),
            ("servo.k_distance", self.servo.k_distance),
            ("servo.max_speed_mps", self.servo.max_speed_mps),
            ("servo.max_turn_deg", self.servo.max_turn_radps),
            ("servo.tolerance_m", self.servo.tolerance_m),
        ];
        for f in FIELDS {
            let v = self.get(f.path).unwrap_or(f64::NAN);
            let nonneg_ok = v >= 0.0 || f.path.ends_with("angle_deg") || f.path.starts_with("pan.");
            // A field that must be positive says so once, below.
            if !nonneg_ok && !positive.iter().any(|(p, _)| *p == f.path) {
                out.push((f.path, format!("`{}` must be ≥ 0", f.path)));
            }
        }
        for (p, v) in positive {
            if !(v > 0.0) {
                out.push((p, format!("`{p}` must be > 0")));
            }
        }
        if self.sonar.min_range_m >= self.sonar.max_range_m {
            out.push(("sonar.min_range_m", "`sonar.min_range_m` must be below `sonar.max_range_m`".into()));
        }
        if self.camera.width == 0
            || self.camera.height == 0
            || self.camera.width > 8192
            || self.camera.height > 8192
        {
            out.push(("camera.width", "the camera image must be 1–8192 pixels each way".into()));
        }
        if self.pan.min_angle > self.pan.max_angle {
            out.push(("pan.min_angle_deg", "`pan.min_angle_deg` must not exceed `pan.max_angle_deg`".into()));
        }
        if !(0.0..=1.0).contains(&self.odometry.random_share) {
            out.push(("odometry.random_share", "`odometry.random_share` is a fraction from 0 to 1".into()));
        }
        out
    }

    /// Where sonar `i` sits and which way it looks, in the world frame, for a robot at
    /// `pose_world_robot` with the turntable at `pan` (the ring turns with the turntable).
    pub fn sonar_mount(
        &self,
        pose_world_robot: &nalgebra::Isometry2<f64>,
        pan: f64,
        i: usize,
    ) -> (crate::geometry::P2, f64) {
        mount(pose_world_robot, pan + self.sonar_angle(i), self.sonar.ring_radius_m)
    }

    /// Where infrared detector `i` sits and which way it looks, as [`Profile::sonar_mount`].
    pub fn ir_mount(
        &self,
        pose_world_robot: &nalgebra::Isometry2<f64>,
        pan: f64,
        i: usize,
    ) -> (crate::geometry::P2, f64) {
        mount(pose_world_robot, pan + self.ir_angle(i), self.ir.ring_radius_m)
    }

    /// Direction of sonar `i` relative to the turntable's zero, radians.
    pub fn sonar_angle(&self, i: usize) -> f64 {
        self.sonar.first_angle + 2.0 * std::f64::consts::PI * i as f64 / self.sonar.count.max(1) as f64
    }

    /// Direction of infrared detector `i` relative to the turntable's zero, radians.
    pub fn ir_angle(&self, i: usize) -> f64 {
        self.ir.first_angle + 2.0 * std::f64::consts::PI * i as f64 / self.ir.count.max(1) as f64
    }
}

/// A sensor on the turntable ring at `angle` (robot frame, pan included) and `radius`.
fn mount(pose: &nalgebra::Isometry2<f64>, angle: f64, radius: f64) -> (crate::geometry::P2, f64) {
    let heading = pose.rotation.angle() + angle;
    let centre = crate::geometry::P2::from(pose.translation.vector);
    (centre + crate::geometry::V2::new(heading.cos(), heading.sin()) * radius, heading)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sensors_sit_on_the_ring_and_turn_with_the_turntable() {
        let p = Profile::sparta();
        let pose = nalgebra::Isometry2::new(nalgebra::Vector2::new(1.0, 2.0), std::f64::consts::FRAC_PI_2);
        // Sonar 2 is at 90° on the ring; robot faces +y, so it looks along −x from (0.8, 2).
        let (o, h) = p.sonar_mount(&pose, 0.0, 2);
        assert!((o.x - 0.8).abs() < 1e-12 && (o.y - 2.0).abs() < 1e-12);
        assert!((h - std::f64::consts::PI).abs() < 1e-12);
        let (_, h) = p.sonar_mount(&pose, std::f64::consts::FRAC_PI_2, 0);
        assert!((h - std::f64::consts::PI).abs() < 1e-12);
    }

    #[test]
    fn every_field_reads_and_writes_back() {
        let mut p = Profile::sparta();
        for f in FIELDS {
            let v = p.get(f.path).unwrap();
            p.set(f.path, v).unwrap();
            assert!((p.get(f.path).unwrap() - v).abs() < 1e-9, "{}", f.path);
        }
        assert_eq!(p, Profile::sparta());
    }

    #[test]
    fn degrees_in_files_radians_in_code() {
        let mut p = Profile::sparta();
        p.set("sonar.beam_half_angle_deg", 15.0).unwrap();
        assert!((p.sonar.beam_half_angle - 15f64.to_radians()).abs() < 1e-12);
    }

    #[test]
    fn counts_must_be_whole_and_unknown_paths_are_refused() {
        let mut p = Profile::sparta();
        assert!(p.set("sonar.count", 2.5).is_err());
        assert!(p.set("sonar.cuont", 2.0).unwrap_err().contains("unknown"));
    }

    #[test]
    fn the_builtin_profile_has_no_problems_and_the_dissertation_values() {
        let p = Profile::sparta();
        assert!(p.problems().is_empty(), "{:?}", p.problems());
        assert_eq!((p.sonar.count, p.ir.count, p.bumpers), (8, 8, 2));
        assert_eq!(p.sonar.max_range_m, 3.4);
        assert_eq!((p.drive.robot_radius_m, p.v_obs_mps, p.drive.top_speed_mps), (0.38, 0.5, 0.85));
        // The 0.5 m disk fits in the 480-row image from 2fR/h = 0.625 m on.
        assert!(2.0 * p.camera.fy * p.landmark.primary_radius / p.camera.height as f64 <= 1.0);
    }
}
