//! Time sources for the tick loop: simulated time for the simulator, monotonic wall time on a
//! robot. Both report seconds since they were created, as `f64`.

use std::time::Instant;

/// A source of time for the SID loop.
///
/// The engine asks the clock for `now()` once per tick and feeds the difference to the tree as
/// `dt`. A simulated clock only moves when told to ([`Clock::advance`]); a wall clock moves by
/// itself and may sleep to keep a cadence.
pub trait Clock {
    /// Seconds since the clock started.
    fn now(&self) -> f64;

    /// Let `seconds` of time pass: a simulated clock jumps, a wall clock sleeps.
    fn advance(&mut self, seconds: f64);
}

/// Simulated time: starts at zero and moves only through [`Clock::advance`].
#[derive(Debug, Clone, Default)]
pub struct SimClock {
    now_s: f64,
}

impl SimClock {
    /// A simulated clock at t = 0.
    pub fn new() -> Self {
        Self::default()
    }
}

impl Clock for SimClock {
    fn now(&self) -> f64 {
        self.now_s
    }

    fn advance(&mut self, seconds: f64) {
        if seconds.is_finite() && seconds > 0.0 {
            self.now_s += seconds;
        }
    }
}

/// Monotonic wall time, for a real robot or a run paced to the wall clock.
#[derive(Debug, Clone)]
pub struct WallClock {
    start: Instant,
}

impl WallClock {
    /// A wall clock whose zero is now.
    pub fn new() -> Self {
        Self { start: Instant::now() }
    }
}

impl Default for WallClock {
    fn default() -> Self {
        Self::new()
    }
}

impl Clock for WallClock {
    fn now(&self) -> f64 {
        self.start.elapsed().as_secs_f64()
    }

    fn advance(&mut self, seconds: f64) {
        if seconds.is_finite() && seconds > 0.0 {
            std::thread::sleep(std::time::Duration::from_secs_f64(seconds));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sim_clock_moves_only_when_advanced() {
        let mut clock = SimClock::new();
        assert_eq!(clock.now(), 0.0);
        clock.advance(0.25);
        clock.advance(0.5);
        assert!((clock.now() - 0.75).abs() < 1e-12);
    }

    #[test]
    fn sim_clock_ignores_negative_and_non_finite_steps() {
        let mut clock = SimClock::new();
        clock.advance(-1.0);
        clock.advance(f64::NAN);
        clock.advance(f64::INFINITY);
        assert_eq!(clock.now(), 0.0);
    }

    #[test]
    fn wall_clock_is_monotonic_and_sleeps() {
        let mut clock = WallClock::new();
        let t0 = clock.now();
        clock.advance(0.01);
        let t1 = clock.now();
        assert!(t1 >= t0 + 0.009, "t0={t0} t1={t1}");
    }
}
