//! `sparta run --log` and `sparta report`: the log read back with the `mcap` crate (channels,
//! schemas, encodings, counts against the run's own summary), with the official Python reader
//! (`pip install mcap`), after SIGKILL, and plotted.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::Duration;

use serde_json::Value;

mod support;
use support::TempDir;

fn sparta(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_sparta")).args(args).output().expect("run sparta")
}

fn repo(p: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..").join(p)
}

/// (topic → (schema name, schema encoding, message encoding, message count)) of a whole log.
fn channels(bytes: &[u8]) -> BTreeMap<String, (String, String, String, usize)> {
    let mut out: BTreeMap<String, (String, String, String, usize)> = BTreeMap::new();
    for m in mcap::MessageStream::new(bytes).expect("an MCAP file") {
        let m = m.expect("a readable message");
        let schema = m.channel.schema.as_ref().expect("every channel has a schema");
        let e = out.entry(m.channel.topic.clone()).or_insert_with(|| {
            (schema.name.clone(), schema.encoding.clone(), m.channel.message_encoding.clone(), 0)
        });
        e.3 += 1;
    }
    out
}

fn logged_run(tmp: &TempDir, world: &str, max_time: &str) -> (PathBuf, Value) {
    let log = tmp.0.join("run.mcap");
    let o = sparta(&[
        "run",
        repo("trees/adaptive_nav.yaml").to_str().unwrap(),
        "--world",
        repo(world).to_str().unwrap(),
        "--max-time",
        max_time,
        "--log",
        log.to_str().unwrap(),
        "--json",
    ]);
    assert!(o.status.code().is_some_and(|c| c <= 1), "{}", String::from_utf8_lossy(&o.stderr));
    (log, serde_json::from_slice(&o.stdout).expect("the run's JSON"))
}

#[test]
fn the_log_has_foxglove_channels_and_a_message_per_cycle() {
    let tmp = TempDir::new("log");
    let (log, report) = logged_run(&tmp, "worlds/workspace_1.yaml", "12");
    let bytes = std::fs::read(&log).unwrap();
    let summary = mcap::Summary::read(&bytes).unwrap().expect("a finished log has its summary");
    assert!(summary.chunk_indexes.len() >= 2, "chunked: {} chunks", summary.chunk_indexes.len());
    let ch = channels(&bytes);
    let want = [
        ("/tf", "foxglove.FrameTransform", "protobuf"),
        ("/map", "foxglove.Grid", "protobuf"),
        ("/world", "foxglove.SceneUpdate", "protobuf"),
        ("/movers", "foxglove.SceneUpdate", "protobuf"),
        ("/sensors", "foxglove.SceneUpdate", "protobuf"),
        ("/walkers", "foxglove.SceneUpdate", "protobuf"),
        ("/lanes", "foxglove.SceneUpdate", "protobuf"),
        ("/log", "foxglove.Log", "protobuf"),
        ("/tree", "sparta.TreeTick", "json"),
        ("/cycle", "sparta.Cycle", "json"),
    ];
    for (topic, schema, encoding) in want {
        let c = ch.get(topic).unwrap_or_else(|| panic!("no {topic}: {ch:?}"));
        assert_eq!((c.0.as_str(), c.2.as_str()), (schema, encoding), "{topic}");
    }
    let cycles = report["sid_cycles"].as_u64().unwrap() as usize;
    let sim_s = report["sim_time_s"].as_f64().unwrap();
    assert!(cycles > 20);
    assert_eq!(ch["/cycle"].3, cycles);
    assert_eq!(ch["/tree"].3, cycles);
    assert_eq!(ch["/tf"].3, 3 * cycles, "true, estimated and odometry poses");
    // Once a simulated second, from the first fused scan.
    assert!((ch["/map"].3 as f64 - sim_s).abs() <= 2.0, "{} maps in {sim_s} s", ch["/map"].3);
    assert_eq!(ch["/walkers"].3, cycles, "the walkers acted on, every cycle");
    assert_eq!(ch["/lanes"].3, ch["/map"].3, "the lanes remembered, with the map");
    assert!(ch["/world"].3 >= 1 && ch["/log"].3 >= 1);
    // The last cycle's JSON is the run's end.
    let last = mcap::MessageStream::new(&bytes)
        .unwrap()
        .filter_map(Result::ok)
        .filter(|m| m.channel.topic == "/cycle")
        .last()
        .unwrap();
    let v: Value = serde_json::from_slice(&last.data).unwrap();
    assert!((v["t"].as_f64().unwrap() - sim_s).abs() < 1e-6);
    assert!(v["wodf"].is_number() && v["level"].is_number() && v["v_max_mps"].is_number());

    // The official Python reader sees the same schemas.
    let script = r#"
import sys
from mcap.reader import make_reader
with open(sys.argv[1], "rb") as f:
    s = make_reader(f).get_summary()
    print("\n".join(sorted({c.topic + " " + s.schemas[c.schema_id].name for c in s.channels.values()})))
"#;
    let py = Command::new("python3").args(["-c", script, log.to_str().unwrap()]).output();
    match py {
        Ok(o) if o.status.success() => {
            let text = String::from_utf8_lossy(&o.stdout);
            for (topic, schema, _) in want {
                assert!(text.contains(&format!("{topic} {schema}")), "python mcap: {text}");
            }
        }
        other => {
            let why =
                other.map_or_else(|e| e.to_string(), |o| String::from_utf8_lossy(&o.stderr).into_owned());
            assert!(
                std::env::var_os("SPARTA_REQUIRE_PYTHON_MCAP").is_none(),
                "the Python mcap reader is required here (.ci/run installs it): {why}"
            );
            eprintln!("skipping the Python reader check (pip install mcap to run it): {why}");
        }
    }
}

