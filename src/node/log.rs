//! The node's log: a `log` backend writing ROS-formatted lines on stderr and the same on
//! `/rosout` (with the caller's file and line), stamped with the node's clock (simulated when
//! `use_sim_time`), and throttling for per-frame warnings so a stream of bad frames cannot
//! flood either. Library code logs with `log`'s macros.

use super::ros_args::LogLevel;
use crate::msgs::builtin_interfaces::Time;
use ros2_client::dds::{NodeLoggingHandle, RosoutRaw};
use std::collections::HashMap;
use std::sync::{Mutex, PoisonError, RwLock};
use std::time::{Duration, Instant, SystemTime};

/// The node's time: the wall clock, or the last `/clock` message under `use_sim_time` (zero
/// until the first arrives, as in rclcpp).
#[derive(Debug)]
pub struct RosClock {
    simulated: Option<RwLock<Time>>,
}

impl RosClock {
    pub fn new(use_sim_time: bool) -> RosClock {
        RosClock { simulated: use_sim_time.then(|| RwLock::new(Time::default())) }
    }

    /// A `/clock` message arrived (ignored on the wall clock).
    pub fn set(&self, t: Time) {
        if let Some(sim) = &self.simulated {
            *sim.write().unwrap_or_else(PoisonError::into_inner) = t;
        }
    }

    pub fn now(&self) -> Time {
        match &self.simulated {
            Some(sim) => *sim.read().unwrap_or_else(PoisonError::into_inner),
            None => Time::from_nanos(SystemTime::now().duration_since(SystemTime::UNIX_EPOCH).map_or(0, |d| d.as_nanos() as u64)),
        }
    }
}

/// The node's `log` backend: records of this crate (targets `irl_costmap::...`; the DDS
/// stack's own records are left out) at the `--log-level` and above, as ROS-formatted lines on
/// stderr and on `/rosout` with their caller's file, line and module, stamped with the node's
/// clock. Installed once per process by [`RosLog::install`].
pub struct RosLog {
    name: String,
    level: LogLevel,
    rosout: Option<NodeLoggingHandle>,
    clock: std::sync::Arc<RosClock>,
}

impl RosLog {
    /// Logs as `name` at `level` and above; to `/rosout` as well when `rosout` is given.
    pub fn new(name: &str, level: LogLevel, rosout: Option<NodeLoggingHandle>, clock: std::sync::Arc<RosClock>) -> RosLog {
        RosLog { name: name.trim_start_matches('/').replace('/', "."), level, rosout, clock }
    }

    /// Makes this the process's logger; false if one was installed before (that one stays).
    pub fn install(self) -> bool {
        let filter = match self.level {
            LogLevel::Debug => log::LevelFilter::Debug,
            LogLevel::Info => log::LevelFilter::Info,
            LogLevel::Warn => log::LevelFilter::Warn,
            LogLevel::Error | LogLevel::Fatal => log::LevelFilter::Error,
        };
        let installed = log::set_boxed_logger(Box::new(self)).is_ok();
        if installed {
            log::set_max_level(filter);
        }
        installed
    }

    fn level_of(level: log::Level) -> LogLevel {
        match level {
            log::Level::Error => LogLevel::Error,
            log::Level::Warn => LogLevel::Warn,
            log::Level::Info => LogLevel::Info,
            log::Level::Debug | log::Level::Trace => LogLevel::Debug,
        }
    }
}

impl log::Log for RosLog {
    fn enabled(&self, metadata: &log::Metadata) -> bool {
        metadata.target().starts_with(env!("CARGO_CRATE_NAME")) && Self::level_of(metadata.level()) >= self.level
    }

    fn log(&self, record: &log::Record) {
        if !self.enabled(record.metadata()) {
            return;
        }
        let (level, msg, stamp) = (Self::level_of(record.level()), record.args().to_string(), self.clock.now());
        let tag = match level {
            LogLevel::Debug => "DEBUG",
            LogLevel::Info => "INFO",
            LogLevel::Warn => "WARN",
            LogLevel::Error => "ERROR",
            LogLevel::Fatal => "FATAL",
        };
        eprintln!("[{tag}] [{}.{:09}] [{}]: {msg}", stamp.sec, stamp.nanosec, self.name);
        if let Some(rosout) = &self.rosout {
            let level = match level {
                LogLevel::Debug => ros2_client::log::LogLevel::Debug,
                LogLevel::Info => ros2_client::log::LogLevel::Info,
                LogLevel::Warn => ros2_client::log::LogLevel::Warn,
                LogLevel::Error => ros2_client::log::LogLevel::Error,
                LogLevel::Fatal => ros2_client::log::LogLevel::Fatal,
            };
            let time = ros2_client::builtin_interfaces::Time::new(stamp.sec, stamp.nanosec);
            let (file, function, line) = (record.file().unwrap_or(""), record.module_path().unwrap_or(""), record.line().unwrap_or(0));
            rosout.rosout_raw(time, level, &self.name, &msg, file, function, line);
        }
    }

    fn flush(&self) {}
}

/// Per-frame warnings at most once per period per key, so that a stream of bad frames cannot
/// flood the log; the next one says how many were held back ([`warn_throttled!`]).
#[derive(Debug, Default)]
pub struct Throttle {
    /// Per key: when it last passed and how many were held back since.
    last: Mutex<HashMap<&'static str, (Instant, u64)>>,
}

impl Throttle {
    /// `Some(held back since the last)` when a message for `key` may be logged now.
    pub fn pass(&self, key: &'static str, period: Duration) -> Option<u64> {
        let mut last = self.last.lock().unwrap_or_else(PoisonError::into_inner);
        match last.get_mut(key) {
            Some((at, held)) if at.elapsed() < period => {
                *held += 1;
                None
            }
            Some((at, held)) => {
                *at = Instant::now();
                Some(std::mem::take(held))
            }
            None => {
                last.insert(key, (Instant::now(), 0));
                Some(0)
            }
        }
    }
}

/// `log::warn!` through a [`Throttle`]: `warn_throttled!(throttle, key, period, "fmt", args..)`;
/// the message is only formatted when it is logged, and the record names the caller's line.
macro_rules! warn_throttled {
    ($throttle:expr, $key:expr, $period:expr, $($arg:tt)+) => {
        if let Some(held) = $throttle.pass($key, $period) {
            let msg = format!($($arg)+);
            if held == 0 {
                log::warn!("{msg}");
            } else {
                log::warn!("{msg} ({held} more like this not logged)");
            }
        }
    };
}
pub(crate) use warn_throttled;
