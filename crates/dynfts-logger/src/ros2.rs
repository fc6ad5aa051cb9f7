//! ROS 2 messages in CDR (little-endian XCDR1), the encoding both Foxglove and Rerun read
//! from MCAP: `sensor_msgs/msg/JointState` for signal groups (Rerun turns `name[]` into
//! series names) and `rcl_interfaces/msg/Log` for the FMU's log messages.

/// The `ros2msg` schema of sensor_msgs/msg/JointState with its dependencies.
pub const JOINT_STATE_SCHEMA: &str = "std_msgs/Header header\n\
string[] name\n\
float64[] position\n\
float64[] velocity\n\
float64[] effort\n\
================================================================================\n\
MSG: std_msgs/Header\n\
builtin_interfaces/Time stamp\n\
string frame_id\n\
================================================================================\n\
MSG: builtin_interfaces/Time\n\
int32 sec\n\
uint32 nanosec\n";

/// The `ros2msg` schema of rcl_interfaces/msg/Log with its dependency.
pub const LOG_SCHEMA: &str = "byte DEBUG=10\n\
byte INFO=20\n\
byte WARN=30\n\
byte ERROR=40\n\
byte FATAL=50\n\
builtin_interfaces/Time stamp\n\
uint8 level\n\
string name\n\
string msg\n\
string file\n\
string function\n\
uint32 line\n\
================================================================================\n\
MSG: builtin_interfaces/Time\n\
int32 sec\n\
uint32 nanosec\n";

/// Log levels of rcl_interfaces/msg/Log.
pub mod level {
    /// Information.
    pub const INFO: u8 = 20;
    /// A warning.
    pub const WARN: u8 = 30;
    /// An error.
    pub const ERROR: u8 = 40;
    /// A fatal error.
    pub const FATAL: u8 = 50;
}

/// A CDR byte buffer after its 4-byte encapsulation header (CDR_LE).
struct Cdr<'a> {
    buf: &'a mut Vec<u8>,
}

impl<'a> Cdr<'a> {
    fn start(buf: &'a mut Vec<u8>) -> Cdr<'a> {
        buf.clear();
        buf.extend_from_slice(&[0x00, 0x01, 0x00, 0x00]);
        Cdr { buf }
    }
    /// Alignment counts from the end of the encapsulation header.
    fn align(&mut self, n: usize) {
        while !(self.buf.len() - 4).is_multiple_of(n) {
            self.buf.push(0);
        }
    }
    fn u32(&mut self, v: u32) {
        self.align(4);
        self.buf.extend_from_slice(&v.to_le_bytes());
    }
    fn i32(&mut self, v: i32) {
        self.align(4);
        self.buf.extend_from_slice(&v.to_le_bytes());
    }
    fn u8(&mut self, v: u8) {
        self.buf.push(v);
    }
    fn string(&mut self, s: &str) {
        self.u32(s.len() as u32 + 1);
        self.buf.extend_from_slice(s.as_bytes());
        self.buf.push(0);
    }
    fn stamp(&mut self, ns: u64) {
        self.i32((ns / 1_000_000_000) as i32);
        self.u32((ns % 1_000_000_000) as u32);
    }
}

/// A JointState encoder for one fixed list of names: everything after the stamp up to
/// the position values is precomputed, so a message costs a copy and the values.
pub struct JointStateEncoder {
    middle: Vec<u8>,
    buf: Vec<u8>,
}

impl JointStateEncoder {
    /// An encoder for signals called `names`.
    pub fn new(names: &[String]) -> JointStateEncoder {
        let mut tmp = Vec::new();
        let mut c = Cdr::start(&mut tmp);
        c.stamp(0);
        let after_stamp = c.buf.len();
        c.string(""); // frame_id
        c.u32(names.len() as u32);
        for n in names {
            c.string(n);
        }
        c.u32(names.len() as u32);
        c.align(8);
        let middle = tmp[after_stamp..].to_vec();
        JointStateEncoder {
            middle,
            buf: Vec::with_capacity(tmp.len() + 8 * names.len() + 8),
        }
    }

    /// The message at log time `ns` with `position` = `values`.
    pub fn encode(&mut self, ns: u64, values: &[f64]) -> &[u8] {
        let mut c = Cdr::start(&mut self.buf);
        c.stamp(ns);
        c.buf.extend_from_slice(&self.middle);
        for v in values {
            c.buf.extend_from_slice(&v.to_le_bytes());
        }
        c.u32(0); // velocity[]
        c.u32(0); // effort[]
        &self.buf
    }
}

/// Encodes one rcl_interfaces/msg/Log.
pub fn encode_log(buf: &mut Vec<u8>, ns: u64, level: u8, name: &str, msg: &str, function: &str) {
    let mut c = Cdr::start(buf);
    c.stamp(ns);
    c.u8(level);
    c.string(name);
    c.string(msg);
    c.string("");
    c.string(function);
    c.u32(0);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn joint_state_layout_matches_cdr_rules() {
        let mut e = JointStateEncoder::new(&["a".into(), "bc".into()]);
        let m = e.encode(1_500_000_000, &[1.0, -2.0]).to_vec();
        assert_eq!(&m[..4], &[0, 1, 0, 0]);
        assert_eq!(i32::from_le_bytes(m[4..8].try_into().unwrap()), 1);
        assert_eq!(
            u32::from_le_bytes(m[8..12].try_into().unwrap()),
            500_000_000
        );
        // frame_id "" is length 1 plus NUL, then 3 bytes of padding to the names count.
        assert_eq!(u32::from_le_bytes(m[12..16].try_into().unwrap()), 1);
        assert_eq!(u32::from_le_bytes(m[20..24].try_into().unwrap()), 2);
        // The doubles sit 8-aligned relative to the end of the encapsulation header.
        let n = m.len();
        let first = n - 8 - 16;
        assert_eq!((first - 4) % 8, 0);
        assert_eq!(
            f64::from_le_bytes(m[first..first + 8].try_into().unwrap()),
            1.0
        );
        assert_eq!(
            f64::from_le_bytes(m[first + 8..first + 16].try_into().unwrap()),
            -2.0
        );
        assert_eq!(&m[n - 8..], &[0; 8]);
    }
}
