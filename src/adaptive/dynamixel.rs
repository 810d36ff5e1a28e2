//! Dynamixel backend for the real hands: position mode, motor limits, torque cap.
//!
//! Protocol 2 (X series, MX with 2.0 firmware) goes through the `dynamixel2` crate. That crate
//! speaks protocol 2 only, so protocol 1 (RX-28, MX-28 with 1.0 firmware, as on the T42 PF) is
//! a small implementation here over the same `serial2` port. On connect every motor is set up
//! as the public OpenHand driver does: torque off, position (joint) mode with the motor's range
//! as position limits, torque capped at `torque_limit_fraction` of stall (0.4 by default;
//! protocol 1: Torque Limit, protocol 2: PWM Limit), torque on. Commands are normalised
//! positions in [0, 1] of each motor's range.

use super::executor::{BackendError, MotorBackend};
use super::hand_model::HandModel;
use serial2::SerialPort;
use std::time::{Duration, Instant};

/// Control-table addresses used here.
pub mod table {
    /// Protocol 1 (RX-28, MX-28 1.0).
    pub mod p1 {
        pub const CW_ANGLE_LIMIT: u8 = 6;
        pub const CCW_ANGLE_LIMIT: u8 = 8;
        pub const TORQUE_ENABLE: u8 = 24;
        pub const GOAL_POSITION: u8 = 30;
        pub const TORQUE_LIMIT: u8 = 34;
        pub const PRESENT_POSITION: u8 = 36;
        /// Torque Limit full scale.
        pub const TORQUE_FULL: f64 = 1023.0;
    }
    /// Protocol 2 (X series, MX 2.0).
    pub mod p2 {
        pub const OPERATING_MODE: u16 = 11;
        pub const PWM_LIMIT: u16 = 36;
        pub const MAX_POSITION_LIMIT: u16 = 48;
        pub const MIN_POSITION_LIMIT: u16 = 52;
        pub const TORQUE_ENABLE: u16 = 64;
        pub const GOAL_POSITION: u16 = 116;
        pub const PRESENT_POSITION: u16 = 132;
        /// Operating mode value of position control.
        pub const POSITION_MODE: u8 = 3;
        /// PWM Limit full scale.
        pub const PWM_FULL: f64 = 885.0;
    }
}

fn io(e: impl std::fmt::Display) -> BackendError {
    BackendError::Io(e.to_string())
}

/// A minimal protocol 1 bus (ping, read, write).
pub struct Protocol1Bus {
    port: SerialPort,
    timeout: Duration,
}

impl Protocol1Bus {
    pub fn new(mut port: SerialPort) -> Result<Self, BackendError> {
        port.set_read_timeout(Duration::from_millis(50)).map_err(io)?;
        Ok(Self { port, timeout: Duration::from_millis(200) })
    }

    fn checksum(body: &[u8]) -> u8 {
        !body.iter().fold(0u8, |a, b| a.wrapping_add(*b))
    }

    /// Sends an instruction and returns the status packet's parameters.
    pub fn transfer(&mut self, id: u8, instruction: u8, params: &[u8]) -> Result<Vec<u8>, BackendError> {
        let mut body = vec![id, (params.len() + 2) as u8, instruction];
        body.extend_from_slice(params);
        let mut pkt = vec![0xFF, 0xFF];
        pkt.extend_from_slice(&body);
        pkt.push(Self::checksum(&body));
        self.port.write_all(&pkt).map_err(io)?;
        // Status: FF FF id len err params.. checksum.
        let deadline = Instant::now() + self.timeout;
        let mut buf: Vec<u8> = Vec::new();
        loop {
            if Instant::now() > deadline {
                return Err(BackendError::Io(format!("protocol 1: no status from motor {id}")));
            }
            let mut chunk = [0u8; 64];
            match self.port.read(&mut chunk) {
                Ok(n) => buf.extend_from_slice(&chunk[..n]),
                Err(e)
                    if e.kind() == std::io::ErrorKind::TimedOut
                        || e.kind() == std::io::ErrorKind::WouldBlock => {}
                Err(e) => return Err(io(e)),
            }
            while buf.len() >= 2 && !(buf[0] == 0xFF && buf[1] == 0xFF) {
                buf.remove(0);
            }
            if buf.len() >= 4 {
                let len = buf[3] as usize;
                if buf.len() >= 4 + len {
                    let body = &buf[2..3 + len];
                    if Self::checksum(body) != buf[3 + len] {
                        return Err(BackendError::Io(format!("protocol 1: bad checksum from motor {id}")));
                    }
                    if buf[2] != id {
                        return Err(BackendError::Io(format!(
                            "protocol 1: status from motor {} instead of {id}",
                            buf[2]
                        )));
                    }
                    if buf[4] != 0 {
                        return Err(BackendError::Io(format!(
                            "protocol 1: motor {id} reports error 0x{:02x}",
                            buf[4]
                        )));
                    }
                    return Ok(buf[5..3 + len].to_vec());
                }
            }
        }
    }

