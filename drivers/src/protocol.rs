//! The frames of PROTOCOL.md, byte for byte: what the host and the boards say to each other, how
//! a frame is laid out (`type u8 | seq u8 | payload | crc u16`, little-endian), its CRC-16/
//! CCITT-FALSE, and its COBS framing with a 0x00 delimiter.
//!
//! Nothing here allocates: [`encode`] writes into a caller's fixed buffer and [`FrameDecoder`]
//! keeps one of its own, so the same code serves firmware-like loops. A decoder never stops on
//! bad bytes: it drops the frame, counts why ([`DecodeStats`]), and resynchronises on the next
//! 0x00.

use crc::{CRC_16_IBM_3740, Crc};

/// The protocol version a board reports in PONG.
pub const PROTOCOL_VERSION: u8 = 1;
/// The most bytes a decoded frame may have (type, seq, payload and CRC).
pub const MAX_FRAME: usize = 64;
/// The most bytes a frame takes on the wire: COBS-encoded, plus the 0x00 delimiter.
pub const MAX_WIRE: usize = cobs::max_encoding_length(MAX_FRAME) + 1;
/// Sonar readings in a SCAN: 0 when the sensor was not fired...
pub const SONAR_NOT_FIRED: u16 = 0;
/// ... and 0xFFFF when it heard no echo within range.
pub const SONAR_NO_ECHO: u16 = 0xFFFF;
/// Sensors a SCAN reports per kind.
pub const SCAN_SENSORS: usize = 8;

/// CRC-16/CCITT-FALSE: poly 0x1021, init 0xFFFF, no reflection, xorout 0 (the catalogue's
/// CRC-16/IBM-3740).
const CRC: Crc<u16> = Crc::<u16>::new(&CRC_16_IBM_3740);

/// The CRC of PROTOCOL.md over `bytes` (type, seq and payload).
pub fn crc16(bytes: &[u8]) -> u16 {
    CRC.checksum(bytes)
}

/// Host → board.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Request {
    /// 0x01: are you there? → PONG.
    Ping,
    /// 0x02: drive at `v_mm_s` forward and `omega_mrad_s` counter-clockwise → ACK.
    Drive { v_mm_s: i16, omega_mrad_s: i16 },
    /// 0x03: brake to zero → ACK.
    Stop,
    /// 0x04: fire the sonars and infrared detectors whose bit is set → SCAN.
    Sense { sonar_mask: u8, ir_mask: u8 },
    /// 0x05: turn the turntable to `angle_mrad` (robot frame) → ACK at once.
    Pan { angle_mrad: i16 },
    /// 0x06: the wheel counters and the turntable's angle → ODOM.
    Odom,
}

/// Why a board refused a request (NAK).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum NakReason {
    UnknownType,
    BadLength,
    NotSupported,
    Busy,
    /// A reason this host does not know, kept as sent.
    Other(u8),
}

/// What an unsolicited FAULT reports.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FaultCode {
    /// No DRIVE, STOP or PING for 300 ms while moving: the board stopped the motors.
    WatchdogStop,
    /// A bumper closed: the board stopped the motors.
    BumperStop,
    MotorFault,
    /// A code this host does not know, kept as sent.
    Other(u8),
}

/// The payload of a SCAN reply.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Scan {
    /// The board's clock, milliseconds, wrapping.
    pub t_ms: u32,
    /// Per sonar: [`SONAR_NOT_FIRED`], [`SONAR_NO_ECHO`], or the range in millimetres.
    pub sonar_mm: [u16; SCAN_SENSORS],
    /// Bit i: detector i sees something (valid where `ir_fired` bit i is set).
    pub ir_bits: u8,
    pub ir_fired: u8,
    /// Bit 0 front, bit 1 back.
    pub bumper_bits: u8,
}

/// The payload of an ODOM reply.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Odom {
    /// The board's clock, milliseconds, wrapping.
    pub t_ms: u32,
    /// Wheel encoder counts since power-up, wrapping.
    pub left_ticks: i32,
    pub right_ticks: i32,
    /// The turntable's angle, robot frame.
    pub pan_mrad: i16,
}

