//! The node on DDS (ros2-client): the input subscription (with `/odom` for point clouds),
//! `/clock` for sim time, the cost-map publishers, `/rosout` and `/diagnostics`. The DDS thread
//! takes messages, turns them into features ([`FeatureSource`]: every point cloud must be
//! accumulated) and leaves the newest in a [`LatestSlot`]; the model runs on its own thread, so
//! a slow model never blocks DDS and nothing queues without bound.

use super::endpoint::{self, dds, domain_id, publisher, subscription, NodeError, DIAGNOSTICS, LATCHED, SENSOR};
use super::log::{warn_throttled, RosClock, RosLog, Throttle};
use super::parameter_services::{service_mapping, ParameterServices};
use super::parameters::Tunables;
use super::ros_args::LogLevel;
use super::{
    Configured, FrameTimes, InputKind, LatestSlot, PipelineStats, CLOCK_TOPIC, COSTMAP_RAW_TOPIC, COSTMAP_TOPIC, DIAGNOSTICS_TOPIC,
    ODOM_TOPIC, TF_STATIC_TOPIC, TF_TOPIC,
};
use crate::grid::FeatureGrid;
use crate::msgs::diagnostic_msgs::DiagnosticArray;
use crate::msgs::grid_map_msgs::GridMap;
use crate::msgs::nav2_msgs::Costmap;
use crate::msgs::nav_msgs::{OccupancyGrid, Odometry};
use crate::msgs::rosgraph_msgs::Clock;
use crate::msgs::sensor_msgs::PointCloud2;
use crate::msgs::std_msgs::Header;
use crate::msgs::tf2_msgs::TFMessage;
use crate::pipeline::{CostMapper, FeatureSource, FrameError, Input};
use ros2_client::dds::rustdds::mio1::{Events, Interest, Poll, Token};
use ros2_client::qos::History;
use ros2_client::{Context, ContextOptions, Node, NodeName, NodeOptions, Publisher, QosProfile, Subscription};
use serde::de::DeserializeOwned;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex, PoisonError};
use std::time::{Duration, Instant};

/// Why a thread that should run until shutdown has ended: its panic message, if it panicked.
fn why_it_ended(thread: std::thread::JoinHandle<()>) -> String {
    match thread.join() {
        Ok(()) => "it returned".into(),
        Err(panic) => match (panic.downcast_ref::<&str>(), panic.downcast_ref::<String>()) {
            (Some(s), _) => format!("panicked: {s}"),
            (_, Some(s)) => format!("panicked: {s}"),
            _ => "panicked".into(),
        },
    }
}

const INPUT: Token = Token(0);
const CLOCK: Token = Token(1);
const ODOM: Token = Token(2);
const PARAMETERS: Token = Token(3);
const TF_STATIC: Token = Token(4);
const TF: Token = Token(5);
/// How often a warning of one kind may be logged.
const WARN_EVERY: Duration = Duration::from_secs(5);

/// A frame's features waiting for the model.
struct Frame {
    features: FeatureGrid,
    /// When its message was taken from DDS, and how long decoding it and making its features took.
    received: Instant,
    decode: Duration,
    made_in: Duration,
}

/// The node's publishers and subscriptions.
struct Endpoints {
    costmap_topic: String,
    costmap: Publisher<OccupancyGrid>,
    /// Always there, as Nav2's `costmap_raw`: `publish_raw` may be set while the node runs.
    raw: Publisher<Costmap>,
    diagnostics: Publisher<DiagnosticArray>,
    input: InputSubscription,
    clock: Option<Subscription<Clock>>,
    odom_topic: String,
    odom: Option<Subscription<Odometry>>,
    /// `/tf_static` and `/tf`, for point clouds placed by TF (no `input.sensor_pose`).
    tf: Option<(Subscription<TFMessage>, Subscription<TFMessage>)>,
}

