//! `sparta`: check, run, test and draw mission trees; benchmark the engine.

use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::Arc;
use std::time::Instant;

use clap::{Parser, Subcommand};
use sparta_behaviors::Status;
use sparta_drivers::{Clock, SimClock, WallClock};
use sparta_engine::diag::{BAD_INPUT, Diagnostic};
use sparta_engine::runtime::Mission;
use sparta_engine::{bench, default_registry, dot, experiment, profile_file, testing, tree, world_file};

// Writing to a closed pipe (`sparta check … | head`) must not panic: ignore write errors.
macro_rules! out {
    ($($t:tt)*) => {{ use std::io::Write as _; let _ = writeln!(std::io::stdout(), $($t)*); }};
}
macro_rules! out_raw {
    ($($t:tt)*) => {{ use std::io::Write as _; let _ = write!(std::io::stdout(), $($t)*); }};
}
macro_rules! err {
    ($($t:tt)*) => {{ use std::io::Write as _; let _ = writeln!(std::io::stderr(), $($t)*); }};
}

/// sparta — autonomy for mobile robots: YAML mission trees, sensor fusion, adaptive navigation
/// and vision-based docking.
#[derive(Parser)]
#[command(name = "sparta", version, about, long_about = None, propagate_version = true)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Load and validate tree files: syntax, node kinds, leaves, parameters and their types,
    /// blackboard keys, subtrees, cycles.
    Check {
        /// Tree files to check.
        #[arg(required = true)]
        trees: Vec<PathBuf>,
        /// Print one JSON object on stdout.
        #[arg(long)]
        json: bool,
    },
    /// Run a mission tree on simulated time until it finishes.
    Run {
        /// The tree file.
        tree: PathBuf,
        /// The world to simulate (FORMATS.md world file). Without it the tree runs on simulated
        /// time with no robot attached.
        #[arg(long)]
        world: Option<PathBuf>,
        /// Seed for everything random in the run.
        #[arg(long, default_value_t = 0)]
        seed: u64,
        /// Seconds per SID cycle when no world is given (with a world, each cycle lasts what its
        /// sensing costs, eq. 4.2).
        #[arg(long, default_value_t = 0.1)]
        dt: f64,
        /// Stop with outcome "timeout" after this many simulated seconds.
        #[arg(long, default_value_t = 600.0)]
        max_time: f64,
        /// Pace the run to the wall clock.
        #[arg(long)]
        realtime: bool,
        /// Write an MCAP mission log (Foxglove schemas; open it in the Foxglove app, or plot it
        /// with `sparta report`). Needs --world.
        #[arg(long, value_name = "run.mcap")]
        log: Option<PathBuf>,
        /// Serve the run live to the Foxglove app (ws://127.0.0.1:8765), paced to the wall
        /// clock. Needs a build with `--features live` and --world.
        #[arg(long)]
        live: bool,
        /// Print the trace of every tick on stderr.
        #[arg(long)]
        trace: bool,
        /// Where the world's walkers start their rounds: `written`, as the world file has them,
        /// or `random`, drawn from the seed. Needs --world.
        #[arg(long, value_enum, default_value_t = sparta_engine::sim_run::WalkerPhase::Written)]
        walker_phase: sparta_engine::sim_run::WalkerPhase,
        /// Print one JSON object on stdout.
        #[arg(long)]
        json: bool,
    },
    /// Run tree test files (substituted leaves, expected outcomes) and report like a test runner.
    Test {
        /// Test files (`*.test.yaml`).
        #[arg(required = true)]
        files: Vec<PathBuf>,
        /// Print one JSON object on stdout.
        #[arg(long)]
        json: bool,
    },
    /// Scan a world from given poses, build maps, and score them: SSD surface, match index over a
    /// sweep of thresholds, best threshold (§3.4), ROC AUC, Brier, held-out threshold.
    MapEval {
        /// The world to scan.
        #[arg(long)]
        world: PathBuf,
        /// A view: X,Y,HEADING_DEG (repeat for more views).
        #[arg(long = "at", required = true, value_name = "X,Y,HEADING_DEG")]
        at: Vec<String>,
        /// Map building method: ut-ir (Table 3.1), sonar (eq. 3.1 only), elfes, bayes, himm, or all.
        #[arg(long, default_value = "ut-ir")]
        method: String,
        /// Turntable positions per view, spread over one sonar spacing.
        #[arg(long, default_value_t = 8)]
        pan_steps: usize,
        /// Seed for sensor noise.
        #[arg(long, default_value_t = 0)]
        seed: u64,
        /// Draw the averaged match-index curves (fig. 3.8) and an SSD surface (fig. 3.7) into a PNG.
        #[arg(long)]
        plot: Option<PathBuf>,
        /// Print one JSON object on stdout.
        #[arg(long)]
        json: bool,
    },
    /// Inspect compiled trees.
    Tree {
        #[command(subcommand)]
        command: TreeCommand,
    },
    /// List every leaf kind with its parameters and blackboard keys.
    Leaves {
        /// Print the Markdown reference (as in trees/README.md).
        #[arg(long)]
        markdown: bool,
    },
    /// Built-in benchmarks on this computer (medians).
    Bench {
        /// Batches of 200 ticks to take the median over.
        #[arg(long, default_value_t = 31)]
        samples: usize,
        /// Print one JSON object on stdout.
        #[arg(long)]
        json: bool,
    },
    /// Robot profiles: every number that describes a robot, with its unit and source.
    Profile {
        #[command(subcommand)]
        command: ProfileCommand,
    },
    /// World files: simulated workspaces and real robots' prior maps.
    World {
        #[command(subcommand)]
        command: WorldCommand,
    },
    /// Plot a mission log (`sparta run … --log run.mcap`): trajectory over the map, speed, WODF
    /// and sensing level against time (fig. 4.3), and the tree's status timeline, as PNGs.
    Report {
        /// The MCAP log.
        log: PathBuf,
        /// Directory for the PNGs (created if needed).
        #[arg(long, value_name = "DIR")]
        out: PathBuf,
    },
    /// Landmarks: where to put them on a floor plan (§5.8).
    Landmarks {
        #[command(subcommand)]
        command: LandmarksCommand,
    },
    /// Vision: find a landmark in an image and measure its pose (§5.4–5.6), the error analysis of
    /// the exact projection model, and the synthetic accuracy suite.
    Landmark {
        #[command(subcommand)]
        command: LandmarkCommand,
    },
    /// Experiments: strategies compared over many seeded simulator runs.
    Experiment {
        #[command(subcommand)]
        command: ExperimentCommand,
    },
    /// Run a tree on hardware that speaks PROTOCOL.md, on the wall clock. The world file is the
    /// prior map (known obstacles, landmarks, mission, start pose); unknown and moving obstacles
    /// are ignored. Exit 1 when the tree fails or a link is lost, with the reason on stderr.
    Robot {
        /// The tree file.
        tree: PathBuf,
        /// The prior map and mission (FORMATS.md world file).
        #[arg(long)]
        world: PathBuf,
        /// The drive board's serial device (and the sensor board's, without --sensor-port).
        #[arg(long, value_name = "DEVICE")]
        port: String,
        /// The sensor board's serial device, when it is a board of its own.
        #[arg(long, value_name = "DEVICE")]
        sensor_port: Option<String>,
        /// Camera frames: the PNG files of this directory, in name order, one per grab.
        #[arg(long, value_name = "DIR")]
        camera_dir: Option<PathBuf>,
        /// Camera frames from a Video4Linux device, e.g. /dev/video0 (a build with
        /// `--features v4l2`), at the profile camera's resolution.
        #[arg(long, value_name = "DEVICE", conflicts_with = "camera_dir")]
        camera_device: Option<String>,
        /// Line speed.
        #[arg(long, default_value_t = 115_200)]
        baud: u32,
        /// RTS/CTS flow control (PROTOCOL.md: none by default).
        #[arg(long)]
        flow_control: bool,
        /// End with outcome "timeout" after this many seconds.
        #[arg(long, default_value_t = 600.0)]
        max_time: f64,
        /// Start with blackboard key KEY set to VALUE (repeatable), e.g. `--set
        /// cycle_budget_s=0.6` on a line slow enough to need it.
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
        /// Print one JSON object on stdout.
        #[arg(long)]
        json: bool,
    },
    /// Serve the simulator over PROTOCOL.md on a serial device or a new pseudo-terminal, as a
    /// robot's boards would, so that `sparta robot` runs end to end without hardware.
    SimBoard {
        /// The world to simulate (all of it: the board is the world).
        #[arg(long)]
        world: PathBuf,
        /// A serial device, or `pty` to make a pseudo-terminal (its path is printed on stdout).
        #[arg(long, value_name = "DEVICE")]
        port: String,
        /// Seed for everything random in the simulation.
        #[arg(long, default_value_t = 0)]
        seed: u64,
        /// Line speed (a device only).
        #[arg(long, default_value_t = 115_200)]
        baud: u32,
        /// Damage this fraction of the bytes, both ways (to test a noisy line), e.g. 0.01.
        #[arg(long, default_value_t = 0.0)]
        noise: f64,
        /// Stop serving after this many seconds (without it: until interrupted).
        #[arg(long)]
        max_time: Option<f64>,
    },
}