/// Board → host.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Reply {
    /// 0x81: the board's protocol version and capabilities ([`caps`]).
    Pong { version: u8, caps: u8 },
    /// 0x82.
    Ack,
    /// 0x83.
    Nak(NakReason),
    /// 0x84.
    Scan(Scan),
    /// 0x86.
    Odom(Odom),
    /// 0x8F, unsolicited, `seq` 0.
    Fault(FaultCode),
}

/// PONG's capability bits.
pub mod caps {
    pub const DRIVE: u8 = 1 << 0;
    pub const SONAR: u8 = 1 << 1;
    pub const IR: u8 = 1 << 2;
    pub const PAN: u8 = 1 << 3;
}

/// One frame's content, either way.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Message {
    Request(Request),
    Reply(Reply),
}

/// A frame: its `seq` (a reply echoes its request's) and what it says.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Frame {
    pub seq: u8,
    pub message: Message,
}

impl Frame {
    pub fn request(seq: u8, request: Request) -> Self {
        Self { seq, message: Message::Request(request) }
    }

    pub fn reply(seq: u8, reply: Reply) -> Self {
        Self { seq, message: Message::Reply(reply) }
    }
}

/// Why a frame was dropped.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
pub enum FrameError {
    #[error("more than {MAX_WIRE} bytes before a delimiter")]
    TooLong,
    #[error("not valid COBS")]
    Cobs,
    #[error("{0} bytes: shorter than type, seq and crc")]
    TooShort(usize),
    #[error("CRC mismatch")]
    Crc,
    #[error("unknown frame type 0x{0:02X}")]
    UnknownType(u8),
    #[error("frame type 0x{kind:02X} with a {len}-byte payload")]
    BadLength { kind: u8, len: usize },
}

impl Message {
    /// The type byte.
    pub fn kind(&self) -> u8 {
        match self {
            Message::Request(r) => match r {
                Request::Ping => 0x01,
                Request::Drive { .. } => 0x02,
                Request::Stop => 0x03,
                Request::Sense { .. } => 0x04,
                Request::Pan { .. } => 0x05,
                Request::Odom => 0x06,
            },
            Message::Reply(r) => match r {
                Reply::Pong { .. } => 0x81,
                Reply::Ack => 0x82,
                Reply::Nak(_) => 0x83,
                Reply::Scan(_) => 0x84,
                Reply::Odom(_) => 0x86,
                Reply::Fault(_) => 0x8F,
            },
        }
    }

    /// Write the payload into `out`; its length.
    fn write_payload(&self, out: &mut [u8]) -> usize {
        let mut w = Writer { out, at: 0 };
        match *self {
            Message::Request(r) => match r {
                Request::Ping | Request::Stop | Request::Odom => {}
                Request::Drive { v_mm_s, omega_mrad_s } => {
                    w.put(&v_mm_s.to_le_bytes());
                    w.put(&omega_mrad_s.to_le_bytes());
                }
                Request::Sense { sonar_mask, ir_mask } => w.put(&[sonar_mask, ir_mask]),
                Request::Pan { angle_mrad } => w.put(&angle_mrad.to_le_bytes()),
            },
            Message::Reply(r) => match r {
                Reply::Ack => {}
                Reply::Pong { version, caps } => w.put(&[version, caps]),
                Reply::Nak(reason) => w.put(&[reason.code()]),
                Reply::Fault(code) => w.put(&[code.code()]),
                Reply::Scan(s) => {
                    w.put(&s.t_ms.to_le_bytes());
                    for mm in s.sonar_mm {
                        w.put(&mm.to_le_bytes());
                    }
                    w.put(&[s.ir_bits, s.ir_fired, s.bumper_bits]);
                }
                Reply::Odom(o) => {
                    w.put(&o.t_ms.to_le_bytes());
                    w.put(&o.left_ticks.to_le_bytes());
                    w.put(&o.right_ticks.to_le_bytes());
                    w.put(&o.pan_mrad.to_le_bytes());
                }
            },
        }
        w.at
    }

