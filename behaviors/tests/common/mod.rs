//! What the leaf tests share: leaves built as the engine builds them, ticked as the tick loop
//! ticks them, and small worlds.

#![allow(dead_code)]

use nalgebra::{Isometry2, Vector2};
use sparta_behaviors::nav::PriorMap;
use sparta_behaviors::{
    Args, Blackboard, BlackboardLayout, Input, Key, Leaf, ParamDir, Registry, Shared, Status, TickCtx, Value,
    ValueType,
};
use sparta_drivers::geometry::{P2, Polygon, Shape};
use sparta_drivers::hal::OdometryReading;
use sparta_drivers::{Robot, World};

// ---------------------------------------------------------------------------------------------
// Fixtures
// ---------------------------------------------------------------------------------------------

/// Builds leaves the way the engine does: every declared input not given takes its default,
/// every fixed key is declared in one layout, so leaves share keys by name.
pub struct Bench {
    registry: Registry,
    layout: BlackboardLayout,
}

impl Bench {
    pub fn new() -> Self {
        Self { registry: Registry::with_core(), layout: BlackboardLayout::new() }
    }

    /// The key `name` of type `ty` (declared if new).
    pub fn key(&mut self, name: &str, ty: ValueType) -> Key {
        self.layout.declare(name, ty).expect("one type per key")
    }

    /// Leaf `name` with `inputs`; the rest of its inputs at their defaults.
    pub fn leaf(&mut self, name: &str, inputs: Vec<(&'static str, Input)>) -> Box<dyn Leaf> {
        let spec = self.registry.get(name).unwrap_or_else(|| panic!("no leaf `{name}`")).clone();
        let mut args = Args::new();
        for p in spec.params {
            match p.dir {
                ParamDir::In => {
                    let given = inputs.iter().find(|(n, _)| *n == p.name).map(|(_, i)| i.clone());
                    let input = given
                        .or_else(|| p.default.map(|d| Input::Literal(d.to_value())))
                        .unwrap_or_else(|| panic!("`{name}` needs `{}`", p.name));
                    args = args.with_input(p.name, input);
                }
                ParamDir::Out => panic!("no ANS leaf writes through an out parameter"),
            }
        }
        for (n, _) in &inputs {
            assert!(spec.param(n).is_some(), "`{name}` has no parameter `{n}`");
        }
        for k in spec.reads.iter().chain(spec.writes) {
            args = args.with_fixed_key(k.name, self.key(k.name, k.ty));
        }
        (spec.factory)(&args).unwrap_or_else(|e| panic!("`{name}` refused its arguments: {e}"))
    }

    pub fn blackboard(&self) -> Blackboard {
        Blackboard::new(self.layout.clone())
    }
}

pub fn text(s: &str) -> Input {
    Input::Literal(Value::Text(s.into()))
}

pub fn float(x: f64) -> Input {
    Input::Literal(Value::Float(x))
}

pub fn int(i: i64) -> Input {
    Input::Literal(Value::Int(i))
}

/// One tick at time 0: the status and the note the leaf left.
pub fn tick(
    leaf: &mut dyn Leaf,
    bb: &mut Blackboard,
    shared: &mut Shared,
    robot: Option<&mut dyn Robot>,
    dt: f64,
    resumed: bool,
) -> (Status, Option<String>) {
    tick_at(leaf, bb, shared, robot, dt, resumed, 0.0)
}

/// One tick at time `now` (what tracks things over time, such as walkers, needs it).
pub fn tick_at(
    leaf: &mut dyn Leaf,
    bb: &mut Blackboard,
    shared: &mut Shared,
    robot: Option<&mut dyn Robot>,
    dt: f64,
    resumed: bool,
    now: f64,
) -> (Status, Option<String>) {
    let mut note = None;
    // Reborrow, so that the context may live shorter than the robot.
    let robot = robot.map(|r| r as &mut dyn Robot);
    let mut ctx = TickCtx { bb, dt, now, resumed, note: &mut note, robot, shared };
    let status = leaf.tick(&mut ctx);
    (status, note)
}

pub fn float_at(bb: &Blackboard, name: &str) -> f64 {
    bb.get_by_name(name).and_then(Value::as_f64).unwrap_or_else(|| panic!("`{name}` is not set"))
}

pub fn int_at(bb: &Blackboard, name: &str) -> i64 {
    bb.get_by_name(name).and_then(Value::as_i64).unwrap_or_else(|| panic!("`{name}` is not set"))
}

/// A rectangle obstacle.
pub fn rect(x0: f64, y0: f64, x1: f64, y1: f64) -> Shape {
    Shape::Polygon(Polygon {
        vertices: vec![P2::new(x0, y0), P2::new(x1, y0), P2::new(x1, y1), P2::new(x0, y1)],
    })
}

/// An empty `w` × `h` room with the robot at (`x`, `y`) heading `heading`, its dead reckoning
/// as exact as `odometry_error` says.
pub fn room(w: f64, h: f64, (x, y, heading): (f64, f64, f64), odometry_error: f64) -> World {
    let mut world = World::room("ans_test_room", w, h, Isometry2::new(Vector2::new(x, y), heading));
    world.robot.odometry_error = Some(odometry_error);
    world
}

/// An odometry reading at pose (x, y, heading), nothing driven yet.
pub fn odometry_at(x: f64, y: f64, heading: f64) -> OdometryReading {
    OdometryReading {
        pose: Isometry2::new(Vector2::new(x, y), heading),
        distance_m: 0.0,
        v_mps: 0.0,
        omega_radps: 0.0,
    }
}

/// Shared state holding `world`'s prior map, as the tick loop sets it up.
pub fn with_prior(world: &World) -> Shared {
    let mut shared = Shared::default();
    shared.prior = Some(PriorMap::from_world(world));
    shared
}

pub fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol
}