#[derive(Subcommand)]
enum ExperimentCommand {
    /// The Adaptive Navigation Strategy against fixed sensing: run the tree adapting its sensing
    /// level (`ans`), pinned to the sparsest level (`fixed-minimal`) and to the richest
    /// (`fixed-richest`) on the same seeds; compare success, contacts, clearance, speed, time
    /// and docking error.
    Ans(AnsArgs),
    /// The three-stage hybrid plan (§5, ch. 6): the mission tree docks at the goal landmark on
    /// many seeds; a table of success, contacts, calibrations and final errors against the
    /// docking pose, and with --plot the dissertation's fig. 6.1 (the legs, the dead-reckoning
    /// uncertainty ellipses and the target zones, under the first seed's path).
    Hybrid(HybridArgs),
}

#[derive(clap::Args)]
struct HybridArgs {
    /// The world to run in (it needs a mission).
    #[arg(long)]
    world: PathBuf,
    /// Runs, on seeds first-seed, first-seed + 1, ...
    #[arg(long)]
    seeds: u64,
    /// The mission tree.
    #[arg(long, default_value = "trees/hybrid_mission.yaml")]
    tree: PathBuf,
    /// The first seed.
    #[arg(long, default_value_t = 0)]
    first_seed: u64,
    /// Simulated seconds after which a run ends as a timeout.
    #[arg(long, default_value_t = 600.0)]
    max_time: f64,
    /// Simulate this dead-reckoning error (1 σ per metre driven, e.g. 0.15) in place of the
    /// world's `odometry_error`.
    #[arg(long, value_name = "FRACTION")]
    odometry_error: Option<f64>,
    /// Start the runs with blackboard key KEY set to VALUE (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    set: Vec<String>,
    /// Where the world's walkers start their rounds: `written`, as the world file has them, or
    /// `random`, drawn from each seed (so the seeds meet them on different schedules).
    #[arg(long, value_enum, default_value_t = sparta_engine::sim_run::WalkerPhase::Written)]
    walker_phase: sparta_engine::sim_run::WalkerPhase,
    /// Draw hybrid_plan.png (fig. 6.1) into this directory.
    #[arg(long, value_name = "DIR")]
    plot: Option<PathBuf>,
    /// Print one JSON object on stdout.
    #[arg(long)]
    json: bool,
}

#[derive(clap::Args)]
struct AnsArgs {
    /// The world to run in.
    #[arg(long)]
    world: PathBuf,
    /// Runs per strategy, on seeds first-seed, first-seed + 1, ...
    #[arg(long)]
    seeds: u64,
    /// The mission tree; it must have the int blackboard key `fixed_level` (-1 adapts, 0 pins
    /// the sparsest level, 2 the richest).
    #[arg(long, default_value = "trees/adaptive_nav.yaml")]
    tree: PathBuf,
    /// The first seed.
    #[arg(long, default_value_t = 0)]
    first_seed: u64,
    /// Simulated seconds after which a run ends as a timeout.
    #[arg(long, default_value_t = 300.0)]
    max_time: f64,
    /// Start every strategy's runs with blackboard key KEY set to VALUE (repeatable), e.g.
    /// `--set switching_rule=delta`. VALUE is read as a bool, an int, a float or else text, and
    /// must fit the key's type in the tree; `fixed_level` belongs to the strategies.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    set: Vec<String>,
    /// Run only this strategy (repeatable): `ans`, `fixed-minimal` or `fixed-richest`. All three
    /// without it.
    #[arg(long = "strategy", value_name = "NAME")]
    strategy: Vec<String>,
    /// Draw trajectory.png and speed_wodf.png (fig. 4.3) of the first seed into this directory.
    #[arg(long, value_name = "DIR")]
    plot: Option<PathBuf>,
    /// Print one JSON object on stdout.
    #[arg(long)]
    json: bool,
}

#[derive(Subcommand)]
enum LandmarkCommand {
    /// Find the landmark in one image: the ellipse, its distance, signed aspect and bearing.
    Locate(sparta_engine::vision_cli::LocateArgs),
    /// The dissertation's error analysis from the exact projection model (figs. 5.11, 5.12).
    ErrorSurface(sparta_engine::error_surface::ErrorSurfaceArgs),
    /// Score `landmark locate` on synthetic images from the simulator's renderer, by occlusion.
    Suite(sparta_engine::vision_suite::SuiteArgs),
}

#[derive(Subcommand)]
enum LandmarksCommand {
    /// Choose landmark sites for a world's points of interest: few landmarks (Rule 1), each in
    /// sight of another (Rule 2), every point of interest in sight of one (Rule 3). Sites are the
    /// points of interest and the known obstacles' convex corners; two sites see each other when
    /// the line between them is clear and within the detection range.
    Place {
        /// The world file (a floor plan needs `bounds`, `robot`, `obstacles` and
        /// `points_of_interest`).
        world: PathBuf,
        /// `seed`: the dissertation's steps (Steiner subgraph, recursive minimum vertex cuts);
        /// `exact`: the fewest landmarks (Dreyfus–Wagner; up to 12 points of interest);
        /// `approx`: polynomial, within (2 + 4 H_k) of the fewest, for large plans.
        #[arg(long, default_value = "exact", value_parser = ["seed", "exact", "approx"])]
        method: String,
        /// Detection range, metres (default: the robot profile's `landmark.detect_range_m`).
        #[arg(long)]
        range: Option<f64>,
        /// Largest aspect angle at which a landmark on a corner or face counts as seen, degrees
        /// (the vision suite measures up to 60; 90: anywhere in front of its face).
        #[arg(long, default_value_t = 60.0)]
        max_aspect: f64,
        /// Draw the plan, its sight lines and the landmarks into this PNG.
        #[arg(long, value_name = "FILE.png")]
        plot: Option<PathBuf>,
        /// Write a copy of the world file with the placed landmarks added.
        #[arg(long, value_name = "WORLD_OUT.yaml")]
        write_landmarks: Option<PathBuf>,
        /// Print one JSON object on stdout.
        #[arg(long)]
        json: bool,
    },
}

#[derive(Subcommand)]
enum ProfileCommand {
    /// Print a robot profile: every field with its value, unit and where the value came from.
    Show {
        /// A built-in profile name (`sparta`) or the path of a profile file.
        #[arg(value_name = "NAME|PATH")]
        profile: String,
        /// Print one JSON object on stdout.
        #[arg(long)]
        json: bool,
    },
}

