//! Byte ports: a real serial port (via `serialport`, built without libudev) or one end of a
//! pseudo-terminal. The client and the simulated controller only need [`BytePort`], so tests
//! and the simulated cell use exactly the code path a real arm does.

use serialport::{DataBits, FlowControl, Parity, SerialPort, StopBits, TTYPort};
use std::io::{self, Read, Write};
use std::time::Duration;

/// Default line speed of the VAL II terminal port.
pub const DEFAULT_BAUD: u32 = 9600;

/// A byte stream whose reads give up after a settable timeout (with `ErrorKind::TimedOut` or
/// `WouldBlock`, or `Ok(0)`), so the client can enforce deadlines.
pub trait BytePort: Read + Write + Send {
    fn set_read_timeout(&mut self, timeout: Duration) -> io::Result<()>;
}

impl BytePort for TTYPort {
    fn set_read_timeout(&mut self, timeout: Duration) -> io::Result<()> {
        SerialPort::set_timeout(self, timeout).map_err(io::Error::from)
    }
}

impl BytePort for Box<dyn SerialPort> {
    fn set_read_timeout(&mut self, timeout: Duration) -> io::Result<()> {
        self.as_mut().set_timeout(timeout).map_err(io::Error::from)
    }
}

/// So a host can hold "a real port or a pty" in one type: `ValClient<Box<dyn BytePort>>`.
impl BytePort for Box<dyn BytePort> {
    fn set_read_timeout(&mut self, timeout: Duration) -> io::Result<()> {
        self.as_mut().set_read_timeout(timeout)
    }
}

/// Opens a real serial port (or a pty's device path) at `baud`, 8N1, no flow control.
/// `available_ports()` does not list ptys, so the path is always typed by the user.
pub fn open_serial(path: &str, baud: u32) -> Result<Box<dyn SerialPort>, serialport::Error> {
    serialport::new(path, baud)
        .data_bits(DataBits::Eight)
        .parity(Parity::None)
        .stop_bits(StopBits::One)
        .flow_control(FlowControl::None)
        .timeout(Duration::from_millis(100))
        .open()
}

/// A pseudo-terminal pair in raw mode: `(controller end, device end)`. The device end's path
/// ([`device_path`]) is what a host opens as if it were a serial port.
pub fn pty_pair() -> Result<(TTYPort, TTYPort), serialport::Error> {
    TTYPort::pair()
}

/// The device path of a pty's device end (e.g. `/dev/pts/7`).
pub fn device_path(device: &TTYPort) -> Option<String> {
    SerialPort::name(device)
}

/// Whether an I/O error from a read just means "nothing arrived before the timeout".
pub fn is_timeout(e: &io::Error) -> bool {
    matches!(
        e.kind(),
        io::ErrorKind::TimedOut | io::ErrorKind::WouldBlock | io::ErrorKind::Interrupted
    )
}
