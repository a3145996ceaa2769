//! `builtin_interfaces`: time stamps.
use serde::{Deserialize, Serialize};

/// A point in time: seconds and nanoseconds since the clock's epoch.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
pub struct Time {
    pub sec: i32,
    pub nanosec: u32,
}

impl Time {
    /// From nanoseconds since the epoch (the unit of bag log times).
    pub fn from_nanos(nanos: u64) -> Self {
        Time { sec: (nanos / 1_000_000_000) as i32, nanosec: (nanos % 1_000_000_000) as u32 }
    }

    /// Nanoseconds since the epoch; times before it saturate to 0.
    pub fn as_nanos(&self) -> u64 {
        (self.sec.max(0) as u64) * 1_000_000_000 + self.nanosec as u64
    }

    pub fn from_secs_f64(secs: f64) -> Self {
        Self::from_nanos((secs.max(0.0) * 1e9).round() as u64)
    }

    pub fn as_secs_f64(&self) -> f64 {
        self.sec as f64 + self.nanosec as f64 * 1e-9
    }
}

super::ros_message!("builtin_interfaces", Time);
