//! The node's log: ROS-formatted lines on stderr and the same on `/rosout`, stamped with the
//! node's clock (simulated when `use_sim_time`), with throttling for per-frame warnings so a
//! stream of bad frames cannot flood either.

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

pub struct Logger {
    name: String,
    level: LogLevel,
    rosout: Option<NodeLoggingHandle>,
    clock: std::sync::Arc<RosClock>,
    /// Per throttle key: when it last logged and how many were held back since.
    throttled: Mutex<HashMap<&'static str, (Instant, u64)>>,
}

impl Logger {
    /// Logs as `name` at `level` and above; to `/rosout` as well when `rosout` is given.
    pub fn new(name: &str, level: LogLevel, rosout: Option<NodeLoggingHandle>, clock: std::sync::Arc<RosClock>) -> Logger {
        Logger { name: name.trim_start_matches('/').replace('/', "."), level, rosout, clock, throttled: Mutex::default() }
    }

    pub fn log(&self, level: LogLevel, msg: &str) {
        if level < self.level {
            return;
        }
        let stamp = self.clock.now();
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
            rosout.rosout_raw(time, level, &self.name, msg, file!(), "", line!());
        }
    }

    pub fn info(&self, msg: &str) {
        self.log(LogLevel::Info, msg)
    }

    pub fn warn(&self, msg: &str) {
        self.log(LogLevel::Warn, msg)
    }

    pub fn error(&self, msg: &str) {
        self.log(LogLevel::Error, msg)
    }

    /// A warning logged at most once per `period` for `key`; the next one says how many were
    /// held back. The message is only built when it is logged.
    pub fn warn_throttled(&self, key: &'static str, period: Duration, msg: impl FnOnce() -> String) {
        let held_back = {
            let mut throttled = self.throttled.lock().unwrap_or_else(PoisonError::into_inner);
            match throttled.get_mut(key) {
                Some((last, held)) if last.elapsed() < period => {
                    *held += 1;
                    return;
                }
                Some((last, held)) => {
                    *last = Instant::now();
                    std::mem::take(held)
                }
                None => {
                    throttled.insert(key, (Instant::now(), 0));
                    0
                }
            }
        };
        let msg = msg();
        if held_back == 0 {
            self.warn(&msg)
        } else {
            self.warn(&format!("{msg} ({held_back} more like this not logged)"))
        }
    }
}