    /// Read a message of type `kind` from `payload`.
    fn parse(kind: u8, p: &[u8]) -> Result<Self, FrameError> {
        let want = payload_len(kind).ok_or(FrameError::UnknownType(kind))?;
        if p.len() != want {
            return Err(FrameError::BadLength { kind, len: p.len() });
        }
        let i16_at = |k: usize| i16::from_le_bytes([p[k], p[k + 1]]);
        let u16_at = |k: usize| u16::from_le_bytes([p[k], p[k + 1]]);
        let u32_at = |k: usize| u32::from_le_bytes([p[k], p[k + 1], p[k + 2], p[k + 3]]);
        let i32_at = |k: usize| i32::from_le_bytes([p[k], p[k + 1], p[k + 2], p[k + 3]]);
        Ok(match kind {
            0x01 => Message::Request(Request::Ping),
            0x02 => Message::Request(Request::Drive { v_mm_s: i16_at(0), omega_mrad_s: i16_at(2) }),
            0x03 => Message::Request(Request::Stop),
            0x04 => Message::Request(Request::Sense { sonar_mask: p[0], ir_mask: p[1] }),
            0x05 => Message::Request(Request::Pan { angle_mrad: i16_at(0) }),
            0x06 => Message::Request(Request::Odom),
            0x81 => Message::Reply(Reply::Pong { version: p[0], caps: p[1] }),
            0x82 => Message::Reply(Reply::Ack),
            0x83 => Message::Reply(Reply::Nak(NakReason::from_code(p[0]))),
            0x84 => Message::Reply(Reply::Scan(Scan {
                t_ms: u32_at(0),
                sonar_mm: std::array::from_fn(|i| u16_at(4 + 2 * i)),
                ir_bits: p[20],
                ir_fired: p[21],
                bumper_bits: p[22],
            })),
            0x86 => Message::Reply(Reply::Odom(Odom {
                t_ms: u32_at(0),
                left_ticks: i32_at(4),
                right_ticks: i32_at(8),
                pan_mrad: i16_at(12),
            })),
            0x8F => Message::Reply(Reply::Fault(FaultCode::from_code(p[0]))),
            _ => unreachable!("payload_len knows only these types"),
        })
    }
}

/// The payload length of frame type `kind`; `None` for a type PROTOCOL.md does not define.
pub fn payload_len(kind: u8) -> Option<usize> {
    Some(match kind {
        0x01 | 0x03 | 0x06 | 0x82 => 0,
        0x02 => 4,
        0x04 | 0x05 | 0x81 => 2,
        0x83 | 0x8F => 1,
        0x84 => 4 + 2 * SCAN_SENSORS + 3,
        0x86 => 14,
        _ => return None,
    })
}

impl NakReason {
    pub fn code(self) -> u8 {
        match self {
            NakReason::UnknownType => 1,
            NakReason::BadLength => 2,
            NakReason::NotSupported => 3,
            NakReason::Busy => 4,
            NakReason::Other(c) => c,
        }
    }

    pub fn from_code(c: u8) -> Self {
        match c {
            1 => NakReason::UnknownType,
            2 => NakReason::BadLength,
            3 => NakReason::NotSupported,
            4 => NakReason::Busy,
            c => NakReason::Other(c),
        }
    }
}

impl std::fmt::Display for NakReason {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            NakReason::UnknownType => f.write_str("unknown request type"),
            NakReason::BadLength => f.write_str("bad request length"),
            NakReason::NotSupported => f.write_str("not supported by this board"),
            NakReason::Busy => f.write_str("busy"),
            NakReason::Other(c) => write!(f, "reason {c}"),
        }
    }
}

impl FaultCode {
    pub fn code(self) -> u8 {
        match self {
            FaultCode::WatchdogStop => 1,
            FaultCode::BumperStop => 2,
            FaultCode::MotorFault => 3,
            FaultCode::Other(c) => c,
        }
    }

    pub fn from_code(c: u8) -> Self {
        match c {
            1 => FaultCode::WatchdogStop,
            2 => FaultCode::BumperStop,
            3 => FaultCode::MotorFault,
            c => FaultCode::Other(c),
        }
    }
}

