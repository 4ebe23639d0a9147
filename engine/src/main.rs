//! `sparta`: check, run, test and draw mission trees; benchmark the engine.

use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::Arc;
use std::time::Instant;

use clap::{Parser, Subcommand};
use sparta_behaviors::Status;
use sparta_drivers::{Clock, SimClock, WallClock};
use sparta_engine::diag::Diagnostic;
use sparta_engine::runtime::Mission;
use sparta_engine::{bench, default_registry, dot, testing, tree};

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
        /// Seed for everything random in the run.
        #[arg(long, default_value_t = 0)]
        seed: u64,
        /// Seconds per SID cycle (one tick).
        #[arg(long, default_value_t = 0.1)]
        dt: f64,
        /// Stop with outcome "timeout" after this many simulated seconds.
        #[arg(long, default_value_t = 600.0)]
        max_time: f64,
        /// Pace the run to the wall clock.
        #[arg(long)]
        realtime: bool,
        /// Print the trace of every tick on stderr.
        #[arg(long)]
        trace: bool,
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
        Command::Run { tree, seed, dt, max_time, realtime, trace, json } => {
            run(&tree, seed, dt, max_time, realtime, trace, json)
        }
        Command::Test { files, json } => test(&files, json),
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
            if json {
                out!(
                    "{}",
                    serde_json::json!({
                        "tick_ns_per_node": r.tick_ns_per_node,
                        "bonsai_tick_ns_per_node": r.bonsai_tick_ns_per_node,
                        "dyn_leaf_tick_ns_per_node": r.dyn_leaf_tick_ns_per_node,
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
            }
            ExitCode::SUCCESS
        }
    }
}

const BAD_INPUT: u8 = 2;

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
        let t = mission.trace();
        for (id, note) in &t.notes {
            err!("[{:8.2} s] {}: {note}", t.now, program.leaf_node(*id).path);
        }
        if trace {
            let ran: Vec<String> =
                t.ticked.iter().map(|(id, s)| format!("{}={s}", program.leaf_node(*id).path)).collect();
            err!(
                "tick {:>5} t={:.2}s {} | {}",
                t.tick,
                t.now,
                t.status.map(|s| s.as_str()).unwrap_or("-"),
                ran.join(" ")
            );
            for id in &t.halted {
                err!("           halted {}", program.leaf_node(*id).path);
            }
        }
        if status.is_done() {
            break;
        }
    }
    if !status.is_done() {
        mission.halt_all();
    }
    let outcome = match status {
        Status::Success => "success",
        Status::Failure => "failure",
        Status::Running => "timeout",
    };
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