#[derive(Subcommand)]
enum WorldCommand {
    /// Load and check a world file: its keys and values, the robot profile, the geometry
    /// (simple polygons, a start clear of obstacles, moving obstacles no faster than V_obs) and
    /// the mission's landmarks.
    Check {
        /// The world file.
        world: PathBuf,
        /// Print one JSON object on stdout.
        #[arg(long)]
        json: bool,
    },
}

#[derive(Subcommand)]
enum TreeCommand {
    /// Print Graphviz DOT of the compiled tree (`| dot -Tsvg > tree.svg`).
    Dot {
        /// The tree file.
        tree: PathBuf,
    },
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match cli.command {
        Command::Check { trees, json } => check(&trees, json),
        Command::Run {
            tree,
            world: Some(world),
            seed,
            max_time,
            realtime,
            log,
            live,
            trace,
            walker_phase,
            json,
            ..
        } => run_world(
            &tree,
            &world,
            seed,
            max_time,
            realtime || live,
            log.as_deref(),
            live,
            trace,
            walker_phase,
            json,
        ),
        Command::Run { log: Some(_), world: None, .. } | Command::Run { live: true, world: None, .. } => {
            err!("error: --log and --live record a simulated run: give --world");
            ExitCode::from(BAD_INPUT)
        }
        Command::Run { walker_phase: sparta_engine::sim_run::WalkerPhase::Random, world: None, .. } => {
            err!("error: --walker-phase places a world's walkers: give --world");
            ExitCode::from(BAD_INPUT)
        }
        Command::Run { tree, world: None, seed, dt, max_time, realtime, trace, json, .. } => {
            run(&tree, seed, dt, max_time, realtime, trace, json)
        }
        Command::Test { files, json } => test(&files, json),
        Command::MapEval { world, at, method, pan_steps, seed, plot, json } => {
            map_eval(&world, &at, &method, pan_steps, seed, plot.as_deref(), json)
        }
        Command::Tree { command: TreeCommand::Dot { tree } } => match load(&tree) {
            Ok(p) => {
                out_raw!("{}", dot::to_dot(&p));
                ExitCode::SUCCESS
            }
            Err(code) => code,
        },
        Command::Leaves { markdown } => {
            let reg = default_registry();
            if markdown {
                out_raw!("{}", reg.reference_markdown());
            } else {
                for spec in reg.specs() {
                    let params: Vec<String> =
                        spec.params.iter().map(|p| format!("{}: {}", p.name, p.ty)).collect();
                    out!("{:<12} {:<9} {}", spec.name, spec.kind.as_str(), params.join(", "));
                }
            }
            ExitCode::SUCCESS
        }
        Command::Bench { samples, json } => {
            let r = bench::run(samples.max(3));
            let sim = bench::sim_realtime_factor(20.0);
            let fusion = bench::fusion_us_per_scan(sparta_behaviors::fusion::Method::UtIr, samples.max(3));
            let wodf = bench::wodf_us(samples.max(3));
            let plan = bench::plan_ms(samples.max(3));
            let place = bench::place_approx_ms(samples.clamp(3, 7));
            let meht = bench::meht_ms(samples.clamp(3, 15));
            let track = bench::track_ms(samples.max(3));
            if json {
                out!(
                    "{}",
                    serde_json::json!({
                        "tick_ns_per_node": r.tick_ns_per_node,
                        "bonsai_tick_ns_per_node": r.bonsai_tick_ns_per_node,
                        "dyn_leaf_tick_ns_per_node": r.dyn_leaf_tick_ns_per_node,
                    "sim_realtime_factor": sim.0,
                    "fusion_us_per_scan": fusion,
                    "wodf_us": wodf,
                    "plan_ms": plan,
                    "place_approx_ms": place.0,
                    "meht_ms": meht.0,
                    "meht_found": meht.1,
                    "track_ms": track.0,
                    "track_found": track.1,
                    "sim_bench_sim_time_s": sim.1,
                    "sim_bench_cycles": sim.2,
                    "sim_bench_contacts": sim.3,
                        "nodes": r.nodes,
                        "samples": r.samples,
                    })
                );
            } else {
                out!(
                    "tick_ns_per_node         {:8.2}  (engine, {}-leaf reactive sequence)",
                    r.tick_ns_per_node,
                    r.nodes
                );
                out!(
                    "bonsai_tick_ns_per_node  {:8.2}  (raw bonsai-bt, same tree)",
                    r.bonsai_tick_ns_per_node
                );
                out!("ratio                    {:8.3}", r.tick_ns_per_node / r.bonsai_tick_ns_per_node);
                out!(
                    "dyn_leaf_tick_ns_per_node {:7.2}  (engine, conditions called through dyn Leaf)",
                    r.dyn_leaf_tick_ns_per_node
                );
                out!("fusion_us_per_scan      {:9.1}  (8 sonar + 8 IR into a 10 × 8 m grid, ut-ir)", fusion);
                out!("wodf_us                 {:9.2}  (eq. 4.11, R_s = 1.5 m, 5 cm cells)", wodf);
                out!("plan_ms                 {:9.2}  (navigate's cost map + A*, 30 × 30 m at 10 cm)", plan);
                out!(
                    "place_approx_ms         {:9.1}  (landmarks place --method approx, 300-corner rack warehouse: {} sites, {} landmarks)",
                    place.0,
                    place.1,
                    place.2
                );
                let found = |f: bool| if f { "found" } else { "NOT found" };
                out!(
                    "meht_ms                 {:9.2}  (locate on a 640×480 frame, f = 800, σ = 4, landmark at 2.5 m, aspect 30°: {}; one thread)",
                    meht.0,
                    found(meht.1)
                );
                out!(
                    "track_ms                {:9.3}  (circle tracking window, frontal landmark at 1.5 m: {})",
                    track.0,
                    found(track.1)
                );
                out!(
                    "sim_realtime_factor     {:9.1}  (20 m drive, all 8 sonars + 8 IR every cycle: {:.1} s simulated, {} cycles, {} contacts)",
                    sim.0,
                    sim.1,
                    sim.2,
                    sim.3
                );
            }
            ExitCode::SUCCESS
        }
        Command::Profile { command: ProfileCommand::Show { profile, json } } => profile_show(&profile, json),
        Command::World { command: WorldCommand::Check { world, json } } => world_check(&world, json),
        Command::Experiment { command: ExperimentCommand::Ans(args) } => experiment_ans(&args),
        Command::Experiment { command: ExperimentCommand::Hybrid(args) } => experiment_hybrid(&args),
        Command::Robot {
            tree,
            world,
            port,
            sensor_port,
            camera_dir,
            camera_device,
            baud,
            flow_control,
            max_time,
            set,
            json,
        } => {
            let overrides: Result<Vec<_>, _> = set.iter().map(|s| experiment::parse_setting(s)).collect();
            let overrides = match overrides {
                Ok(o) => o,
                Err(e) => {
                    err!("error: {e}");
                    return ExitCode::from(BAD_INPUT);
                }
            };
            let spec = |path: &str| sparta_engine::hardware::PortSpec {
                baud,
                flow_control,
                ..sparta_engine::hardware::PortSpec::new(path)
            };
            let opts = sparta_engine::hardware::RobotOptions {
                drive_port: spec(&port),
                sensor_port: sensor_port.as_deref().map(spec),
                camera_dir,
                camera_device,
                max_time_s: max_time,
                overrides,
            };
            robot(&tree, &world, &opts, json)
        }
        Command::SimBoard { world, port, seed, baud, noise, max_time } => {
            sim_board(&world, &port, seed, baud, noise, max_time)
        }
        Command::Report { log, out } => report_log(&log, &out),
        Command::Landmark { command } => match command {
            LandmarkCommand::Locate(args) => sparta_engine::vision_cli::locate(&args),
            LandmarkCommand::ErrorSurface(args) => sparta_engine::error_surface::run(&args),
            LandmarkCommand::Suite(args) => sparta_engine::vision_suite::run(&args),
        },
        Command::Landmarks {
            command: LandmarksCommand::Place { world, method, range, max_aspect, plot, write_landmarks, json },
        } => landmarks_place(
            &world,
            &method,
            range,
            max_aspect,
            plot.as_deref(),
            write_landmarks.as_deref(),
            json,
        ),
    }
}