    pub fn write(&mut self, id: u8, address: u8, data: &[u8]) -> Result<(), BackendError> {
        let mut p = vec![address];
        p.extend_from_slice(data);
        self.transfer(id, 3, &p).map(|_| ())
    }

    pub fn read_u16(&mut self, id: u8, address: u8) -> Result<u16, BackendError> {
        let r = self.transfer(id, 2, &[address, 2])?;
        if r.len() != 2 {
            return Err(BackendError::Io(format!(
                "protocol 1: motor {id} sent {} bytes, expected 2",
                r.len()
            )));
        }
        Ok(u16::from_le_bytes([r[0], r[1]]))
    }
}

enum Bus {
    V1(Protocol1Bus),
    V2(Box<dynamixel2::Bus<Vec<u8>, Vec<u8>>>),
}

/// One servo's mapping between normalised commands and encoder ticks.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ServoChannel {
    pub id: u8,
    /// Ticks at the bottom and top of the motor's range.
    pub min_tick: u32,
    pub max_tick: u32,
}

impl ServoChannel {
    /// Channels from a hand's motors: tick 0 is the fingers-open zero of the range.
    pub fn from_model(model: &HandModel) -> Vec<Self> {
        model
            .motors
            .iter()
            .map(|m| {
                let per_rad = m.ticks_per_rev as f64 / std::f64::consts::TAU;
                ServoChannel {
                    id: m.id,
                    min_tick: (m.range_rad[0] * per_rad).round().max(0.0) as u32,
                    max_tick: (m.range_rad[1] * per_rad).round().max(0.0) as u32,
                }
            })
            .collect()
    }

    pub fn ticks(&self, fraction: f64) -> u32 {
        let f = fraction.clamp(0.0, 1.0);
        (self.min_tick as f64 + f * (self.max_tick - self.min_tick) as f64).round() as u32
    }

    pub fn fraction(&self, ticks: u32) -> f64 {
        (ticks as f64 - self.min_tick as f64) / (self.max_tick - self.min_tick).max(1) as f64
    }
}

/// The hand's servos on one serial bus.
pub struct DynamixelBackend {
    bus: Bus,
    channels: Vec<ServoChannel>,
    last: Vec<f64>,
}

impl DynamixelBackend {
    /// Opens `path` at `baud` and configures every motor of `model`.
    pub fn open(path: &str, baud: u32, model: &HandModel) -> Result<Self, BackendError> {
        let port = SerialPort::open(path, baud).map_err(|e| BackendError::Io(format!("{path}: {e}")))?;
        Self::from_port(port, model)
    }

