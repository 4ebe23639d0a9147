//! World files, profile files and the `sparta world check` / `sparta profile show` commands.
//!
//! Every world in `worlds/` must load and must be drivable: the robot fits everywhere it has to
//! go (a 1.5 m wide swath from the start to every docking pose), landmarks sit on a wall or an
//! obstacle face looking into free space, docking poses see their landmark, and moving obstacles
//! never pass through static ones. Each kind of malformed world is refused by the real binary
//! with exit code 2 and a first stderr line `path:line:column: message` that names the item.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use sparta_drivers::World;
use sparta_drivers::geometry::{P2, Shape};
use sparta_engine::profile_file;
use sparta_engine::world_file::{LoadedWorld, load_world};

mod support;
use support::TempDir;

// ---------------------------------------------------------------------------------------------
// Helpers
// ---------------------------------------------------------------------------------------------

fn sparta(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_sparta")).args(args).output().expect("run sparta")
}

fn worlds_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../worlds")
}

/// The worlds of `worlds/` and of `worlds/untuned/` (those the hybrid plan was not tuned on).
fn world_paths() -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = [worlds_dir(), worlds_dir().join("untuned")]
        .iter()
        .flat_map(|d| std::fs::read_dir(d).unwrap_or_else(|e| panic!("{}: {e}", d.display())))
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "yaml"))
        .collect();
    v.sort();
    v
}

/// A small valid world; the malformed cases edit one line of it.
const BASE: &str = "\
name: t
bounds: { min: [0.0, 0.0], max: [10.0, 8.0] }
obstacles:
  - polygon: [[2.0, 2.0], [3.0, 2.0], [3.0, 3.0], [2.0, 3.0]]
  - circle: { center: [5.0, 5.0], radius: 0.3 }
moving_obstacles:
  - circle: { center: [4.0, 1.0], radius: 0.25 }
    waypoints: [[4.0, 1.0], [4.0, 6.0]]
    speed: 0.3
landmarks:
  - { id: L1, position: [9.9, 4.0], normal_deg: 180 }
  - { id: L2, position: [5.0, 7.9], normal_deg: 270 }
robot:
  profile: sparta
  start: { x: 1.0, y: 1.0, heading_deg: 0 }
mission:
  goal_landmark: L1
  via: [L2]
  dock_distance: 1.0
";

/// `BASE` with `from` replaced by `to` (which must occur).
fn edit(from: &str, to: &str) -> String {
    assert!(BASE.contains(from), "{from:?} is not in the base world");
    BASE.replacen(from, to, 1)
}

/// Run `sparta world check` on `text`; assert exit 2 and a positioned first line, and return
/// (line, column, message).
fn refused(case: &str, text: &str) -> (u32, u32, String) {
    let dir = TempDir::new(case);
    let path = dir.write("world.yaml", text);
    let out = sparta(&["world", "check", path.to_str().unwrap()]);
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    assert_eq!(out.status.code(), Some(2), "{case}: expected exit 2, stderr:\n{stderr}");
    assert!(!stderr.contains("panicked"), "{case}: panic:\n{stderr}");
    let first = stderr.lines().next().unwrap_or("");
    let rest = first
        .strip_prefix(path.to_str().unwrap())
        .and_then(|r| r.strip_prefix(':'))
        .unwrap_or_else(|| panic!("{case}: first line does not start with the path: {first}"));
    let mut parts = rest.splitn(3, ':');
    let line = parts.next().and_then(|l| l.parse().ok());
    let col = parts.next().and_then(|c| c.parse().ok());
    let (Some(line), Some(col), Some(msg)) = (line, col, parts.next()) else {
        panic!("{case}: first line is not path:line:column: message: {first}");
    };
    (line, col, msg.trim().to_owned())
}

fn assert_says(case: &str, msg: &str, words: &[&str]) {
    for w in words {
        assert!(msg.contains(w), "{case}: message lacks {w:?}: {msg}");
    }
}

// ---------------------------------------------------------------------------------------------
// The shipped worlds
// ---------------------------------------------------------------------------------------------

/// Whether a disc of radius `c` at `p` is inside the bounds and clear of every static obstacle.
fn clear(w: &World, p: P2, c: f64) -> bool {
    p.x - c >= w.min.x
        && p.x + c <= w.max.x
        && p.y - c >= w.min.y
        && p.y + c <= w.max.y
        && w.static_obstacles().all(|s| s.distance(p) >= c)
}

