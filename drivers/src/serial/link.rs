//! The host's end of one PROTOCOL.md link: a request and its reply, with the host's duties —
//! a reply timeout, resending with the same `seq`, ignoring duplicate and stray replies,
//! collecting the board's unsolicited FAULTs, declaring the link lost when the board stays
//! silent through the retries, and reconnecting afterwards. A board that does answer, but whose
//! replies arrive damaged, is not silent: on a noisy line a request is sent up to
//! [`NOISY_TRIES`] times before the link counts as lost (with 1 % of bytes damaged both ways, a
//! SCAN exchange fails about one time in three, and four tries would lose the link about once a
//! hundred exchanges).
//!
//! The byte transport is a [`Port`]: a serial port (`serialport`), a pseudo-terminal in tests,
//! or a wrapper that corrupts bytes to test all of the above.

use std::io;
use std::time::{Duration, Instant};

use crate::protocol::{FaultCode, Frame, FrameDecoder, MAX_WIRE, Message, NakReason, Reply, Request, encode};

/// The most times a request is sent while the board answers, but damaged (PROTOCOL.md's
/// retries count against a silent board).
pub const NOISY_TRIES: u32 = 12;
/// A line that delivered a damaged frame this recently is noisy: a request that met silence
/// was most likely damaged on its way out, and is sent up to [`NOISY_TRIES`] times. A board
/// that really went silent stays silent past this, and is lost after the retries again.
const NOISY_FOR: Duration = Duration::from_secs(1);
/// FAULTs kept until [`Link::take_faults`]; more are counted, not kept.
const MAX_PENDING_FAULTS: usize = 16;

/// A byte stream to a board.
pub trait Port: Send {
    /// Write all of `bytes`.
    fn send(&mut self, bytes: &[u8]) -> io::Result<()>;
    /// Read what has arrived into `buf`, waiting up to `timeout` for the first byte; 0 when
    /// nothing came.
    fn receive(&mut self, buf: &mut [u8], timeout: Duration) -> io::Result<usize>;
}

impl Port for Box<dyn Port> {
    fn send(&mut self, bytes: &[u8]) -> io::Result<()> {
        self.as_mut().send(bytes)
    }

    fn receive(&mut self, buf: &mut [u8], timeout: Duration) -> io::Result<usize> {
        self.as_mut().receive(buf, timeout)
    }
}

impl Port for Box<dyn serialport::SerialPort> {
    fn send(&mut self, bytes: &[u8]) -> io::Result<()> {
        serial_send(self.as_mut(), bytes)
    }

    fn receive(&mut self, buf: &mut [u8], timeout: Duration) -> io::Result<usize> {
        serial_receive(self.as_mut(), buf, timeout)
    }
}

#[cfg(unix)]
impl Port for serialport::TTYPort {
    fn send(&mut self, bytes: &[u8]) -> io::Result<()> {
        serial_send(self, bytes)
    }

    fn receive(&mut self, buf: &mut [u8], timeout: Duration) -> io::Result<usize> {
        serial_receive(self, buf, timeout)
    }
}

fn serial_send<S: serialport::SerialPort + ?Sized>(port: &mut S, bytes: &[u8]) -> io::Result<()> {
    port.write_all(bytes)?;
    port.flush()
}

/// A read with the port's timeout set to `timeout`; a timeout is 0 bytes, not an error.
fn serial_receive<S: serialport::SerialPort + ?Sized>(
    port: &mut S,
    buf: &mut [u8],
    timeout: Duration,
) -> io::Result<usize> {
    port.set_timeout(timeout)?;
    match port.read(buf) {
        Ok(n) => Ok(n),
        Err(e) if e.kind() == io::ErrorKind::TimedOut || e.kind() == io::ErrorKind::WouldBlock => Ok(0),
        Err(e) => Err(e),
    }
}

/// Opens the port again after the link was lost.
pub type Reopen = Box<dyn FnMut() -> io::Result<Box<dyn Port>> + Send>;

/// How patient the host is (PROTOCOL.md's defaults).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinkConfig {
    /// How long to wait for a reply before resending.
    pub timeout: Duration,
    /// How many times a request is resent before the link counts as lost.
    pub retries: u32,
    /// After a loss, how often a reconnect is tried (at most).
    pub reconnect_every: Duration,
}

impl Default for LinkConfig {
    fn default() -> Self {
        Self { timeout: Duration::from_millis(50), retries: 3, reconnect_every: Duration::from_millis(500) }
    }
}

/// What happened on the link so far.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct LinkStats {
    /// Requests answered.
    pub requests: u64,
    /// Requests sent again after a timeout.
    pub resent: u64,
    /// Replies ignored: another `seq` (a late answer to an earlier send) or a request frame.
    pub ignored: u64,
    /// Unsolicited FAULT frames.
    pub faults: u64,
    /// Times the link was declared lost.
    pub losses: u64,
    /// Times it came back.
    pub reconnects: u64,
    /// Frames the decoder dropped (bad CRC, framing, length or type).
    pub bad_frames: u64,
}

