//! World files (FORMATS.md "World file"): read a simulated workspace or a real robot's prior map
//! from YAML, resolve its robot profile, and check it, with every mistake reported at the line of
//! the item it is about.
//!
//! Reading happens in three passes. The first reads the file's shape: unknown keys (with the
//! nearest valid name), missing sections (`bounds`, `robot`), values of the wrong kind. The second
//! resolves `robot.profile` (a built-in name, or a profile file relative to the world file) and
//! applies the `robot:` section's profile overrides and `odometry_error`. The third runs
//! [`World::problems`] and a few checks of its own (landmarks and points of interest inside the
//! bounds, landmark faces looking into free space) and maps each finding to the YAML position of
//! its item, with a message that names the item ("obstacle 3: the polygon intersects itself").
//! Each pass reports everything it finds; a later pass runs only when the earlier ones found
//! nothing.
//!
//! Beyond FORMATS.md: a landmark may carry `geometry: { primary_radius_m, strip_width_m,
//! secondary_radius_m, secondary_offset_m }` overriding the profile's landmark geometry, the start
//! heading defaults to 0, `mission.dock_distance` defaults to [`DEFAULT_DOCK_DISTANCE`], and a
//! section left empty (`obstacles:`) is an empty list.

use std::path::Path;

use sparta_drivers::Profile;
use sparta_drivers::geometry::{Circle, P2, Polygon, Shape};
use sparta_drivers::world::{
    Item, Landmark, LandmarkGeometry, MissionSpec, MovingObstacle, PointOfInterest, RobotPlacement, World,
};

use crate::diag::{Diagnostic, Pos, Source};
use crate::profile_file::{self, LoadedProfile, Setting};
use crate::yaml::{self, Node, Yaml};

/// Top-level keys of a world file.
pub const WORLD_KEYS: &[&str] = &[
    "name",
    "bounds",
    "obstacles",
    "unknown_obstacles",
    "moving_obstacles",
    "landmarks",
    "points_of_interest",
    "robot",
    "mission",
];
/// Keys of `robot:` besides profile overrides.
pub const ROBOT_KEYS: &[&str] = &["profile", "start", "odometry_error"];
/// Keys of a landmark's `geometry:` override (as under a profile's `landmark:` section).
pub const LANDMARK_GEOMETRY_KEYS: &[&str] =
    &["primary_radius_m", "strip_width_m", "secondary_radius_m", "secondary_offset_m"];
/// `mission.dock_distance` when the file does not give it, metres.
pub const DEFAULT_DOCK_DISTANCE: f64 = 1.0;

const BOUNDS_KEYS: &[&str] = &["min", "max"];
const SHAPE_KEYS: &[&str] = &["polygon", "circle"];
const CIRCLE_KEYS: &[&str] = &["center", "radius"];
const MOVING_KEYS: &[&str] = &["polygon", "circle", "waypoints", "speed", "phase_s"];
const LANDMARK_KEYS: &[&str] = &["id", "position", "normal_deg", "geometry"];
const POI_KEYS: &[&str] = &["id", "position"];
const START_KEYS: &[&str] = &["x", "y", "heading_deg"];
const MISSION_KEYS: &[&str] = &["goal_landmark", "via", "dock_distance"];

/// How far in front of a landmark's face the free-space check looks, metres.
const FACE_PROBE_M: f64 = 0.25;

/// Where each item of a world is in its file (line 0 where the file does not have it).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Positions {
    /// The `bounds:` key.
    pub bounds: Pos,
    /// Each list entry (`- polygon: …`), in order.
    pub obstacles: Vec<Pos>,
    pub unknown_obstacles: Vec<Pos>,
    pub moving_obstacles: Vec<Pos>,
    pub landmarks: Vec<Pos>,
    pub points_of_interest: Vec<Pos>,
    /// The `robot:` key.
    pub robot: Pos,
    /// The `profile:` value under `robot:`.
    pub robot_profile: Pos,
    /// The `start:` key.
    pub robot_start: Pos,
    /// The `mission:` key.
    pub mission: Pos,
    /// The `goal_landmark:` value.
    pub goal_landmark: Pos,
    /// Each entry of `via:`.
    pub via: Vec<Pos>,
    /// The `dock_distance:` key.
    pub dock_distance: Pos,
}

impl Positions {
    /// The position of `item`.
    pub fn of(&self, item: &Item) -> Pos {
        let at = |v: &[Pos], i: usize| v.get(i).copied().unwrap_or_default();
        match item {
            Item::Bounds => self.bounds,
            Item::Obstacle(i) => at(&self.obstacles, *i),
            Item::UnknownObstacle(i) => at(&self.unknown_obstacles, *i),
            Item::MovingObstacle(i) => at(&self.moving_obstacles, *i),
            Item::Landmark(i) => at(&self.landmarks, *i),
            Item::PointOfInterest(i) => at(&self.points_of_interest, *i),
            Item::RobotStart => self.robot_start,
            Item::GoalLandmark => self.goal_landmark,
            Item::Via(i) => at(&self.via, *i),
        }
    }
}

