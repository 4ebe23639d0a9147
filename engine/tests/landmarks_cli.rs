//! `sparta landmarks place` on every shipped world and floor plan, by every method, checked from
//! the JSON alone against the world's geometry — not through the placement code: every listed
//! neighbour is in clear line of sight and range (the segment sampled every centimetre against
//! the obstacles), neighbours are mutual and nearest first, every landmark has one, the
//! landmarks' graph is connected, and every point of interest sees a landmark. `exact` never uses
//! more landmarks than `seed` or `approx`, and `approx` keeps within its stated ratio.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use serde_json::Value;
use sparta_drivers::World;
use sparta_drivers::geometry::P2;
use sparta_engine::world_file::load_world;

mod support;
use support::TempDir;

fn sparta(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_sparta")).args(args).output().expect("run sparta")
}

fn plans() -> Vec<PathBuf> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../worlds");
    let mut v = vec![];
    for dir in [root.clone(), root.join("floor_plans")] {
        for e in std::fs::read_dir(&dir).expect("worlds/ exists") {
            let p = e.unwrap().path();
            if p.extension().is_some_and(|e| e == "yaml") {
                v.push(p);
            }
        }
    }
    v.sort();
    v
}

fn place(world: &Path, method: &str) -> Value {
    let out = sparta(&["landmarks", "place", world.to_str().unwrap(), "--method", method, "--json"]);
    assert!(
        out.status.success(),
        "{} {method}: {}\n{}",
        world.display(),
        String::from_utf8_lossy(&out.stderr),
        String::from_utf8_lossy(&out.stdout)
    );
    serde_json::from_slice(&out.stdout).expect("one JSON object")
}

fn xy(v: &Value) -> P2 {
    P2::new(v[0].as_f64().unwrap(), v[1].as_f64().unwrap())
}

/// Sampled every centimetre: no point of the segment inside an obstacle, or outside the walls.
fn clear(world: &World, a: P2, b: P2) -> bool {
    let n = ((b - a).norm() / 0.01).ceil().max(1.0) as usize;
    (0..=n).all(|k| {
        let p = a + (b - a) * (k as f64 / n as f64);
        let inside = p.x > world.min.x && p.y > world.min.y && p.x < world.max.x && p.y < world.max.y;
        inside && world.obstacles.iter().all(|s| !s.contains(p))
    })
}

/// Every point of the placement JSON `j` holds for `world`; the landmark count.
fn check(world: &World, j: &Value, what: &str) -> usize {
    let range = j["range_m"].as_f64().unwrap();
    let lms = j["landmarks"].as_array().unwrap();
    assert!(lms.len() >= 2, "{what}: {} landmarks", lms.len());
    let ids: Vec<&str> = lms.iter().map(|l| l["id"].as_str().unwrap()).collect();
    let at = |id: &str| xy(&lms[ids.iter().position(|i| *i == id).unwrap()]["position"]);
    for l in lms {
        let me = l["id"].as_str().unwrap();
        let p = xy(&l["position"]);
        assert!(world.obstacles.iter().all(|s| s.distance(p) > 0.0), "{what}: {me} inside an obstacle");
        let ns = l["neighbors"].as_array().unwrap();
        assert!(!ns.is_empty(), "{what}: {me} sees no other landmark");
        let mut last = 0.0;
        for n in ns {
            let other = n["id"].as_str().unwrap();
            let q = at(other);
            let d = n["distance_m"].as_f64().unwrap();
            assert!(((q - p).norm() - d).abs() < 2e-3, "{what}: {me}→{other} distance");
            assert!(d >= last, "{what}: {me}'s neighbours not nearest first");
            last = d;
            assert!(d <= range + 1e-9, "{what}: {me}→{other} {d} m beyond the range");
            assert!(clear(world, p, q), "{what}: {me}→{other} is not a clear line of sight");
            let bearing = n["bearing_deg"].as_f64().unwrap().to_radians();
            let dir = (q - p).normalize();
            assert!(
                (bearing.cos() - dir.x).abs() < 5e-3 && (bearing.sin() - dir.y).abs() < 5e-3,
                "{what}: bearing"
            );
            let back = &lms[ids.iter().position(|i| *i == other).unwrap()]["neighbors"];
            assert!(
                back.as_array().unwrap().iter().any(|b| b["id"] == me),
                "{what}: {me}→{other} not mutual"
            );
        }
    }
    // Connected: a walk over the neighbour lists reaches everything.
    let mut seen = vec![ids[0]];
    let mut k = 0;
    while k < seen.len() {
        let l = &lms[ids.iter().position(|i| *i == seen[k]).unwrap()];
        for n in l["neighbors"].as_array().unwrap() {
            let id = n["id"].as_str().unwrap();
            if !seen.contains(&id) {
                seen.push(id);
            }
        }
        k += 1;
    }
    assert_eq!(seen.len(), ids.len(), "{what}: the landmarks' graph is not connected");
    // Every point of interest sees a landmark (or is one), and the JSON says so.
    let covers: Vec<&str> = j["covers"].as_array().unwrap().iter().map(|c| c.as_str().unwrap()).collect();
    for poi in &world.points_of_interest {
        let sees = lms.iter().any(|l| {
            let q = xy(&l["position"]);
            (q - poi.position).norm() < 1e-6
                || ((q - poi.position).norm() <= range && clear(world, poi.position, q))
        });
        assert!(sees, "{what}: point of interest {} sees no landmark", poi.id);
        assert!(covers.contains(&poi.id.as_str()), "{what}: `covers` misses {}", poi.id);
    }
    lms.len()
}