/// Why a request got no useful reply.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum LinkError {
    /// No reply after the retries, or the port failed: the link is lost.
    #[error("{0}")]
    Lost(String),
    /// The board refused.
    #[error("refused by the board: {0}")]
    Nak(NakReason),
}

/// One link to one board.
pub struct Link {
    name: String,
    port: Option<Box<dyn Port>>,
    reopen: Option<Reopen>,
    config: LinkConfig,
    decoder: FrameDecoder,
    seq: u8,
    stats: LinkStats,
    faults: Vec<FaultCode>,
    lost: Option<(String, Instant)>,
    /// Keep the board's watchdog fed: no longer than this between DRIVE, STOP or PING.
    keepalive: Option<Duration>,
    fed: Instant,
    /// When the last damaged frame arrived.
    damaged_at: Option<Instant>,
}

impl Link {
    /// A link called `name` (for messages, e.g. the device path) over `port`.
    pub fn new(name: impl Into<String>, port: Box<dyn Port>, config: LinkConfig) -> Self {
        Self {
            name: name.into(),
            port: Some(port),
            reopen: None,
            config,
            decoder: FrameDecoder::new(),
            seq: 0,
            stats: LinkStats::default(),
            faults: Vec::new(),
            lost: None,
            keepalive: None,
            fed: Instant::now(),
            damaged_at: None,
        }
    }

    /// While `Some(d)` (the robot drives), a request that could end more than `d` after the
    /// last DRIVE, STOP or PING — including each resend of it — is preceded by a PING, so that
    /// the board's watchdog is fed however long sensing and retries take.
    pub fn set_keepalive(&mut self, keepalive: Option<Duration>) {
        self.keepalive = keepalive;
    }

    /// PING now when the keepalive says the board's watchdog would go hungry while another
    /// link waits for a request that takes `extra` beyond the timeout.
    pub fn keep_fed(&mut self, extra: Duration) -> Result<(), LinkError> {
        if self.lost.is_some() {
            return Ok(());
        }
        self.feed_for(self.config.timeout + extra).map_err(LinkError::Lost)
    }

    /// PING first when the keepalive says the watchdog would go hungry during a wait of `wait`.
    fn feed_for(&mut self, wait: Duration) -> Result<(), String> {
        match self.keepalive {
            Some(d) if self.fed.elapsed() + wait > d => {
                self.exchange(Request::Ping, Duration::ZERO).map(|_| ())
            }
            _ => Ok(()),
        }
    }

    /// How to open the port again after a loss (without it, a reconnect reuses the port).
    pub fn with_reopen(mut self, reopen: Reopen) -> Self {
        self.reopen = Some(reopen);
        self
    }

    pub fn name(&self) -> &str {
        &self.name
    }

    pub fn stats(&self) -> LinkStats {
        LinkStats { bad_frames: self.decoder.stats().dropped(), ..self.stats }
    }

    /// Why the link is down, while it is.
    pub fn lost(&self) -> Option<&str> {
        self.lost.as_ref().map(|(why, _)| why.as_str())
    }

    /// FAULTs the board sent since the last call, oldest first.
    pub fn take_faults(&mut self) -> Vec<FaultCode> {
        std::mem::take(&mut self.faults)
    }

    /// Send `request` and wait for its reply, allowing `extra` beyond the timeout for the board
    /// to do the work (a SENSE takes the sensors' acquisition time). A NAK is an error; so is a
    /// lost link, until a reconnect (tried at most every `reconnect_every`) succeeds.
    pub fn request(&mut self, request: Request, extra: Duration) -> Result<Reply, LinkError> {
        if let Some((why, since)) = &self.lost {
            if since.elapsed() < self.config.reconnect_every {
                return Err(LinkError::Lost(why.clone()));
            }
            self.reconnect()?;
        }
        match self.exchange(request, extra) {
            Ok(Reply::Nak(reason)) => Err(LinkError::Nak(reason)),
            Ok(reply) => Ok(reply),
            Err(why) => {
                self.stats.losses += 1;
                self.lost = Some((why.clone(), Instant::now()));
                Err(LinkError::Lost(why))
            }
        }
    }

    /// Read whatever has arrived without sending anything (to collect FAULTs between requests).
    pub fn poll(&mut self) {
        if self.lost.is_none() {
            let _ = self.read_until(Instant::now(), None);
        }
    }