impl std::fmt::Display for FaultCode {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            FaultCode::WatchdogStop => f.write_str("watchdog stop (no command for 300 ms)"),
            FaultCode::BumperStop => f.write_str("bumper stop"),
            FaultCode::MotorFault => f.write_str("motor fault"),
            FaultCode::Other(c) => write!(f, "fault code {c}"),
        }
    }
}

struct Writer<'a> {
    out: &'a mut [u8],
    at: usize,
}

impl Writer<'_> {
    fn put(&mut self, bytes: &[u8]) {
        self.out[self.at..self.at + bytes.len()].copy_from_slice(bytes);
        self.at += bytes.len();
    }
}

/// The decoded bytes of `frame` (type, seq, payload, CRC little-endian) into `out`; their count.
pub fn raw(frame: &Frame, out: &mut [u8; MAX_FRAME]) -> usize {
    out[0] = frame.message.kind();
    out[1] = frame.seq;
    let n = 2 + frame.message.write_payload(&mut out[2..]);
    let crc = crc16(&out[..n]);
    out[n..n + 2].copy_from_slice(&crc.to_le_bytes());
    n + 2
}

/// `frame` as it goes on the wire — COBS-encoded and 0x00-terminated — written into `out`.
pub fn encode<'a>(frame: &Frame, out: &'a mut [u8; MAX_WIRE]) -> &'a [u8] {
    let mut bytes = [0u8; MAX_FRAME];
    let n = raw(frame, &mut bytes);
    let m = cobs::encode(&bytes[..n], &mut out[..]);
    out[m] = 0;
    &out[..=m]
}

/// Parse decoded frame bytes (type, seq, payload, CRC).
pub fn parse(bytes: &[u8]) -> Result<Frame, FrameError> {
    if bytes.len() < 4 {
        return Err(FrameError::TooShort(bytes.len()));
    }
    let (body, crc) = bytes.split_at(bytes.len() - 2);
    if crc16(body) != u16::from_le_bytes([crc[0], crc[1]]) {
        return Err(FrameError::Crc);
    }
    let message = Message::parse(body[0], &body[2..])?;
    Ok(Frame { seq: body[1], message })
}

/// Frames dropped, by why.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct DecodeStats {
    /// Frames decoded.
    pub good: u64,
    pub too_long: u64,
    pub cobs: u64,
    pub too_short: u64,
    pub crc: u64,
    pub unknown_type: u64,
    pub bad_length: u64,
}

impl DecodeStats {
    /// All frames dropped.
    pub fn dropped(&self) -> u64 {
        self.too_long + self.cobs + self.too_short + self.crc + self.unknown_type + self.bad_length
    }

    fn count(&mut self, e: FrameError) {
        match e {
            FrameError::TooLong => self.too_long += 1,
            FrameError::Cobs => self.cobs += 1,
            FrameError::TooShort(_) => self.too_short += 1,
            FrameError::Crc => self.crc += 1,
            FrameError::UnknownType(_) => self.unknown_type += 1,
            FrameError::BadLength { .. } => self.bad_length += 1,
        }
    }
}

/// Splits a byte stream into frames on 0x00, with a fixed buffer.
#[derive(Debug, Clone)]
pub struct FrameDecoder {
    buf: [u8; MAX_WIRE],
    len: usize,
    overflow: bool,
    stats: DecodeStats,
}

impl Default for FrameDecoder {
    fn default() -> Self {
        Self::new()
    }
}

impl FrameDecoder {
    pub const fn new() -> Self {
        Self {
            buf: [0; MAX_WIRE],
            len: 0,
            overflow: false,
            stats: DecodeStats {
                good: 0,
                too_long: 0,
                cobs: 0,
                too_short: 0,
                crc: 0,
                unknown_type: 0,
                bad_length: 0,
            },
        }
    }

    /// What was decoded and dropped so far.
    pub fn stats(&self) -> DecodeStats {
        self.stats
    }