fn report(diags: &[Diagnostic]) {
    for d in diags {
        err!("{}", d.render());
    }
}

fn load(path: &std::path::Path) -> Result<tree::Program, ExitCode> {
    tree::load_program(path, &default_registry()).map_err(|ds| {
        report(&ds);
        ExitCode::from(BAD_INPUT)
    })
}

fn load_world(path: &std::path::Path) -> Result<world_file::LoadedWorld, ExitCode> {
    world_file::load_world(path).map_err(|ds| {
        report(&ds);
        ExitCode::from(BAD_INPUT)
    })
}

fn check(trees: &[PathBuf], json: bool) -> ExitCode {
    let reg = default_registry();
    let mut results = vec![];
    let mut bad = false;
    for path in trees {
        match tree::check_file(path, &reg) {
            Ok(programs) => {
                if !json {
                    for p in &programs {
                        err!(
                            "{}: `{}` ok ({} nodes, {} leaves, {} blackboard keys)",
                            path.display(),
                            p.main,
                            p.shape.len(),
                            p.leaves.len(),
                            p.layout.len()
                        );
                    }
                }
                results
                    .push(serde_json::json!({"path": path.display().to_string(), "ok": true, "errors": []}));
            }
            Err(ds) => {
                bad = true;
                report(&ds);
                let errors: Vec<_> = ds
                    .iter()
                    .map(|d| serde_json::json!({"path": d.path, "line": d.pos.line, "column": d.pos.col, "message": d.message, "help": d.help}))
                    .collect();
                results.push(
                    serde_json::json!({"path": path.display().to_string(), "ok": false, "errors": errors}),
                );
            }
        }
    }
    if json {
        out!("{}", serde_json::json!({ "ok": !bad, "files": results }));
    }
    if bad { ExitCode::from(BAD_INPUT) } else { ExitCode::SUCCESS }
}

#[allow(clippy::too_many_arguments)]
/// Prints what the tree says on stderr: each leaf's note when it differs from that leaf's last
/// one (a leaf that waits says so once, not every cycle), and with `--trace` every tick in full.
#[derive(Default)]
struct TickPrinter {
    last: std::collections::HashMap<u32, String>,
}

impl TickPrinter {
    fn print(&mut self, program: &tree::Program, t: &sparta_engine::runtime::Trace, trace: bool) {
        for (id, note) in &t.notes {
            if trace || self.last.get(&id.0) != Some(note) {
                err!("[{:8.2} s] {}: {note}", t.now, program.leaf_node(*id).path);
                self.last.insert(id.0, note.clone());
            }
        }
        // A leaf that ticked without a note has stopped saying it: its next note is news.
        for (id, _) in &t.ticked {
            if !t.notes.iter().any(|(n, _)| n == id) {
                self.last.remove(&id.0);
            }
        }
        if trace {
            let ran: Vec<String> = t
                .ticked
                .iter()
                .filter(|(id, _)| !program.leaves[id.0 as usize].hidden)
                .map(|(id, s)| format!("{}={s}", program.leaf_node(*id).path))
                .collect();
            err!(
                "tick {:>5} t={:.3}s {} | {}",
                t.tick,
                t.now,
                t.status.map(|s| s.as_str()).unwrap_or("-"),
                ran.join(" ")
            );
            for id in &t.halted {
                err!("           halted {}", program.leaf_node(*id).path);
            }
        }
    }
}

fn parse_view(text: &str) -> Result<(f64, f64, f64), String> {
    let parts: Vec<&str> = text.split(',').map(str::trim).collect();
    let nums: Vec<f64> =
        parts.iter().filter_map(|p| p.parse::<f64>().ok()).filter(|x| x.is_finite()).collect();
    match (parts.len(), nums.as_slice()) {
        (3, &[x, y, h]) => Ok((x, y, h.to_radians())),
        _ => Err(format!("--at `{text}`: expected X,Y,HEADING_DEG (three numbers)")),
    }
}

#[allow(clippy::too_many_arguments)]
fn map_eval(
    world_path: &std::path::Path,
    at: &[String],
    method: &str,
    pan_steps: usize,
    seed: u64,
    plot: Option<&std::path::Path>,
    json: bool,
) -> ExitCode {
    use sparta_behaviors::fusion::Method;
    let methods: Vec<Method> = match method {
        "all" => vec![Method::Sonar, Method::UtIr, Method::Elfes, Method::Bayes, Method::Himm],
        m => match Method::parse(m) {
            Some(m) => vec![m],
            None => {
                err!("error: unknown method `{m}` (expected ut-ir, sonar, elfes, bayes, himm or all)");
                return ExitCode::from(BAD_INPUT);
            }
        },
    };
    if pan_steps == 0 || pan_steps > 360 {
        err!("error: --pan-steps must be 1 to 360");
        return ExitCode::from(BAD_INPUT);
    }
    let loaded = match load_world(world_path) {
        Ok(w) => w,
        Err(code) => return code,
    };
    let mut views = vec![];
    for text in at {
        match parse_view(text) {
            Ok(v) => match sparta_engine::map_eval::bad_view(&loaded.world, &loaded.profile, v) {
                None => views.push(v),
                Some(why) => {
                    err!("error: --at `{text}`: {why}");
                    return ExitCode::from(BAD_INPUT);
                }
            },
            Err(e) => {
                err!("error: {e}");
                return ExitCode::from(BAD_INPUT);
            }
        }
    }
    let opts = sparta_engine::map_eval::EvalOptions { methods, views, pan_steps, seed, resolution: 0.05 };
    let eval = sparta_engine::map_eval::evaluate(&loaded.world, &loaded.profile, &opts);
    if let Some(p) = plot
        && let Err(e) = sparta_engine::map_eval::plot(p, &eval, &loaded.world.name)
    {
        err!("error: {e}");
        return ExitCode::from(1);
    }
    if json {
        let value = match eval.results.as_slice() {
            [one] => serde_json::to_value(one).unwrap_or_default(),
            many => serde_json::json!({ "methods": many }),
        };
        out!("{value}");
    } else {
        err!("{:<7} {:>6} {:>7} {:>7} {:>7} {:>9}", "method", "δ*", "I(δ*)", "AUC", "Brier", "held-out");
        for r in &eval.results {
            err!(
                "{:<7} {:>6.2} {:>7.4} {:>7} {:>7.4} {:>9}",
                r.method,
                r.best_threshold,
                r.match_index,
                r.roc_auc.map_or("-".into(), |a| format!("{a:.4}")),
                r.brier,
                r.held_out.as_ref().map_or("-".into(), |h| format!("{:.4}", h.held_out_index))
            );
        }
    }
    ExitCode::SUCCESS
}