impl Endpoints {
    fn create(
        node: &mut Node,
        names: &super::ros_args::NodeNames,
        params: &super::NodeParams,
        input_topic: &str,
    ) -> Result<Endpoints, NodeError> {
        let costmap_topic = names.resolve(COSTMAP_TOPIC)?;
        let costmap = publisher::<OccupancyGrid>(node, &costmap_topic, LATCHED)?;
        let raw = publisher::<Costmap>(node, &names.resolve(COSTMAP_RAW_TOPIC)?, LATCHED)?;
        let diagnostics = publisher::<DiagnosticArray>(node, &names.resolve(DIAGNOSTICS_TOPIC)?, DIAGNOSTICS)?;
        let input = match params.input.kind {
            InputKind::GridMap => InputSubscription::GridMap(subscription(node, input_topic, SENSOR)?),
            InputKind::PointCloud => InputSubscription::PointCloud(subscription(node, input_topic, SENSOR)?),
        };
        let clock = match params.use_sim_time {
            true => Some(subscription::<Clock>(node, &names.resolve(CLOCK_TOPIC)?, SENSOR)?),
            false => None,
        };
        // Every odometry message counts (a cloud is placed between two of them): keep 50, 1 s.
        let odom_topic = names.resolve(ODOM_TOPIC)?;
        let odom = match params.input.kind {
            InputKind::PointCloud => {
                Some(subscription::<Odometry>(node, &odom_topic, QosProfile { history: History::KeepLast { depth: 50 }, ..SENSOR })?)
            }
            InputKind::GridMap => None,
        };
        let tf = match (params.input.kind, params.input.sensor_pose) {
            (InputKind::PointCloud, None) => Some((
                subscription::<TFMessage>(node, &names.resolve(TF_STATIC_TOPIC)?, endpoint::TF_STATIC)?,
                subscription::<TFMessage>(node, &names.resolve(TF_TOPIC)?, endpoint::TF)?,
            )),
            _ => None,
        };
        Ok(Endpoints { costmap_topic, costmap, raw, diagnostics, input, clock, odom_topic, odom, tf })
    }

    /// Wakes the poll on every subscription.
    fn register(&mut self, poll: &Poll) -> Result<(), NodeError> {
        let registry = poll.registry();
        self.input.register(registry).map_err(|e| dds("poll", e))?;
        if let Some(c) = self.clock.as_mut() {
            registry.register(c, CLOCK, Interest::READABLE).map_err(|e| dds("poll", e))?;
        }
        if let Some(o) = self.odom.as_mut() {
            registry.register(o, ODOM, Interest::READABLE).map_err(|e| dds("poll", e))?;
        }
        if let Some((tf_static, tf)) = self.tf.as_mut() {
            registry.register(tf_static, TF_STATIC, Interest::READABLE).map_err(|e| dds("poll", e))?;
            registry.register(tf, TF, Interest::READABLE).map_err(|e| dds("poll", e))?;
        }
        Ok(())
    }
}

/// The start line of the log: model, levels, input, output.
fn start_message(
    params: &super::NodeParams,
    source: &FeatureSource,
    mapper: &CostMapper,
    input_topic: &str,
    endpoints: &Endpoints,
) -> String {
    format!(
        "model {}: {}, free at {} and lethal at {} (range offsets {}); {:?} input on {input_topic}{}, {} s accumulated; publishing {}{}{}",
        params.model,
        source.grid,
        mapper.output.free_level,
        mapper.output.threshold,
        mapper.output.range_offsets,
        params.input.kind,
        match (&endpoints.odom, params.input.sensor_pose) {
            (None, _) => String::new(),
            (Some(_), Some(pose)) => format!(
                " placed by {} into {}, the lidar {}",
                endpoints.odom_topic,
                params.input.base_frame,
                crate::tf::Rigid::from_xyz_rpy(pose).describe()
            ),
            (Some(_), None) => format!(" placed by {} and TF into {}", endpoints.odom_topic, params.input.base_frame),
        },
        source.accumulation().window,
        endpoints.costmap_topic,
        if params.publish_raw { " and its nav2_msgs/Costmap" } else { "" },
        if params.use_sim_time { "; sim time from /clock" } else { "" },
    )
}

