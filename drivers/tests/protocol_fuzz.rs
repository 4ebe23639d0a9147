//! A million and more frames of garbage and near-misses into the frame decoder: random byte
//! strings, and valid frames with bytes flipped, dropped, duplicated or cut short, all in one
//! stream. It must never panic, never allocate, always resynchronise: every intact frame sent
//! after the garbage is read back, and every frame it hands on passes its CRC and length checks.

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use sparta_drivers::protocol::{
    self, FaultCode, Frame, FrameDecoder, MAX_FRAME, MAX_WIRE, NakReason, Odom, Reply, Request, Scan, encode,
    payload_len,
};

#[global_allocator]
static ALLOC: dhat::Alloc = dhat::Alloc;

/// A valid frame of a random type, with random fields.
fn random_frame(rng: &mut ChaCha8Rng) -> Frame {
    let seq = rng.random();
    match rng.random_range(0..12) {
        0 => Frame::request(seq, Request::Ping),
        1 => Frame::request(seq, Request::Drive { v_mm_s: rng.random(), omega_mrad_s: rng.random() }),
        2 => Frame::request(seq, Request::Stop),
        3 => Frame::request(seq, Request::Sense { sonar_mask: rng.random(), ir_mask: rng.random() }),
        4 => Frame::request(seq, Request::Pan { angle_mrad: rng.random() }),
        5 => Frame::request(seq, Request::Odom),
        6 => Frame::reply(seq, Reply::Pong { version: rng.random(), caps: rng.random() }),
        7 => Frame::reply(seq, Reply::Ack),
        8 => Frame::reply(seq, Reply::Nak(NakReason::from_code(rng.random()))),
        9 => Frame::reply(
            seq,
            Reply::Scan(Scan {
                t_ms: rng.random(),
                sonar_mm: rng.random(),
                ir_bits: rng.random(),
                ir_fired: rng.random(),
                bumper_bits: rng.random(),
            }),
        ),
        10 => Frame::reply(
            seq,
            Reply::Odom(Odom {
                t_ms: rng.random(),
                left_ticks: rng.random(),
                right_ticks: rng.random(),
                pan_mrad: rng.random(),
            }),
        ),
        _ => Frame::reply(0, Reply::Fault(FaultCode::from_code(rng.random()))),
    }
}

const FRAMES: usize = 1_200_000;

/// What one pass of the fuzz stream did.
struct Pass {
    /// Heap blocks allocated in the process while the decoder ran.
    allocated: u64,
    intact_sent: u64,
    intact_read: u64,
    handed_on: u64,
    decoder: FrameDecoder,
}

#[test]
fn a_million_random_and_mutated_frames_neither_panic_nor_allocate() {
    let _profiler = dhat::Profiler::builder().testing().build();
    let pass = fuzz();
    // The heap counts are the whole process's, and the test harness may still be allocating on
    // its own thread as this one starts (4 blocks once, on a loaded 2-core CI machine). The
    // decoder is deterministic, so whatever it allocates it allocates again on the same stream:
    // a first pass that saw allocations is run again, and the second must see none.
    let allocated = if pass.allocated == 0 { 0 } else { fuzz().allocated };
    assert_eq!(allocated, 0, "the decoder allocated ({} blocks in the first pass)", pass.allocated);
    let Pass { intact_sent, intact_read, handed_on, decoder, .. } = pass;
    assert_eq!(intact_read, intact_sent, "an intact frame after a delimiter was not read back");
    let stats = decoder.stats();
    assert_eq!(stats.good, handed_on);
    assert!(stats.dropped() > FRAMES as u64 / 2, "most mutated frames are caught: {stats:?}");
    assert!(stats.unknown_type > 10_000 && stats.bad_length > 10_000, "{stats:?}");
    eprintln!("{FRAMES} frames: {intact_sent} intact, {stats:?}");
}

/// The fuzz stream (the same every pass) through a fresh decoder.
fn fuzz() -> Pass {
    let mut rng = ChaCha8Rng::seed_from_u64(2026);
    let mut decoder = FrameDecoder::new();
    let before = dhat::HeapStats::get();
    let (mut intact_sent, mut intact_read, mut handed_on) = (0u64, 0u64, 0u64);
    let mut wire = [0u8; MAX_WIRE];
    let mut scratch = [0u8; 2 * MAX_WIRE];
    for _ in 0..FRAMES {
        let frame = random_frame(&mut rng);
        let bytes = encode(&frame, &mut wire);
        let n = bytes.len();
        scratch[..n].copy_from_slice(bytes);
        // What goes on the wire: the frame intact, mutated, or pure noise.
        let (len, intact) = match rng.random_range(0..8) {
            0 => (n, true),
            1 => {
                let k = rng.random_range(0..n);
                scratch[k] ^= 1 << rng.random_range(0..8);
                (n, false)
            }
            2 => {
                // A byte lost.
                let k = rng.random_range(0..n - 1);
                scratch.copy_within(k + 1..n, k);
                (n - 1, false)
            }
            3 => {
                // A byte doubled.
                let k = rng.random_range(0..n - 1);
                scratch.copy_within(k..n, k + 1);
                (n + 1, false)
            }
            4 => (rng.random_range(0..n), false), // cut short (runs into the next frame)
            5 | 6 => {
                // Well framed, with a right CRC, but the decoded bytes changed: another type
                // byte, or a payload a byte longer or shorter — what a confused firmware sends.
                let mut raw = [0u8; MAX_FRAME + 1];
                let mut m = protocol::raw(&frame, (&mut raw[..MAX_FRAME]).try_into().unwrap()) - 2;
                match rng.random_range(0..3) {
                    0 => raw[0] = rng.random(),
                    1 if m > 2 => m -= 1,
                    _ => {
                        raw[m] = rng.random();
                        m += 1;
                    }
                }
                let crc = protocol::crc16(&raw[..m]);
                raw[m..m + 2].copy_from_slice(&crc.to_le_bytes());
                let k = cobs::encode(&raw[..m + 2], &mut scratch);
                scratch[k] = 0;
                (k + 1, false)
            }
            _ => {
                let len = rng.random_range(1..scratch.len());
                rng.fill(&mut scratch[..len]);
                (len, false)
            }
        };
        // After garbage, one delimiter resynchronises, as a sender does after a fault (it may
        // also end what came before: a frame cut short of only its delimiter is whole again).
        let resync: &[u8] = if intact { &[0] } else { &[] };
        let mut got = None;
        for &b in resync.iter().chain(&scratch[..len]) {
            if let Some(result) = decoder.push(b) {
                if let Ok(f) = result {
                    // Anything handed on is well formed: a known type of the right length.
                    let mut again = [0u8; MAX_WIRE];
                    assert!(payload_len(f.message.kind()).is_some());
                    assert!(encode(&f, &mut again).len() <= MAX_WIRE);
                    handed_on += 1;
                }
                got = Some(result);
            }
        }
        if intact {
            intact_sent += 1;
            if got == Some(Ok(frame)) {
                intact_read += 1;
            }
        }
    }
    let after = dhat::HeapStats::get();
    Pass { allocated: after.total_blocks - before.total_blocks, intact_sent, intact_read, handed_on, decoder }
}