#[allow(clippy::too_many_arguments)]
fn run_world(
    path: &std::path::Path,
    world: &std::path::Path,
    seed: u64,
    max_time: f64,
    realtime: bool,
    log_to: Option<&std::path::Path>,
    live: bool,
    trace: bool,
    walker_phase: sparta_engine::sim_run::WalkerPhase,
    json: bool,
) -> ExitCode {
    if !(max_time.is_finite() && max_time > 0.0) {
        err!("error: --max-time must be a positive number of seconds");
        return ExitCode::from(BAD_INPUT);
    }
    let program = match load(path) {
        Ok(p) => Arc::new(p),
        Err(code) => return code,
    };
    let loaded = match load_world(world) {
        Ok(w) => w,
        Err(code) => return code,
    };
    let opts = sparta_engine::sim_run::RunOptions {
        realtime,
        walker_phase,
        ..sparta_engine::sim_run::RunOptions::new(seed, max_time)
    };
    let shown = program.clone();
    let mut printer = TickPrinter::default();
    let mut log = if log_to.is_some() || live {
        match sparta_engine::mcap_log::MissionLog::open(log_to, live, &loaded.source.text) {
            Ok(l) => Some(l),
            Err(e) => {
                err!("error: {e}");
                return ExitCode::from(BAD_INPUT);
            }
        }
    } else {
        None
    };
    // Whether the tree drives to the mission's docking pose (it reads `goal_pose`): only then is
    // the final pose against it worth a line of the summary (the JSON always has it).
    let mut docks = false;
    let result = sparta_engine::sim_run::run(program, loaded.world, loaded.profile, &opts, |m, sim| {
        docks = m.blackboard().layout().key("goal_pose").is_some();
        if let Some(l) = log.as_mut() {
            l.record(m, sim);
        }
        printer.print(&shown, m.trace(), trace)
    });
    if let Some(l) = log {
        let end = result.as_ref().map_or(0.0, |r| r.sim_time_s);
        match (l.finish(end, result.as_ref().ok()), log_to) {
            (Ok(()), Some(p)) => err!("wrote {}", p.display()),
            (Ok(()), None) => {}
            (Err(e), _) => err!("error: {e}"),
        }
    }
    let r = match result {
        Ok(r) => r,
        Err(e) => {
            err!("error: {e}");
            return ExitCode::from(BAD_INPUT);
        }
    };
    if json {
        out!("{}", serde_json::to_string(&r).unwrap_or_default());
    } else {
        err!(
            "{}: {} after {} SID cycles, {:.1} s simulated ({:.2} s wall): {:.2} m at {:.2} m/s mean, top {:.2} m/s, {} contacts, min clearance {:.2} m",
            path.display(),
            r.outcome,
            r.sid_cycles,
            r.sim_time_s,
            r.wall_time_s,
            r.distance_m,
            r.mean_speed_mps,
            r.top_speed_mps,
            r.collisions,
            r.min_clearance_m
        );
        if let (true, Some(e), Some(h)) = (docks, r.final_position_error_m, r.final_heading_error_deg) {
            err!("final pose against the docking pose: {e:.2} m, {h:.1}°");
        }
        if let Some(reason) = &r.reason {
            err!("why: {reason}");
        }
    }
    if r.outcome == "success" { ExitCode::SUCCESS } else { ExitCode::from(1) }
}

fn run(
    path: &std::path::Path,
    seed: u64,
    dt: f64,
    max_time: f64,
    realtime: bool,
    trace: bool,
    json: bool,
) -> ExitCode {
    if !(dt.is_finite() && dt > 0.0 && max_time.is_finite() && max_time > 0.0) {
        err!("error: --dt and --max-time must be positive numbers of seconds");
        return ExitCode::from(BAD_INPUT);
    }
    let program = match load(path) {
        Ok(p) => Arc::new(p),
        Err(code) => return code,
    };
    let mut printer = TickPrinter::default();
    let mut mission = match Mission::new(program.clone()) {
        Ok(m) => m,
        Err(e) => {
            err!("error: {e}");
            return ExitCode::from(BAD_INPUT);
        }
    };
    let wall = Instant::now();
    let mut clock: Box<dyn Clock> =
        if realtime { Box::new(WallClock::new()) } else { Box::new(SimClock::new()) };
    let mut last = clock.now();
    let mut status = Status::Running;
    let mut sim_time = 0.0;
    while sim_time < max_time {
        clock.advance(dt);
        let now = clock.now();
        let step = now - last;
        last = now;
        sim_time += step;
        status = mission.tick(step);
        printer.print(&program, mission.trace(), trace);
        if status.is_done() {
            break;
        }
    }
    if !status.is_done() {
        mission.halt_all();
    }
    let outcome = sparta_engine::sim_run::outcome(status);
    if json {
        out!(
            "{}",
            serde_json::json!({
                "outcome": outcome,
                "sim_time_s": sim_time,
                "sid_cycles": mission.ticks(),
                "seed": seed,
                "wall_time_s": wall.elapsed().as_secs_f64(),
                // Filled in once the simulator lands (robot motion, sensing, vision):
                "distance_m": null, "mean_speed_mps": null, "top_speed_mps": null, "collisions": null,
                "min_clearance_m": null, "final_position_error_m": null, "final_heading_error_deg": null,
                "calibrations": null,
            })
        );
    } else {
        err!(
            "{}: {outcome} after {} SID cycles, {:.2} s simulated",
            path.display(),
            mission.ticks(),
            sim_time
        );
    }
    if status == Status::Success { ExitCode::SUCCESS } else { ExitCode::from(1) }
}

fn test(files: &[PathBuf], json: bool) -> ExitCode {
    let reg = default_registry();
    let (mut passed, mut failed) = (0usize, 0usize);
    let mut bad_input = false;
    let mut out = vec![];
    for path in files {
        let file = match testing::load(path, &reg) {
            Ok(f) => f,
            Err(ds) => {
                report(&ds);
                bad_input = true;
                continue;
            }
        };
        for r in file.run() {
            let label = format!("{}::{}", path.display(), r.name);
            if r.passed() {
                passed += 1;
                err!("test {label} ... ok");
            } else {
                failed += 1;
                err!("test {label} ... FAILED");
                for f in &r.failures {
                    err!("    {f}");
                }
            }
            out.push(serde_json::json!({"name": label, "passed": r.passed(), "failures": r.failures, "ticks": r.ticks, "status": r.status.as_str()}));
        }
    }
    if json {
        out!("{}", serde_json::json!({"passed": passed, "failed": failed, "tests": out}));
    }
    err!();
    err!("{passed} passed, {failed} failed");
    if bad_input {
        ExitCode::from(BAD_INPUT)
    } else if failed > 0 {
        ExitCode::from(1)
    } else {
        ExitCode::SUCCESS
    }
}

/// Diagnostics as JSON objects (as `check --json` writes them).
fn diags_json(ds: &[Diagnostic]) -> Vec<serde_json::Value> {
    ds.iter()
        .map(|d| serde_json::json!({"path": d.path, "line": d.pos.line, "column": d.pos.col, "message": d.message, "help": d.help}))
        .collect()
}

/// A profile field's value for people and JSON: counts as whole numbers, angles without the
/// noise of the radian round trip.
fn field_value(info: &sparta_drivers::profile::FieldInfo, v: f64) -> serde_json::Value {
    use sparta_drivers::profile::FieldKind;
    match info.kind {
        FieldKind::Count => serde_json::json!(v as u64),
        FieldKind::Degrees => serde_json::json!((v * 1e9).round() / 1e9),
        FieldKind::Number => serde_json::json!(v),
    }
}