/// Runs the node until `shutdown` is set (by SIGINT/SIGTERM in the binary).
pub fn run(configured: Configured, log_level: LogLevel, shutdown: Arc<AtomicBool>) -> Result<(), NodeError> {
    let input_topic = configured.input_topic()?;
    let Configured { names, parameters: mut table, mut source, mapper, files_without_section } = configured;
    let params = table.params().clone();
    let fq_name = names.fully_qualified();
    let mapping = service_mapping(std::env::var("RMW_IMPLEMENTATION").ok().as_deref())?;
    let context = Context::with_options(ContextOptions::new().domain_id(domain_id()?)).map_err(|e| dds("DDS participant", e))?;
    // ros2-client's own parameter services have a fixed service mapping and no descriptions
    // or read-only parameters: the node serves its own (parameter_services.rs).
    let options = NodeOptions::new().enable_rosout(true).start_parameter_services(false);
    let node_name = NodeName::new(&names.namespace, &names.name).map_err(|e| dds(format!("node name {fq_name}"), format!("{e:?}")))?;
    let mut node = context.new_node(node_name, options).map_err(|e| dds(format!("node {fq_name}"), format!("{e:?}")))?;
    let clock = Arc::new(RosClock::new(params.use_sim_time));
    RosLog::new(&fq_name, log_level, Some(node.logging_handle()), clock.clone()).install();
    let throttle = Arc::new(Throttle::default());
    for file in &files_without_section {
        log::warn!("params file {} has no section for {fq_name} or /**", file.display());
    }
    let mut endpoints = Endpoints::create(&mut node, &names, &params, &input_topic)?;
    let mut services = ParameterServices::create(&mut node, &fq_name, mapping)?;
    log::info!("{}", start_message(&params, &source, &mapper, &input_topic, &endpoints));
    let [trained_on, built_by] = mapper.cost.provenance();
    log::info!("model {}: trained on {trained_on}; by {built_by}", params.model);
    let mut poll = Poll::new().map_err(|e| dds("poll", e))?;
    endpoints.register(&poll)?;
    services.register(poll.registry(), PARAMETERS).map_err(|e| dds("poll", e))?;

    let spinner = node.spinner().map_err(|e| dds("spinner", e))?;
    let spin_thread = std::thread::Builder::new()
        .name("ros2-spinner".into())
        .spawn(move || futures::executor::block_on(spinner.spin()))
        .map_err(|e| dds("spinner thread", e))?;

    let slot = Arc::new(LatestSlot::<Frame>::default());
    let stats = Arc::new(PipelineStats::default());
    let tunables = Arc::new(Mutex::new(table.tunables()));
    let inference = {
        let (slot, stats, throttle, tunables) = (slot.clone(), stats.clone(), throttle.clone(), tunables.clone());
        let publishers = (endpoints.costmap, endpoints.raw);
        std::thread::Builder::new()
            .name("inference".into())
            .spawn(move || infer(mapper, &tunables, &slot, &stats, &throttle, publishers))
            .map_err(|e| dds("inference thread", e))?
    };

    let period = Duration::from_secs_f64(params.diagnostics_period);
    let mut next_report = Instant::now() + period;
    let mut events = Events::with_capacity(8);
    let status_name = format!("{}: cost map pipeline", fq_name.trim_start_matches('/'));
    while !shutdown.load(Ordering::Relaxed) {
        // A node without its inference thread would look alive and publish nothing: exit with
        // an error instead, so that `ros2 launch` (respawn) can restart it.
        if inference.is_finished() {
            let err = NodeError::InferenceEnded(why_it_ended(inference));
            log::error!("{err}");
            node.stop_spinner();
            let _ = spin_thread.join();
            return Err(err);
        }
        // Wake at least every 100 ms to notice a shutdown; a signal may also interrupt the poll.
        let timeout = next_report.saturating_duration_since(Instant::now()).min(Duration::from_millis(100));
        if let Err(e) = poll.poll(&mut events, Some(timeout)) {
            if e.kind() != std::io::ErrorKind::Interrupted {
                log::error!("poll: {e}");
            }
        }
        // Readiness is edge-triggered: take everything there is after every wake-up.
        if let Some(c) = &endpoints.clock {
            while let Ok(Some((msg, _))) = c.take() {
                clock.set(msg.clock);
            }
        }
        // Transforms and odometry first: the clouds that came with them are placed by them.
        if let Some((tf_static, tf)) = &endpoints.tf {
            for (sub, is_static) in [(tf_static, true), (tf, false)] {
                while let Ok(Some((msg, _))) = sub.take() {
                    if let Err(e) = source.transforms(&msg, is_static) {
                        warn_throttled!(throttle, "transform", WARN_EVERY, "ignored a transform: {e}");
                    }
                }
            }
        }
        if let Some(o) = &endpoints.odom {
            while let Ok(Some((msg, _))) = o.take() {
                source.odometry(&msg);
            }
        }
        endpoints.input.drain(&input_topic, &mut source, &slot, &stats, &throttle);
        if let Some(changed) = services.serve(&mut table, &throttle, clock.now()) {
            *tunables.lock().unwrap_or_else(PoisonError::into_inner) = changed;
        }
        if Instant::now() >= next_report {
            let status = stats.status(&status_name, &params.model, period);
            let msg = DiagnosticArray { header: Header { stamp: clock.now(), frame_id: String::new() }, status: vec![status] };
            if let Err(e) = endpoints.diagnostics.publish(msg) {
                warn_throttled!(throttle, "diagnostics", WARN_EVERY, "could not publish diagnostics: {e}");
            }
            next_report += period;
            if next_report < Instant::now() {
                next_report = Instant::now() + period;
            }
        }
    }
    log::info!("shutting down");
    slot.close();
    let _ = inference.join();
    node.stop_spinner();
    let _ = spin_thread.join();
    Ok(())
}

/// The input subscription of either kind.
enum InputSubscription {
    GridMap(Subscription<GridMap>),
    PointCloud(Subscription<PointCloud2>),
}