/// The centres of the cylinders of a `foxglove.SceneUpdate`'s entities.
fn cylinder_centres(data: &[u8]) -> Vec<(f64, f64)> {
    use foxglove::Decode;
    let update = foxglove::schemas::SceneUpdate::decode(data).expect("a SceneUpdate");
    update
        .entities
        .iter()
        .flat_map(|e| &e.cylinders)
        .map(|c| {
            let p = c.pose.as_ref().and_then(|p| p.position.as_ref()).expect("a cylinder's position");
            (p.x, p.y)
        })
        .collect()
}

#[test]
fn the_log_has_the_walkers_the_robot_acted_on_beside_where_the_people_were() {
    // The cluttered hall's crossing person is heard from about 17 s on.
    let tmp = TempDir::new("log-walkers");
    let (log, _) = logged_run(&tmp, "worlds/cluttered_hall.yaml", "20");
    let bytes = std::fs::read(&log).unwrap();
    // Per log time: the /cycle walkers, the /walkers markers, the true movers.
    type Points = Vec<(f64, f64)>;
    let mut at: BTreeMap<u64, (Option<Points>, Option<Points>, Points)> = BTreeMap::new();
    for m in mcap::MessageStream::new(&bytes).unwrap().filter_map(Result::ok) {
        let e = at.entry(m.log_time).or_default();
        match m.channel.topic.as_str() {
            "/cycle" => {
                let v: Value = serde_json::from_slice(&m.data).unwrap();
                let w = v["walkers"].as_array().expect("`walkers` in every cycle");
                e.0 = Some(w.iter().map(|w| (w[0].as_f64().unwrap(), w[1].as_f64().unwrap())).collect());
            }
            "/walkers" => e.1 = Some(cylinder_centres(&m.data)),
            "/movers" => e.2 = cylinder_centres(&m.data),
            _ => {}
        }
    }
    let mut with_walkers = 0;
    for (t, (cycle, markers, truth)) in &at {
        let (Some(cycle), Some(markers)) = (cycle, markers) else { continue };
        // (serde_json reads floats to within an ulp or so.)
        let same = cycle.len() == markers.len()
            && cycle.iter().zip(markers).all(|(a, b)| (a.0 - b.0).abs() < 1e-9 && (a.1 - b.1).abs() < 1e-9);
        assert!(same, "at {t} ns: /cycle has walkers {cycle:?}, /walkers {markers:?}");
        for &(x, y) in cycle {
            let off = truth.iter().map(|m| (m.0 - x).hypot(m.1 - y)).fold(f64::INFINITY, f64::min);
            assert!(off <= 1.0, "at {t} ns a walker at ({x:.2}, {y:.2}) is {off:.2} m from every person");
        }
        with_walkers += usize::from(!cycle.is_empty());
    }
    assert!(with_walkers >= 5, "walkers in {with_walkers} cycles");
}

