//! Execution semantics of the tree format, tick by tick: memory and reactivity of composites,
//! parallel and timeout races, loops, decorators, subtrees, and the halting rules of
//! `sparta_engine::runtime` (every abandoned running leaf is halted exactly once).
//!
//! Leaves whose ticks and halts matter are replaced by [`Probe`]s through
//! `Mission::with_leaves`; every expected number below is computed by hand in the comments.

use std::path::Path;
use std::sync::Arc;
use std::sync::atomic::{AtomicUsize, Ordering::SeqCst};

use sparta_behaviors::{Leaf, Status, TickCtx, Value};
use sparta_engine::runtime::Mission;
use sparta_engine::tree::{NodeId, Program, program_from_str};

use Status::{Failure, Running, Success};

/// The tick length used throughout (seconds).
const DT: f64 = 0.1;

// ---------------------------------------------------------------------------------------------
// Helpers
// ---------------------------------------------------------------------------------------------

/// Compile `yaml` against the core leaves, panicking with the rendered diagnostics.
fn compile(yaml: &str) -> Arc<Program> {
    let reg = sparta_engine::default_registry();
    match program_from_str(Path::new("t.yaml"), yaml, &reg) {
        Ok(p) => Arc::new(p),
        Err(d) => {
            panic!("tree does not compile:\n{}", d.iter().map(|x| x.render()).collect::<Vec<_>>().join("\n"))
        }
    }
}

/// What a probe saw, shared between the probe (or all copies of it) and the test.
#[derive(Debug, Default)]
struct Counts {
    ticks: AtomicUsize,
    halts: AtomicUsize,
    /// Ticks with `resumed == false`: fresh starts.
    starts: AtomicUsize,
}

impl Counts {
    fn ticks(&self) -> usize {
        self.ticks.load(SeqCst)
    }
    fn halts(&self) -> usize {
        self.halts.load(SeqCst)
    }
    fn starts(&self) -> usize {
        self.starts.load(SeqCst)
    }
}

/// A test leaf following `script`, the statuses of one run: a fresh start (`resumed == false`)
/// returns `script[0]`, each resumed tick the next entry, and the last entry repeats. Ticks,
/// fresh starts and halts are counted in [`Counts`], shared by every copy of the probe.
struct Probe {
    counts: Arc<Counts>,
    script: &'static [Status],
    step: usize,
}

impl Leaf for Probe {
    fn tick(&mut self, ctx: &mut TickCtx<'_>) -> Status {
        self.counts.ticks.fetch_add(1, SeqCst);
        if ctx.resumed {
            self.step += 1;
        } else {
            self.counts.starts.fetch_add(1, SeqCst);
            self.step = 0;
        }
        self.script[self.step.min(self.script.len() - 1)]
    }

    fn halt(&mut self, _robot: Option<&mut dyn sparta_drivers::Robot>) {
        self.counts.halts.fetch_add(1, SeqCst);
    }
}

/// The last path segment of a node (`flaky#2` for the second copy made by `retry`).
fn segment(path: &str) -> &str {
    path.rsplit('/').next().unwrap_or(path)
}

