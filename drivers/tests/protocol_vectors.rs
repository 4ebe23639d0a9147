//! PROTOCOL.md's frames against bytes written down independently of this codec: the CRC from
//! Python's `binascii.crc_hqx(body, 0xFFFF)` (CRC-16/CCITT-FALSE), COBS by hand. Firmware
//! written from PROTOCOL.md alone produces exactly these bytes, so the host must read them —
//! and write them — exactly. One vector per frame type, each both ways.

use sparta_drivers::protocol::{
    FaultCode, Frame, FrameDecoder, MAX_WIRE, NakReason, Odom, Reply, Request, Scan, encode,
};

fn vectors() -> Vec<(&'static str, Frame, &'static [u8])> {
    vec![
        ("PING seq 1", Frame::request(1, Request::Ping), &[0x05, 0x01, 0x01, 0x1F, 0x3E, 0x00]),
        (
            // 300 = 0x012C, −500 = 0xFE0C, little-endian.
            "DRIVE seq 2, 300 mm/s, −500 mrad/s",
            Frame::request(2, Request::Drive { v_mm_s: 300, omega_mrad_s: -500 }),
            &[0x09, 0x02, 0x02, 0x2C, 0x01, 0x0C, 0xFE, 0x23, 0xC5, 0x00],
        ),
        ("STOP seq 3", Frame::request(3, Request::Stop), &[0x05, 0x03, 0x03, 0x3F, 0x78, 0x00]),
        (
            "SENSE seq 4, sonars 0, 1 and 7, every detector",
            Frame::request(4, Request::Sense { sonar_mask: 0x83, ir_mask: 0xFF }),
            &[0x07, 0x04, 0x04, 0x83, 0xFF, 0xCA, 0xC2, 0x00],
        ),
        (
            "PAN seq 5, 1571 mrad",
            Frame::request(5, Request::Pan { angle_mrad: 1571 }),
            &[0x07, 0x05, 0x05, 0x23, 0x06, 0x06, 0xE0, 0x00],
        ),
        ("ODOM request seq 6", Frame::request(6, Request::Odom), &[0x05, 0x06, 0x06, 0x6F, 0xD7, 0x00]),
        (
            "PONG seq 1, version 1, every capability",
            Frame::reply(1, Reply::Pong { version: 1, caps: 0x0F }),
            &[0x07, 0x81, 0x01, 0x01, 0x0F, 0xA2, 0xDA, 0x00],
        ),
        ("ACK seq 2", Frame::reply(2, Reply::Ack), &[0x05, 0x82, 0x02, 0xB7, 0x40, 0x00]),
        (
            "NAK seq 2, busy",
            Frame::reply(2, Reply::Nak(NakReason::Busy)),
            &[0x06, 0x83, 0x02, 0x04, 0x70, 0x88, 0x00],
        ),
        (
            // t 1000 ms; sonar 0 at 1.5 m, 1 no echo, 2–6 not fired, 7 at 256 mm; IR 0 and 2
            // see, all fired; front bumper. Its zero bytes are where COBS codes stand.
            "SCAN seq 4",
            Frame::reply(
                4,
                Reply::Scan(Scan {
                    t_ms: 1000,
                    sonar_mm: [1500, 0xFFFF, 0, 0, 0, 0, 0, 256],
                    ir_bits: 0x05,
                    ir_fired: 0xFF,
                    bumper_bits: 0x01,
                }),
            ),
            &[
                0x05, 0x84, 0x04, 0xE8, 0x03, 0x01, 0x05, 0xDC, 0x05, 0xFF, 0xFF, 0x01, 0x01, 0x01, 0x01,
                0x01, 0x01, 0x01, 0x01, 0x01, 0x01, 0x07, 0x01, 0x05, 0xFF, 0x01, 0xCB, 0xEC, 0x00,
            ],
        ),
        (
            "ODOM reply seq 6: t 123456 ms, ticks 40000 and −20000, pan −785 mrad",
            Frame::reply(
                6,
                Reply::Odom(Odom { t_ms: 123_456, left_ticks: 40_000, right_ticks: -20_000, pan_mrad: -785 }),
            ),
            &[
                0x06, 0x86, 0x06, 0x40, 0xE2, 0x01, 0x03, 0x40, 0x9C, 0x01, 0x09, 0xE0, 0xB1, 0xFF, 0xFF,
                0xEF, 0xFC, 0x71, 0x9A, 0x00,
            ],
        ),
        (
            "FAULT, watchdog stop (seq 0)",
            Frame::reply(0, Reply::Fault(FaultCode::WatchdogStop)),
            &[0x02, 0x8F, 0x04, 0x01, 0xD6, 0xCB, 0x00],
        ),
    ]
}

#[test]
fn the_codec_writes_every_frame_type_byte_for_byte() {
    for (name, frame, wire) in vectors() {
        let mut out = [0u8; MAX_WIRE];
        assert_eq!(encode(&frame, &mut out), wire, "{name}");
    }
}

#[test]
fn the_codec_reads_every_frame_type_from_its_bytes() {
    // All the vectors back to back in one stream, as they arrive on a port.
    let mut decoder = FrameDecoder::new();
    let stream: Vec<u8> = vectors().iter().flat_map(|(_, _, w)| w.iter().copied()).collect();
    let got: Vec<_> = stream.iter().filter_map(|&b| decoder.push(b)).collect();
    let want: Vec<_> = vectors().into_iter().map(|(_, f, _)| Ok(f)).collect();
    assert_eq!(got, want);
    assert_eq!(decoder.stats().dropped(), 0);
}

#[test]
fn frames_of_the_wrong_length_or_an_unknown_type_are_dropped_and_counted() {
    // A PING whose CRC is right but with a one-byte payload (01 01 AA | crc): bad length. Type
    // 0x07 (01 07 01 | crc): unknown. Then a good ACK: the decoder reads on.
    let bad_length = [0x06, 0x01, 0x01, 0xAA, 0x3D, 0xDC, 0x00];
    let unknown = [0x05, 0x07, 0x01, 0xB9, 0x94, 0x00];
    let ack = [0x05, 0x82, 0x02, 0xB7, 0x40, 0x00];
    let mut decoder = FrameDecoder::new();
    let got: Vec<_> =
        bad_length.iter().chain(&unknown).chain(&ack).filter_map(|&b| decoder.push(b)).collect();
    assert_eq!(got.len(), 3, "{got:?}");
    assert!(
        matches!(got[0], Err(sparta_drivers::protocol::FrameError::BadLength { kind: 0x01, len: 1 })),
        "{got:?}"
    );
    assert!(matches!(got[1], Err(sparta_drivers::protocol::FrameError::UnknownType(0x07))), "{got:?}");
    assert_eq!(got[2], Ok(Frame::reply(2, Reply::Ack)));
    let stats = decoder.stats();
    assert_eq!((stats.bad_length, stats.unknown_type, stats.good), (1, 1, 1));
}
