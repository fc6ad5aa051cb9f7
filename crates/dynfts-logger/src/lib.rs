//! The companion logger: an FMI 2.0 Co-Simulation master that steps any FMU and records
//! every input, output and local variable to MCAP (and CSV), for Foxglove and Rerun. It
//! reaches FMUs only through their C ABI ([`import`]), as any master would, and knows
//! nothing of the physics but the rig it can drive a `strain` input with.
//!
//! [`session::run`] is one run; [`mcap_writer`] the chunked MCAP writer, [`ros2`] the
//! message encodings, [`mcap_log`] the channels of a run, [`recover`] the rebuild of a
//! file whose writer died.
#![warn(missing_docs)]

pub mod drive;
pub mod import;
pub mod layout;
pub mod live;
pub mod mcap_log;
pub mod mcap_writer;
pub mod recover;
pub mod ros2;
pub mod session;
pub mod supervise;
pub mod system;

pub use drive::{FmuPlant, InputHold};
pub use layout::Channels;
pub use session::{RunConfig, Source, run};