fn profile_show(spec: &str, json: bool) -> ExitCode {
    use sparta_drivers::profile::FIELDS;
    let loaded = match profile_file::load_profile(spec) {
        Ok(p) => p,
        Err(ds) => {
            report(&ds);
            if json {
                out!("{}", serde_json::json!({"ok": false, "errors": diags_json(&ds)}));
            }
            return ExitCode::from(BAD_INPUT);
        }
    };
    let p = &loaded.profile;
    if json {
        let mut root = serde_json::Map::new();
        root.insert("name".into(), p.name.clone().into());
        root.insert("base".into(), loaded.base.clone().into());
        root.insert("file".into(), loaded.file.clone().into());
        let mut fields = vec![];
        for f in FIELDS {
            let value = field_value(f, p.get(f.path).unwrap_or(f64::NAN));
            let mut parts: Vec<&str> = f.path.split('.').collect();
            let leaf = parts.pop().unwrap_or(f.path);
            let mut node = &mut root;
            for part in parts {
                let entry = node.entry(part).or_insert_with(|| serde_json::Value::Object(Default::default()));
                match entry {
                    serde_json::Value::Object(m) => node = m,
                    _ => unreachable!("a field path is never a prefix of another"),
                }
            }
            node.insert(leaf.into(), value.clone());
            fields.push(serde_json::json!({
                "path": f.path, "value": value, "unit": f.unit,
                "source": loaded.source_of(f.path), "doc": f.doc,
            }));
        }
        root.insert("fields".into(), fields.into());
        root.insert("levels".into(), sensing_levels(p).into_iter().map(|l| l.json()).collect());
        out!("{}", serde_json::Value::Object(root));
        return ExitCode::SUCCESS;
    }
    match &loaded.file {
        Some(file) => out!("profile `{}` from {file} (base: {})", p.name, loaded.base),
        None => out!("profile `{}` (built-in)", p.name),
    }
    let rows: Vec<[String; 4]> = FIELDS
        .iter()
        .map(|f| {
            let value = match field_value(f, p.get(f.path).unwrap_or(f64::NAN)) {
                serde_json::Value::Number(n) => n.to_string(),
                other => other.to_string(),
            };
            [f.path.to_owned(), value, f.unit.to_owned(), loaded.source_of(f.path)]
        })
        .collect();
    let w0 = rows.iter().map(|r| r[0].chars().count()).max().unwrap_or(5).max(5);
    let w1 = rows.iter().map(|r| r[1].chars().count()).max().unwrap_or(5).max(5);
    let w2 = rows.iter().map(|r| r[2].chars().count()).max().unwrap_or(4).max(4);
    out!("{:<w0$}  {:>w1$}  {:<w2$}  SOURCE", "FIELD", "VALUE", "UNIT");
    for [path, value, unit, source] in rows {
        let pad = w2.saturating_sub(unit.chars().count());
        out!("{path:<w0$}  {value:>w1$}  {unit}{:pad$}  {source}", "");
    }
    out!("");
    out!("sensor configuration levels (select_level; μ from the timings above, eq. 4.2):");
    for l in sensing_levels(p) {
        out!("  {}", l.line());
    }
    ExitCode::SUCCESS
}

/// One sensor configuration level of a profile, for `profile show`.
struct LevelRow {
    index: usize,
    name: String,
    sonar_mask: u32,
    ir_mask: u32,
    sonars: u32,
    irs: u32,
    mu_s: f64,
}

impl LevelRow {
    fn json(&self) -> serde_json::Value {
        serde_json::json!({
            "level": self.index, "name": self.name, "sonar_mask": self.sonar_mask,
            "ir_mask": self.ir_mask, "sonars": self.sonars, "irs": self.irs, "mu_s": self.mu_s,
        })
    }

    fn line(&self) -> String {
        format!(
            "{} {:<12} sonars {:#010b} ({}), ir {:#010b} ({}), μ = {:.4} s",
            self.index, self.name, self.sonar_mask, self.sonars, self.ir_mask, self.irs, self.mu_s
        )
    }
}

/// The profile's sensor configuration levels with what a cycle of each costs.
fn sensing_levels(p: &sparta_drivers::Profile) -> Vec<LevelRow> {
    use sparta_behaviors::ans::{cycle_time, default_levels};
    default_levels(p)
        .into_iter()
        .enumerate()
        .map(|(index, l)| LevelRow {
            index,
            sonars: l.config.sonars(p),
            irs: l.config.irs(p),
            mu_s: cycle_time(p, &l.config),
            name: l.name,
            sonar_mask: l.config.sonar_mask,
            ir_mask: l.config.ir_mask,
        })
        .collect()
}

fn report_log(log: &std::path::Path, out: &std::path::Path) -> ExitCode {
    let run = match sparta_engine::report::read(log) {
        Ok(r) => r,
        Err(e) => {
            err!("{e}");
            return ExitCode::from(BAD_INPUT);
        }
    };
    if !run.complete {
        err!(
            "{}: the log ends without its summary (the run was cut short): plotting the {} cycles it kept",
            log.display(),
            run.cycles.len()
        );
    }
    match sparta_engine::report::write(&run, out) {
        Ok(files) => {
            for f in files {
                err!("wrote {}", f.display());
            }
            ExitCode::SUCCESS
        }
        Err(e) => {
            err!("{}: {e}", log.display());
            ExitCode::from(1)
        }
    }
}

fn landmarks_place(
    path: &std::path::Path,
    method: &str,
    range: Option<f64>,
    max_aspect_deg: f64,
    plot: Option<&std::path::Path>,
    write_to: Option<&std::path::Path>,
    json: bool,
) -> ExitCode {
    let loaded = match load_world(path) {
        Ok(w) => w,
        Err(code) => return code,
    };
    let range = range.unwrap_or(loaded.profile.landmark_range_m);
    if !(range > 0.0 && range.is_finite()) {
        err!("--range: the detection range must be a positive number of metres, not {range}");
        return ExitCode::from(BAD_INPUT);
    }
    if !(max_aspect_deg > 0.0 && max_aspect_deg <= 90.0) {
        err!("--max-aspect: an angle in (0, 90] degrees, not {max_aspect_deg}");
        return ExitCode::from(BAD_INPUT);
    }
    let sighting = sparta_behaviors::placement::Sighting { range, max_aspect: max_aspect_deg.to_radians() };
    let Some(method) = sparta_behaviors::placement::Method::parse(method) else {
        err!("--method: one of seed, exact, approx");
        return ExitCode::from(BAD_INPUT);
    };
    let world = &loaded.world;
    let placed = match sparta_engine::landmarks::place(world, method, sighting) {
        Ok(p) => p,
        Err(e) => {
            err!("{}: {e}", path.display());
            if json {
                out!("{}", serde_json::json!({"method": method.name(), "error": e}));
            }
            return ExitCode::from(1);
        }
    };
    if let Some(out) = write_to {
        let text = match placed.with_landmarks(world, &loaded.source.text) {
            Ok(t) => t,
            Err(e) => {
                err!("{}: {e}", path.display());
                return ExitCode::from(BAD_INPUT);
            }
        };
        // What is written must load again.
        if let Err(ds) = world_file::world_from_str(out, &text) {
            err!("the world with the landmarks added does not load (a bug: please report it):");
            report(&ds);
            return ExitCode::from(1);
        }
        if let Err(e) = std::fs::write(out, text) {
            err!("cannot write {}: {e}", out.display());
            return ExitCode::from(1);
        }
        err!("wrote {} with {} landmarks added", out.display(), placed.chosen.len());
    }
    if let Some(p) = plot {
        if let Err(e) = placed.plot(world, p) {
            err!("{e}");
            return ExitCode::from(1);
        }
        err!("wrote {}", p.display());
    }
    if json {
        out!("{}", placed.json(world));
    } else {
        out_raw!("{}", placed.text(world));
    }
    ExitCode::SUCCESS
}

fn world_check(path: &std::path::Path, json: bool) -> ExitCode {
    let shown = path.display().to_string();
    let loaded = match world_file::load_world(path) {
        Ok(w) => w,
        Err(ds) => {
            report(&ds);
            if json {
                out!("{}", serde_json::json!({"path": shown, "ok": false, "errors": diags_json(&ds)}));
            }
            return ExitCode::from(BAD_INPUT);
        }
    };
    let w = &loaded.world;
    let start = w.robot.start;
    let (x, y) = (start.translation.vector.x, start.translation.vector.y);
    let heading = (start.rotation.angle().to_degrees() * 1e9).round() / 1e9;
    if json {
        let mission = w.mission.as_ref().map(|m| {
            serde_json::json!({"goal_landmark": m.goal_landmark, "via": m.via, "dock_distance": m.dock_distance})
        });
        out!(
            "{}",
            serde_json::json!({
                "path": shown,
                "ok": true,
                "name": w.name,
                "bounds": {"min": [w.min.x, w.min.y], "max": [w.max.x, w.max.y]},
                "obstacles": w.obstacles.len(),
                "unknown_obstacles": w.unknown_obstacles.len(),
                "moving_obstacles": w.moving_obstacles.len(),
                "landmarks": w.landmarks.iter().map(|l| l.id.as_str()).collect::<Vec<_>>(),
                "points_of_interest": w.points_of_interest.iter().map(|p| p.id.as_str()).collect::<Vec<_>>(),
                "robot": {
                    "profile": w.robot.profile,
                    "start": {"x": x, "y": y, "heading_deg": heading},
                    "radius_m": loaded.profile.drive.robot_radius_m,
                    "odometry_error": loaded.profile.odometry.error_fraction,
                },
                "mission": mission,
                "errors": [],
            })
        );
    } else {
        let mission = match &w.mission {
            Some(m) if m.via.is_empty() => format!("goal {} at {} m", m.goal_landmark, m.dock_distance),
            Some(m) => format!("goal {} via {} at {} m", m.goal_landmark, m.via.join(", "), m.dock_distance),
            None => "no mission".to_owned(),
        };
        err!(
            "{shown}: `{}` ok ({} × {} m, {} obstacles, {} unknown, {} moving, {} landmarks, robot `{}` at ({x}, {y}, {heading}°), {mission})",
            w.name,
            w.max.x - w.min.x,
            w.max.y - w.min.y,
            w.obstacles.len(),
            w.unknown_obstacles.len(),
            w.moving_obstacles.len(),
            w.landmarks.len(),
            w.robot.profile,
        );
    }
    ExitCode::SUCCESS
}