/// Whether a disc of radius `c` can travel from `a` to `b` on a 10 cm grid.
fn reachable(w: &World, a: P2, b: P2, c: f64) -> bool {
    const STEP: f64 = 0.1;
    let nx = ((w.max.x - w.min.x) / STEP).floor() as usize + 1;
    let ny = ((w.max.y - w.min.y) / STEP).floor() as usize + 1;
    let at = |i: usize, j: usize| P2::new(w.min.x + i as f64 * STEP, w.min.y + j as f64 * STEP);
    let cell = |p: P2| {
        (((p.x - w.min.x) / STEP).round() as usize).min(nx - 1)
            + nx * (((p.y - w.min.y) / STEP).round() as usize).min(ny - 1)
    };
    let free: Vec<bool> = (0..nx * ny).map(|k| clear(w, at(k % nx, k / nx), c - STEP)).collect();
    let (start, goal) = (cell(a), cell(b));
    let mut seen = vec![false; nx * ny];
    let mut queue = std::collections::VecDeque::from([start]);
    seen[start] = true;
    while let Some(k) = queue.pop_front() {
        if k == goal {
            return true;
        }
        let (i, j) = (k % nx, k / nx);
        let mut next = vec![];
        if i > 0 {
            next.push(k - 1);
        }
        if i + 1 < nx {
            next.push(k + 1);
        }
        if j > 0 {
            next.push(k - nx);
        }
        if j + 1 < ny {
            next.push(k + nx);
        }
        for n in next {
            if free[n] && !seen[n] {
                seen[n] = true;
                queue.push_back(n);
            }
        }
    }
    false
}

/// Distance from `p` to the nearest wall or known-obstacle boundary.
fn distance_to_surface(w: &World, p: P2) -> f64 {
    let walls = [p.x - w.min.x, w.max.x - p.x, p.y - w.min.y, w.max.y - p.y].into_iter();
    let faces = w.obstacles.iter().map(|s| match s {
        Shape::Circle(c) => ((p - c.center).norm() - c.radius).abs(),
        Shape::Polygon(poly) => poly
            .edges()
            .map(|(a, b)| sparta_drivers::geometry::distance_to_segment(p, a, b))
            .fold(f64::INFINITY, f64::min),
    });
    walls.map(f64::abs).chain(faces).fold(f64::INFINITY, f64::min)
}

fn check_drivable(name: &str, lw: &LoadedWorld) {
    let w = &lw.world;
    // Half of the 1.5 m corridor width the brief asks for; the robot itself is 0.38 m.
    let swath = 0.75;
    assert!(lw.profile.drive.robot_radius_m <= swath);
    let start = P2::from(w.robot.start.translation.vector);
    assert!(clear(w, start, swath), "{name}: the start has less than {swath} m clearance");
    for l in &w.landmarks {
        let d = distance_to_surface(w, l.position);
        assert!(d <= 0.1, "{name}: landmark {} is {d:.2} m from any wall or known obstacle face", l.id);
        let probe = l.position + l.normal_vector() * 0.5;
        assert!(clear(w, probe, 0.0), "{name}: landmark {} faces into an obstacle or a wall", l.id);
    }
    if let Some(m) = &w.mission {
        for id in m.via.iter().chain([&m.goal_landmark]) {
            let l = w.landmark(id).unwrap();
            let dock = P2::from(l.docking_pose(m.dock_distance).translation.vector);
            assert!(
                clear(w, dock, swath),
                "{name}: the docking pose at {id} has less than {swath} m clearance"
            );
            assert!(reachable(w, start, dock, swath), "{name}: no 1.5 m wide way from the start to {id}");
            // The docking pose sees the landmark: nothing static on the line between them.
            for k in 1..50 {
                let p = dock + (l.position - dock) * (k as f64 / 50.0);
                assert!(
                    w.static_obstacles().all(|s| !s.contains(p)),
                    "{name}: something blocks the view from the docking pose to {id}"
                );
            }
        }
    }
    for (i, m) in w.moving_obstacles.iter().enumerate() {
        let length: f64 = m.waypoints.windows(2).map(|p| (p[1] - p[0]).norm()).sum();
        let period = 2.0 * length / m.speed.max(1e-9);
        for k in 0..=200 {
            let shape = m.shape_at(period * k as f64 / 200.0);
            let outline = shape.to_polygon(16);
            for v in &outline.vertices {
                assert!(
                    v.x >= w.min.x && v.x <= w.max.x && v.y >= w.min.y && v.y <= w.max.y,
                    "{name}: moving obstacle {} leaves the bounds",
                    i + 1
                );
                assert!(
                    w.static_obstacles().all(|s| !s.contains(*v)),
                    "{name}: moving obstacle {} passes through a static obstacle",
                    i + 1
                );
            }
        }
    }
}