impl InputSubscription {
    fn register(&mut self, registry: &ros2_client::dds::rustdds::mio1::Registry) -> std::io::Result<()> {
        match self {
            InputSubscription::GridMap(s) => registry.register(s, INPUT, Interest::READABLE),
            InputSubscription::PointCloud(s) => registry.register(s, INPUT, Interest::READABLE),
        }
    }

    fn drain(&self, topic: &str, source: &mut FeatureSource, slot: &LatestSlot<Frame>, stats: &PipelineStats, throttle: &Throttle) {
        match self {
            InputSubscription::GridMap(s) => drain(s, Input::GridMap, topic, source, slot, stats, throttle),
            InputSubscription::PointCloud(s) => drain(s, Input::PointCloud, topic, source, slot, stats, throttle),
        }
    }
}

/// Takes every waiting message through the feature source into the slot; one that does not
/// decode, or whose features cannot be made, is logged and counted.
fn drain<M: DeserializeOwned + 'static>(
    sub: &Subscription<M>,
    wrap: fn(M) -> Input,
    topic: &str,
    source: &mut FeatureSource,
    slot: &LatestSlot<Frame>,
    stats: &PipelineStats,
    throttle: &Throttle,
) {
    // Bounded, so a peer that floods us cannot keep this thread from its other duties.
    for _ in 0..1000 {
        let received = Instant::now();
        match sub.take() {
            Ok(Some((msg, _))) => {
                let decode = received.elapsed();
                let input = wrap(msg);
                match source.features(&input) {
                    Ok(features) => {
                        let made_in = received.elapsed() - decode;
                        stats.received(slot.put(Frame { features, received, decode, made_in }))
                    }
                    // Counted, not warned of: a peer retrying until it sees the map is no fault.
                    Err(e @ FrameError::Duplicate { .. }) => {
                        stats.duplicate();
                        log::debug!("dropped the frame stamped {}.{:09}: {e}", input.header().stamp.sec, input.header().stamp.nanosec);
                    }
                    Err(e) => {
                        stats.bad(&e.to_string());
                        let stamp = input.header().stamp;
                        warn_throttled!(
                            throttle,
                            e.kind(),
                            WARN_EVERY,
                            "dropped the frame stamped {}.{:09}: {e}",
                            stamp.sec,
                            stamp.nanosec
                        );
                    }
                }
            }
            Ok(None) => return,
            Err(e) => {
                stats.bad(&format!("a message on {topic} that does not decode: {e}"));
                warn_throttled!(throttle, "malformed", WARN_EVERY, "dropped a message on {topic} that does not decode: {e}");
            }
        }
    }
}

/// The inference thread: frames from the slot through the pipeline to the publishers, with
/// the output settings of the moment.
fn infer(
    mut mapper: CostMapper,
    tunables: &Mutex<Tunables>,
    slot: &LatestSlot<Frame>,
    stats: &PipelineStats,
    throttle: &Throttle,
    (costmap, raw): (Publisher<OccupancyGrid>, Publisher<Costmap>),
) {
    while let Some(frame) = slot.take() {
        // Tests end the thread here (FAILPOINTS=inference=panic): no input can.
        fail::fail_point!("inference");
        let now = *tunables.lock().unwrap_or_else(PoisonError::into_inner);
        now.apply(&mut mapper);
        match mapper.process(&frame.features) {
            Ok(out) => {
                let publishing = Instant::now();
                if let Err(e) = costmap.publish(out.costmap) {
                    warn_throttled!(throttle, "publish", WARN_EVERY, "could not publish the cost map: {e}");
                }
                if let Some(m) = out.raw {
                    if let Err(e) = raw.publish(m) {
                        warn_throttled!(throttle, "publish_raw", WARN_EVERY, "could not publish the raw cost map: {e}");
                    }
                }
                let times = FrameTimes {
                    decode: frame.decode,
                    features: frame.made_in,
                    forward: out.timing.cost,
                    values: out.timing.values,
                    publish: publishing.elapsed(),
                };
                stats.published(frame.received.elapsed(), times);
            }
            Err(e) => {
                stats.bad(&e.to_string());
                let stamp = frame.features.header.stamp;
                warn_throttled!(throttle, "bad_frame", WARN_EVERY, "dropped the frame stamped {}.{:09}: {e}", stamp.sec, stamp.nanosec);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_thread_that_ended_says_why() {
        let panicked = std::thread::spawn(|| panic!("normalisation has 6 entries"));
        assert_eq!(why_it_ended(panicked), "panicked: normalisation has 6 entries");
        let formatted = std::thread::spawn(|| panic!("index {} out of range", 6));
        assert_eq!(why_it_ended(formatted), "panicked: index 6 out of range");
        assert_eq!(why_it_ended(std::thread::spawn(|| {})), "it returned");
    }
}