/// A world read from a file, with its robot's profile resolved.
#[derive(Debug, Clone)]
pub struct LoadedWorld {
    pub world: World,
    /// The robot's profile: `robot.profile` with the `robot:` overrides and `odometry_error`
    /// applied.
    pub profile: Profile,
    /// Profile values set by the profile file and the world file, in the order applied.
    pub profile_settings: Vec<Setting>,
    /// Where each item is in the file.
    pub positions: Positions,
    pub source: Source,
}

impl LoadedWorld {
    /// A diagnostic about `item`, at its position, with the message prefixed by its name.
    pub fn diag(&self, item: &Item, message: &str) -> Diagnostic {
        item_diag(&self.source, &self.world, &self.positions, item, message)
    }
}

/// How messages name an item: "obstacle 3", "landmark 2 (`L1`)", "robot start", …
/// (numbers count from 1 within their section).
pub fn item_name(world: &World, item: &Item) -> String {
    match item {
        Item::Bounds => "bounds".into(),
        Item::Obstacle(i) => format!("obstacle {}", i + 1),
        Item::UnknownObstacle(i) => format!("unknown obstacle {}", i + 1),
        Item::MovingObstacle(i) => format!("moving obstacle {}", i + 1),
        Item::Landmark(i) => match world.landmarks.get(*i) {
            Some(l) => format!("landmark {} (`{}`)", i + 1, l.id),
            None => format!("landmark {}", i + 1),
        },
        Item::PointOfInterest(i) => match world.points_of_interest.get(*i) {
            Some(p) => format!("point of interest {} (`{}`)", i + 1, p.id),
            None => format!("point of interest {}", i + 1),
        },
        Item::RobotStart => "robot start".into(),
        Item::GoalLandmark => "mission goal_landmark".into(),
        Item::Via(i) => format!("mission via {}", i + 1),
    }
}

fn item_diag(
    source: &Source,
    world: &World,
    positions: &Positions,
    item: &Item,
    message: &str,
) -> Diagnostic {
    let (pos, prefix) = if matches!(item, Item::GoalLandmark) && message.contains("dock_distance") {
        (
            if positions.dock_distance.line > 0 { positions.dock_distance } else { positions.mission },
            "mission dock_distance".to_owned(),
        )
    } else {
        (positions.of(item), item_name(world, item))
    };
    let mut d = Diagnostic::at(source, pos, format!("{prefix}: {message}"));
    let landmark_ref = match (item, &world.mission) {
        (Item::GoalLandmark, Some(m)) => Some(&m.goal_landmark),
        (Item::Via(i), Some(m)) => m.via.get(*i),
        _ => None,
    };
    if let Some(id) = landmark_ref
        && world.landmark(id).is_none()
        && !message.contains("dock_distance")
    {
        let ids: Vec<&str> = world.landmarks.iter().map(|l| l.id.as_str()).collect();
        d = d.with_help(match profile_file::suggest(id, ids.iter().copied()) {
            Some(h) => h,
            None if ids.is_empty() => "the world defines no landmarks".to_owned(),
            None => format!("landmarks defined: {}", ids.join(", ")),
        });
    }
    d
}

/// Read and check the world file at `path`. A relative `robot.profile` path is taken from the
/// world file's directory.
pub fn load_world(path: &Path) -> Result<LoadedWorld, Vec<Diagnostic>> {
    let (source, root) = yaml::load_file(path).map_err(|d| vec![d])?;
    read_world(&source, &root, path.parent())
}

/// A world file's text, read as if from `path` (profile paths relative to its directory).
pub fn world_from_str(path: &Path, text: &str) -> Result<LoadedWorld, Vec<Diagnostic>> {
    let (source, root) = yaml::parse(&path.display().to_string(), text.as_bytes()).map_err(|d| vec![d])?;
    read_world(&source, &root, path.parent())
}