    /// Take one byte; at a delimiter, the frame it ends (or why it was dropped — counted in
    /// [`FrameDecoder::stats`]). Empty frames (delimiters back to back) are no frame at all.
    pub fn push(&mut self, byte: u8) -> Option<Result<Frame, FrameError>> {
        if byte != 0 {
            if self.len == self.buf.len() {
                self.overflow = true;
            } else {
                self.buf[self.len] = byte;
                self.len += 1;
            }
            return None;
        }
        let (len, overflow) = (self.len, self.overflow);
        self.len = 0;
        self.overflow = false;
        if len == 0 && !overflow {
            return None;
        }
        let result = if overflow {
            Err(FrameError::TooLong)
        } else {
            match cobs::decode_in_place(&mut self.buf[..len]) {
                Ok(n) if n > MAX_FRAME => Err(FrameError::TooLong),
                Ok(n) => parse(&self.buf[..n]),
                Err(_) => Err(FrameError::Cobs),
            }
        };
        match result {
            Ok(_) => self.stats.good += 1,
            Err(e) => self.stats.count(e),
        }
        Some(result)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_crc_is_ccitt_false() {
        // The catalogue check value of CRC-16/CCITT-FALSE.
        assert_eq!(crc16(b"123456789"), 0x29B1);
    }

    #[test]
    fn every_message_round_trips() {
        let scan = Scan {
            t_ms: 0xDEAD_BEEF,
            sonar_mm: [0, 1, 0x00FF, 0x0100, 3400, 0xFFFF, 0x8000, 7],
            ir_bits: 0b1010_0000,
            ir_fired: 0xF0,
            bumper_bits: 0b10,
        };
        let odom = Odom { t_ms: 1, left_ticks: -40_000, right_ticks: i32::MAX, pan_mrad: -1571 };
        let frames = [
            Frame::request(1, Request::Ping),
            Frame::request(2, Request::Drive { v_mm_s: -850, omega_mrad_s: 1571 }),
            Frame::request(3, Request::Stop),
            Frame::request(4, Request::Sense { sonar_mask: 0xFF, ir_mask: 0 }),
            Frame::request(5, Request::Pan { angle_mrad: i16::MIN }),
            Frame::request(255, Request::Odom),
            Frame::reply(1, Reply::Pong { version: 1, caps: 0x0F }),
            Frame::reply(2, Reply::Ack),
            Frame::reply(3, Reply::Nak(NakReason::Busy)),
            Frame::reply(3, Reply::Nak(NakReason::Other(9))),
            Frame::reply(4, Reply::Scan(scan)),
            Frame::reply(6, Reply::Odom(odom)),
            Frame::reply(0, Reply::Fault(FaultCode::BumperStop)),
        ];
        let mut decoder = FrameDecoder::new();
        for frame in frames {
            let mut wire = [0u8; MAX_WIRE];
            let bytes = encode(&frame, &mut wire);
            assert_eq!(bytes.last(), Some(&0));
            assert!(!bytes[..bytes.len() - 1].contains(&0), "{frame:?}: a 0x00 inside the frame");
            let mut got = None;
            for &b in bytes {
                if let Some(r) = decoder.push(b) {
                    got = Some(r);
                }
            }
            assert_eq!(got, Some(Ok(frame)));
        }
        assert_eq!(decoder.stats().good, frames.len() as u64);
        assert_eq!(decoder.stats().dropped(), 0);
    }

    #[test]
    fn a_bad_frame_is_dropped_counted_and_the_next_one_decoded() {
        let mut wire = [0u8; MAX_WIRE];
        let good = encode(&Frame::request(7, Request::Ping), &mut wire).to_vec();
        let mut flipped = good.clone();
        flipped[2] ^= 0x40;
        let mut decoder = FrameDecoder::new();
        let mut results = vec![];
        // A flipped bit, noise longer than any frame, then a good frame.
        for &b in flipped.iter().chain(&[0x55; 200]).chain(&[0]).chain(&good) {
            results.extend(decoder.push(b));
        }
        assert_eq!(results.len(), 3, "{results:?}");
        assert!(results[0].is_err());
        assert_eq!(results[1], Err(FrameError::TooLong));
        assert_eq!(results[2], Ok(Frame::request(7, Request::Ping)));
        assert_eq!(decoder.stats().dropped(), 2);
    }
}