#[test]
fn a_run_killed_with_sigkill_leaves_a_readable_log_and_a_report() {
    let tmp = TempDir::new("log-kill");
    let log = tmp.0.join("killed.mcap");
    let mut child = Command::new(env!("CARGO_BIN_EXE_sparta"))
        .args([
            "run",
            repo("trees/adaptive_nav.yaml").to_str().unwrap(),
            "--world",
            repo("worlds/cluttered_hall.yaml").to_str().unwrap(),
            "--realtime",
            "--log",
            log.to_str().unwrap(),
        ])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    std::thread::sleep(Duration::from_millis(3500));
    child.kill().unwrap(); // SIGKILL on Unix: no destructor, no summary.
    let status = child.wait().unwrap();
    assert!(!status.success(), "the run must still have been going");
    let bytes = std::fs::read(&log).unwrap();
    assert!(!bytes.ends_with(mcap::MAGIC), "a killed log has no end magic");
    assert!(
        mcap::MessageStream::new(&bytes).is_err()
            || mcap::Summary::read(&bytes).map_or(true, |s| s.is_none())
    );
    let options = enumset::enum_set!(mcap::read::Options::IgnoreEndMagic);
    let mut cycles = 0;
    for m in mcap::MessageStream::new_with_options(&bytes, options).unwrap() {
        match m {
            Ok(m) if m.channel.topic == "/cycle" => cycles += 1,
            Ok(_) => {}
            Err(_) => break, // the chunk being written when it died
        }
    }
    // Realtime: ~4 cycles a simulated (= wall) second, a chunk closed at least every second.
    assert!(cycles >= 8, "{cycles} cycles readable after 3.5 s");
    let out = tmp.0.join("report");
    let o = sparta(&["report", log.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(String::from_utf8_lossy(&o.stderr).contains("cut short"));
    for f in ["trajectory.png", "speed_wodf.png", "tree.png"] {
        image::open(out.join(f)).unwrap_or_else(|e| panic!("{f}: {e}"));
    }
}

#[test]
fn the_report_draws_a_finished_log_and_refuses_what_is_not_one() {
    let tmp = TempDir::new("report");
    let (log, _) = logged_run(&tmp, "worlds/l_corridor.yaml", "15");
    let out = tmp.0.join("plots");
    let o = sparta(&["report", log.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let sizes: Vec<(u32, u32)> = ["trajectory.png", "speed_wodf.png", "tree.png"]
        .iter()
        .map(|f| {
            let img = image::open(out.join(f)).unwrap();
            (img.width(), img.height())
        })
        .collect();
    assert!(sizes.iter().all(|&(w, h)| w >= 1000 && h >= 200), "{sizes:?}");

    let junk = tmp.write("junk.mcap", "not an mcap file at all");
    let o = sparta(&["report", junk.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("junk.mcap"));
    let o = sparta(&["report", "no/such.mcap", "--out", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));

    // --log records a simulated run; --live needs the `live` build.
    let tree = repo("trees/adaptive_nav.yaml");
    let o = sparta(&["run", tree.to_str().unwrap(), "--log", tmp.0.join("x.mcap").to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    if !cfg!(feature = "live") {
        let w = repo("worlds/workspace_1.yaml");
        let o = sparta(&["run", tree.to_str().unwrap(), "--world", w.to_str().unwrap(), "--live"]);
        assert_eq!(o.status.code(), Some(2));
        assert!(String::from_utf8_lossy(&o.stderr).contains("--features live"));
    }
    let o = sparta(&[
        "run",
        tree.to_str().unwrap(),
        "--world",
        repo("worlds/workspace_1.yaml").to_str().unwrap(),
        "--log",
        "/no/such/dir/x.mcap",
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("cannot write the log"));
}
