//! A port that damages bytes, both ways, at a given rate: for testing that the link survives a
//! noisy line (the frames it hits are dropped and counted, requests are resent).

use std::io;
use std::time::Duration;

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::serial::link::Port;

/// `inner` with each byte sent or received flipped in one random bit with probability `rate`.
pub struct NoisyPort<P> {
    inner: P,
    rate: f64,
    rng: ChaCha8Rng,
    /// Bytes damaged so far.
    pub damaged: u64,
}

impl<P: Port> NoisyPort<P> {
    pub fn new(inner: P, rate: f64, seed: u64) -> Self {
        Self { inner, rate, rng: ChaCha8Rng::seed_from_u64(seed), damaged: 0 }
    }

    fn damage(&mut self, bytes: &mut [u8]) {
        for b in bytes {
            if self.rng.random_bool(self.rate) {
                *b ^= 1 << self.rng.random_range(0..8);
                self.damaged += 1;
            }
        }
    }
}

impl<P: Port> Port for NoisyPort<P> {
    fn send(&mut self, bytes: &[u8]) -> io::Result<()> {
        let mut copy = bytes.to_vec();
        self.damage(&mut copy);
        self.inner.send(&copy)
    }

    fn receive(&mut self, buf: &mut [u8], timeout: Duration) -> io::Result<usize> {
        let n = self.inner.receive(buf, timeout)?;
        self.damage(&mut buf[..n]);
        Ok(n)
    }
}