    /// Configures the motors on an open, raw-mode port.
    pub fn from_port(port: SerialPort, model: &HandModel) -> Result<Self, BackendError> {
        let protocol = model.motors[0].protocol;
        if let Some(m) = model.motors.iter().find(|m| m.protocol != protocol) {
            return Err(BackendError::Io(format!(
                "motor {} uses protocol {} but motor {} uses {protocol}: one bus speaks one protocol",
                m.name, m.protocol, model.motors[0].name
            )));
        }
        let channels = ServoChannel::from_model(model);
        let frac = model.torque_limit_fraction;
        let mut bus = if protocol == 1 {
            Bus::V1(Protocol1Bus::new(port)?)
        } else {
            let b = dynamixel2::Bus::new(port).map_err(io)?;
            Bus::V2(Box::new(b))
        };
        for c in &channels {
            match &mut bus {
                Bus::V1(b) => {
                    use table::p1::*;
                    b.write(c.id, TORQUE_ENABLE, &[0])?;
                    b.write(c.id, CW_ANGLE_LIMIT, &(c.min_tick as u16).to_le_bytes())?;
                    b.write(c.id, CCW_ANGLE_LIMIT, &(c.max_tick as u16).to_le_bytes())?;
                    b.write(c.id, TORQUE_LIMIT, &((frac * TORQUE_FULL).round() as u16).to_le_bytes())?;
                    b.write(c.id, TORQUE_ENABLE, &[1])?;
                }
                Bus::V2(b) => {
                    use table::p2::*;
                    b.write_u8(c.id, TORQUE_ENABLE, 0).map_err(io)?;
                    b.write_u8(c.id, OPERATING_MODE, POSITION_MODE).map_err(io)?;
                    b.write_u32(c.id, MIN_POSITION_LIMIT, c.min_tick).map_err(io)?;
                    b.write_u32(c.id, MAX_POSITION_LIMIT, c.max_tick).map_err(io)?;
                    b.write_u16(c.id, PWM_LIMIT, (frac * PWM_FULL).round() as u16).map_err(io)?;
                    b.write_u8(c.id, TORQUE_ENABLE, 1).map_err(io)?;
                }
            }
        }
        let n = channels.len();
        Ok(Self { bus, channels, last: vec![f64::NAN; n] })
    }

    /// Turns the torque of every motor off (release).
    pub fn torque_off(&mut self) -> Result<(), BackendError> {
        for c in &self.channels {
            match &mut self.bus {
                Bus::V1(b) => b.write(c.id, table::p1::TORQUE_ENABLE, &[0])?,
                Bus::V2(b) => b.write_u8(c.id, table::p2::TORQUE_ENABLE, 0).map(|_| ()).map_err(io)?,
            }
        }
        Ok(())
    }
}

impl MotorBackend for DynamixelBackend {
    fn n_motors(&self) -> usize {
        self.channels.len()
    }

    fn command(&mut self, positions: &[f64]) -> Result<(), BackendError> {
        if positions.len() != self.channels.len() {
            return Err(BackendError::Count { expected: self.channels.len(), got: positions.len() });
        }
        for (motor, &value) in positions.iter().enumerate() {
            if !(0.0..=1.0).contains(&value) {
                return Err(BackendError::OutOfRange { motor, value });
            }
        }
        for (c, &p) in self.channels.iter().zip(positions) {
            let t = c.ticks(p);
            match &mut self.bus {
                Bus::V1(b) => b.write(c.id, table::p1::GOAL_POSITION, &(t as u16).to_le_bytes())?,
                Bus::V2(b) => b.write_u32(c.id, table::p2::GOAL_POSITION, t).map(|_| ()).map_err(io)?,
            }
        }
        self.last = positions.to_vec();
        Ok(())
    }

    fn read(&mut self) -> Result<Vec<f64>, BackendError> {
        let mut out = Vec::with_capacity(self.channels.len());
        for c in &self.channels {
            let t = match &mut self.bus {
                Bus::V1(b) => b.read_u16(c.id, table::p1::PRESENT_POSITION)? as u32,
                Bus::V2(b) => b.read_u32(c.id, table::p2::PRESENT_POSITION).map_err(io)?.data,
            };
            out.push(c.fraction(t));
        }
        Ok(out)
    }
}

#[cfg(test)]
mod tests {
    //! An emulated servo bus on the other end of a pseudo-terminal pair.
    use super::*;
    use std::collections::HashMap;
    use std::sync::{Arc, Mutex};

    type Tables = Arc<Mutex<HashMap<u8, [u8; 256]>>>;

    fn crc(data: &[u8]) -> u16 {
        dynamixel2::checksum::calculate_checksum(0, data)
    }