/// A parsed world file; `dir` is where relative profile paths start.
pub fn read_world(source: &Source, root: &Node, dir: Option<&Path>) -> Result<LoadedWorld, Vec<Diagnostic>> {
    let rd = Rd { src: source };
    // Pass 1: the file's shape.
    let mut errors = vec![];
    let top = match rd.mapping(root, "a world file", WORLD_KEYS) {
        Ok(t) => t,
        Err(d) => return Err(vec![d]),
    };
    let mut pos = Positions::default();
    let mut keep = |r: Result<(), Diagnostic>| {
        if let Err(d) = r {
            errors.push(d);
        }
    };
    let stem =
        Path::new(&source.path).file_stem().map_or_else(String::new, |s| s.to_string_lossy().into_owned());
    let mut name = stem;
    if let Some((_, v)) = top.get("name") {
        keep(rd.string(v, "`name`").map(|n| name = n));
    }
    let mut bounds = None;
    match top.get("bounds") {
        Some((k, v)) => {
            pos.bounds = k.pos;
            keep(rd.bounds(v).map(|b| bounds = Some(b)));
        }
        None => keep(Err(rd.err(
            root.pos,
            "a world file needs `bounds: { min: [x, y], max: [x, y] }` (the walls)".to_owned(),
        ))),
    }
    let shapes =
        |key: &str, label: &str, out: &mut Vec<Shape>, at: &mut Vec<Pos>, errs: &mut Vec<Diagnostic>| {
            let Some((_, v)) = top.get(key) else { return };
            let items = match rd.list(v, &format!("`{key}`")) {
                Ok(items) => items,
                Err(d) => return errs.push(d),
            };
            for (i, item) in items.iter().enumerate() {
                let what = format!("{label} {}", i + 1);
                match rd.mapping(item, &what, SHAPE_KEYS).and_then(|e| rd.shape(&e, &what)) {
                    Ok(s) => {
                        out.push(s);
                        at.push(item.pos);
                    }
                    Err(d) => errs.push(d),
                }
            }
        };
    let (mut obstacles, mut unknown) = (vec![], vec![]);
    let mut errs = vec![];
    shapes("obstacles", "obstacle", &mut obstacles, &mut pos.obstacles, &mut errs);
    shapes("unknown_obstacles", "unknown obstacle", &mut unknown, &mut pos.unknown_obstacles, &mut errs);
    errors.append(&mut errs);
    let mut keep = |r: Result<(), Diagnostic>| {
        if let Err(d) = r {
            errors.push(d);
        }
    };
    let mut moving = vec![];
    if let Some((_, v)) = top.get("moving_obstacles") {
        match rd.list(v, "`moving_obstacles`") {
            Ok(items) => {
                for (i, item) in items.iter().enumerate() {
                    keep(rd.moving(item, &format!("moving obstacle {}", i + 1)).map(|m| {
                        moving.push(m);
                        pos.moving_obstacles.push(item.pos);
                    }));
                }
            }
            Err(d) => keep(Err(d)),
        }
    }
    let mut landmarks = vec![];
    let mut geometry_overrides = vec![];
    if let Some((_, v)) = top.get("landmarks") {
        match rd.list(v, "`landmarks`") {
            Ok(items) => {
                for (i, item) in items.iter().enumerate() {
                    keep(rd.landmark(item, &format!("landmark {}", i + 1)).map(|(l, g)| {
                        landmarks.push(l);
                        geometry_overrides.push(g);
                        pos.landmarks.push(item.pos);
                    }));
                }
            }
            Err(d) => keep(Err(d)),
        }
    }
    let mut pois = vec![];
    if let Some((_, v)) = top.get("points_of_interest") {
        match rd.list(v, "`points_of_interest`") {
            Ok(items) => {
                for (i, item) in items.iter().enumerate() {
                    keep(rd.poi(item, &format!("point of interest {}", i + 1)).map(|p| {
                        pois.push(p);
                        pos.points_of_interest.push(item.pos);
                    }));
                }
            }
            Err(d) => keep(Err(d)),
        }
    }
    let mut robot = None;
    match top.get("robot") {
        Some((k, v)) => {
            pos.robot = k.pos;
            keep(rd.robot(v, &mut pos).map(|r| robot = Some(r)));
        }
        None => keep(Err(rd.err(
            root.pos,
            "a world file needs a `robot:` section (`start: { x, y, heading_deg }`, optional `profile`)"
                .to_owned(),
        ))),
    }
    let mut mission = None;
    if let Some((k, v)) = top.get("mission") {
        pos.mission = k.pos;
        keep(rd.mission(v, &mut pos).map(|m| mission = Some(m)));
    }

    // Pass 2: the robot's profile.
    let mut loaded = None;
    if let Some(r) = &robot {
        match resolve_profile(source, r, dir, &pos) {
            Ok(p) => loaded = Some(p),
            Err(mut es) => errors.append(&mut es),
        }
    }
    if !errors.is_empty() {
        errors.sort_by_key(|d| (d.path != source.path, d.pos.line, d.pos.col));
        return Err(errors);
    }
    let (Some((min, max)), Some(robot), Some(loaded)) = (bounds, robot, loaded) else {
        return Err(vec![rd.err(root.pos, "the world file is incomplete".to_owned())]);
    };
    let LoadedProfile { mut profile, settings: mut profile_settings, .. } = loaded;
    let mut problems = vec![];
    match profile_file::apply_overrides(&mut profile, source, robot.node, ROBOT_KEYS) {
        Ok(mut s) => profile_settings.append(&mut s),
        Err(mut es) => problems.append(&mut es),
    }
    if let Some((x, key_pos)) = robot.odometry_error {
        match profile.set("odometry.error_fraction", x) {
            Ok(()) => profile_settings.push(Setting {
                path: "odometry.error_fraction",
                source: source.clone(),
                pos: key_pos,
                derived_from: None,
            }),
            Err(e) => problems.push(rd.err(key_pos, format!("robot odometry_error: {e}"))),
        }
    }
    if !problems.is_empty() {
        return Err(problems);
    }
    for (l, g) in landmarks.iter_mut().zip(&geometry_overrides) {
        l.geometry = g.apply(profile.landmark);
    }

    // Pass 3: what the data shows.
    let world = World {
        name,
        min,
        max,
        obstacles,
        unknown_obstacles: unknown,
        moving_obstacles: moving,
        landmarks,
        points_of_interest: pois,
        robot: placement(robot.profile, robot.start, robot.odometry_error.map(|o| o.0)),
        mission,
    };
    let robot_profile_pos = if pos.robot_profile.line > 0 { pos.robot_profile } else { pos.robot };
    let mut problems = profile_file::profile_problems(&profile, &profile_settings, |m| {
        Diagnostic::at(source, robot_profile_pos, format!("robot profile: {m}"))
    });
    let mut findings = world.problems(profile.drive.robot_radius_m, profile.v_obs_mps);
    findings.extend(extra_problems(&world));
    for p in findings {
        problems.push(item_diag(source, &world, &pos, &p.item, &p.message));
    }
    if !problems.is_empty() {
        problems.sort_by_key(|d| (d.path != source.path, d.pos.line, d.pos.col));
        return Err(problems);
    }
    Ok(LoadedWorld { world, profile, profile_settings, positions: pos, source: source.clone() })
}

