//! The node on DDS (ros2-client): the input subscription (with `/odom` and TF for point
//! clouds), `/clock` for sim time, the cost-map publishers, `/rosout` and `/diagnostics`. Three
//! threads, data flowing one way: the DDS thread only takes messages and hands them on, in
//! order, through a bounded queue (a message that finds it full is counted as dropped); the
//! features thread turns them into features ([`FeatureSource`]: every point cloud it is handed
//! is accumulated) and leaves the newest in a [`LatestSlot`]; the model runs on the inference
//! thread. A slow model or a slow cloud never blocks DDS, and nothing queues without bound.

use super::endpoint::service_mapping;
use super::endpoint::{self, dds, domain_id, publisher, subscription, NodeError, DIAGNOSTICS, LATCHED, SENSOR};
use super::lifecycle::{LifecycleServices, LifecycleState, Machine, Outcome};
use super::log::{warn_throttled, RosClock, RosLog, Throttle};
use super::parameter_services::ParameterServices;
use super::parameters::Tunables;
use super::ros_args::{LogLevel, NodeNames, RosArgs};
use super::{
    Configured, FrameTimes, InputKind, LatestSlot, PipelineStats, BOND_TOPIC, CLOCK_TOPIC, COSTMAP_RAW_TOPIC, COSTMAP_TOPIC,
    DIAGNOSTICS_TOPIC, ODOM_TOPIC, TF_STATIC_TOPIC, TF_TOPIC, TRANSITION_EVENT_TOPIC,
};
use crate::grid::FeatureGrid;
use crate::msgs::diagnostic_msgs::{DiagnosticArray, DiagnosticStatus};
use crate::msgs::grid_map_msgs::GridMap;
use crate::msgs::nav2_msgs::Costmap;
use crate::msgs::nav_msgs::{OccupancyGrid, Odometry};
use crate::msgs::rosgraph_msgs::Clock;
use crate::msgs::sensor_msgs::PointCloud2;
use crate::msgs::std_msgs::Header;
use crate::msgs::tf2_msgs::TFMessage;
use crate::pipeline::{CostMapper, FeatureSource, FrameError, Input};
use ros2_client::dds::rustdds::mio1::event::Source;
use ros2_client::dds::rustdds::mio1::{Events, Interest, Poll, Registry, Token};
use ros2_client::qos::History;
use ros2_client::service::ServiceMapping;
use ros2_client::{Context, ContextOptions, Node, NodeName, NodeOptions, Publisher, QosProfile, Subscription};
use serde::de::DeserializeOwned;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{Receiver, SyncSender, TrySendError};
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

/// Every subscription and server wakes the one poll; after a wake-up the loop takes all there is.
const DDS: Token = Token(0);
/// How often a warning of one kind may be logged.
const WARN_EVERY: Duration = Duration::from_secs(5);
/// Messages waiting for the features thread at most: a second of 50 Hz odometry, 100 Hz TF and
/// clouds arriving together, or at most this many clouds' memory when a flood fills it alone.
const SOURCE_QUEUE: usize = 128;
/// The input reader's depth: with the DDS thread only taking and handing on, a burst is taken
/// before it overwrites (SensorDataQoS's depth).
const INPUT_DEPTH: usize = 5;

/// What the DDS thread hands the features thread, in the order it took them.
enum ToSource {
    Input {
        input: Input,
        received: Instant,
        decode: Duration,
    },
    /// Boxed: an odometry message (two covariances) is three times an input's handle.
    Odometry(Box<Odometry>),
    Transforms {
        msg: TFMessage,
        is_static: bool,
    },
}

impl ToSource {
    fn kind(&self) -> &'static str {
        match self {
            ToSource::Input { .. } => "input",
            ToSource::Odometry(_) => "odometry",
            ToSource::Transforms { .. } => "transform",
        }
    }
}