    /// Serves protocol `proto` for motors `ids`; a written goal position moves the present
    /// position there at once, within the position limits, when torque is on.
    fn emulate(
        port: SerialPort,
        proto: u8,
        ids: Vec<u8>,
        tables: Tables,
        stop: Arc<std::sync::atomic::AtomicBool>,
    ) {
        let mut port = port;
        port.set_read_timeout(Duration::from_millis(20)).unwrap();
        let mut buf: Vec<u8> = Vec::new();
        while !stop.load(std::sync::atomic::Ordering::SeqCst) {
            let mut chunk = [0u8; 256];
            if let Ok(n) = port.read(&mut chunk) {
                buf.extend_from_slice(&chunk[..n]);
            }
            while let Some((id, instr, params, used)) = if proto == 2 { parse2(&buf) } else { parse1(&buf) } {
                buf.drain(..used);
                if !ids.contains(&id) {
                    continue;
                }
                let mut t = tables.lock().unwrap();
                let tab = t.entry(id).or_insert([0u8; 256]);
                let reply = handle(proto, tab, instr, &params);
                drop(t);
                let pkt = if proto == 2 { status2(id, &reply) } else { status1(id, &reply) };
                port.write_all(&pkt).unwrap();
            }
        }
    }

    fn parse2(b: &[u8]) -> Option<(u8, u8, Vec<u8>, usize)> {
        let start = b.windows(4).position(|w| w == [0xFF, 0xFF, 0xFD, 0x00])?;
        let b = &b[start..];
        if b.len() < 7 {
            return None;
        }
        let len = u16::from_le_bytes([b[5], b[6]]) as usize;
        if b.len() < 7 + len {
            return None;
        }
        let total = 7 + len;
        let want = u16::from_le_bytes([b[total - 2], b[total - 1]]);
        assert_eq!(crc(&b[..total - 2]), want, "bad CRC from the host");
        Some((b[4], b[7], b[8..total - 2].to_vec(), start + total))
    }

    fn parse1(b: &[u8]) -> Option<(u8, u8, Vec<u8>, usize)> {
        let start = b.windows(2).position(|w| w == [0xFF, 0xFF])?;
        let b = &b[start..];
        if b.len() < 4 {
            return None;
        }
        let len = b[3] as usize;
        if b.len() < 4 + len {
            return None;
        }
        assert_eq!(Protocol1Bus::checksum(&b[2..3 + len]), b[3 + len], "bad checksum from the host");
        Some((b[2], b[4], b[5..3 + len].to_vec(), start + 4 + len))
    }

    fn handle(proto: u8, tab: &mut [u8; 256], instr: u8, p: &[u8]) -> Vec<u8> {
        let (addr, rest) = if proto == 2 {
            (u16::from_le_bytes([p[0], p[1]]) as usize, &p[2..])
        } else {
            (p[0] as usize, &p[1..])
        };
        match instr {
            2 => {
                let n = if proto == 2 {
                    u16::from_le_bytes([rest[0], rest[1]]) as usize
                } else {
                    rest[0] as usize
                };
                tab[addr..addr + n].to_vec()
            }
            3 => {
                tab[addr..addr + rest.len()].copy_from_slice(rest);
                // Move instantly to a new goal, clipped to the limits.
                let (goal, present, lo, hi, torque, w) =
                    if proto == 2 { (116, 132, 52, 48, 64, 4) } else { (30, 36, 6, 8, 24, 2) };
                if addr == goal && tab[torque] == 1 {
                    let rd = |a: usize| -> u32 {
                        let mut v = [0u8; 4];
                        v[..w].copy_from_slice(&tab[a..a + w]);
                        u32::from_le_bytes(v)
                    };
                    let g = rd(goal).clamp(rd(lo), rd(hi));
                    tab[present..present + w].copy_from_slice(&g.to_le_bytes()[..w]);
                }
                Vec::new()
            }
            _ => Vec::new(),
        }
    }

    fn status2(id: u8, params: &[u8]) -> Vec<u8> {
        let len = (params.len() + 4) as u16;
        let mut p = vec![0xFF, 0xFF, 0xFD, 0x00, id, len as u8, (len >> 8) as u8, 0x55, 0];
        p.extend_from_slice(params);
        let c = crc(&p);
        p.extend_from_slice(&c.to_le_bytes());
        p
    }

    fn status1(id: u8, params: &[u8]) -> Vec<u8> {
        let mut body = vec![id, (params.len() + 2) as u8, 0];
        body.extend_from_slice(params);
        let mut p = vec![0xFF, 0xFF];
        p.extend_from_slice(&body);
        p.push(Protocol1Bus::checksum(&body));
        p
    }