/// Checks the engine adds to [`World::problems`]: landmarks and points of interest inside the
/// bounds, and each landmark's face looking into free space (not into a wall or an obstacle).
fn extra_problems(world: &World) -> Vec<sparta_drivers::world::Problem> {
    use sparta_drivers::world::Problem;
    let inside = |p: P2| p.x >= world.min.x && p.x <= world.max.x && p.y >= world.min.y && p.y <= world.max.y;
    let mut out = vec![];
    for (i, l) in world.landmarks.iter().enumerate() {
        if !inside(l.position) {
            out.push(Problem {
                item: Item::Landmark(i),
                message: "the position is outside the bounds".into(),
            });
            continue;
        }
        let probe = l.position + l.normal_vector() * FACE_PROBE_M;
        let blocked = world.static_obstacles().position(|s| s.contains(probe));
        if !inside(probe) || blocked.is_some() {
            let into = match blocked {
                Some(k) if k < world.obstacles.len() => format!("obstacle {}", k + 1),
                Some(k) => format!("unknown obstacle {}", k - world.obstacles.len() + 1),
                None => "the wall".to_owned(),
            };
            out.push(Problem {
                item: Item::Landmark(i),
                message: format!(
                    "the face (normal_deg {}) looks into {into}; the normal must point into free space",
                    round(l.normal.to_degrees())
                ),
            });
        }
    }
    for (i, p) in world.points_of_interest.iter().enumerate() {
        if !inside(p.position) {
            out.push(Problem {
                item: Item::PointOfInterest(i),
                message: "the position is outside the bounds".into(),
            });
        }
    }
    out
}

fn round(x: f64) -> f64 {
    (x * 1e6).round() / 1e6
}

/// The robot's placement.
fn placement(
    profile: String,
    (x, y, heading): (f64, f64, f64),
    odometry_error: Option<f64>,
) -> RobotPlacement {
    RobotPlacement {
        profile,
        start: nalgebra::Isometry2::new(nalgebra::Vector2::new(x, y), heading),
        odometry_error,
    }
}

/// `robot.profile` as a built-in name or a file relative to `dir`.
fn resolve_profile(
    source: &Source,
    robot: &RobotRead,
    dir: Option<&Path>,
    pos: &Positions,
) -> Result<LoadedProfile, Vec<Diagnostic>> {
    if let Some(p) = LoadedProfile::builtin(&robot.profile) {
        return Ok(p);
    }
    let given = Path::new(&robot.profile);
    let path = match dir {
        Some(d) if given.is_relative() => d.join(given),
        _ => given.to_path_buf(),
    };
    if !path.is_file() {
        let mut m = profile_file::not_a_profile_message(&robot.profile);
        if path != given {
            m.push_str(&format!(" (looked for {})", path.display()));
        }
        return Err(vec![Diagnostic::at(source, pos.robot_profile, format!("robot profile: {m}"))]);
    }
    profile_file::load_profile_file(&path)
}

