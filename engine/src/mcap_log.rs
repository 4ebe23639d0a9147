//! Mission logs: MCAP files with Foxglove's well-known schemas, one batch of messages per SID
//! cycle, for the Foxglove app and for `sparta report`.
//!
//! Channels (log time = simulated time from the Unix epoch, so a run starts at 1970-01-01):
//! - `/tf` `foxglove.FrameTransform`: world → `robot` (the simulator's true pose), world →
//!   `robot_estimated` (the pose the tree navigates on: dead reckoning with `localize`'s
//!   correction) and world → `robot_odometry` (dead reckoning alone);
//! - `/map` `foxglove.Grid`: the fused occupancy map (uint8 `occupancy`, 0–100 %), once a second;
//! - `/world` `foxglove.SceneUpdate`: walls, known and unknown obstacles, landmarks — at the start
//!   and every 10 s; `/movers` the moving obstacles and `/sensors` the sonar cones (to their
//!   echo) and IR rays (red when they see something), every cycle;
//! - `/walkers` `foxglove.SceneUpdate`: the walkers the tree acted on this cycle — where
//!   `navigate` or `give_way` took each to be and, as an arrow, where its velocity takes it in
//!   [`WALKER_ARROW_S`] — every cycle (an empty entity when there were none), and `/lanes` the
//!   lanes the robot remembers ([`sparta_behaviors::nav::lanes`]), each point a short line
//!   along its axis, once a second: what the robot believes beside `/movers`, the truth;
//! - `/log` `foxglove.Log`: what leaves said (a failure's reason, a guard's stop);
//! - `/tree` (JSON): the tick, the root's status and every leaf that ticked, `[path, status]` in
//!   the order they ticked;
//! - `/cycle` (JSON): the ANS state (WODF, level, μ, v_max, the speed cap), speed, the three
//!   poses — what `sparta report` plots — and `walkers`, the walkers of `/walkers` as
//!   `[x, y, vx, vy]`.
//!
//! The world file's text is stored as metadata `sparta.world` so a report can draw the map.
//! Chunks are zstd-compressed, at most 256 KiB, and closed at least once a wall-clock second and
//! every [`FLUSH_CYCLES`] cycles: a run killed with SIGKILL leaves a file whose messages up to the
//! last closed chunk can still be read (`mcap::MessageStream` without the end magic).

use std::collections::BTreeMap;
use std::io::BufWriter;
use std::path::Path;
use std::sync::Arc;
use std::time::Instant;

use foxglove::schemas::{
    Color, CubePrimitive, CylinderPrimitive, FrameTransform, Grid, LinePrimitive, Log, PackedElementField,
    Point3, Pose, Quaternion, SceneEntity, SceneUpdate, Timestamp, Vector2, Vector3, line_primitive, log,
    packed_element_field,
};
use foxglove::{
    Channel, ChannelBuilder, Context, McapWriteOptions, McapWriter, McapWriterHandle, PartialMetadata,
};
use nalgebra::Isometry2;
use sparta_behaviors::Status;
use sparta_behaviors::nav::lanes;
use sparta_drivers::geometry::{P2, Shape, V2};
use sparta_drivers::sim::Sim;
use sparta_drivers::world::World;
use sparta_drivers::{Echo, Robot};

use crate::runtime::Mission;

/// Close the current chunk at least every this many SID cycles.
pub const FLUSH_CYCLES: u64 = 20;
/// Largest chunk, bytes (the writer closes a chunk when it grows past this).
const CHUNK_BYTES: u64 = 256 * 1024;
/// Seconds of simulated time between two `/map` grids and two `/world` scenes.
const MAP_EVERY_S: f64 = 1.0;
const WORLD_EVERY_S: f64 = 10.0;
/// How far ahead a walker's arrow on `/walkers` reaches along its velocity, seconds.
pub const WALKER_ARROW_S: f64 = 2.0;
/// Radius of a walker's marker on `/walkers`, metres (a person's).
const WALKER_MARK_M: f64 = 0.25;