    fn run(hand: &str) -> (Vec<f64>, HashMap<u8, [u8; 256]>, u8) {
        let model = HandModel::load_named(&HandModel::default_dir(), hand).unwrap();
        let proto = model.motors[0].protocol;
        let (host, servo) = SerialPort::pair().unwrap();
        let tables: Tables = Arc::new(Mutex::new(HashMap::new()));
        let stop = Arc::new(std::sync::atomic::AtomicBool::new(false));
        let ids: Vec<u8> = model.motors.iter().map(|m| m.id).collect();
        let h = {
            let (t, s) = (tables.clone(), stop.clone());
            std::thread::spawn(move || emulate(servo, proto, ids, t, s))
        };
        let mut host = host;
        let mut cfg = host.get_configuration().unwrap();
        cfg.set_baud_rate(57600).unwrap();
        host.set_configuration(&cfg).unwrap();
        host.set_read_timeout(Duration::from_millis(100)).unwrap();
        let mut dxl = DynamixelBackend::from_port(host, &model).unwrap();
        dxl.command(&[0.25, 0.75]).unwrap();
        let back = dxl.read().unwrap();
        assert!(dxl.command(&[1.2, 0.0]).is_err());
        assert!(dxl.command(&[0.5]).is_err());
        dxl.torque_off().unwrap();
        stop.store(true, std::sync::atomic::Ordering::SeqCst);
        h.join().unwrap();
        let t = tables.lock().unwrap().clone();
        (back, t, proto)
    }

    #[test]
    fn protocol_1_servo_on_a_pty() {
        let (back, t, proto) = run("t42_pf");
        assert_eq!(proto, 1);
        let tick = 1.0
            / ServoChannel::from_model(&HandModel::load_named(&HandModel::default_dir(), "t42_pf").unwrap())
                [0]
            .max_tick as f64;
        assert!((back[0] - 0.25).abs() <= tick && (back[1] - 0.75).abs() <= tick, "{back:?}");
        let tab = &t[&1];
        // Torque capped at 0.4 of full scale, limits set, torque off at the end.
        assert_eq!(u16::from_le_bytes([tab[34], tab[35]]), (0.4f64 * 1023.0).round() as u16);
        assert!(u16::from_le_bytes([tab[8], tab[9]]) > 0);
        assert_eq!(tab[24], 0);
    }

    #[test]
    fn protocol_2_servo_on_a_pty_through_dynamixel2() {
        // The T42 PP file uses protocol 1 MX-28s; switch it to protocol 2 (MX 2.0 firmware).
        let dir = std::env::temp_dir().join(format!("ambidex_dxl_{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let text = std::fs::read_to_string(HandModel::default_dir().join("t42_pp.yaml")).unwrap();
        std::fs::write(
            dir.join("t42_p2.yaml"),
            text.replace("protocol: 1", "protocol: 2").replace("hand: t42_pp", "hand: t42_p2"),
        )
        .unwrap();
        let model = HandModel::load_named(&dir, "t42_p2").unwrap();
        let (host, servo) = SerialPort::pair().unwrap();
        let tables: Tables = Arc::new(Mutex::new(HashMap::new()));
        let stop = Arc::new(std::sync::atomic::AtomicBool::new(false));
        let h = {
            let (t, s) = (tables.clone(), stop.clone());
            std::thread::spawn(move || emulate(servo, 2, vec![1, 2], t, s))
        };
        let mut host = host;
        let mut cfg = host.get_configuration().unwrap();
        cfg.set_baud_rate(57600).unwrap();
        host.set_configuration(&cfg).unwrap();
        host.set_read_timeout(Duration::from_millis(100)).unwrap();
        let mut dxl = DynamixelBackend::from_port(host, &model).unwrap();
        dxl.command(&[0.1, 0.9]).unwrap();
        let back = dxl.read().unwrap();
        assert!((back[0] - 0.1).abs() < 1e-3 && (back[1] - 0.9).abs() < 1e-3, "{back:?}");
        stop.store(true, std::sync::atomic::Ordering::SeqCst);
        h.join().unwrap();
        let t = tables.lock().unwrap();
        let tab = &t[&2];
        assert_eq!(tab[11], 3, "position mode");
        assert_eq!(u16::from_le_bytes([tab[36], tab[37]]), (0.4f64 * 885.0).round() as u16);
        std::fs::remove_dir_all(&dir).ok();
    }
}