#[test]
fn every_shipped_world_loads_and_is_drivable() {
    let paths = world_paths();
    let names: Vec<String> =
        paths.iter().map(|p| p.file_stem().unwrap().to_string_lossy().into_owned()).collect();
    for expected in ["workspace_1", "cluttered_hall", "l_corridor"] {
        assert!(names.iter().any(|n| n == expected), "worlds/{expected}.yaml is missing");
    }
    for p in &paths {
        let name = p.display().to_string();
        let lw = load_world(p).unwrap_or_else(|ds| panic!("{name}: {}", ds[0].headline()));
        assert_eq!(lw.profile.drive.robot_radius_m, 0.38);
        check_drivable(&name, &lw);
        let out = sparta(&["world", "check", p.to_str().unwrap(), "--json"]);
        assert_eq!(out.status.code(), Some(0), "{name}: {}", String::from_utf8_lossy(&out.stderr));
        let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("one JSON object");
        assert_eq!(v["ok"], true);
        assert_eq!(v["name"], lw.world.name.as_str());
    }
}

#[test]
fn the_shipped_worlds_have_what_the_readme_says() {
    let load = |n: &str| load_world(&worlds_dir().join(format!("{n}.yaml"))).unwrap().world;
    let w = load("workspace_1");
    assert_eq!((w.max.x - w.min.x, w.max.y - w.min.y), (10.0, 8.0));
    assert!(!w.obstacles.is_empty() && !w.unknown_obstacles.is_empty());
    let m = w.mission.as_ref().unwrap();
    assert_eq!((m.goal_landmark.as_str(), m.dock_distance), ("L1", 1.0));
    assert!(w.points_of_interest.iter().any(|p| p.id == "dock"));

    let w = load("cluttered_hall");
    assert!(w.obstacles.len() >= 8 && w.unknown_obstacles.len() >= 4);
    assert!((2..=3).contains(&w.moving_obstacles.len()));
    assert!(w.moving_obstacles.iter().all(|m| m.speed <= 0.5));
    assert!(w.mission.is_some());

    let w = load("l_corridor");
    let m = w.mission.as_ref().unwrap();
    assert_eq!(m.via.len(), 1);
    assert_ne!(m.via[0], m.goal_landmark);
}

// ---------------------------------------------------------------------------------------------
// Malformed worlds, through the binary
// ---------------------------------------------------------------------------------------------