#[test]
fn every_method_places_valid_landmarks_on_every_world_and_floor_plan() {
    let plans = plans();
    assert!(plans.iter().any(|p| p.ends_with("floor_plans/office.yaml")));
    assert!(plans.iter().any(|p| p.ends_with("floor_plans/warehouse.yaml")));
    for path in plans {
        let world = load_world(&path).map_err(|d| format!("{d:?}")).unwrap().world;
        let mut count = std::collections::BTreeMap::new();
        for method in ["seed", "exact", "approx"] {
            let j = place(&path, method);
            assert_eq!(j["method"], method);
            count.insert(method, check(&world, &j, &format!("{} {method}", path.display())));
            if method == "approx" {
                let bound = j["approx_ratio_bound"].as_f64().unwrap();
                assert!(count["approx"] as f64 <= bound * count["exact"] as f64);
            }
        }
        assert!(count["exact"] <= count["seed"], "{}: {count:?}", path.display());
        assert!(count["exact"] <= count["approx"], "{}: {count:?}", path.display());
    }
}

#[test]
fn the_landmarks_go_into_a_copy_of_the_world_that_loads_and_keeps_its_comments() {
    let tmp = TempDir::new("place");
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("../worlds/cluttered_hall.yaml");
    let out = tmp.0.join("placed.yaml");
    let png = tmp.0.join("placed.png");
    let o = sparta(&[
        "landmarks",
        "place",
        src.to_str().unwrap(),
        "--write-landmarks",
        out.to_str().unwrap(),
        "--plot",
        png.to_str().unwrap(),
        "--json",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let j: Value = serde_json::from_slice(&o.stdout).unwrap();
    let before = load_world(&src).unwrap().world;
    let after = load_world(&out).map_err(|d| format!("{d:?}")).unwrap().world;
    let placed = j["landmarks"].as_array().unwrap();
    assert_eq!(after.landmarks.len(), before.landmarks.len() + placed.len());
    for l in placed {
        let id = l["id"].as_str().unwrap();
        let got = after.landmark(id).expect("placed landmark in the copy");
        assert!((got.position - xy(&l["position"])).norm() < 1e-9);
        assert!(before.landmark(id).is_none(), "{id} was already taken");
    }
    let text = std::fs::read_to_string(&out).unwrap();
    assert!(text.contains("# 6 pillar"), "comments kept");
    assert!(text.contains("placed by `sparta landmarks place --method exact`"));
    assert_eq!(after.mission, before.mission);
    let img = image::open(&png).expect("a PNG");
    assert!(img.width() >= 800 && img.height() >= 300);

    // A world with no `landmarks:` section, and one with a flow list, get one.
    let office = Path::new(env!("CARGO_MANIFEST_DIR")).join("../worlds/floor_plans/office.yaml");
    let text = std::fs::read_to_string(&office).unwrap();
    for (name, body) in [("none.yaml", text.clone()), ("flow.yaml", format!("{text}landmarks: []\n"))] {
        let input = tmp.write(name, body);
        let copy = tmp.0.join(format!("out-{name}"));
        let o = sparta(&[
            "landmarks",
            "place",
            input.to_str().unwrap(),
            "--write-landmarks",
            copy.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{name}: {}", String::from_utf8_lossy(&o.stderr));
        assert_eq!(
            load_world(&copy).map_err(|d| format!("{d:?}")).unwrap().world.landmarks.len(),
            14,
            "{name}"
        );
    }
}

#[test]
fn plans_that_cannot_be_served_say_why_and_bad_flags_are_bad_input() {
    let tmp = TempDir::new("place-bad");
    let bare = tmp.write(
        "bare.yaml",
        "name: bare\nbounds: { min: [0.0, 0.0], max: [10.0, 8.0] }\nrobot:\n  profile: sparta\n  start: { x: 1.0, y: 1.0, heading_deg: 0 }\n",
    );
    let o = sparta(&["landmarks", "place", bare.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr).contains("no `points_of_interest`"));

    // Two rooms with no way between them: named in the reason.
    let apart = tmp.write(
        "apart.yaml",
        "name: apart\nbounds: { min: [0.0, 0.0], max: [10.0, 4.0] }\nobstacles:\n  - polygon: [[4.9, 0.0], [5.1, 0.0], [5.1, 4.0], [4.9, 4.0]]\npoints_of_interest:\n  - { id: west, position: [2.0, 2.0] }\n  - { id: east, position: [8.0, 2.0] }\nrobot:\n  profile: sparta\n  start: { x: 1.0, y: 1.0, heading_deg: 0 }\n",
    );
    let o = sparta(&["landmarks", "place", apart.to_str().unwrap(), "--json"]);
    assert_eq!(o.status.code(), Some(1));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("`west` and `east` cannot be joined"), "{err}");
    let j: Value = serde_json::from_slice(&o.stdout).unwrap();
    assert!(j["error"].as_str().unwrap().contains("cannot be joined"));

    // More points of interest than the exact method takes.
    let mut many =
        String::from("name: many\nbounds: { min: [0.0, 0.0], max: [14.0, 4.0] }\npoints_of_interest:\n");
    for k in 0..13 {
        many += &format!("  - {{ id: p{k}, position: [{}, 2.0] }}\n", 0.5 + k as f64);
    }
    many += "robot:\n  profile: sparta\n  start: { x: 1.0, y: 1.0, heading_deg: 0 }\n";
    let many = tmp.write("many.yaml", many);
    let o = sparta(&["landmarks", "place", many.to_str().unwrap(), "--method", "exact"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr).contains("use --method approx"));
    // approx takes them; seed too (its Steiner subgraph by KMB past twelve).
    for method in ["approx", "seed"] {
        let o = sparta(&["landmarks", "place", many.to_str().unwrap(), "--method", method, "--json"]);
        assert!(o.status.success(), "{method}: {}", String::from_utf8_lossy(&o.stderr));
        let world = load_world(&many).unwrap().world;
        check(&world, &serde_json::from_slice(&o.stdout).unwrap(), method);
    }

    let w = Path::new(env!("CARGO_MANIFEST_DIR")).join("../worlds/workspace_1.yaml");
    let w = w.to_str().unwrap();
    for args in [
        vec!["landmarks", "place", w, "--method", "best"],
        vec!["landmarks", "place", w, "--range", "-1"],
        vec!["landmarks", "place", w, "--max-aspect", "120"],
        vec!["landmarks", "place", "no/such/world.yaml"],
    ] {
        let o = sparta(&args);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", String::from_utf8_lossy(&o.stderr));
        assert!(!String::from_utf8_lossy(&o.stderr).contains("panicked"));
    }
}