    /// Open the port again (when there is a way to) and PING the board.
    fn reconnect(&mut self) -> Result<(), LinkError> {
        if let Some(reopen) = self.reopen.as_mut() {
            self.port = None;
            match reopen() {
                Ok(port) => self.port = Some(port),
                Err(e) => {
                    let why = format!("{}: cannot reopen: {e}", self.name);
                    self.lost = Some((why.clone(), Instant::now()));
                    return Err(LinkError::Lost(why));
                }
            }
        }
        self.decoder = FrameDecoder::new();
        match self.exchange(Request::Ping, Duration::ZERO) {
            Ok(Reply::Pong { .. }) => {
                self.lost = None;
                self.stats.reconnects += 1;
                Ok(())
            }
            _ => {
                let why = self.lost.as_ref().map_or_else(String::new, |(w, _)| w.clone());
                self.lost = Some((why.clone(), Instant::now()));
                Err(LinkError::Lost(why))
            }
        }
    }

    /// One request: send, wait, resend with the same `seq`; the reply, or why there was none.
    /// The link is lost when the board stays silent through the retries; a board that answers
    /// but whose replies arrive damaged (a noisy line) is asked up to [`NOISY_TRIES`] times.
    fn exchange(&mut self, request: Request, extra: Duration) -> Result<Reply, String> {
        self.seq = if self.seq == 255 { 1 } else { self.seq + 1 };
        let seq = self.seq;
        let mut wire = [0u8; MAX_WIRE];
        let bytes = encode(&Frame::request(seq, request), &mut wire);
        let feeds = matches!(request, Request::Drive { .. } | Request::Stop | Request::Ping);
        let mut heard = false;
        let mut tries = 0;
        while tries <= self.config.retries || ((heard || self.noisy()) && tries < NOISY_TRIES) {
            if tries > 0 {
                self.stats.resent += 1;
            }
            if !feeds {
                self.feed_for(self.config.timeout + extra)?;
            }
            let Some(port) = self.port.as_mut() else { return Err(format!("{}: no port", self.name)) };
            // A resend starts with a delimiter: if noise ate the last one, the board's decoder
            // holds the damaged bytes, and this frame would be lost with them.
            let sent =
                if tries > 0 { port.send(&[0]).and_then(|()| port.send(bytes)) } else { port.send(bytes) };
            sent.map_err(|e| format!("{}: write failed: {e}", self.name))?;
            tries += 1;
            let deadline = Instant::now() + self.config.timeout + extra;
            let (reply, got_bytes) = self.read_until(deadline, Some(seq))?;
            if let Some(reply) = reply {
                self.stats.requests += 1;
                if feeds {
                    self.fed = Instant::now();
                }
                return Ok(reply);
            }
            heard |= got_bytes;
        }
        let wait = (self.config.timeout + extra).as_millis();
        Err(if heard || self.noisy() {
            format!(
                "{}: no intact reply to {request:?} in {tries} tries of {wait} ms (a noisy line)",
                self.name
            )
        } else {
            format!(
                "{}: the board is silent: no reply to {request:?} in {tries} tries of {wait} ms",
                self.name
            )
        })
    }

    /// Whether the line delivered a damaged frame within [`NOISY_FOR`].
    fn noisy(&self) -> bool {
        self.damaged_at.is_some_and(|t| t.elapsed() < NOISY_FOR)
    }

    /// Read frames until `deadline`, until the reply to `seq` arrives (returned), or until a
    /// damaged frame does; and whether any byte arrived. FAULTs are kept for
    /// [`Link::take_faults`]; anything else is ignored.
    fn read_until(&mut self, deadline: Instant, seq: Option<u8>) -> Result<(Option<Reply>, bool), String> {
        let mut buf = [0u8; 256];
        let mut heard = false;
        loop {
            let wait = deadline.saturating_duration_since(Instant::now());
            let Some(port) = self.port.as_mut() else { return Err(format!("{}: no port", self.name)) };
            let n = port.receive(&mut buf, wait).map_err(|e| format!("{}: read failed: {e}", self.name))?;
            heard |= n > 0;
            let (mut reply, mut damaged) = (None, false);
            for &b in &buf[..n] {
                let frame = match self.decoder.push(b) {
                    None => continue,
                    Some(Err(_)) => {
                        damaged = true;
                        self.damaged_at = Some(Instant::now());
                        continue;
                    }
                    Some(Ok(frame)) => frame,
                };
                match frame.message {
                    Message::Reply(Reply::Fault(code)) => {
                        self.stats.faults += 1;
                        if self.faults.len() < MAX_PENDING_FAULTS {
                            self.faults.push(code);
                        }
                    }
                    Message::Reply(r) if reply.is_none() && Some(frame.seq) == seq => reply = Some(r),
                    _ => self.stats.ignored += 1,
                }
            }
            // A damaged frame while waiting is most likely the reply: ask again at once rather
            // than at the deadline (a board answers a repeated request from its last reply).
            if reply.is_some() || (damaged && seq.is_some()) || Instant::now() >= deadline {
                return Ok((reply, heard));
            }
        }
    }
}