/// Why an experiment's `--seeds`, `--first-seed` and `--max-time` are bad input, if they are.
fn check_runs(seeds: u64, first_seed: u64, max_time: f64) -> Result<(), String> {
    if seeds == 0 {
        return Err("--seeds must be at least 1".into());
    }
    if first_seed.checked_add(seeds).is_none() {
        return Err("--first-seed + --seeds overflows the seed range".into());
    }
    if !(max_time.is_finite() && max_time > 0.0) {
        return Err("--max-time must be a positive number of seconds".into());
    }
    Ok(())
}

/// The tree and world of an experiment, once `check` has vetted the tree's `--set` overrides
/// (replacing them by the values the runs will apply), and its `--plot` directory made; the
/// exit code when any of that is bad input (with the message on stderr).
fn experiment_inputs(
    tree: &std::path::Path,
    world: &std::path::Path,
    plot: Option<&std::path::Path>,
    overrides: &mut Vec<(String, sparta_behaviors::Value)>,
    check: impl Fn(
        &Arc<tree::Program>,
        &[(String, sparta_behaviors::Value)],
    ) -> Result<Vec<(String, sparta_behaviors::Value)>, String>,
) -> Result<(Arc<tree::Program>, world_file::LoadedWorld), ExitCode> {
    let program = Arc::new(load(tree)?);
    *overrides = check(&program, overrides).map_err(|e| {
        err!("{}: {e}", tree.display());
        ExitCode::from(BAD_INPUT)
    })?;
    let loaded = load_world(world)?;
    if let Some(dir) = plot
        && let Err(e) = std::fs::create_dir_all(dir)
    {
        err!("error: --plot {}: cannot create the directory: {e}", dir.display());
        return Err(ExitCode::from(BAD_INPUT));
    }
    Ok((program, loaded))
}

/// The plan of `sparta experiment ans`, or why its flags are bad input.
fn ans_plan(a: &AnsArgs) -> Result<experiment::Plan, String> {
    check_runs(a.seeds, a.first_seed, a.max_time)?;
    let overrides = a.set.iter().map(|s| experiment::parse_override(s)).collect::<Result<_, _>>()?;
    let mut strategies = Vec::new();
    for name in &a.strategy {
        let s = experiment::Strategy::from_name(name).ok_or_else(|| {
            format!("--strategy `{name}`: expected `ans`, `fixed-minimal` or `fixed-richest`")
        })?;
        if strategies.contains(&s) {
            return Err(format!("--strategy {name}: given more than once"));
        }
        strategies.push(s);
    }
    if strategies.is_empty() {
        strategies = experiment::Strategy::ALL.to_vec();
    }
    strategies.sort_by_key(|s| experiment::Strategy::ALL.iter().position(|a| a == s));
    Ok(experiment::Plan {
        strategies,
        first_seed: a.first_seed,
        seeds: a.seeds,
        max_time_s: a.max_time,
        trace_first_seed: a.plot.is_some(),
        overrides,
    })
}

/// A progress bar on stderr for `len` runs (drawn only when stderr is a terminal).
fn progress(len: u64, what: &'static str) -> indicatif::ProgressBar {
    let bar = indicatif::ProgressBar::new(len);
    let template = "{msg} [{bar:40}] {pos}/{len} runs, {elapsed}";
    if let Ok(style) = indicatif::ProgressStyle::with_template(template) {
        bar.set_style(style.progress_chars("=> "));
    }
    bar.set_message(what);
    bar
}

fn experiment_ans(a: &AnsArgs) -> ExitCode {
    let mut plan = match ans_plan(a) {
        Ok(p) => p,
        Err(e) => {
            err!("error: {e}");
            return ExitCode::from(BAD_INPUT);
        }
    };
    let (program, loaded) = match experiment_inputs(
        &a.tree,
        &a.world,
        a.plot.as_deref(),
        &mut plan.overrides,
        experiment::check_tree,
    ) {
        Ok(inputs) => inputs,
        Err(code) => return code,
    };
    let wall = Instant::now();
    let bar = progress(plan.seeds * plan.strategies.len() as u64, "experiment ans");
    let trials = experiment::run_trials(&program, &loaded.world, &loaded.profile, &plan, || bar.inc(1));
    bar.finish_and_clear();
    let trials = match trials {
        Ok(t) => t,
        Err(e) => {
            err!("error: {e}");
            return ExitCode::from(BAD_INPUT);
        }
    };
    let top = loaded.profile.drive.top_speed_mps;
    let strategies = experiment::summarize(&trials, top);
    let set: String = plan.overrides.iter().map(|(k, v)| format!(", {k} = {v}")).collect();
    err!(
        "{}: {} runs per strategy (seeds {}..={}{set}), {} runs in {:.1} s",
        a.world.display(),
        plan.seeds,
        plan.first_seed,
        plan.first_seed + (plan.seeds - 1),
        trials.len(),
        wall.elapsed().as_secs_f64()
    );
    err!("{}", experiment::table(&strategies));
    if let Some(failed) = experiment::failures_text(&strategies) {
        err!("\nruns that did not succeed:\n{failed}");
    }
    if let Some(dir) = &a.plot {
        if let Err(e) = experiment::plot(dir, &loaded.world, &loaded.profile, &trials) {
            err!("error: {e}");
            return ExitCode::from(1);
        }
        err!("plots: {}, {}", dir.join("trajectory.png").display(), dir.join("speed_wodf.png").display());
    }
    if a.json {
        let result = experiment::Experiment {
            world: loaded.world.name.clone(),
            seeds: plan.seeds,
            first_seed: plan.first_seed,
            max_time_s: plan.max_time_s,
            top_speed_mps: top,
            overrides: experiment::overrides_json(&plan.overrides),
            strategies,
        };
        out!("{}", serde_json::to_string(&result).unwrap_or_default());
    }
    ExitCode::SUCCESS
}

/// The plan of `sparta experiment hybrid`, or why its flags are bad input.
fn hybrid_plan(a: &HybridArgs) -> Result<sparta_engine::hybrid_experiment::Plan, String> {
    check_runs(a.seeds, a.first_seed, a.max_time)?;
    if let Some(e) = a.odometry_error
        && !(e.is_finite() && (0.0..1.0).contains(&e))
    {
        return Err(format!("--odometry-error {e}: expected a fraction of the distance driven, 0 ≤ e < 1"));
    }
    let overrides = a.set.iter().map(|s| experiment::parse_setting(s)).collect::<Result<_, _>>()?;
    Ok(sparta_engine::hybrid_experiment::Plan {
        first_seed: a.first_seed,
        seeds: a.seeds,
        max_time_s: a.max_time,
        odometry_error: a.odometry_error,
        overrides,
        trace_first_seed: a.plot.is_some(),
        walker_phase: a.walker_phase,
    })
}