/// A landmark's geometry keys, applied over the profile's.
#[derive(Debug, Clone, Copy, Default)]
struct GeometryOverride([Option<f64>; 4]);

impl GeometryOverride {
    fn apply(&self, mut g: LandmarkGeometry) -> LandmarkGeometry {
        let [a, b, c, d] = self.0;
        g.primary_radius = a.unwrap_or(g.primary_radius);
        g.strip_width = b.unwrap_or(g.strip_width);
        g.secondary_radius = c.unwrap_or(g.secondary_radius);
        g.secondary_offset = d.unwrap_or(g.secondary_offset);
        g
    }
}

/// What `robot:` says besides profile overrides.
struct RobotRead<'n> {
    profile: String,
    start: (f64, f64, f64),
    /// The value and its key's position.
    odometry_error: Option<(f64, Pos)>,
    node: &'n Node,
}

type R<T> = Result<T, Diagnostic>;

/// A mapping whose keys have been checked.
struct Entries<'n> {
    pos: Pos,
    entries: &'n [(Node, Node)],
}

impl<'n> Entries<'n> {
    fn get(&self, key: &str) -> Option<(&'n Node, &'n Node)> {
        self.entries.iter().find(|(k, _)| k.as_str() == Some(key)).map(|(k, v)| (k, v))
    }
}

/// Reads world items from YAML nodes with positioned messages.
struct Rd<'a> {
    src: &'a Source,
}