/// An open mission log: an MCAP file, the Foxglove app live, or both.
pub struct MissionLog {
    // The sinks take what the context's channels log; the context must outlive them.
    _ctx: Arc<Context>,
    writer: Option<McapWriterHandle<BufWriter<std::fs::File>>>,
    #[cfg(feature = "live")]
    server: Option<foxglove::WebSocketServerHandle>,
    tf: Channel<FrameTransform>,
    map: Channel<Grid>,
    world_scene: Channel<SceneUpdate>,
    movers: Channel<SceneUpdate>,
    walkers: Channel<SceneUpdate>,
    lanes: Channel<SceneUpdate>,
    sensors: Channel<SceneUpdate>,
    log: Channel<Log>,
    tree: Arc<foxglove::RawChannel>,
    cycle: Arc<foxglove::RawChannel>,
    cycles: u64,
    last_flush: Instant,
    next_map_s: f64,
    next_world_s: f64,
}

impl MissionLog {
    /// Log to `path` (replaced; `world_text`, the world file, stored as metadata), and/or, with
    /// `live`, to the Foxglove app over its WebSocket protocol on 127.0.0.1:8765 (a build with the
    /// `live` feature).
    pub fn open(path: Option<&Path>, live: bool, world_text: &str) -> Result<Self, String> {
        let ctx = Context::new();
        let writer = match path {
            Some(path) => {
                let options = McapWriteOptions::new()
                    .compression(Some(mcap::Compression::Zstd))
                    .chunk_size(Some(CHUNK_BYTES))
                    .library(format!("sparta {}", env!("CARGO_PKG_VERSION")));
                let file = std::fs::File::create(path)
                    .map_err(|e| format!("cannot write the log {}: {e}", path.display()))?;
                let writer = McapWriter::with_options(options)
                    .context(&ctx)
                    .create(BufWriter::new(file))
                    .map_err(|e| format!("cannot write the log {}: {e}", path.display()))?;
                let meta = BTreeMap::from([("text".to_owned(), world_text.to_owned())]);
                writer
                    .write_metadata("sparta.world", meta)
                    .map_err(|e| format!("{}: {e}", path.display()))?;
                Some(writer)
            }
            None => None,
        };
        #[cfg(feature = "live")]
        let server = if live {
            let s = foxglove::WebSocketServer::new()
                .name("sparta")
                .context(&ctx)
                .start_blocking()
                .map_err(|e| format!("--live: cannot serve on 127.0.0.1:8765: {e}"))?;
            Some(s)
        } else {
            None
        };
        #[cfg(not(feature = "live"))]
        if live {
            return Err(
                "--live needs a build with the `live` feature: cargo run --release --features live -- run …"
                    .into(),
            );
        }
        let json = |topic: &str, schema: &str| {
            ChannelBuilder::new(topic)
                .context(&ctx)
                .message_encoding("json")
                .schema(foxglove::Schema::new(schema, "jsonschema", br#"{"type":"object"}"#.to_vec()))
                .build_raw()
                .map_err(|e| format!("{topic}: {e}"))
        };
        Ok(Self {
            tf: ChannelBuilder::new("/tf").context(&ctx).build(),
            map: ChannelBuilder::new("/map").context(&ctx).build(),
            world_scene: ChannelBuilder::new("/world").context(&ctx).build(),
            movers: ChannelBuilder::new("/movers").context(&ctx).build(),
            walkers: ChannelBuilder::new("/walkers").context(&ctx).build(),
            lanes: ChannelBuilder::new("/lanes").context(&ctx).build(),
            sensors: ChannelBuilder::new("/sensors").context(&ctx).build(),
            log: ChannelBuilder::new("/log").context(&ctx).build(),
            tree: json("/tree", "sparta.TreeTick")?,
            cycle: json("/cycle", "sparta.Cycle")?,
            _ctx: ctx,
            writer,
            #[cfg(feature = "live")]
            server,
            cycles: 0,
            last_flush: Instant::now(),
            next_map_s: 0.0,
            next_world_s: 0.0,
        })
    }

    /// Record one SID cycle: what the tree did and what the simulator and the maps hold now.
    pub fn record(&mut self, mission: &Mission, sim: &Sim) {
        let t = sim.time();
        let ns = nanos(t);
        let meta = || PartialMetadata::with_log_time(ns);
        let stamp = Some(timestamp(t));
        let odometry = sim.estimated_pose();
        let believed = crate::sim_run::believed_pose(mission, sim);
        for (child, pose) in
            [("robot", sim.true_pose()), ("robot_estimated", believed), ("robot_odometry", odometry)]
        {
            self.tf.log_with_meta(&frame(stamp, child, &pose), meta());
        }
        if t >= self.next_world_s {
            self.world_scene.log_with_meta(&world_scene(sim.world(), stamp), meta());
            self.next_world_s = t + WORLD_EVERY_S;
        }
        self.movers.log_with_meta(&movers_scene(sim.world(), t, stamp), meta());
        let walkers = &mission.shared().walkers_seen;
        self.walkers.log_with_meta(&walkers_scene(walkers, stamp), meta());
        if let Some(scan) = &mission.shared().scan {
            self.sensors.log_with_meta(&sensors_scene(scan, sim.profile().sonar.max_range_m, stamp), meta());
        }
        if t >= self.next_map_s
            && let Some(builder) = &mission.shared().map
        {
            self.map.log_with_meta(&grid(&builder.map(), stamp), meta());
            self.lanes.log_with_meta(&lanes_scene(&mission.shared().lanes, stamp), meta());
            self.next_map_s = t + MAP_EVERY_S;
        }
        let program = mission.program();
        let trace = mission.trace();
        for (id, note) in &trace.notes {
            let level =
                if trace.status == Some(Status::Failure) { log::Level::Error } else { log::Level::Info };
            let name = program.leaf_node(*id).path.clone();
            let msg =
                Log { timestamp: stamp, level: level as i32, message: note.clone(), name, ..Log::default() };
            self.log.log_with_meta(&msg, meta());
        }
        // In the order they ticked: [[path, status], ...].
        let ticked: Vec<(String, &str)> = trace
            .ticked
            .iter()
            .filter(|(id, _)| !program.leaves[id.0 as usize].hidden)
            .map(|(id, s)| (program.leaf_node(*id).path.clone(), s.as_str()))
            .collect();
        let tick = serde_json::json!({
            "tick": trace.tick,
            "t": t,
            "status": trace.status.map_or("-", |s| s.as_str()),
            "ticked": ticked,
        });
        self.tree.log_with_meta(tick.to_string().as_bytes(), meta());
        let bb = mission.blackboard();
        let number = |name: &str| {
            bb.layout().key(name).and_then(|k| bb.get(k)).and_then(|v| match v {
                sparta_behaviors::Value::Float(x) => Some(*x),
                sparta_behaviors::Value::Int(i) => Some(*i as f64),
                _ => None,
            })
        };
        let xyh = |p: &Isometry2<f64>| [p.translation.vector.x, p.translation.vector.y, p.rotation.angle()];
        let cycle = serde_json::json!({
            "t": t,
            "tick": trace.tick,
            "speed_mps": sim.speed(),
            "wodf": number("wodf"),
            "level": number("level"),
            "mu_s": number("mu_s"),
            "cycle_s": number("cycle_s"),
            "v_max_mps": number("v_max_mps"),
            "speed_cap_mps": number("speed_cap_mps"),
            "true_pose": xyh(&sim.true_pose()),
            "estimated_pose": xyh(&believed),
            "odometry_pose": xyh(&odometry),
            "contacts": sim.stats().collisions,
            "walkers": walkers.iter().map(|(p, v)| [p.x, p.y, v.x, v.y]).collect::<Vec<_>>(),
        });
        self.cycle.log_with_meta(cycle.to_string().as_bytes(), meta());
        self.cycles += 1;
        if self.cycles.is_multiple_of(FLUSH_CYCLES) || self.last_flush.elapsed().as_secs_f64() >= 1.0 {
            if let Some(w) = &self.writer {
                let _ = w.flush();
            }
            self.last_flush = Instant::now();
        }
    }

    /// Log the run's end (`report`: its summary; `None` if it could not run), write the summary
    /// and close the file; stop serving.
    pub fn finish(mut self, at_s: f64, report: Option<&crate::sim_run::RunReport>) -> Result<(), String> {
        let (outcome, reason) = match report {
            Some(r) => (r.outcome, r.reason.clone().unwrap_or_default()),
            None => ("error", String::new()),
        };
        let level = if outcome == "success" { log::Level::Info } else { log::Level::Error };
        let message = if reason.is_empty() {
            format!("mission {outcome}")
        } else {
            format!("mission {outcome}: {reason}")
        };
        let end = Log {
            timestamp: Some(timestamp(at_s)),
            level: level as i32,
            message,
            name: "sparta".into(),
            ..Log::default()
        };
        self.log.log_with_meta(&end, PartialMetadata::with_log_time(nanos(at_s)));
        if let Some(w) = &self.writer {
            let mut meta =
                BTreeMap::from([("outcome".to_owned(), outcome.to_owned()), ("reason".to_owned(), reason)]);
            if let Some(r) = report {
                meta.insert("report".into(), serde_json::to_string(r).unwrap_or_default());
            }
            w.write_metadata("sparta.outcome", meta).map_err(|e| format!("cannot finish the log: {e}"))?;
        }
        #[cfg(feature = "live")]
        if let Some(s) = self.server.take() {
            s.stop().wait_blocking();
        }
        match self.writer.take() {
            Some(w) => w.close().map(|_| ()).map_err(|e| format!("cannot finish the log: {e}")),
            None => Ok(()),
        }
    }
}

fn nanos(t: f64) -> u64 {
    (t.max(0.0) * 1e9).round() as u64
}

fn timestamp(t: f64) -> Timestamp {
    let ns = nanos(t);
    Timestamp::new((ns / 1_000_000_000) as u32, (ns % 1_000_000_000) as u32)
}

fn quaternion(yaw: f64) -> Quaternion {
    Quaternion { x: 0.0, y: 0.0, z: (yaw / 2.0).sin(), w: (yaw / 2.0).cos() }
}

fn pose2(x: f64, y: f64, z: f64, yaw: f64) -> Option<Pose> {
    Some(Pose { position: Some(Vector3 { x, y, z }), orientation: Some(quaternion(yaw)) })
}

fn frame(stamp: Option<Timestamp>, child: &str, pose: &Isometry2<f64>) -> FrameTransform {
    let v = pose.translation.vector;
    FrameTransform {
        timestamp: stamp,
        parent_frame_id: "world".into(),
        child_frame_id: child.into(),
        translation: Some(Vector3 { x: v.x, y: v.y, z: 0.0 }),
        rotation: Some(quaternion(pose.rotation.angle())),
    }
}

fn color(r: f64, g: f64, b: f64, a: f64) -> Option<Color> {
    Some(Color { r, g, b, a })
}

fn point(p: P2, z: f64) -> Point3 {
    Point3 { x: p.x, y: p.y, z }
}

/// A line through `points` (world frame), `thickness` metres wide.
fn line(
    kind: line_primitive::Type,
    points: Vec<Point3>,
    thickness: f64,
    color: Option<Color>,
) -> LinePrimitive {
    LinePrimitive {
        r#type: kind as i32,
        pose: pose2(0.0, 0.0, 0.0, 0.0),
        thickness,
        points,
        color,
        ..LinePrimitive::default()
    }
}

/// A shape's outline as a closed line on the floor.
fn outline(shape: &Shape, c: Option<Color>) -> LinePrimitive {
    let pts = shape.to_polygon(24).vertices.into_iter().map(|p| point(p, 0.0)).collect();
    line(line_primitive::Type::LineLoop, pts, 0.04, c)
}

fn entity(id: &str, stamp: Option<Timestamp>) -> SceneEntity {
    SceneEntity { timestamp: stamp, frame_id: "world".into(), id: id.into(), ..SceneEntity::default() }
}

fn world_scene(world: &World, stamp: Option<Timestamp>) -> SceneUpdate {
    let mut walls = entity("walls", stamp);
    walls.lines.push(outline(&Shape::Polygon(world.walls()), color(0.1, 0.1, 0.1, 1.0)));
    let mut known = entity("known_obstacles", stamp);
    known.lines.extend(world.obstacles.iter().map(|s| outline(s, color(0.45, 0.45, 0.45, 1.0))));
    let mut unknown = entity("unknown_obstacles", stamp);
    unknown.lines.extend(world.unknown_obstacles.iter().map(|s| outline(s, color(0.6, 0.3, 0.0, 1.0))));
    let mut landmarks = entity("landmarks", stamp);
    for l in &world.landmarks {
        let r = l.geometry.primary_radius;
        // A thin disk standing on the wall, its axis along the normal.
        landmarks.cylinders.push(CylinderPrimitive {
            pose: Some(Pose {
                position: Some(Vector3 { x: l.position.x, y: l.position.y, z: r }),
                // Rotate the cylinder's z axis onto the horizontal normal: pitch 90°, then yaw.
                orientation: Some(yaw_pitch(l.normal, std::f64::consts::FRAC_PI_2)),
            }),
            size: Some(Vector3 { x: 2.0 * r, y: 2.0 * r, z: 0.02 }),
            bottom_scale: 1.0,
            top_scale: 1.0,
            color: color(0.0, 0.0, 0.0, 1.0),
        });
    }
    SceneUpdate { deletions: vec![], entities: vec![walls, known, unknown, landmarks] }
}

/// The rotation yaw about z after pitch about y.
fn yaw_pitch(yaw: f64, pitch: f64) -> Quaternion {
    let (cy, sy) = ((yaw / 2.0).cos(), (yaw / 2.0).sin());
    let (cp, sp) = ((pitch / 2.0).cos(), (pitch / 2.0).sin());
    Quaternion { x: -sy * sp, y: cy * sp, z: sy * cp, w: cy * cp }
}

fn movers_scene(world: &World, t: f64, stamp: Option<Timestamp>) -> SceneUpdate {
    let mut e = entity("moving_obstacles", stamp);
    for m in &world.moving_obstacles {
        let shape = m.shape_at(t);
        match &shape {
            Shape::Circle(c) => e.cylinders.push(CylinderPrimitive {
                pose: pose2(c.center.x, c.center.y, 0.85, 0.0),
                size: Some(Vector3 { x: 2.0 * c.radius, y: 2.0 * c.radius, z: 1.7 }),
                bottom_scale: 1.0,
                top_scale: 1.0,
                color: color(0.5, 0.0, 0.63, 0.8),
            }),
            Shape::Polygon(_) => e.lines.push(outline(&shape, color(0.5, 0.0, 0.63, 1.0))),
        }
    }
    SceneUpdate { deletions: vec![], entities: vec![e] }
}

/// The walkers the tree acted on (position, velocity): a person-sized marker at each and an
/// arrow to where its velocity takes it in [`WALKER_ARROW_S`].
fn walkers_scene(walkers: &[(P2, V2)], stamp: Option<Timestamp>) -> SceneUpdate {
    let mut e = entity("walkers", stamp);
    for &(at, v) in walkers {
        e.cylinders.push(CylinderPrimitive {
            pose: pose2(at.x, at.y, 0.05, 0.0),
            size: Some(Vector3 { x: 2.0 * WALKER_MARK_M, y: 2.0 * WALKER_MARK_M, z: 0.1 }),
            bottom_scale: 1.0,
            top_scale: 1.0,
            color: color(1.0, 0.5, 0.0, 0.7),
        });
        let ahead = at + v * WALKER_ARROW_S;
        e.lines.push(line(
            line_primitive::Type::LineStrip,
            vec![point(at, 0.1), point(ahead, 0.1)],
            0.04,
            color(1.0, 0.5, 0.0, 1.0),
        ));
    }
    SceneUpdate { deletions: vec![], entities: vec![e] }
}

/// The lanes remembered: each point a line [`lanes::SPACING_M`] long along its axis.
fn lanes_scene(lanes: &lanes::Lanes, stamp: Option<Timestamp>) -> SceneUpdate {
    let mut e = entity("lanes", stamp);
    let half = 0.5 * lanes::SPACING_M;
    let points = lanes
        .points
        .iter()
        .flat_map(|l| [point(l.at - l.axis * half, 0.02), point(l.at + l.axis * half, 0.02)])
        .collect::<Vec<_>>();
    if !points.is_empty() {
        e.lines.push(line(line_primitive::Type::LineList, points, 0.06, color(0.9, 0.75, 0.0, 0.8)));
    }
    SceneUpdate { deletions: vec![], entities: vec![e] }
}

fn sensors_scene(
    scan: &sparta_behaviors::fusion::Scan,
    max_range: f64,
    stamp: Option<Timestamp>,
) -> SceneUpdate {
    let mut sonar = entity("sonar", stamp);
    for r in &scan.sonar {
        let (d, c) = match r.echo {
            Echo::Range(d) => (d, color(0.12, 0.47, 0.71, 0.9)),
            Echo::None => (max_range, color(0.6, 0.75, 0.9, 0.5)),
            Echo::NotFired => continue,
        };
        let half = 12.5f64.to_radians();
        let fan: Vec<Point3> = std::iter::once(point(r.origin, 0.3))
            .chain((0..=6).map(|k| {
                let a = r.heading - half + 2.0 * half * f64::from(k) / 6.0;
                point(r.origin + V2::new(a.cos(), a.sin()) * d, 0.3)
            }))
            .collect();
        sonar.lines.push(line(line_primitive::Type::LineLoop, fan, 0.02, c));
    }
    let mut ir = entity("infrared", stamp);
    for r in &scan.ir {
        let end = r.origin + V2::new(r.heading.cos(), r.heading.sin()) * 0.5;
        let c = if r.seen { color(0.84, 0.15, 0.16, 1.0) } else { color(0.85, 0.6, 0.6, 0.5) };
        ir.lines.push(line(
            line_primitive::Type::LineStrip,
            vec![point(r.origin, 0.25), point(end, 0.25)],
            0.02,
            c,
        ));
    }
    // The robot's body, for a view without a URDF.
    let mut body = entity("robot_body", stamp);
    body.frame_id = "robot".into();
    body.cubes.push(CubePrimitive {
        pose: pose2(0.0, 0.0, 0.2, 0.0),
        size: Some(Vector3 { x: 0.6, y: 0.5, z: 0.4 }),
        color: color(0.2, 0.6, 0.2, 0.6),
    });
    SceneUpdate { deletions: vec![], entities: vec![sonar, ir, body] }
}

fn grid(map: &sparta_behaviors::fusion::Grid, stamp: Option<Timestamp>) -> Grid {
    let data: Vec<u8> = map.cells.iter().map(|&p| (p.clamp(0.0, 1.0) * 100.0).round() as u8).collect();
    Grid {
        timestamp: stamp,
        frame_id: "world".into(),
        pose: pose2(map.origin.x, map.origin.y, 0.0, 0.0),
        column_count: map.width as u32,
        cell_size: Some(Vector2 { x: map.resolution, y: map.resolution }),
        row_stride: map.width as u32,
        cell_stride: 1,
        fields: vec![PackedElementField {
            name: "occupancy".into(),
            offset: 0,
            r#type: packed_element_field::NumericType::Uint8 as i32,
        }],
        data: data.into(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{UnitQuaternion, Vector3 as V3};

    fn rotate(q: &Quaternion, v: V3<f64>) -> V3<f64> {
        UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(q.w, q.x, q.y, q.z)) * v
    }

    #[test]
    fn times_are_simulated_seconds_as_epoch_nanoseconds() {
        assert_eq!(nanos(1.5), 1_500_000_000);
        let t = timestamp(61.25);
        assert_eq!((t.sec(), t.nsec()), (61, 250_000_000));
        assert_eq!(nanos(-1.0), 0);
    }

    #[test]
    fn a_heading_is_a_rotation_about_z() {
        let q = quaternion(std::f64::consts::FRAC_PI_2);
        assert!((q.z - std::f64::consts::FRAC_1_SQRT_2).abs() < 1e-12 && (q.w - q.z).abs() < 1e-12);
        let x = rotate(&q, V3::x());
        assert!((x - V3::y()).norm() < 1e-12);
    }

    #[test]
    fn a_landmark_disk_faces_along_its_normal() {
        // The cylinder's axis (z) is turned onto the horizontal normal: east, then north.
        for (yaw, want) in
            [(0.0, V3::x()), (std::f64::consts::FRAC_PI_2, V3::y()), (std::f64::consts::PI, -V3::x())]
        {
            let axis = rotate(&yaw_pitch(yaw, std::f64::consts::FRAC_PI_2), V3::z());
            assert!((axis - want).norm() < 1e-12, "yaw {yaw}: {axis}");
        }
    }

    #[test]
    fn a_walker_is_a_marker_and_an_arrow_to_where_it_walks_in_two_seconds() {
        let update = walkers_scene(&[(P2::new(1.0, 2.0), V2::new(0.5, -0.25))], None);
        let e = &update.entities[0];
        let at = e.cylinders[0].pose.as_ref().unwrap().position.as_ref().unwrap();
        assert_eq!((at.x, at.y), (1.0, 2.0));
        let arrow = &e.lines[0].points;
        assert_eq!((arrow[0].x, arrow[0].y, arrow[1].x, arrow[1].y), (1.0, 2.0, 2.0, 1.5));
        // No walkers: the entity stays, empty, so that the last cycle's markers go.
        let none = walkers_scene(&[], None);
        assert_eq!(none.entities.len(), 1);
        assert!(none.entities[0].cylinders.is_empty() && none.entities[0].lines.is_empty());
    }

    #[test]
    fn a_lane_point_is_a_segment_along_its_axis() {
        let lanes = lanes::Lanes {
            points: vec![lanes::LanePoint { at: P2::new(3.0, 4.0), axis: V2::new(0.0, 1.0) }],
        };
        let update = lanes_scene(&lanes, None);
        let ends = &update.entities[0].lines[0].points;
        let half = 0.5 * lanes::SPACING_M;
        assert_eq!((ends[0].x, ends[0].y, ends[1].x, ends[1].y), (3.0, 4.0 - half, 3.0, 4.0 + half));
        assert!(lanes_scene(&lanes::Lanes::default(), None).entities[0].lines.is_empty());
    }

    #[test]
    fn the_map_is_a_row_major_grid_of_percent_from_its_lower_left_corner() {
        let mut map = sparta_behaviors::fusion::Grid::new(P2::new(-1.0, 2.0), 0.5, 3, 2, 0.5);
        map.set(2, 1, 1.0);
        map.set(0, 0, 0.0);
        map.set(1, 0, 0.333);
        let g = grid(&map, None);
        assert_eq!((g.column_count, g.row_stride, g.cell_stride), (3, 3, 1));
        assert_eq!(g.data.as_ref(), &[0, 33, 50, 50, 50, 100]);
        let p = g.pose.unwrap().position.unwrap();
        assert_eq!((p.x, p.y), (-1.0, 2.0));
        assert_eq!(g.fields[0].r#type, packed_element_field::NumericType::Uint8 as i32);
    }
}
