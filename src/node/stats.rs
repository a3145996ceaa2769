//! What the node reports on `/diagnostics`: input rate, latency (a frame's arrival to its map's
//! publication: waiting plus inference), dropped, bad and resent frames, per period and in total;
//! and the watchdog: an inference that holds one frame longer than a period is an ERROR.

use crate::msgs::diagnostic_msgs::{DiagnosticStatus, KeyValue};
use std::sync::{Mutex, PoisonError};
use std::time::{Duration, Instant};

/// Latencies kept per period at most (at 1 kHz input and a 1 s period, every one).
const MAX_LATENCIES: usize = 1024;

/// Where a frame's time went between its message's arrival and its map's publication (the
/// rest is waiting in the one-frame mailbox for the inference thread).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct FrameTimes {
    /// Taking the message from DDS: its deserialisation.
    pub decode: Duration,
    /// Its lidar features: a GridMap's layers, or a cloud accumulated and gridded.
    pub features: Duration,
    /// The network's forward pass (or the prior).
    pub forward: Duration,
    /// The published values and messages from the costs.
    pub values: Duration,
    /// Handing the messages to DDS.
    pub publish: Duration,
}

impl FrameTimes {
    const STAGES: [&'static str; 5] = ["decode", "features", "forward", "values", "publish"];

    fn ms(&self) -> [f32; 5] {
        [self.decode, self.features, self.forward, self.values, self.publish].map(|d| d.as_secs_f32() * 1e3)
    }
}

#[derive(Debug, Default)]
struct Counts {
    received: u64,
    dropped: u64,
    bad: u64,
    published: u64,
    /// Frames refused as resends of the one before ([`crate::pipeline::FrameError::Duplicate`]):
    /// not bad input, but a sign of a peer retrying or a topic relayed twice.
    duplicates: u64,
    /// Messages (input, odometry, TF) that found the features thread's queue full.
    queue_full: u64,
    period_received: u64,
    period_dropped: u64,
    period_queue_full: u64,
    period_bad: u64,
    latencies_ms: Vec<f32>,
    /// Per published frame of the period, [`FrameTimes`] in ms.
    stages_ms: Vec<[f32; 5]>,
    last_input: Option<Instant>,
    /// Why the latest bad frame was dropped.
    last_bad: Option<String>,
    /// When the inference thread took the frame it is working on (none: it waits for one).
    inferring_since: Option<Instant>,
}

/// Counters shared by the DDS and inference threads.
#[derive(Debug, Default)]
pub struct PipelineStats {
    counts: Mutex<Counts>,
}

impl PipelineStats {
    fn with<R>(&self, f: impl FnOnce(&mut Counts) -> R) -> R {
        f(&mut self.counts.lock().unwrap_or_else(PoisonError::into_inner))
    }

    /// An input message was taken from DDS.
    pub fn received(&self) {
        self.with(|c| {
            c.received += 1;
            c.period_received += 1;
            c.last_input = Some(Instant::now());
        })
    }

    /// A frame's features pushed out a frame that was never inferred.
    pub fn replaced(&self) {
        self.with(|c| {
            c.dropped += 1;
            c.period_dropped += 1;
        })
    }

    /// A message found the features thread's queue full and was dropped.
    pub fn queue_full(&self) {
        self.with(|c| {
            c.queue_full += 1;
            c.period_queue_full += 1;
        })
    }

    /// A message or frame was bad and dropped, for the reason `why`.
    pub fn bad(&self, why: &str) {
        self.with(|c| {
            c.bad += 1;
            c.period_bad += 1;
            c.last_bad = Some(why.into());
        })
    }

    /// The inference thread took a frame (`true`) or is done with it (`false`).
    pub fn inferring(&self, busy: bool) {
        self.with(|c| c.inferring_since = busy.then(Instant::now))
    }

    /// A frame was a resend of the one before it, and dropped.
    pub fn duplicate(&self) {
        self.with(|c| c.duplicates += 1)
    }

    /// A cost map went out, `latency` after its frame's message arrived, its time spent as
    /// `times` says.
    pub fn published(&self, latency: Duration, times: FrameTimes) {
        self.with(|c| {
            c.published += 1;
            if c.latencies_ms.len() < MAX_LATENCIES {
                c.latencies_ms.push(latency.as_secs_f32() * 1e3);
                c.stages_ms.push(times.ms());
            }
        })
    }