fn experiment_hybrid(a: &HybridArgs) -> ExitCode {
    use sparta_engine::hybrid_experiment as hybrid;
    let mut plan = match hybrid_plan(a) {
        Ok(p) => p,
        Err(e) => {
            err!("error: {e}");
            return ExitCode::from(BAD_INPUT);
        }
    };
    let (program, loaded) = match experiment_inputs(
        &a.tree,
        &a.world,
        a.plot.as_deref(),
        &mut plan.overrides,
        experiment::check_overrides,
    ) {
        Ok(inputs) => inputs,
        Err(code) => return code,
    };
    if loaded.world.mission.is_none() {
        err!("error: {}: the world has no `mission`, so there is nothing to dock at", a.world.display());
        return ExitCode::from(BAD_INPUT);
    }
    let wall = Instant::now();
    let bar = progress(plan.seeds, "experiment hybrid");
    let world = hybrid::world_for(&loaded.world, &plan);
    let trials = hybrid::run_trials(&program, &world, &loaded.profile, &plan, || bar.inc(1));
    bar.finish_and_clear();
    let trials = match trials {
        Ok(t) => t,
        Err(e) => {
            err!("error: {e}");
            return ExitCode::from(BAD_INPUT);
        }
    };
    let odometry_error = world.robot.odometry_error.unwrap_or(loaded.profile.odometry.error_fraction);
    let summary = hybrid::summarize(&trials);
    let mut set: String = plan.overrides.iter().map(|(k, v)| format!(", {k} = {v}")).collect();
    if plan.walker_phase == sparta_engine::sim_run::WalkerPhase::Random {
        set += ", walkers starting at random";
    }
    err!(
        "{}: {} runs (seeds {}..={}, odometry error {odometry_error}{set}) in {:.1} s",
        a.world.display(),
        plan.seeds,
        plan.first_seed,
        plan.first_seed + (plan.seeds - 1),
        wall.elapsed().as_secs_f64()
    );
    err!("{}", hybrid::table(&loaded.world.name, &summary));
    if let Some(line) = hybrid::walker_contacts_text(&summary) {
        err!("{line}");
    }
    if let Some(failed) = experiment::failed_runs_text(summary.failures.iter().map(|f| ("hybrid", f))) {
        err!("\nruns that did not succeed:\n{failed}");
    }
    if let Some(dir) = &a.plot {
        let path = dir.join("hybrid_plan.png");
        if let Err(e) = hybrid::plot(&path, &world, &loaded.profile, &trials) {
            err!("error: {e}");
            return ExitCode::from(1);
        }
        err!(
            "\nplanned legs (fig. 6.1):\n{}",
            hybrid::legs_text(&hybrid::planned_legs(&world, &loaded.profile))
        );
        err!("plot: {}", path.display());
    }
    if a.json {
        let result = hybrid::Experiment {
            world: loaded.world.name.clone(),
            seeds: plan.seeds,
            first_seed: plan.first_seed,
            max_time_s: plan.max_time_s,
            odometry_error,
            overrides: experiment::overrides_json(&plan.overrides),
            walker_phase: plan.walker_phase,
            runs: hybrid::rows(&trials),
            summary,
        };
        out!("{}", serde_json::to_string(&result).unwrap_or_default());
    }
    ExitCode::SUCCESS
}

/// `sparta robot`: the tree on a PROTOCOL.md robot.
fn robot(
    tree_path: &std::path::Path,
    world: &std::path::Path,
    opts: &sparta_engine::hardware::RobotOptions,
    json: bool,
) -> ExitCode {
    use sparta_engine::hardware::{ConnectError, connect, run_robot};
    if !(opts.max_time_s.is_finite() && opts.max_time_s > 0.0) {
        err!("error: --max-time must be a positive number of seconds");
        return ExitCode::from(BAD_INPUT);
    }
    let program = match load(tree_path) {
        Ok(p) => Arc::new(p),
        Err(code) => return code,
    };
    let loaded = match load_world(world) {
        Ok(w) => w,
        Err(code) => return code,
    };
    let mut robot = match connect(&loaded.world, &loaded.profile, opts) {
        Ok(r) => r,
        Err(ConnectError::Setup(e)) => {
            err!("error: {e}");
            return ExitCode::from(BAD_INPUT);
        }
        Err(ConnectError::Board(e)) => {
            err!("{}: cannot start: {e}", tree_path.display());
            return ExitCode::FAILURE;
        }
    };
    let r = match run_robot(program, &loaded.world, &mut robot, opts) {
        Ok(r) => r,
        Err(e) => {
            err!("error: {e}");
            return ExitCode::from(BAD_INPUT);
        }
    };
    if json {
        out!("{}", serde_json::to_string(&r).unwrap_or_default());
    } else {
        let bad: u64 = r.links.iter().map(|l| l.bad_frames).sum();
        let resent: u64 = r.links.iter().map(|l| l.resent).sum();
        err!(
            "{}: {} after {} SID cycles, {:.1} s (cycles {}): {:.2} m by odometry at {:.2} m/s mean, {} bumper stops; link: {} requests resent, {} bad frames dropped",
            tree_path.display(),
            r.outcome,
            r.sid_cycles,
            r.wall_time_s,
            match (r.median_cycle_s, r.max_cycle_s) {
                (Some(m), Some(x)) => format!("{:.0} ms median, {:.0} ms longest", m * 1e3, x * 1e3),
                _ => "too few to say".to_owned(),
            },
            r.distance_m,
            r.mean_speed_mps,
            r.collisions,
            resent,
            bad
        );
    }
    match &r.reason {
        None => ExitCode::SUCCESS,
        Some(why) => {
            err!("{}: {}: {why}", tree_path.display(), r.outcome);
            ExitCode::FAILURE
        }
    }
}

/// `sparta sim-board`: the simulator as a PROTOCOL.md board.
fn sim_board(
    world: &std::path::Path,
    port: &str,
    seed: u64,
    baud: u32,
    noise: f64,
    max_time: Option<f64>,
) -> ExitCode {
    use sparta_engine::hardware::{BoardPort, PortSpec, serve_board};
    if !(0.0..0.5).contains(&noise) {
        err!("error: --noise must be a fraction of bytes from 0 to 0.5");
        return ExitCode::from(BAD_INPUT);
    }
    if max_time.is_some_and(|t| !(t.is_finite() && t > 0.0)) {
        err!("error: --max-time must be a positive number of seconds");
        return ExitCode::from(BAD_INPUT);
    }
    let loaded = match load_world(world) {
        Ok(w) => w,
        Err(code) => return code,
    };
    let where_ = if port == "pty" {
        BoardPort::Pty
    } else {
        BoardPort::Device(PortSpec { baud, ..PortSpec::new(port) })
    };
    let board = match serve_board(loaded.world, loaded.profile, seed, where_, noise) {
        Ok(b) => b,
        Err(e) => {
            err!("error: {e}");
            return ExitCode::from(BAD_INPUT);
        }
    };
    if port == "pty" {
        out!("{}", board.robot_path);
    }
    err!(
        "serving {} on {} (PROTOCOL.md v1){}",
        world.display(),
        board.robot_path,
        if noise > 0.0 { format!(", damaging {:.1} % of bytes", noise * 100.0) } else { String::new() }
    );
    if let Some(t) = max_time {
        let control = board.control.clone();
        std::thread::spawn(move || {
            std::thread::sleep(std::time::Duration::from_secs_f64(t));
            control.stop.store(true, std::sync::atomic::Ordering::Relaxed);
        });
    }
    match board.join() {
        Ok(board) => {
            err!("{}", sparta_engine::hardware::board_summary(&board));
            ExitCode::SUCCESS
        }
        Err(e) => {
            err!("error: {e}");
            ExitCode::FAILURE
        }
    }
}