#[test]
fn the_base_world_is_accepted() {
    let dir = TempDir::new("base");
    let p = dir.write("world.yaml", BASE);
    let out = sparta(&["world", "check", p.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(0), "{}", String::from_utf8_lossy(&out.stderr));
}

#[test]
fn self_intersecting_polygon() {
    let (line, col, msg) = refused(
        "bowtie",
        &edit(
            "[[2.0, 2.0], [3.0, 2.0], [3.0, 3.0], [2.0, 3.0]]",
            "[[2.0, 2.0], [3.0, 2.0], [2.0, 3.0], [3.0, 3.0]]",
        ),
    );
    assert_eq!((line, col), (4, 5), "{msg}");
    assert_says("bowtie", &msg, &["obstacle 1", "intersects itself"]);
}

#[test]
fn robot_starting_inside_an_obstacle() {
    let (line, _, msg) = refused("start", &edit("x: 1.0, y: 1.0", "x: 2.5, y: 2.5"));
    assert_eq!(line, 15, "{msg}");
    assert_says("start", &msg, &["robot start", "obstacle 1"]);
}

#[test]
fn duplicate_landmark_id() {
    let (line, _, msg) = refused("dup", &edit("id: L2", "id: L1"));
    assert_eq!(line, 12, "{msg}");
    assert_says("dup", &msg, &["landmark 2", "`L1`", "used twice"]);
}

#[test]
fn unknown_goal_landmark() {
    let (line, col, msg) = refused("goal", &edit("goal_landmark: L1", "goal_landmark: L9"));
    assert_eq!((line, col), (17, 18), "{msg}");
    assert_says("goal", &msg, &["goal_landmark", "`L9`", "not defined"]);
}

#[test]
fn unknown_via_landmark() {
    let (line, col, msg) = refused("via", &edit("via: [L2]", "via: [L2, L7]"));
    assert_eq!((line, col), (18, 13), "{msg}");
    assert_says("via", &msg, &["via 2", "`L7`", "not defined"]);
}

#[test]
fn moving_obstacle_faster_than_v_obs() {
    let (line, _, msg) = refused("fast", &edit("speed: 0.3", "speed: 0.9"));
    assert_eq!(line, 7, "{msg}");
    assert_says("fast", &msg, &["moving obstacle 1", "0.9", "v_obs"]);
}

#[test]
fn unknown_keys_name_the_key_and_suggest() {
    let (line, col, msg) = refused("top", &edit("obstacles:", "obstacels:"));
    assert_eq!((line, col), (3, 1), "{msg}");
    assert_says("top", &msg, &["unknown key `obstacels`", "did you mean `obstacles`?"]);
    let (line, _, msg) = refused("circle", &edit("radius: 0.3 }", "raduis: 0.3 }"));
    assert_eq!(line, 5, "{msg}");
    assert_says("circle", &msg, &["unknown key `raduis`", "obstacle 2", "did you mean `radius`?"]);
    let (line, _, msg) =
        refused("robot", &edit("  profile: sparta\n", "  profile: sparta\n  odometry_eror: 0.2\n"));
    assert_eq!(line, 15, "{msg}");
    assert_says("robot", &msg, &["unknown key `odometry_eror`", "did you mean `odometry_error`?"]);
    let (line, _, msg) = refused(
        "override",
        &edit("  profile: sparta\n", "  profile: sparta\n  drive: { wheel_bse_m: 0.5 }\n"),
    );
    assert_eq!(line, 15, "{msg}");
    assert_says("override", &msg, &["unknown key `wheel_bse_m`", "did you mean `wheel_base_m`?"]);
}

#[test]
fn a_non_number_where_a_number_belongs() {
    let (line, col, msg) = refused("nan", &edit("radius: 0.3", "radius: big"));
    assert_eq!((line, col), (5, 43), "{msg}");
    assert_says("nan", &msg, &["obstacle 2", "`radius`", "must be a number", "string"]);
    let (line, _, msg) = refused("nan-start", &edit("heading_deg: 0", "heading_deg: north"));
    assert_eq!(line, 15, "{msg}");
    assert_says("nan-start", &msg, &["heading_deg", "must be a number"]);
}

#[test]
fn a_polygon_with_two_points() {
    let (line, _, msg) =
        refused("two", &edit("[[2.0, 2.0], [3.0, 2.0], [3.0, 3.0], [2.0, 3.0]]", "[[2.0, 2.0], [3.0, 2.0]]"));
    assert_eq!(line, 4, "{msg}");
    assert_says("two", &msg, &["obstacle 1", "at least 3 vertices"]);
}

#[test]
fn missing_bounds_and_missing_robot() {
    let (line, _, msg) = refused("bounds", &edit("bounds: { min: [0.0, 0.0], max: [10.0, 8.0] }\n", ""));
    assert_eq!(line, 1, "{msg}");
    assert_says("bounds", &msg, &["needs `bounds"]);
    let (_, _, msg) = refused(
        "robot",
        &edit("robot:\n  profile: sparta\n  start: { x: 1.0, y: 1.0, heading_deg: 0 }\n", ""),
    );
    assert_says("robot", &msg, &["needs a `robot:`"]);
}

#[test]
fn bad_input_json_is_one_object_with_the_errors() {
    let dir = TempDir::new("json");
    let p = dir.write("world.yaml", edit("speed: 0.3", "speed: 0.9"));
    let out = sparta(&["world", "check", p.to_str().unwrap(), "--json"]);
    assert_eq!(out.status.code(), Some(2));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("one JSON object");
    assert_eq!(v["ok"], false);
    assert_eq!(v["errors"][0]["line"], 7);
}

#[test]
fn a_missing_world_file_is_bad_input() {
    let out = sparta(&["world", "check", "/nonexistent/world.yaml"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).starts_with("/nonexistent/world.yaml: cannot read"));
}

// ---------------------------------------------------------------------------------------------
// Profiles
// ---------------------------------------------------------------------------------------------

#[test]
fn profile_show_sparta_json_has_the_formats_keys_and_spec_values() {
    let out = sparta(&["profile", "show", "sparta", "--json"]);
    assert_eq!(out.status.code(), Some(0), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("one JSON object");
    for key in ["wheel_base_m", "ticks_per_m", "top_speed_mps"] {
        assert!(v["drive"][key].is_number(), "drive.{key}");
    }
    assert_eq!(v["drive"]["top_speed_mps"], 0.85);
    assert_eq!(v["sonar"]["count"], 8);
    assert_eq!(v["sonar"]["max_range_m"], 3.4);
    assert_eq!(v["ir"]["count"], 8);
    assert!(v["ir"]["range_m"].is_number());
    for key in ["width", "height", "fx", "fy", "cx", "cy"] {
        assert!(v["camera"][key].is_number(), "camera.{key}");
    }
    assert_eq!(v["drive"]["robot_radius_m"], 0.38);
    assert_eq!(v["v_obs_mps"], 0.5);
    let fields = v["fields"].as_array().unwrap();
    assert_eq!(fields.len(), sparta_drivers::profile::FIELDS.len());
    assert!(fields.iter().all(|f| f["unit"].is_string() && f["source"].is_string() && f["doc"].is_string()));
    // The sensing levels with their cycle cost, eq. 4.2: sonar α+τ+λ = 0.028 s, IR 0.0032 s,
    // Δ + κ = 0.006 s; 3 sonars → 0.090 s, 5 sonars + 3 IR → 0.1556 s, everything → 0.2556 s.
    let levels = v["levels"].as_array().expect("levels");
    let mu: Vec<f64> = levels.iter().map(|l| l["mu_s"].as_f64().unwrap()).collect();
    let want = [0.090, 0.1556, 0.2556];
    assert!(mu.iter().zip(want).all(|(a, b)| (a - b).abs() < 1e-9), "{mu:?}");
    assert_eq!(
        (levels[0]["sonar_mask"].as_u64(), levels[2]["ir_mask"].as_u64()),
        (Some(0b1000_0011), Some(255))
    );
}

#[test]
fn profile_show_human_lists_every_field() {
    let out = sparta(&["profile", "show", "sparta"]);
    assert_eq!(out.status.code(), Some(0));
    let text = String::from_utf8_lossy(&out.stdout);
    for f in sparta_drivers::profile::FIELDS {
        assert!(text.lines().any(|l| l.starts_with(f.path)), "{} missing:\n{text}", f.path);
    }
    assert!(text.contains("sonar.max_range_m") && text.contains("3.4"));
}

#[test]
fn a_profile_file_overrides_fields_and_says_where() {
    let dir = TempDir::new("profile");
    let p = dir.write(
        "wide.yaml",
        "name: wide\nbase: sparta\ndrive:\n  wheel_base_m: 0.55\nsonar: { beam_half_angle_deg: 15 }\nv_obs_mps: 0.4\n",
    );
    let out = sparta(&["profile", "show", p.to_str().unwrap(), "--json"]);
    assert_eq!(out.status.code(), Some(0), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["name"], "wide");
    assert_eq!(v["drive"]["wheel_base_m"], 0.55);
    assert_eq!(v["sonar"]["beam_half_angle_deg"], 15.0);
    assert_eq!(v["v_obs_mps"], 0.4);
    assert_eq!(v["sonar"]["count"], 8, "fields not in the file keep the base value");
    let field = v["fields"].as_array().unwrap().iter().find(|f| f["path"] == "drive.wheel_base_m").unwrap();
    assert_eq!(field["source"], format!("{}:4", p.display()));

    // A world can name it, relative to the world file, and override it again.
    let world = edit(
        "  profile: sparta\n",
        "  profile: wide.yaml\n  drive: { top_speed_mps: 0.45 }\n  odometry_error: 0.2\n",
    );
    let wp = dir.write("world.yaml", world.replace("speed: 0.3", "speed: 0.35"));
    let lw = load_world(&wp).unwrap_or_else(|ds| panic!("{}", ds[0].headline()));
    assert_eq!(lw.profile.name, "wide");
    assert_eq!(lw.profile.drive.wheel_base_m, 0.55);
    assert_eq!(lw.profile.drive.top_speed_mps, 0.45);
    assert_eq!(lw.profile.odometry.error_fraction, 0.2);
    // v_obs 0.4 from the profile file now refuses a moving obstacle at 0.45 m/s.
    let wp = dir.write("fast.yaml", world.replace("speed: 0.3", "speed: 0.45"));
    let ds = load_world(&wp).unwrap_err();
    assert!(ds[0].message.contains("v_obs of 0.4"), "{}", ds[0].headline());
}

#[test]
fn a_profile_file_with_an_unknown_key_is_refused() {
    let dir = TempDir::new("profile-bad");
    let p = dir.write("bad.yaml", "name: bad\nsonar:\n  count: 8\n  max_rnage_m: 3.0\n");
    let out = sparta(&["profile", "show", p.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&out.stderr);
    let first = stderr.lines().next().unwrap();
    assert!(first.starts_with(&format!("{}:4:3: unknown key `max_rnage_m`", p.display())), "{first}");
    assert!(first.contains("did you mean `max_range_m`?"), "{first}");

    let p = dir.write("neg.yaml", "drive:\n  top_speed_mps: fast\n");
    let out = sparta(&["profile", "show", p.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains(":2:18: `drive.top_speed_mps` must be a number"));

    let out = sparta(&["profile", "show", "spartan"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("did you mean `sparta`?"));
}

#[test]
fn a_camera_file_loads_with_the_rest_from_the_sparta_profile() {
    let dir = TempDir::new("camera");
    let p = dir.write("cam.yaml", "width: 640\nheight: 480\nfx: 800.0\nfy: 800.0\ncx: 319.5\ncy: 239.5\n");
    let c = profile_file::load_camera(&p).unwrap_or_else(|ds| panic!("{}", ds[0].headline()));
    assert_eq!((c.width, c.height, c.fx, c.fy, c.cx, c.cy), (640, 480, 800.0, 800.0, 319.5, 239.5));
    let p = dir.write("bad.yaml", "width: 640\nfocal: 800\n");
    let ds = profile_file::load_camera(&p).unwrap_err();
    assert_eq!(ds[0].pos.line, 2);
    assert!(ds[0].message.contains("`focal`"));
}

#[test]
fn a_run_stopped_by_the_guard_exits_1_and_says_why() {
    // The tree's cycle budget below the full ring's 0.256 s: the first cycle overruns.
    let dir = TempDir::new("guard");
    let tree =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("../trees/adaptive_nav.yaml"))
            .unwrap()
            .replace("cycle_budget_s: 0.3 ", "cycle_budget_s: 0.2 ");
    let path = dir.write("tight.yaml", &tree);
    let world = worlds_dir().join("workspace_1.yaml");
    let out = sparta(&["run", path.to_str().unwrap(), "--world", world.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("why: SID cycle overran its budget: stopped"), "{err}");
    let out = sparta(&["run", path.to_str().unwrap(), "--world", world.to_str().unwrap(), "--json"]);
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("one JSON object");
    assert_eq!(
        (v["outcome"].as_str(), v["reason"].as_str()),
        (Some("failure"), Some("SID cycle overran its budget: stopped"))
    );
}

#[test]
fn the_run_summary_gives_the_docking_error_only_for_a_tree_that_docks() {
    // `trees/square.yaml` (the README's first command) never reads `goal_pose`: the docking
    // pose 8 m away is no error of its. `adaptive_nav` drives there. The JSON has it either way.
    let trees = Path::new(env!("CARGO_MANIFEST_DIR")).join("../trees");
    let world = worlds_dir().join("workspace_1.yaml");
    let summary = |tree: &str, json: bool| {
        let path = trees.join(tree);
        let mut args = vec!["run", path.to_str().unwrap(), "--world", world.to_str().unwrap()];
        if json {
            args.push("--json");
        }
        let out = sparta(&args);
        assert_eq!(out.status.code(), Some(0), "{tree}: {}", String::from_utf8_lossy(&out.stderr));
        (String::from_utf8_lossy(&out.stderr).into_owned(), String::from_utf8_lossy(&out.stdout).into_owned())
    };
    let (err, _) = summary("square.yaml", false);
    assert!(err.contains("success") && !err.contains("docking pose"), "{err}");
    let (err, _) = summary("adaptive_nav.yaml", false);
    assert!(err.contains("final pose against the docking pose"), "{err}");
    let (_, out) = summary("square.yaml", true);
    let v: serde_json::Value = serde_json::from_str(&out).expect("one JSON object");
    assert!(v["final_position_error_m"].as_f64().is_some_and(|e| e > 8.0), "{v}");
}