    /// The status for the period of length `period` that ends now; starts the next period.
    pub fn status(&self, name: &str, model: &str, period: Duration) -> DiagnosticStatus {
        self.with(|c| {
            let sorted = |mut values: Vec<f32>| {
                values.sort_by(f32::total_cmp);
                values
            };
            let percentile = |sorted: &[f32], p: f64| {
                sorted.get(((sorted.len() as f64 - 1.0) * p).round() as usize).map_or("n/a".to_string(), |v| format!("{v:.1}"))
            };
            let lat = sorted(std::mem::take(&mut c.latencies_ms));
            let stages = std::mem::take(&mut c.stages_ms);
            let rate = c.period_received as f64 / period.as_secs_f64();
            let silent = c.last_input.is_none_or(|t| t.elapsed() > 2 * period);
            // Bad frames first: input that arrives and is all dropped (a cloud with no
            // transform) is not "no input".
            let last_bad = c.last_bad.as_deref().unwrap_or("");
            // A stalled inference first: the last map stays latched and looks current, so
            // a planner must hear that nothing new comes (docs/design.md section 2).
            let stalled = c.inferring_since.map(|t| t.elapsed()).filter(|held| *held > period);
            let (level, message) = if let Some(held) = stalled {
                (
                    DiagnosticStatus::ERROR,
                    format!("inference stalled: one frame held {:.1} s, no cost map published since", held.as_secs_f64()),
                )
            } else if c.period_bad > 0 {
                (DiagnosticStatus::WARN, format!("{} bad frames dropped; the last: {last_bad}", c.period_bad))
            } else if silent {
                (DiagnosticStatus::WARN, "no input".to_string())
            } else if c.period_queue_full > 0 {
                (DiagnosticStatus::WARN, format!("{} messages dropped: the features thread is behind", c.period_queue_full))
            } else if c.period_dropped > 0 {
                (DiagnosticStatus::WARN, format!("{} frames dropped: input faster than inference", c.period_dropped))
            } else {
                (DiagnosticStatus::OK, "ok".to_string())
            };
            let kv = |key: &str, value: String| KeyValue { key: key.into(), value };
            let mut values = vec![
                kv("input_rate_hz", format!("{rate:.2}")),
                kv("latency_ms_p50", percentile(&lat, 0.5)),
                kv("latency_ms_max", percentile(&lat, 1.0)),
                kv("dropped_frames", c.period_dropped.to_string()),
                kv("bad_frames", c.period_bad.to_string()),
                kv("frames_received_total", c.received.to_string()),
                kv("maps_published_total", c.published.to_string()),
                kv("dropped_frames_total", c.dropped.to_string()),
                kv("bad_frames_total", c.bad.to_string()),
                kv("duplicate_frames_total", c.duplicates.to_string()),
                kv("queue_full_dropped_total", c.queue_full.to_string()),
                kv("last_bad_frame", last_bad.to_string()),
                kv("model", model.to_string()),
            ];
            // The median of each stage, from arrival to publication: where the latency goes.
            for (k, stage) in FrameTimes::STAGES.iter().enumerate() {
                values.push(kv(&format!("{stage}_ms_p50"), percentile(&sorted(stages.iter().map(|s| s[k]).collect()), 0.5)));
            }
            (c.period_received, c.period_dropped, c.period_bad, c.period_queue_full) = (0, 0, 0, 0);
            DiagnosticStatus { level, name: name.into(), message, hardware_id: String::new(), values }
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn value<'a>(s: &'a DiagnosticStatus, key: &str) -> &'a str {
        &s.values.iter().find(|kv| kv.key == key).unwrap().value
    }

    #[test]
    fn a_period_reports_its_own_counts_and_the_totals() {
        let stats = PipelineStats::default();
        let s = stats.status("n", "manual", Duration::from_secs(1));
        assert_eq!((s.level, s.message.as_str()), (DiagnosticStatus::WARN, "no input"));
        for _ in 0..4 {
            stats.received();
        }
        stats.replaced();
        let forward = |ms| FrameTimes { forward: Duration::from_millis(ms), decode: Duration::from_millis(1), ..Default::default() };
        stats.published(Duration::from_millis(30), forward(25));
        stats.published(Duration::from_millis(10), forward(5));
        stats.published(Duration::from_millis(20), forward(15));
        let s = stats.status("n", "manual", Duration::from_secs(2));
        assert_eq!(s.level, DiagnosticStatus::WARN);
        assert_eq!((value(&s, "input_rate_hz"), value(&s, "dropped_frames")), ("2.00", "1"));
        assert_eq!((value(&s, "latency_ms_p50"), value(&s, "latency_ms_max")), ("20.0", "30.0"));
        assert_eq!((value(&s, "forward_ms_p50"), value(&s, "decode_ms_p50"), value(&s, "publish_ms_p50")), ("15.0", "1.0", "0.0"));
        stats.received();
        stats.bad("a grid of 4x5 cells");
        stats.duplicate();
        let s = stats.status("n", "manual", Duration::from_secs(1));
        assert_eq!((value(&s, "dropped_frames"), value(&s, "dropped_frames_total"), value(&s, "bad_frames_total")), ("0", "1", "1"));
        assert_eq!(value(&s, "duplicate_frames_total"), "1");
        assert_eq!(s.message, "1 bad frames dropped; the last: a grid of 4x5 cells");
        stats.received();
        stats.queue_full();
        let s = stats.status("n", "manual", Duration::from_secs(1));
        assert_eq!((s.message.as_str(), value(&s, "queue_full_dropped_total")), ("1 messages dropped: the features thread is behind", "1"));
        // Input that is all bad says why, not "no input".
        std::thread::sleep(Duration::from_millis(5));
        stats.bad("no transform from `velodyne` to `base_link`");
        let s = stats.status("n", "manual", Duration::from_millis(1));
        assert_eq!(s.message, "1 bad frames dropped; the last: no transform from `velodyne` to `base_link`");
        stats.received();
        assert_eq!(stats.status("n", "manual", Duration::from_secs(1)).level, DiagnosticStatus::OK);
    }

    #[test]
    fn an_inference_that_holds_a_frame_longer_than_a_period_is_an_error() {
        let stats = PipelineStats::default();
        stats.received();
        stats.inferring(true);
        assert_eq!(stats.status("n", "manual", Duration::from_secs(1)).level, DiagnosticStatus::OK, "a frame in hand is no stall");
        std::thread::sleep(Duration::from_millis(20));
        stats.received();
        let s = stats.status("n", "manual", Duration::from_millis(10));
        assert_eq!(s.level, DiagnosticStatus::ERROR, "{}", s.message);
        assert!(s.message.starts_with("inference stalled: one frame held 0.0"), "{}", s.message);
        stats.inferring(false);
        stats.received();
        assert_eq!(stats.status("n", "manual", Duration::from_millis(10)).level, DiagnosticStatus::OK);
    }
}