/// Hands `msg` to the features thread; one that finds the queue full is dropped and counted.
fn hand_on(queue: &SyncSender<ToSource>, msg: ToSource, stats: &PipelineStats, throttle: &Throttle) {
    if let Err(TrySendError::Full(msg)) = queue.try_send(msg) {
        stats.queue_full();
        warn_throttled!(throttle, "queue_full", WARN_EVERY, "dropped a message ({}): the features thread is behind", msg.kind());
    }
    // Disconnected: the features thread ended, and the DDS loop says so and stops.
}

/// A frame's features waiting for the model.
struct Frame {
    features: FeatureGrid,
    /// When its message was taken from DDS, and how long decoding it and making its features took.
    received: Instant,
    decode: Duration,
    made_in: Duration,
}

/// The cost maps' publishers, which the inference thread owns: `~/costmap` and, always there
/// as Nav2's `costmap_raw` (`publish_raw` may be set while the node runs), `~/costmap_raw`.
type MapPublishers = (Publisher<OccupancyGrid>, Publisher<Costmap>);

/// The node's subscriptions and its diagnostics publisher.
struct Endpoints {
    costmap_topic: String,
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
    ) -> Result<(Endpoints, MapPublishers), NodeError> {
        let costmap_topic = names.resolve(COSTMAP_TOPIC)?;
        let costmap = publisher::<OccupancyGrid>(node, &costmap_topic, LATCHED)?;
        let raw = publisher::<Costmap>(node, &names.resolve(COSTMAP_RAW_TOPIC)?, LATCHED)?;
        let diagnostics = publisher::<DiagnosticArray>(node, &names.resolve(DIAGNOSTICS_TOPIC)?, DIAGNOSTICS)?;
        let input_qos = QosProfile { history: History::KeepLast { depth: INPUT_DEPTH }, ..SENSOR };
        let input = match params.input.kind {
            InputKind::GridMap => InputSubscription::GridMap(subscription(node, input_topic, input_qos)?),
            InputKind::PointCloud => InputSubscription::PointCloud(subscription(node, input_topic, input_qos)?),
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
        Ok((Endpoints { costmap_topic, diagnostics, input, clock, odom_topic, odom, tf }, (costmap, raw)))
    }

    /// Every subscription, for the poll.
    fn sources(&mut self) -> Vec<&mut dyn Source> {
        let mut all: Vec<&mut dyn Source> = vec![self.input.source()];
        if let Some(c) = self.clock.as_mut() {
            all.push(c);
        }
        if let Some(o) = self.odom.as_mut() {
            all.push(o);
        }
        if let Some((tf_static, tf)) = self.tf.as_mut() {
            all.extend([tf_static as &mut dyn Source, tf]);
        }
        all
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

/// The node's DDS side that lives from start to exit, whatever its lifecycle state: the
/// participant and node, the clock and the log, the poll and the spinner thread.
struct Participant {
    node: Node,
    names: NodeNames,
    fq_name: String,
    mapping: ServiceMapping,
    clock: Arc<RosClock>,
    throttle: Arc<Throttle>,
    poll: Poll,
    events: Events,
    spin_thread: Option<std::thread::JoinHandle<Result<(), ros2_client::CreateError>>>,
}

impl Participant {
    fn start(names: NodeNames, use_sim_time: bool, log_level: LogLevel) -> Result<Participant, NodeError> {
        let fq_name = names.fully_qualified();
        let mapping = service_mapping(std::env::var("RMW_IMPLEMENTATION").ok().as_deref())?;
        let context = Context::with_options(ContextOptions::new().domain_id(domain_id()?)).map_err(|e| dds("DDS participant", e))?;
        // ros2-client's own parameter services have a fixed service mapping and no descriptions
        // or read-only parameters: the node serves its own (parameter_services.rs).
        let options = NodeOptions::new().enable_rosout(true).start_parameter_services(false);
        let node_name = NodeName::new(&names.namespace, &names.name).map_err(|e| dds(format!("node name {fq_name}"), format!("{e:?}")))?;
        let mut node = context.new_node(node_name, options).map_err(|e| dds(format!("node {fq_name}"), format!("{e:?}")))?;
        let clock = Arc::new(RosClock::new(use_sim_time));
        RosLog::new(&fq_name, log_level, Some(node.logging_handle()), clock.clone()).install();
        let spinner = node.spinner().map_err(|e| dds("spinner", e))?;
        let spin_thread = std::thread::Builder::new()
            .name("ros2-spinner".into())
            .spawn(move || futures::executor::block_on(spinner.spin()))
            .map_err(|e| dds("spinner thread", e))?;
        Ok(Participant {
            node,
            names,
            fq_name,
            mapping,
            clock,
            throttle: Arc::new(Throttle::default()),
            poll: Poll::new().map_err(|e| dds("poll", e))?,
            events: Events::with_capacity(8),
            spin_thread: Some(spin_thread),
        })
    }

    /// Waits for DDS until `until`, 100 ms at most (to notice a shutdown; a signal may also
    /// interrupt the poll).
    fn wait(&mut self, until: Instant) {
        let timeout = until.saturating_duration_since(Instant::now()).min(Duration::from_millis(100));
        if let Err(e) = self.poll.poll(&mut self.events, Some(timeout)) {
            if e.kind() != std::io::ErrorKind::Interrupted {
                log::error!("poll: {e}");
            }
        }
    }
}

impl Drop for Participant {
    fn drop(&mut self) {
        self.node.stop_spinner();
        if let Some(t) = self.spin_thread.take() {
            let _ = t.join();
        }
    }
}

/// The cost-map pipeline while the node is configured: its endpoints and parameter services,
/// the features and inference threads, and its diagnostics.
struct Pipeline {
    input_topic: String,
    model: String,
    endpoints: Endpoints,
    services: ParameterServices,
    table: super::parameters::ParameterTable,
    tunables: Arc<Mutex<Tunables>>,
    /// Whether the inference thread publishes (a managed node only while active).
    publishing: Arc<AtomicBool>,
    queue: SyncSender<ToSource>,
    slot: Arc<LatestSlot<Frame>>,
    stats: Arc<PipelineStats>,
    features: Option<std::thread::JoinHandle<()>>,
    inference: Option<std::thread::JoinHandle<()>>,
    period: Duration,
    next_report: Instant,
    status_name: String,
}

impl Pipeline {
    fn start(p: &mut Participant, configured: Configured, publishing: bool) -> Result<Pipeline, NodeError> {
        let input_topic = configured.input_topic()?;
        let Configured { parameters: table, source, mapper, .. } = configured;
        let params = table.params().clone();
        let (mut endpoints, publishers) = Endpoints::create(&mut p.node, &p.names, &params, &input_topic)?;
        let mut services = ParameterServices::create(&mut p.node, &p.fq_name, p.mapping)?;
        log::info!("{}", start_message(&params, &source, &mapper, &input_topic, &endpoints));
        let [trained_on, built_by] = mapper.cost.provenance();
        log::info!("model {}: trained on {trained_on}; by {built_by}", params.model);
        for source in endpoints.sources().into_iter().chain(services.sources()) {
            p.poll.registry().register(source, DDS, Interest::READABLE).map_err(|e| dds("poll", e))?;
        }

        let slot = Arc::new(LatestSlot::<Frame>::default());
        let stats = Arc::new(PipelineStats::default());
        let (queue, handed) = std::sync::mpsc::sync_channel(SOURCE_QUEUE);
        let features = {
            let (slot, stats, throttle, clock) = (slot.clone(), stats.clone(), p.throttle.clone(), p.clock.clone());
            let max_ahead = params.input.max_stamp_ahead;
            std::thread::Builder::new()
                .name("features".into())
                .spawn(move || make_features(source, &handed, &clock, max_ahead, &slot, &stats, &throttle))
                .map_err(|e| dds("features thread", e))?
        };
        let tunables = Arc::new(Mutex::new(table.tunables()));
        let publishing = Arc::new(AtomicBool::new(publishing));
        let inference = {
            let (slot, stats, throttle, tunables, on) =
                (slot.clone(), stats.clone(), p.throttle.clone(), tunables.clone(), publishing.clone());
            std::thread::Builder::new()
                .name("inference".into())
                .spawn(move || infer(mapper, &tunables, &on, &slot, &stats, &throttle, publishers))
                .map_err(|e| dds("inference thread", e))?
        };
        let period = Duration::from_secs_f64(params.diagnostics_period);
        Ok(Pipeline {
            status_name: format!("{}: cost map pipeline", p.fq_name.trim_start_matches('/')),
            input_topic,
            model: params.model,
            endpoints,
            services,
            table,
            tunables,
            publishing,
            queue,
            slot,
            stats,
            features: Some(features),
            inference: Some(inference),
            period,
            next_report: Instant::now() + period,
        })
    }

    /// A pipeline without its features or inference thread would look alive and publish
    /// nothing: the error that says which ended, so that the node exits and `ros2 launch`
    /// (respawn) can restart it.
    fn thread_ended(&mut self) -> Option<NodeError> {
        for (thread, handle) in [("features", &mut self.features), ("inference", &mut self.inference)] {
            if handle.as_ref().is_some_and(|t| t.is_finished()) {
                let why = handle.take().map(why_it_ended).unwrap_or_default();
                return Some(NodeError::ThreadEnded { thread, why });
            }
        }
        None
    }

    /// Takes everything DDS has (readiness is edge-triggered: after every wake-up), answers the
    /// parameter services, and publishes the diagnostics when they are due.
    fn step(&mut self, clock: &RosClock, throttle: &Throttle) {
        let (endpoints, stats, queue) = (&self.endpoints, &*self.stats, &self.queue);
        if let Some(c) = &endpoints.clock {
            while let Ok(Some((msg, _))) = c.take() {
                clock.set(msg.clock);
            }
        }
        // Transforms and odometry first: the clouds that came with them are placed by them.
        if let Some((tf_static, tf)) = &endpoints.tf {
            for (sub, is_static) in [(tf_static, true), (tf, false)] {
                while let Ok(Some((msg, _))) = sub.take() {
                    hand_on(queue, ToSource::Transforms { msg, is_static }, stats, throttle);
                }
            }
        }
        if let Some(o) = &endpoints.odom {
            while let Ok(Some((msg, _))) = o.take() {
                hand_on(queue, ToSource::Odometry(Box::new(msg)), stats, throttle);
            }
        }
        endpoints.input.drain(&self.input_topic, queue, stats, throttle);
        if let Some(changed) = self.services.serve(&mut self.table, throttle, clock.now()) {
            *self.tunables.lock().unwrap_or_else(PoisonError::into_inner) = changed;
        }
        if Instant::now() >= self.next_report {
            let status = stats.status(&self.status_name, &self.model, self.period);
            if status.level == DiagnosticStatus::ERROR {
                log::error!("{}", status.message);
            }
            let msg = DiagnosticArray { header: Header { stamp: clock.now(), frame_id: String::new() }, status: vec![status] };
            if let Err(e) = endpoints.diagnostics.publish(msg) {
                warn_throttled!(throttle, "diagnostics", WARN_EVERY, "could not publish diagnostics: {e}");
            }
            self.next_report += self.period;
            if self.next_report < Instant::now() {
                self.next_report = Instant::now() + self.period;
            }
        }
    }

    /// Ends the threads (the features thread when its queue closes, the inference thread when
    /// its slot does) and closes the endpoints.
    fn stop(mut self, registry: &Registry) {
        for source in self.endpoints.sources().into_iter().chain(self.services.sources()) {
            let _ = registry.deregister(source);
        }
        let Pipeline { queue, features, slot, inference, .. } = self;
        drop(queue);
        features.map(std::thread::JoinHandle::join);
        slot.close();
        inference.map(std::thread::JoinHandle::join);
    }
}

/// Runs the node until `shutdown` is set (by SIGINT/SIGTERM in the binary), configured at
/// start and publishing at once.
pub fn run(configured: Configured, log_level: LogLevel, shutdown: Arc<AtomicBool>) -> Result<(), NodeError> {
    let mut p = Participant::start(configured.names.clone(), configured.params().use_sim_time, log_level)?;
    for warning in &configured.warnings {
        log::warn!("{warning}");
    }
    let mut pipeline = Pipeline::start(&mut p, configured, true)?;
    while !shutdown.load(Ordering::Relaxed) {
        if let Some(err) = pipeline.thread_ended() {
            log::error!("{err}");
            return Err(err);
        }
        p.wait(pipeline.next_report);
        pipeline.step(&p.clock, &p.throttle);
    }
    log::info!("shutting down");
    pipeline.stop(p.poll.registry());
    Ok(())
}

/// Runs a managed node (`lifecycle: true`) until `shutdown` is set: unconfigured at start, its
/// lifecycle manager's transitions do the rest (lifecycle.rs): configure reads the parameters
/// and loads the model (a model that does not load fails the transition and leaves the node
/// unconfigured), activate starts publishing, deactivate stops, cleanup and shutdown close
/// the pipeline.
pub fn run_managed(
    ros: &RosArgs,
    device: &burn::tensor::Device,
    named: super::Named,
    log_level: LogLevel,
    shutdown: Arc<AtomicBool>,
) -> Result<(), NodeError> {
    let mut p = Participant::start(named.names, named.params.use_sim_time, log_level)?;
    for warning in &named.warnings {
        log::warn!("{warning}");
    }
    let node_name = p.names.name.clone();
    let (events_topic, bond_topic) = (p.names.resolve(TRANSITION_EVENT_TOPIC)?, p.names.resolve(BOND_TOPIC)?);
    let mut lifecycle = LifecycleServices::create(&mut p.node, p.mapping, (&p.fq_name, &node_name), &events_topic, &bond_topic)?;
    for source in lifecycle.sources() {
        p.poll.registry().register(source, DDS, Interest::READABLE).map_err(|e| dds("poll", e))?;
    }
    let mut machine = Machine::default();
    let mut pipeline: Option<Pipeline> = None;
    log::info!("managed node: unconfigured, waiting for its lifecycle manager on {}/change_state", p.fq_name);
    while !shutdown.load(Ordering::Relaxed) {
        if let Some(err) = pipeline.as_mut().and_then(Pipeline::thread_ended) {
            log::error!("{err}");
            return Err(err);
        }
        p.wait(pipeline.as_ref().map_or(Instant::now() + Duration::from_millis(100), |pl| pl.next_report));
        let clock = p.clock.clone();
        let throttle = p.throttle.clone();
        lifecycle.serve(
            &mut machine,
            &throttle,
            || clock.now(),
            |edge| match edge.goal {
                LifecycleState::Configuring => match super::configure(ros, device) {
                    Ok(configured) => match Pipeline::start(&mut p, configured, false) {
                        Ok(started) => {
                            pipeline = Some(started);
                            Outcome::Success
                        }
                        Err(e) => {
                            log::error!("configure: {e}");
                            Outcome::Error
                        }
                    },
                    Err(e) => {
                        log::error!("configure: {e}");
                        Outcome::Failure
                    }
                },
                LifecycleState::Activating | LifecycleState::Deactivating => {
                    let on = edge.goal == LifecycleState::Activating;
                    pipeline.as_ref().inspect(|pl| pl.publishing.store(on, Ordering::Relaxed));
                    Outcome::Success
                }
                _ => {
                    // Cleaning up, shutting down, error processing: the pipeline closes.
                    if let Some(pl) = pipeline.take() {
                        pl.stop(p.poll.registry());
                    }
                    Outcome::Success
                }
            },
        )?;
        lifecycle.heartbeat(machine.state() == LifecycleState::Active, clock.now());
        if let Some(pl) = pipeline.as_mut() {
            pl.step(&clock, &throttle);
        }
    }
    log::info!("shutting down");
    if let Some(pl) = pipeline.take() {
        pl.stop(p.poll.registry());
    }
    Ok(())
}

/// The input subscription of either kind.
enum InputSubscription {
    GridMap(Subscription<GridMap>),
    PointCloud(Subscription<PointCloud2>),
}

impl InputSubscription {
    fn source(&mut self) -> &mut dyn Source {
        match self {
            InputSubscription::GridMap(s) => s,
            InputSubscription::PointCloud(s) => s,
        }
    }

    fn drain(&self, topic: &str, queue: &SyncSender<ToSource>, stats: &PipelineStats, throttle: &Throttle) {
        match self {
            InputSubscription::GridMap(s) => drain(s, Input::GridMap, topic, queue, stats, throttle),
            InputSubscription::PointCloud(s) => drain(s, Input::PointCloud, topic, queue, stats, throttle),
        }
    }
}

/// Takes every waiting input message and hands it on; one that does not decode is logged and
/// counted.
fn drain<M: DeserializeOwned + 'static>(
    sub: &Subscription<M>,
    wrap: fn(M) -> Input,
    topic: &str,
    queue: &SyncSender<ToSource>,
    stats: &PipelineStats,
    throttle: &Throttle,
) {
    // Bounded, so a peer that floods us cannot keep this thread from its other duties.
    for _ in 0..1000 {
        let received = Instant::now();
        match sub.take() {
            Ok(Some((msg, _))) => {
                stats.received();
                let decode = received.elapsed();
                hand_on(queue, ToSource::Input { input: wrap(msg), received, decode }, stats, throttle);
            }
            Ok(None) => return,
            Err(e) => {
                stats.received();
                stats.bad(&format!("a message on {topic} that does not decode: {e}"));
                warn_throttled!(throttle, "malformed", WARN_EVERY, "dropped a message on {topic} that does not decode: {e}");
            }
        }
    }
}

/// The features thread: what the DDS thread hands on, in order, through the feature source;
/// each input's features into the slot. Stamps are judged by the node's clock.
fn make_features(
    mut source: FeatureSource,
    handed: &Receiver<ToSource>,
    clock: &RosClock,
    max_ahead: f32,
    slot: &LatestSlot<Frame>,
    stats: &PipelineStats,
    throttle: &Throttle,
) {
    while let Ok(msg) = handed.recv() {
        // Before the first /clock message sim time is 0: nothing to judge stamps by yet.
        let now = clock.now();
        if now.as_nanos() > 0 {
            source.set_clock(now, max_ahead);
        }
        match msg {
            ToSource::Transforms { msg, is_static } => {
                if let Err(e) = source.transforms(&msg, is_static) {
                    warn_throttled!(throttle, "transform", WARN_EVERY, "ignored a transform: {e}");
                }
            }
            ToSource::Odometry(msg) => {
                if let Err(e) = source.odometry(&msg) {
                    warn_throttled!(throttle, "odometry", WARN_EVERY, "ignored odometry: {e}");
                }
            }
            ToSource::Input { input, received, decode } => {
                // Tests slow this thread here (FAILPOINTS=features=sleep(ms)): the queue fills.
                fail::fail_point!("features");
                let making = Instant::now();
                match source.features(&input) {
                    Ok(features) => {
                        if slot.put(Frame { features, received, decode, made_in: making.elapsed() }) {
                            stats.replaced();
                        }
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
        }
    }
}

/// The inference thread: frames from the slot through the pipeline to the publishers, with
/// the output settings of the moment, while `publishing` is set.
fn infer(
    mut mapper: CostMapper,
    tunables: &Mutex<Tunables>,
    publishing: &AtomicBool,
    slot: &LatestSlot<Frame>,
    stats: &PipelineStats,
    throttle: &Throttle,
    (costmap, raw): MapPublishers,
) {
    while let Some(frame) = slot.take() {
        // An inactive managed node makes no maps: the frame goes, the model does not run.
        if !publishing.load(Ordering::Relaxed) {
            continue;
        }
        stats.inferring(true);
        // Tests end or stall the thread here (FAILPOINTS=inference=panic, =sleep(ms)): no
        // input can.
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
        stats.inferring(false);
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