/// A mission over `yaml` where leaves are replaced by [`Probe`]s: a probe `name` stands for every
/// (non-hidden) leaf whose path ends in `name` and for its `retry`/`repeat` copies (`name#2`, …),
/// unless a probe names that copy itself. The counts come back in the order given.
fn probed<const N: usize>(yaml: &str, probes: [(&str, &'static [Status]); N]) -> (Mission, [Arc<Counts>; N]) {
    let program = compile(yaml);
    let counts: [Arc<Counts>; N] = std::array::from_fn(|_| Arc::default());
    let mut used = [false; N];
    let shape = program.clone();
    let m = Mission::with_leaves(program, |_, slot| {
        if slot.hidden {
            return None;
        }
        let seg = segment(&shape.shape[slot.node].path);
        let base = seg.split('#').next().unwrap_or(seg);
        let i = probes
            .iter()
            .position(|(p, _)| *p == seg)
            .or_else(|| probes.iter().position(|(p, _)| *p == base))?;
        used[i] = true;
        Some(Box::new(Probe { counts: counts[i].clone(), script: probes[i].1, step: 0 }))
    })
    .expect("mission builds");
    for (i, (name, _)) in probes.iter().enumerate() {
        assert!(used[i], "no leaf named `{name}` in the tree");
    }
    (m, counts)
}

/// A mission over `yaml` with the real leaves.
fn mission(yaml: &str) -> Mission {
    probed(yaml, []).0
}

/// Tick until the root finishes; returns the final status and the tick it finished at.
fn run_to_end(m: &mut Mission, max_ticks: u64) -> (Status, u64) {
    for _ in 0..max_ticks {
        let s = m.tick(DT);
        if s.is_done() {
            return (s, m.ticks());
        }
    }
    panic!("still running after {max_ticks} ticks");
}

/// Tick `n` times, asserting the root keeps running.
fn tick_running(m: &mut Mission, n: usize) {
    for _ in 0..n {
        assert_eq!(m.tick(DT), Running, "tick {} should keep the tree running", m.ticks());
    }
}

fn int(m: &Mission, key: &str) -> Option<i64> {
    m.blackboard().get_by_name(key).and_then(Value::as_i64)
}

fn set_bool(m: &mut Mission, key: &str, value: bool) {
    assert!(m.blackboard_mut().set_by_name(key, Value::Bool(value)), "no key `{key}`");
}

/// Paths of the leaves halted at the last tick.
fn halted(m: &Mission) -> Vec<String> {
    m.trace().halted.iter().map(|&id| m.program().leaf_node(id).path.clone()).collect()
}

/// Paths of the leaves ticked at the last tick, in order.
fn ticked(m: &Mission) -> Vec<String> {
    m.trace().ticked.iter().map(|&(id, _)| m.program().leaf_node(id).path.clone()).collect()
}

/// The shape node at `path`.
fn node(m: &Mission, path: &str) -> NodeId {
    m.program().shape.iter().position(|n| n.path == path).unwrap_or_else(|| {
        let all: Vec<&str> = m.program().shape.iter().map(|n| n.path.as_str()).collect();
        panic!("no node `{path}`; nodes: {all:?}")
    })
}

// ---------------------------------------------------------------------------------------------
// Sequences and fallbacks: memory and reactivity
// ---------------------------------------------------------------------------------------------

#[test]
fn sequence_keeps_its_place_across_ticks() {
    let mut m = mission(
        r#"
trees:
  main:
    sequence:
      - {action: increment, with: {key: a}}
      - {wait: 0.2}
      - {action: increment, with: {key: b}}
"#,
    );
    // Tick 1: a = 1, the wait starts (elapsed 0). Tick 2: elapsed 0.1. Tick 3: elapsed 0.2 ≥ 0.2,
    // so the wait succeeds and b = 1 in the same tick.
    assert_eq!(m.tick(DT), Running);
    assert_eq!((int(&m, "a"), int(&m, "b")), (Some(1), None));
    assert_eq!(m.tick(DT), Running);
    assert_eq!(ticked(&m), ["main/wait"], "the sequence resumes at the wait, not at the start");
    assert_eq!((int(&m, "a"), int(&m, "b")), (Some(1), None));
    assert_eq!(m.tick(DT), Success);
    assert_eq!(m.ticks(), 3);
    assert_eq!((int(&m, "a"), int(&m, "b")), (Some(1), Some(1)));
}

#[test]
fn reactive_sequence_rechecks_its_condition_every_tick_and_halts_the_running_child_once() {
    let (mut m, [work]) = probed(
        r#"
blackboard: {go: true}
trees:
  main:
    reactive_sequence:
      - {check: "go", name: gate}
      - {action: running, name: work}
"#,
        [("work", &[Running])],
    );
    for t in 1..=3 {
        assert_eq!(m.tick(DT), Running);
        assert_eq!(ticked(&m), ["main/gate", "main/work"], "tick {t}: the check runs every tick");
    }
    assert_eq!((work.ticks(), work.starts(), work.halts()), (3, 1, 0), "started once, resumed twice");

    set_bool(&mut m, "go", false);
    assert_eq!(m.tick(DT), Failure);
    assert_eq!(ticked(&m), ["main/gate"]);
    assert_eq!(halted(&m), ["main/work"]);
    assert_eq!((work.ticks(), work.halts()), (3, 1));

    // Finished: nothing runs or halts any more.
    assert_eq!(m.tick(DT), Failure);
    assert_eq!((work.ticks(), work.halts()), (3, 1));
}

#[test]
fn reactive_fallback_won_by_its_first_child_halts_the_running_action_once() {
    // The fallback sits in a sequence so that the mission goes on after it succeeds.
    let (mut m, [cruise, after]) = probed(
        r#"
blackboard: {stop_now: false}
trees:
  main:
    sequence:
      - reactive_fallback:
          - check: "stop_now"
          - {action: running, name: cruise}
      - {action: running, name: after}
"#,
        [("cruise", &[Running]), ("after", &[Running])],
    );
    tick_running(&mut m, 3);
    assert_eq!((cruise.ticks(), cruise.halts()), (3, 0));

    set_bool(&mut m, "stop_now", true);
    assert_eq!(m.tick(DT), Running);
    // Tick 4: the check succeeds, the fallback succeeds, the sequence moves on to `after`.
    assert_eq!(ticked(&m), ["main/reactive_fallback/check", "main/after"]);
    assert_eq!(halted(&m), ["main/reactive_fallback/cruise"]);
    assert_eq!((cruise.ticks(), cruise.halts()), (3, 1));

    set_bool(&mut m, "stop_now", false);
    for _ in 0..5 {
        assert_eq!(m.tick(DT), Running);
        assert!(halted(&m).is_empty(), "tick {}: nothing else is halted", m.ticks());
    }
    assert_eq!((cruise.ticks(), cruise.halts()), (3, 1));
    assert_eq!((after.ticks(), after.starts(), after.halts()), (6, 1, 0));
}

#[test]
fn reactive_fallback_preemption_back_and_forth_halts_each_action_once_and_restarts_it_fresh() {
    let (mut m, [brake, cruise]) = probed(
        r#"
blackboard: {obstacle: false}
trees:
  main:
    reactive_fallback:
      - reactive_sequence:
          - check: "obstacle"
          - {action: running, name: brake}
      - {action: running, name: cruise}
"#,
        [("brake", &[Running]), ("cruise", &[Running])],
    );
    tick_running(&mut m, 2);
    assert_eq!((cruise.ticks(), cruise.starts(), brake.ticks()), (2, 1, 0));

    // Preempt cruise: brake takes over at tick 3, cruise (not ticked) is halted at that tick.
    set_bool(&mut m, "obstacle", true);
    tick_running(&mut m, 1);
    assert_eq!(halted(&m), ["main/cruise"]);
    tick_running(&mut m, 2);
    assert!(halted(&m).is_empty());
    assert_eq!((cruise.halts(), brake.ticks(), brake.starts(), brake.halts()), (1, 3, 1, 0));

    // And back: brake is halted at tick 6, cruise starts afresh (not resumed).
    set_bool(&mut m, "obstacle", false);
    tick_running(&mut m, 1);
    assert_eq!(halted(&m), ["main/reactive_sequence/brake"]);
    tick_running(&mut m, 2);
    assert_eq!((brake.ticks(), brake.halts()), (3, 1));
    assert_eq!((cruise.ticks(), cruise.starts(), cruise.halts()), (5, 2, 1));
}

// ---------------------------------------------------------------------------------------------
// Parallel and timeout (races)
// ---------------------------------------------------------------------------------------------

/// `sequence: [parallel(policy) [first, second], after]`, ticked until the parallel is decided
/// at tick 3 and for three ticks more. Returns the counts of (first, second, after) and the
/// paths halted at tick 3.
fn race_in_sequence(
    policy: &str,
    composite: &str,
    first: &'static [Status],
    second: &'static [Status],
) -> ([Arc<Counts>; 3], Vec<String>) {
    let yaml = format!(
        r#"
trees:
  main:
    {composite}:
      - parallel:
          - {{action: running, name: first}}
          - {{action: running, name: second}}
        policy: {policy}
      - {{action: running, name: after}}
"#
    );
    let (mut m, counts) = probed(&yaml, [("first", first), ("second", second), ("after", &[Running])]);
    tick_running(&mut m, 2);
    assert_eq!(counts[2].ticks(), 0, "the parallel is undecided for two ticks");
    tick_running(&mut m, 1);
    assert_eq!(counts[2].ticks(), 1, "tick 3 decides the parallel and moves on");
    let at_decision = halted(&m);
    tick_running(&mut m, 3);
    assert!(halted(&m).is_empty());
    (counts, at_decision)
}

const RUN_RUN_SUCCEED: &[Status] = &[Running, Running, Success];
const RUN_RUN_FAIL: &[Status] = &[Running, Running, Failure];

#[test]
fn parallel_any_halts_the_sibling_that_ran_at_the_tick_another_succeeded() {
    // Rule 2: `first` is ticked at tick 3 (returns running), then `second` succeeds.
    let ([first, second, _], halted_now) = race_in_sequence("any", "sequence", &[Running], RUN_RUN_SUCCEED);
    assert_eq!(halted_now, ["main/parallel/first"]);
    assert_eq!((first.ticks(), first.halts()), (3, 1));
    assert_eq!((second.ticks(), second.halts()), (3, 0));
}

#[test]
fn parallel_any_halts_the_sibling_it_stopped_ticking_when_another_succeeded() {
    // Rule 1: `first` succeeds at tick 3, so `second` is not ticked at all at that tick.
    let ([first, second, _], halted_now) = race_in_sequence("any", "sequence", RUN_RUN_SUCCEED, &[Running]);
    assert_eq!(halted_now, ["main/parallel/second"]);
    assert_eq!((first.ticks(), first.halts()), (3, 0));
    assert_eq!((second.ticks(), second.halts()), (2, 1));
}

#[test]
fn parallel_all_failure_halts_the_running_sibling_at_that_tick() {
    let ([first, second, _], halted_now) = race_in_sequence("all", "fallback", &[Running], RUN_RUN_FAIL);
    assert_eq!(halted_now, ["main/parallel/first"]);
    assert_eq!((first.ticks(), first.halts()), (3, 1));
    assert_eq!((second.ticks(), second.halts()), (3, 0));
}

/// Ticks at which `timeout: 0.5` fails with dt = 0.1: the deadline starts at tick 1 (elapsed 0)
/// and adds 0.1 per later tick, so it reaches 0.5 at tick 6.
const TIMEOUT_TICK: u64 = 6;

fn assert_timed_out(m: &Mission, slow: &Counts) {
    assert_eq!(m.ticks(), TIMEOUT_TICK);
    assert!(
        halted(m).iter().any(|p| p.ends_with("/slow")),
        "slow halted at the timeout tick: {:?}",
        halted(m)
    );
    assert_eq!((slow.ticks(), slow.halts()), (TIMEOUT_TICK as usize, 1));
    let notes: Vec<&str> = m.trace().notes.iter().map(|(_, n)| n.as_str()).collect();
    assert!(notes.iter().any(|n| n.contains("timed out")), "notes: {notes:?}");
}

#[test]
fn timeout_fails_after_its_duration_and_halts_its_child_once() {
    let (mut m, [slow]) = probed(
        r#"
trees:
  main:
    timeout: 0.5
    do: {action: running, name: slow}
"#,
        [("slow", &[Running])],
    );
    assert_eq!(run_to_end(&mut m, 20), (Failure, TIMEOUT_TICK));
    assert_timed_out(&m, &slow);
    assert_eq!(m.tick(DT), Failure);
    assert_eq!(slow.halts(), 1);
}

#[test]
fn timeout_halts_its_child_at_the_deadline_even_when_the_mission_goes_on() {
    let (mut m, [slow, recover]) = probed(
        r#"
trees:
  main:
    fallback:
      - timeout: 0.5
        do: {action: running, name: slow}
      - {action: running, name: recover}
"#,
        [("slow", &[Running]), ("recover", &[Running])],
    );
    tick_running(&mut m, TIMEOUT_TICK as usize);
    assert_timed_out(&m, &slow);
    assert_eq!(recover.ticks(), 1, "the fallback moves on at the timeout tick");
    tick_running(&mut m, 3);
    assert_eq!((slow.ticks(), slow.halts(), recover.ticks()), (TIMEOUT_TICK as usize, 1, 4));
}

#[test]
fn timeout_still_fires_under_a_reactive_sequence() {
    let (mut m, [slow]) = probed(
        r#"
blackboard: {ok: true}
trees:
  main:
    reactive_sequence:
      - check: "ok"
      - timeout: 0.5
        do: {action: running, name: slow}
"#,
        [("slow", &[Running])],
    );
    assert_eq!(run_to_end(&mut m, 20), (Failure, TIMEOUT_TICK));
    assert_timed_out(&m, &slow);
    assert_eq!(slow.starts(), 1, "slow kept running across the reactive re-walks");
}

#[test]
fn wait_under_a_reactive_parent_finishes() {
    let mut m = mission(
        r#"
blackboard: {ok: true}
trees:
  main:
    reactive_sequence:
      - check: "ok"
      - {wait: 0.3}
      - {action: increment, with: {key: done}}
"#,
    );
    // Elapsed after ticks 1‥4: 0, 0.1, 0.2, 0.3(0000000000000004) ≥ 0.3 → done at tick 4.
    assert_eq!(run_to_end(&mut m, 20), (Success, 4));
    assert_eq!(int(&m, "done"), Some(1));
}

// ---------------------------------------------------------------------------------------------
// Loops
// ---------------------------------------------------------------------------------------------

#[test]
fn while_with_an_instant_body_takes_one_tick_per_iteration() {
    let mut m = mission(
        r#"
blackboard: {count: 0}
trees:
  main:
    while: "count < 3"
    do: {action: increment, with: {key: count}}
"#,
    );
    // The condition is checked at the start of each tick; each iteration ends at a tick boundary.
    // Ticks 1‥3 run one iteration each (n = 1, 2, 3); tick 4 finds n < 3 false and succeeds.
    for (t, n) in [(1, 1), (2, 2), (3, 3)] {
        assert_eq!(m.tick(DT), Running, "tick {t}");
        assert_eq!(int(&m, "count"), Some(n), "tick {t}");
    }
    assert_eq!(m.tick(DT), Success);
    assert_eq!((m.ticks(), int(&m, "count")), (4, Some(3)));
}

#[test]
fn while_halts_its_running_body_when_the_condition_turns_false() {
    let (mut m, [work]) = probed(
        r#"
blackboard: {go: true}
trees:
  main:
    while: "go"
    do: {action: running, name: work}
"#,
        [("work", &[Running])],
    );
    tick_running(&mut m, 3);
    assert_eq!((work.ticks(), work.starts(), work.halts()), (3, 1, 0));
    set_bool(&mut m, "go", false);
    assert_eq!(m.tick(DT), Success);
    assert_eq!(halted(&m), ["main/work"]);
    assert_eq!((work.ticks(), work.halts()), (3, 1));
}

#[test]
fn retry_fails_after_all_attempts() {
    let (mut m, [flaky]) = probed(
        r#"
trees:
  main:
    retry: 3
    do: {action: fail, name: flaky}
"#,
        [("flaky", &[Failure])],
    );
    // Three copies tried one after the other in the same tick.
    assert_eq!(run_to_end(&mut m, 5), (Failure, 1));
    assert_eq!(ticked(&m), ["main/flaky", "main/flaky#2", "main/flaky#3"]);
    assert_eq!((flaky.ticks(), flaky.starts()), (3, 3));
}

#[test]
fn retry_succeeds_when_the_second_attempt_succeeds() {
    let (mut m, [first, second, third]) = probed(
        r#"
trees:
  main:
    retry: 3
    do: {action: fail, name: flaky}
"#,
        [("flaky", &[Running, Failure]), ("flaky#2", &[Success]), ("flaky#3", &[Success])],
    );
    // Tick 1: attempt 1 runs. Tick 2: attempt 1 fails, attempt 2 starts and succeeds at once.
    assert_eq!(run_to_end(&mut m, 5), (Success, 2));
    assert_eq!(ticked(&m), ["main/flaky", "main/flaky#2"]);
    assert_eq!((first.ticks(), first.starts(), first.halts()), (2, 1, 0));
    assert_eq!((second.ticks(), third.ticks()), (1, 0));
}

#[test]
fn repeat_n_runs_its_child_n_times() {
    let mut m = mission(
        r#"
trees:
  main:
    repeat: 3
    do: {action: increment, with: {key: count}}
"#,
    );
    assert_eq!(run_to_end(&mut m, 5), (Success, 1));
    assert_eq!(int(&m, "count"), Some(3));
}

#[test]
fn repeat_forever_never_finishes_and_ticks_its_child_once_per_tick() {
    let (mut m, [step]) = probed(
        r#"
trees:
  main:
    repeat: forever
    do: {action: succeed, name: step}
"#,
        [("step", &[Success])],
    );
    for t in 1..=50 {
        assert_eq!(m.tick(DT), Running);
        assert_eq!(step.ticks(), t, "tick {t}");
    }
}

// ---------------------------------------------------------------------------------------------
// Branching and decorators
// ---------------------------------------------------------------------------------------------

#[test]
fn if_without_else_fails_when_the_condition_is_false() {
    let mut m = mission(
        r#"
blackboard: {flag: false}
trees:
  main:
    if: "flag"
    then: {action: increment, with: {key: took_then}}
"#,
    );
    assert_eq!(run_to_end(&mut m, 5), (Failure, 1));
    assert_eq!(int(&m, "took_then"), None);
}

#[test]
fn if_then_else_picks_the_branch_by_the_condition() {
    let yaml = r#"
blackboard: {flag: false}
trees:
  main:
    if: "flag"
    then: {action: increment, with: {key: took_then}}
    else: {action: increment, with: {key: took_else}}
"#;
    for (flag, then, otherwise) in [(true, Some(1), None), (false, None, Some(1))] {
        let mut m = mission(yaml);
        set_bool(&mut m, "flag", flag);
        assert_eq!(run_to_end(&mut m, 5), (Success, 1), "flag {flag}");
        assert_eq!((int(&m, "took_then"), int(&m, "took_else")), (then, otherwise), "flag {flag}");
    }
}

#[test]
fn invert_force_success_and_force_failure_map_statuses() {
    let leaf = [("succeed", Success), ("fail", Failure), ("running", Running)];
    let table = [
        ("invert", [Failure, Success, Running]),
        ("force_success", [Success, Success, Running]),
        ("force_failure", [Failure, Failure, Running]),
    ];
    for (decorator, expected) in table {
        for ((action, child), want) in leaf.iter().zip(expected) {
            let mut m = mission(&format!("trees:\n  main:\n    {decorator}: {{action: {action}}}\n"));
            assert_eq!(m.tick(DT), want, "{decorator} of {child}");
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Subtrees
// ---------------------------------------------------------------------------------------------

#[test]
fn subtree_parameters_bind_keys_and_values_per_call() {
    let mut m = mission(
        r#"
blackboard: {step: 10}
trees:
  main:
    sequence:
      - subtree: bump
        with: {counter: "{apples}", by: 2}
      - subtree: bump
        with: {counter: "{pears}"}
      - subtree: bump
        with: {counter: "{apples}", by: "{step}"}
  bump:
    params: {counter: ~, by: 1}
    body: {action: increment, with: {key: "{counter}", by: "{by}"}}
"#,
    );
    // apples: 2 + 10 (by read from `step`); pears: the default 1.
    assert_eq!(run_to_end(&mut m, 5), (Success, 1));
    assert_eq!((int(&m, "apples"), int(&m, "pears")), (Some(12), Some(1)));
    assert_eq!(m.blackboard().get_by_name("counter"), None, "parameters are not blackboard keys");
    assert_eq!(m.blackboard().get_by_name("by"), None);
}

// ---------------------------------------------------------------------------------------------
// The end of a mission, and node statuses
// ---------------------------------------------------------------------------------------------

#[test]
fn a_finished_mission_ticks_nothing_and_its_still_running_leaf_was_halted_once() {
    let (mut m, [slow, fast]) = probed(
        r#"
trees:
  main:
    parallel:
      - {action: running, name: slow}
      - {action: running, name: fast}
    policy: any
"#,
        [("slow", &[Running]), ("fast", &[Running, Success])],
    );
    // Tick 2: slow runs, fast succeeds, the root succeeds; slow (ticked, running) is halted.
    assert_eq!(run_to_end(&mut m, 5), (Success, 2));
    assert_eq!(halted(&m), ["main/slow"]);
    let (trace_tick, trace_len) = (m.trace().tick, m.trace().ticked.len());
    for _ in 0..3 {
        assert_eq!(m.tick(DT), Success);
    }
    assert_eq!(m.finished(), Some(Success));
    assert_eq!(m.ticks(), 2, "no tick is counted after the end");
    assert_eq!(
        (m.trace().tick, m.trace().ticked.len()),
        (trace_tick, trace_len),
        "the trace is the final tick's"
    );
    assert_eq!((slow.ticks(), fast.ticks()), (2, 2));
    m.halt_all();
    assert!(m.trace().halted.is_empty(), "nothing is left running to halt");
    assert_eq!((slow.halts(), fast.halts()), (1, 0));
}

#[test]
fn halt_all_halts_every_running_leaf_once() {
    let (mut m, [left, right]) = probed(
        r#"
trees:
  main:
    parallel:
      - {action: running, name: left}
      - {action: running, name: right}
"#,
        [("left", &[Running]), ("right", &[Running])],
    );
    tick_running(&mut m, 2);
    m.halt_all();
    m.halt_all();
    assert_eq!((left.halts(), right.halts()), (1, 1));
}

#[test]
fn node_statuses_follow_the_last_tick() {
    let mut m = mission(
        r#"
trees:
  main:
    sequence:
      - {action: succeed, name: first}
      - {action: running, name: second}
      - {action: succeed, name: third}
"#,
    );
    let [root, first, second, third] =
        ["main", "main/first", "main/second", "main/third"].map(|p| node(&m, p));
    assert_eq!(root, 0, "the root is the first node (preorder)");
    assert!(m.node_statuses().iter().all(Option::is_none), "nothing ticked yet");

    let s = m.tick(DT);
    let st = m.node_statuses();
    assert_eq!(st[root], Some(s));
    assert_eq!([st[first], st[second], st[third]], [Some(Success), Some(Running), None]);

    // The sequence resumes at `second`: `first` is not ticked again.
    let s = m.tick(DT);
    let st = m.node_statuses();
    assert_eq!(st[root], Some(s));
    assert_eq!([st[first], st[second], st[third]], [None, Some(Running), None]);
}

#[test]
fn the_root_node_status_equals_the_tick_status_for_every_construct() {
    let trees = [
        "while: \"count < 2\"\n    do: {action: increment, with: {key: count}}",
        "repeat: 2\n    do: {action: increment, with: {key: count}}",
        "retry: 2\n    do: {action: fail}",
        "timeout: 0.3\n    do: {action: running}",
        "parallel: [{action: running}, {wait: 0.2}]\n    policy: any",
        "parallel: [{action: succeed}, {wait: 0.2}]",
        "if: \"count > 0\"\n    then: {action: succeed}",
        "reactive_fallback: [{check: \"count > 0\"}, {wait: 0.2}]",
        "force_failure: {wait: 0.1}",
    ];
    for body in trees {
        let mut m = mission(&format!("blackboard: {{count: 0}}\ntrees:\n  main:\n    {body}\n"));
        for _ in 0..10 {
            let s = m.tick(DT);
            assert_eq!(m.node_statuses()[0], Some(s), "tick {} of `{body}`", m.ticks());
            if s.is_done() {
                break;
            }
        }
    }
}

// ---------------------------------------------------------------------------------------------
// State under reactive parents, and YAML 1.2 booleans (bugs found and fixed)
// ---------------------------------------------------------------------------------------------

#[test]
fn sequence_under_a_reactive_parent_keeps_its_place() {
    let mut m = mission(
        r#"
blackboard: {ok: true}
trees:
  main:
    reactive_sequence:
      - check: "ok"
      - sequence:
          - {action: increment, with: {key: a}}
          - {wait: 0.2}
          - {action: increment, with: {key: b}}
"#,
    );
    // As in `sequence_keeps_its_place_across_ticks`: success at tick 3 with a = b = 1.
    // Actual: a = 3 (the increment re-runs at ticks 2 and 3; only the wait's leaf-held clock
    // survives the rebuild).
    assert_eq!(run_to_end(&mut m, 10), (Success, 3));
    assert_eq!((int(&m, "a"), int(&m, "b")), (Some(1), Some(1)));
}

#[test]
fn while_under_a_reactive_parent_takes_one_tick_per_iteration() {
    let mut m = mission(
        r#"
blackboard: {ok: true, count: 0}
trees:
  main:
    reactive_sequence:
      - check: "ok"
      - while: "count < 5"
        do: {action: increment, with: {key: count}}
"#,
    );
    // Expected n = 1, 2, 3 after ticks 1, 2, 3. Actual: 1, 3, 5.
    for (t, n) in [(1, 1), (2, 2), (3, 3)] {
        assert_eq!(m.tick(DT), Running, "tick {t}");
        assert_eq!(int(&m, "count"), Some(n), "tick {t}");
    }
}

#[test]
fn retry_under_a_reactive_parent_makes_at_most_n_attempts() {
    let (mut m, [flaky]) = probed(
        r#"
blackboard: {ok: true}
trees:
  main:
    reactive_sequence:
      - check: "ok"
      - retry: 2
        do: {action: fail, name: flaky}
"#,
        [("flaky", &[Running, Failure])],
    );
    // Every attempt runs one tick, then fails. Expected: tick 1 attempt 1 starts; tick 2 it fails
    // and attempt 2 starts; tick 3 attempt 2 fails, so the retry fails after 2 fresh starts.
    // Actual: at tick 3 the first copy is started again as a third attempt (and the running
    // second copy is halted), at tick 4 the second copy again, and so on: never failing.
    let statuses: Vec<Status> = (0..3).map(|_| m.tick(DT)).collect();
    assert_eq!(flaky.starts(), 2, "attempts started in 3 ticks");
    assert_eq!(statuses, [Running, Running, Failure]);
}

#[test]
fn parallel_under_a_reactive_parent_does_not_rerun_finished_children() {
    let mut m = mission(
        r#"
blackboard: {ok: true}
trees:
  main:
    reactive_sequence:
      - check: "ok"
      - parallel:
          - {action: increment, with: {key: a}}
          - {wait: 0.2}
"#,
    );
    // Expected: success at tick 3 with a = 1. Actual: a = 3.
    assert_eq!(run_to_end(&mut m, 10), (Success, 3));
    assert_eq!(int(&m, "a"), Some(1));
}

#[test]
fn names_and_text_spelled_like_yaml_1_1_booleans_stay_text() {
    // Actual: the tree is refused with "`blackboard key` must be a string, not a boolean" at
    // `y`; with the key renamed, `key: y` is refused ("names the blackboard key it writes") and
    // `message: no` is refused as "text, but bool is given".
    let mut m = mission(
        r#"
blackboard: {y: 0}
trees:
  main:
    sequence:
      - {action: increment, with: {key: y}}
      - {action: log, with: {message: no}}
"#,
    );
    assert_eq!(run_to_end(&mut m, 5), (Success, 1));
    assert_eq!(int(&m, "y"), Some(1));
    assert_eq!(m.trace().notes.last().map(|(_, n)| n.as_str()), Some("no"));
}