impl Rd<'_> {
    fn err(&self, pos: Pos, message: String) -> Diagnostic {
        Diagnostic::at(self.src, pos, message)
    }

    fn unknown_key(&self, k: &Node, allowed: &[&str], where_: &str) -> Diagnostic {
        let text = k.key_text();
        let d = self.err(
            k.pos,
            format!("unknown key `{text}` in {where_} (expected one of: {})", allowed.join(", ")),
        );
        match profile_file::suggest(&text, allowed.iter().copied()) {
            Some(h) => d.with_help(h),
            None => d,
        }
    }

    /// `v` as a mapping whose keys are all in `allowed`.
    fn mapping<'n>(&self, v: &'n Node, what: &str, allowed: &[&str]) -> R<Entries<'n>> {
        let Some(entries) = v.as_map() else {
            return Err(self.err(
                v.pos,
                format!("{what} must be a mapping (with {}), not {}", allowed.join(", "), v.describe()),
            ));
        };
        if let Some((k, _)) = entries.iter().find(|(k, _)| !k.as_str().is_some_and(|s| allowed.contains(&s)))
        {
            return Err(self.unknown_key(k, allowed, what));
        }
        Ok(Entries { pos: v.pos, entries })
    }

    fn require<'n>(&self, e: &Entries<'n>, key: &str, what: &str) -> R<&'n Node> {
        e.get(key).map(|(_, v)| v).ok_or_else(|| self.err(e.pos, format!("{what} needs `{key}`")))
    }

    /// A list; an empty value (`obstacles:` with nothing after it) is an empty list.
    fn list<'n>(&self, v: &'n Node, what: &str) -> R<&'n [Node]> {
        match &v.value {
            Yaml::Seq(items) => Ok(items),
            Yaml::Null => Ok(&[]),
            _ => Err(self.err(v.pos, format!("{what} must be a list, not {}", v.describe()))),
        }
    }

    fn number(&self, v: &Node, what: &str) -> R<f64> {
        match v.value {
            Yaml::Int(i) => Ok(i as f64),
            Yaml::Float(x) if x.is_finite() => Ok(x),
            Yaml::Float(_) => Err(self.err(v.pos, format!("{what} must be a finite number"))),
            _ => Err(self.err(v.pos, format!("{what} must be a number, not {}", v.describe()))),
        }
    }

    fn string(&self, v: &Node, what: &str) -> R<String> {
        v.as_str()
            .map(str::to_owned)
            .ok_or_else(|| self.err(v.pos, format!("{what} must be a string, not {}", v.describe())))
    }

    /// An id: a string, or a whole number taken as its text.
    fn id(&self, v: &Node, what: &str) -> R<String> {
        match &v.value {
            Yaml::Str(s) if !s.trim().is_empty() => Ok(s.clone()),
            Yaml::Int(i) => Ok(i.to_string()),
            Yaml::Str(_) => Err(self.err(v.pos, format!("{what} must not be empty"))),
            _ => Err(self.err(v.pos, format!("{what} must be a name, not {}", v.describe()))),
        }
    }

    fn point(&self, v: &Node, what: &str) -> R<P2> {
        let Some(items) = v.as_seq() else {
            return Err(self.err(v.pos, format!("{what} must be a point [x, y], not {}", v.describe())));
        };
        if items.len() != 2 {
            return Err(self.err(
                v.pos,
                format!("{what} must be a point [x, y] (2 numbers), but it has {}", items.len()),
            ));
        }
        Ok(P2::new(
            self.number(&items[0], &format!("{what}: x"))?,
            self.number(&items[1], &format!("{what}: y"))?,
        ))
    }

    fn points(&self, v: &Node, what: &str) -> R<Vec<P2>> {
        let Some(items) = v.as_seq() else {
            return Err(
                self.err(v.pos, format!("{what} must be a list of points [[x, y], …], not {}", v.describe()))
            );
        };
        items.iter().enumerate().map(|(i, p)| self.point(p, &format!("{what}, point {}", i + 1))).collect()
    }

    fn bounds(&self, v: &Node) -> R<(P2, P2)> {
        let e = self.mapping(v, "`bounds`", BOUNDS_KEYS)?;
        let min = self.point(self.require(&e, "min", "`bounds`")?, "`bounds.min`")?;
        let max = self.point(self.require(&e, "max", "`bounds`")?, "`bounds.max`")?;
        Ok((min, max))
    }

    /// The `polygon:` or `circle:` of an entry whose keys are already checked.
    fn shape(&self, e: &Entries, what: &str) -> R<Shape> {
        match (e.get("polygon"), e.get("circle")) {
            (Some((_, v)), None) => {
                Ok(Shape::Polygon(Polygon { vertices: self.points(v, &format!("{what}: `polygon`"))? }))
            }
            (None, Some((_, v))) => {
                let c = self.mapping(v, &format!("{what}: `circle`"), CIRCLE_KEYS)?;
                let center = self.point(
                    self.require(&c, "center", &format!("{what}: `circle`"))?,
                    &format!("{what}: `center`"),
                )?;
                let radius = self.number(
                    self.require(&c, "radius", &format!("{what}: `circle`"))?,
                    &format!("{what}: `radius`"),
                )?;
                Ok(Shape::Circle(Circle { center, radius }))
            }
            (Some(_), Some((k, _))) => {
                Err(self
                    .err(k.pos, format!("{what} has both `polygon` and `circle`; an outline is one of them")))
            }
            (None, None) => Err(self.err(
                e.pos,
                format!("{what} needs `polygon: [[x, y], …]` or `circle: {{ center: [x, y], radius: r }}`"),
            )),
        }
    }

    fn moving(&self, v: &Node, what: &str) -> R<MovingObstacle> {
        let e = self.mapping(v, what, MOVING_KEYS)?;
        let shape = self.shape(&e, what)?;
        let waypoints = self.points(self.require(&e, "waypoints", what)?, &format!("{what}: `waypoints`"))?;
        let speed = self.number(self.require(&e, "speed", what)?, &format!("{what}: `speed`"))?;
        let phase_s = match e.get("phase_s") {
            Some((_, p)) => {
                let phase = self.number(p, &format!("{what}: `phase_s`"))?;
                if phase < 0.0 {
                    return Err(
                        self.err(p.pos, format!("{what}: `phase_s` must be ≥ 0 (seconds into its round)"))
                    );
                }
                phase
            }
            None => 0.0,
        };
        Ok(MovingObstacle { shape, waypoints, speed, phase_s })
    }

    fn landmark(&self, v: &Node, what: &str) -> R<(Landmark, GeometryOverride)> {
        let e = self.mapping(v, what, LANDMARK_KEYS)?;
        let id = self.id(self.require(&e, "id", what)?, &format!("{what}: `id`"))?;
        let position = self.point(self.require(&e, "position", what)?, &format!("{what}: `position`"))?;
        let normal_deg =
            self.number(self.require(&e, "normal_deg", what)?, &format!("{what}: `normal_deg`"))?;
        let mut g = GeometryOverride::default();
        if let Some((_, gv)) = e.get("geometry") {
            let ge = self.mapping(gv, &format!("{what}: `geometry`"), LANDMARK_GEOMETRY_KEYS)?;
            for (i, key) in LANDMARK_GEOMETRY_KEYS.iter().enumerate() {
                if let Some((_, x)) = ge.get(key) {
                    let n = self.number(x, &format!("{what}: `{key}`"))?;
                    let ok = if *key == "secondary_offset_m" { n >= 0.0 } else { n > 0.0 };
                    if !ok {
                        let bound = if *key == "secondary_offset_m" { "≥ 0" } else { "> 0" };
                        return Err(self.err(x.pos, format!("{what}: `{key}` must be {bound}")));
                    }
                    g.0[i] = Some(n);
                }
            }
        }
        let landmark =
            Landmark { id, position, normal: normal_deg.to_radians(), geometry: LandmarkGeometry::default() };
        Ok((landmark, g))
    }

    fn poi(&self, v: &Node, what: &str) -> R<PointOfInterest> {
        let e = self.mapping(v, what, POI_KEYS)?;
        let id = self.id(self.require(&e, "id", what)?, &format!("{what}: `id`"))?;
        let position = self.point(self.require(&e, "position", what)?, &format!("{what}: `position`"))?;
        Ok(PointOfInterest { id, position })
    }

    /// `robot:`. Keys other than [`ROBOT_KEYS`] are profile overrides, checked when applied.
    fn robot<'n>(&self, v: &'n Node, pos: &mut Positions) -> R<RobotRead<'n>> {
        let Some(entries) = v.as_map() else {
            return Err(self.err(
                v.pos,
                format!(
                    "`robot` must be a mapping (with profile, start, odometry_error), not {}",
                    v.describe()
                ),
            ));
        };
        let e = Entries { pos: v.pos, entries };
        // Unknown keys are found here, before the profile is loaded, so they are reported with
        // the rest of the file's shape.
        let mut scratch = Profile::sparta();
        if let Err(mut ds) = profile_file::apply_overrides(&mut scratch, self.src, v, ROBOT_KEYS) {
            ds.retain(|d| d.message.starts_with("unknown key"));
            if let Some(mut d) = ds.into_iter().next() {
                d.message = d.message.replacen(" here ", " in `robot` ", 1);
                return Err(d);
            }
        }
        let mut profile = "sparta".to_owned();
        if let Some((_, p)) = e.get("profile") {
            pos.robot_profile = p.pos;
            profile = self.string(p, "robot `profile` (a built-in name or a profile file)")?;
        }
        let (start_key, start) = e
            .entries
            .iter()
            .find(|(k, _)| k.as_str() == Some("start"))
            .ok_or_else(|| self.err(v.pos, "`robot` needs `start: { x, y, heading_deg }`".to_owned()))?;
        pos.robot_start = start_key.pos;
        let s = self.mapping(start, "robot `start`", START_KEYS)?;
        let x = self.number(self.require(&s, "x", "robot `start`")?, "robot start `x`")?;
        let y = self.number(self.require(&s, "y", "robot `start`")?, "robot start `y`")?;
        let heading = match s.get("heading_deg") {
            Some((_, h)) => self.number(h, "robot start `heading_deg`")?.to_radians(),
            None => 0.0,
        };
        let odometry_error = match e.get("odometry_error") {
            Some((k, o)) => Some((self.number(o, "robot `odometry_error`")?, k.pos)),
            None => None,
        };
        Ok(RobotRead { profile, start: (x, y, heading), odometry_error, node: v })
    }

    fn mission(&self, v: &Node, pos: &mut Positions) -> R<MissionSpec> {
        let e = self.mapping(v, "`mission`", MISSION_KEYS)?;
        let goal = self.require(&e, "goal_landmark", "`mission`")?;
        pos.goal_landmark = goal.pos;
        let goal_landmark = self.id(goal, "mission `goal_landmark`")?;
        let mut via = vec![];
        if let Some((_, vv)) = e.get("via") {
            let items: Vec<&Node> = match &vv.value {
                Yaml::Str(_) | Yaml::Int(_) => vec![vv],
                _ => self.list(vv, "mission `via`")?.iter().collect(),
            };
            for (i, item) in items.into_iter().enumerate() {
                via.push(self.id(item, &format!("mission via {}", i + 1))?);
                pos.via.push(item.pos);
            }
        }
        let dock_distance = match e.get("dock_distance") {
            Some((k, d)) => {
                pos.dock_distance = k.pos;
                self.number(d, "mission `dock_distance`")?
            }
            None => DEFAULT_DOCK_DISTANCE,
        };
        Ok(MissionSpec { goal_landmark, via, dock_distance })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use sparta_drivers::geometry::V2;

    const GOOD: &str = "\
name: t
bounds: { min: [0.0, 0.0], max: [10.0, 8.0] }
obstacles:
  - polygon: [[2.0, 2.0], [3.0, 2.0], [3.0, 3.0], [2.0, 3.0]]
  - circle: { center: [5.0, 5.0], radius: 0.3 }
unknown_obstacles:
  - polygon: [[6.0, 3.0], [6.5, 3.0], [6.5, 3.5]]
moving_obstacles:
  - circle: { center: [4.0, 1.0], radius: 0.25 }
    waypoints: [[4.0, 1.0], [4.0, 6.0]]
    speed: 0.3
landmarks:
  - { id: L1, position: [9.9, 4.0], normal_deg: 180 }
points_of_interest:
  - { id: dock, position: [9.2, 4.0] }
robot:
  profile: sparta
  start: { x: 1.0, y: 1.0, heading_deg: 90 }
  odometry_error: 0.2
  drive: { wheel_base_m: 0.55 }
mission:
  goal_landmark: L1
  via: []
  dock_distance: 1.0
";

    fn load(text: &str) -> Result<LoadedWorld, Vec<Diagnostic>> {
        world_from_str(Path::new("w.yaml"), text)
    }

    fn first_err(text: &str) -> Diagnostic {
        load(text).expect_err("should be refused").remove(0)
    }

    #[test]
    fn the_formats_example_loads() {
        let w = load(GOOD).unwrap_or_else(|ds| panic!("{}", ds[0].headline()));
        assert_eq!(w.world.obstacles.len(), 2);
        assert_eq!(w.world.moving_obstacles[0].speed, 0.3);
        assert_eq!(w.positions.obstacles, vec![Pos::new(4, 5), Pos::new(5, 5)]);
        let start = w.world.robot.start;
        assert!((start.translation.vector - V2::new(1.0, 1.0)).norm() < 1e-12);
        assert!((start.rotation.angle() - 90f64.to_radians()).abs() < 1e-12);
        assert_eq!(w.profile.odometry.error_fraction, 0.2);
        assert_eq!(w.profile.drive.wheel_base_m, 0.55);
        assert_eq!(w.world.robot.odometry_error, Some(0.2));
        assert_eq!(w.world.mission.as_ref().unwrap().goal_landmark, "L1");
    }

    #[test]
    fn problems_land_on_their_items() {
        let d = first_err(&GOOD.replace("[3.0, 3.0], [2.0, 3.0]", "[2.0, 3.0], [3.0, 3.0]"));
        assert_eq!(d.pos.line, 4);
        assert!(d.message.starts_with("obstacle 1: the polygon intersects itself"), "{}", d.headline());
        let d = first_err(&GOOD.replace("goal_landmark: L1", "goal_landmark: L2"));
        assert_eq!(d.pos, Pos::new(22, 18));
        assert_eq!(d.help.as_deref(), Some("did you mean `L1`?"));
        let d = first_err(&GOOD.replace("dock_distance: 1.0", "dock_distance: 0"));
        assert_eq!(d.pos.line, 24, "{}", d.headline());
        let d = first_err(&GOOD.replace("normal_deg: 180", "normal_deg: 0"));
        assert!(d.message.contains("looks into the wall"), "{}", d.headline());
    }

    #[test]
    fn a_moving_obstacles_phase_is_read_and_checked() {
        assert_eq!(load(GOOD).unwrap().world.moving_obstacles[0].phase_s, 0.0, "0 when not given");
        let late = GOOD.replace("speed: 0.3\n", "speed: 0.3\n    phase_s: 12.5\n");
        assert_eq!(load(&late).unwrap().world.moving_obstacles[0].phase_s, 12.5);
        let d = first_err(&GOOD.replace("speed: 0.3\n", "speed: 0.3\n    phase_s: -1\n"));
        assert_eq!(d.pos.line, 12, "{}", d.headline());
        assert!(d.message.contains("`phase_s` must be ≥ 0"), "{}", d.headline());
    }

    #[test]
    fn robot_overrides_are_checked() {
        let d = first_err(&GOOD.replace("wheel_base_m: 0.55", "wheel_bas_m: 0.55"));
        assert_eq!(d.pos.line, 20);
        assert!(d.message.contains("unknown key `wheel_bas_m` under `drive`"), "{}", d.headline());
        let d = first_err(&GOOD.replace("odometry_error: 0.2", "odometry_eror: 0.2"));
        assert_eq!(d.help.as_deref(), Some("did you mean `odometry_error`?"));
        assert!(d.message.contains("in `robot`"), "{}", d.headline());
        let d = first_err(&GOOD.replace("drive: { wheel_base_m: 0.55 }", "v_obs_mps: 0.1"));
        assert_eq!(d.pos.line, 9, "{}", d.headline());
        let d = first_err(&GOOD.replace("drive: { wheel_base_m: 0.55 }", "drive: { top_speed_mps: -2 }"));
        assert_eq!(d.pos.line, 20, "{}", d.headline());
        let d = first_err(&GOOD.replace("profile: sparta", "profile: nope.yaml"));
        assert_eq!(d.pos, Pos::new(17, 12), "{}", d.headline());
    }
}
