//! The MS-FCN (Wulfmeier, Wang & Posner 2016) in burn, and the model file that carries it.
//!
//! The network: a full-resolution branch (5x5 then 3x3 convolutions) and a 2x-pooled branch
//! (max pool, two 3x3 convolutions, bilinear upsampling back), concatenated before two 1x1
//! convolutions; sigmoid activations as in the paper (ReLU as an option) and one output
//! channel through a sigmoid: the cost c(s) in (0, 1) of every cell.
//!
//! Inference runs on [`CpuNet`] (`cpu.rs`): the same network in plain Rust with a direct
//! AVX-512 convolution kernel, equal to burn's forward pass to 1e-5 and several times faster
//! than burn-flex on a CPU; training stays on burn.
//!
//! The model file is a SafeTensors file (PyTorch-compatible keys) whose metadata holds a
//! [`ModelHeader`]: the network config, the input normalisation learned on the training set,
//! the grid it was trained for, the channel names, the threshold and the MDP parameters.

mod backward;
mod cpu;

pub use backward::{ConvGradient, NetGradients};
pub use cpu::{CpuNet, ForwardPass};

use crate::grid::{channel, AccumulationConfig, FeatureGrid, GridSpec, Window, CHANNELS};
use crate::learn::mdp::MdpConfig;
use burn::module::{Module, Param, ParamId};
use burn::nn::conv::{Conv2d, Conv2dConfig};
use burn::nn::interpolate::{Interpolate2d, Interpolate2dConfig, InterpolateMode};
use burn::nn::pool::{MaxPool2d, MaxPool2dConfig};
use burn::nn::PaddingConfig2d;
use burn::optim::GradientsParams;
use burn::store::{ModuleSnapshot, SafetensorsStore};
use burn::tensor::activation::{relu, sigmoid};
use burn::tensor::{Device, Tensor, TensorData};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// Cells around a cell beyond which no input changes its cost, plus one: the receptive field
/// of [`MsFcn`] reaches 3 cells through the full-resolution branch (5x5, 3x3) and 9 through
/// the pooled one (those 3, the 2x2 pool, two 3x3 at half resolution, the upsampling's two
/// coarse taps). The network run on a window grown by this gives the window's costs and, for
/// a loss of those costs only, its weight gradients exactly (`backward.rs` tests it; 8 fails).
pub const RECEPTIVE_RADIUS: usize = 10;

/// The cells the network must see to give `window`'s costs exactly: the window grown by
/// [`RECEPTIVE_RADIUS`] (corners and sizes even, for the pooling), or the whole grid where its
/// size is odd (the pooling cannot be cut exactly there).
pub fn input_window(window: &Window) -> Window {
    if window.grid_rows % 2 == 1 || window.grid_cols % 2 == 1 {
        return Window::whole(window.grid_rows, window.grid_cols);
    }
    window.grown_even(RECEPTIVE_RADIUS)
}

/// Hidden activation of the network.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Activation {
    Sigmoid,
    Relu,
}

/// The network's shape.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct MsFcnConfig {
    /// Input channels (the lidar features).
    pub in_channels: usize,
    /// Channels of every hidden layer.
    pub width: usize,
    pub activation: Activation,
}

impl Default for MsFcnConfig {
    fn default() -> Self {
        MsFcnConfig { in_channels: CHANNELS.len(), width: 16, activation: Activation::Sigmoid }
    }
}

impl MsFcnConfig {
    pub fn init(&self, device: &Device) -> MsFcn {
        // Parameter ids by place, not burn's random ones: the optimiser's state is keyed by
        // them, and a network loaded from a checkpoint must find its own again.
        let conv = |i, o, k, place: u64| {
            let mut conv = Conv2dConfig::new([i, o], [k, k]).with_padding(PaddingConfig2d::Same).init(device);
            conv.weight.id = ParamId::from(2 * place);
            if let Some(bias) = &mut conv.bias {
                bias.id = ParamId::from(2 * place + 1);
            }
            conv
        };
        let w = self.width;
        MsFcn {
            full_5x5: conv(self.in_channels, w, 5, 1),
            full_3x3: conv(w, w, 3, 2),
            pool: MaxPool2dConfig::new([2, 2]).init(),
            coarse_3x3_a: conv(w, w, 3, 3),
            coarse_3x3_b: conv(w, w, 3, 4),
            mix_1x1: conv(2 * w, w, 1, 5),
            out_1x1: conv(w, 1, 1, 6),
            activation: self.activation,
        }
    }
}

#[derive(Module, Debug)]
pub struct MsFcn {
    full_5x5: Conv2d,
    full_3x3: Conv2d,
    pool: MaxPool2d,
    coarse_3x3_a: Conv2d,
    coarse_3x3_b: Conv2d,
    mix_1x1: Conv2d,
    out_1x1: Conv2d,
    #[module(skip)]
    activation: Activation,
}

impl MsFcn {
    fn act(&self, x: Tensor<4>) -> Tensor<4> {
        match self.activation {
            Activation::Sigmoid => sigmoid(x),
            Activation::Relu => relu(x),
        }
    }

    /// Normalised features `[batch, channels, rows, cols]` -> costs `[batch, 1, rows, cols]`.
    pub fn forward(&self, x: Tensor<4>) -> Tensor<4> {
        sigmoid(self.logits(x))
    }

    /// The output layer before its sigmoid: a residual model adds its prior's logits here.
    pub fn logits(&self, x: Tensor<4>) -> Tensor<4> {
        let [_, _, rows, cols] = x.dims();
        let full = self.act(self.full_3x3.forward(self.act(self.full_5x5.forward(x))));
        let coarse = self.pool.forward(full.clone());
        let coarse = self.act(self.coarse_3x3_b.forward(self.act(self.coarse_3x3_a.forward(coarse))));
        let up = Interpolate2dConfig::new()
            .with_output_size(Some([rows, cols]))
            .with_mode(InterpolateMode::Linear)
            .with_align_corners(false)
            .init();
        let coarse = Interpolate2d::forward(&up, coarse);
        let mixed = self.act(self.mix_1x1.forward(Tensor::cat(vec![full, coarse], 1)));
        self.out_1x1.forward(mixed)
    }

    /// The network with its output layer's weights and bias zeroed: f(x) = 0 everywhere, so a
    /// residual model starts as its prior exactly.
    pub fn with_zero_output(mut self) -> MsFcn {
        self.out_1x1.weight = self.out_1x1.weight.map(|t| t.zeros_like());
        self.out_1x1.bias = self.out_1x1.bias.map(|b| b.map(|t| t.zeros_like()));
        self
    }
}

/// An exponential moving average of a network's weights, the one training judges and saves
/// ([`crate::learn::train::TrainConfig::average_epochs`]). Kept as plain numbers: an update is one copy
/// of the live weights out of burn and a multiply-add per weight, where blending burn tensors
/// took five tensor ops per parameter every step (about a tenth of a step).
#[derive(Debug, Clone)]
pub struct WeightAverage {
    /// The shapes, ids and activation the averaged weights are put back into.
    net: MsFcn,
    /// Every float parameter's values, in the order burn visits them.
    values: Vec<Vec<f32>>,
}

impl WeightAverage {
    /// An average that starts at `net`'s weights.
    pub fn new(net: &MsFcn) -> WeightAverage {
        WeightAverage { net: net.clone(), values: weights_of(net) }
    }

    /// Moves every weight `1 - decay` of the way to `live`'s.
    pub fn update(&mut self, live: &MsFcn, decay: f32) {
        for (average, live) in self.values.iter_mut().zip(weights_of(live)) {
            for (a, l) in average.iter_mut().zip(live) {
                *a = decay * *a + (1.0 - decay) * l;
            }
        }
    }

    /// The averaged weights as a network.
    pub fn net(&self) -> MsFcn {
        struct Write<'a>(std::slice::Iter<'a, Vec<f32>>);
        impl burn::module::ModuleMapper for Write<'_> {
            fn map_float<const D: usize>(&mut self, param: Param<Tensor<D>>) -> Param<Tensor<D>> {
                let values = self.0.next().expect("one value list per parameter").clone();
                param.map(|t| Tensor::from_data(TensorData::new(values, t.shape()), &t.device()))
            }
        }
        self.net.clone().map(&mut Write(self.values.iter()))
    }
}

/// Every float parameter's values of `net`, in the order burn visits them.
fn weights_of(net: &MsFcn) -> Vec<Vec<f32>> {
    struct Read(Vec<Vec<f32>>);
    impl burn::module::ModuleVisitor for Read {
        fn visit_float<const D: usize>(&mut self, param: &Param<Tensor<D>>) {
            self.0.push(param.val().into_data().try_to_vec::<f32>().expect("f32 weights"));
        }
    }
    let mut read = Read(Vec::new());
    net.visit(&mut read);
    read.0
}

impl MsFcn {
    /// Each convolution with its name and its part of `grads`.
    fn convolutions_with<'a>(&'a self, grads: &'a NetGradients) -> [(&'static str, &'a Conv2d, &'a ConvGradient); 6] {
        [
            ("full_5x5", &self.full_5x5, &grads.full_5x5),
            ("full_3x3", &self.full_3x3, &grads.full_3x3),
            ("coarse_3x3_a", &self.coarse_3x3_a, &grads.coarse_3x3_a),
            ("coarse_3x3_b", &self.coarse_3x3_b, &grads.coarse_3x3_b),
            ("mix_1x1", &self.mix_1x1, &grads.mix_1x1),
            ("out_1x1", &self.out_1x1, &grads.out_1x1),
        ]
    }

    /// Gradients computed by [`CpuNet::backward`] as burn's optimisers take them, times
    /// `scale`, on the network's device (their inner device when it records autodiff).
    pub fn gradients_params(&self, grads: &NetGradients, scale: f32) -> GradientsParams {
        let mut params = GradientsParams::new();
        for (_, conv, grad) in self.convolutions_with(grads) {
            let dims = conv.weight.dims();
            let device = conv.weight.val().device().inner();
            let scaled = |v: &[f32]| v.iter().map(|g| g * scale).collect::<Vec<f32>>();
            params.register(conv.weight.id, Tensor::<4>::from_data(TensorData::new(scaled(&grad.weight), dims), &device));
            if let Some(bias) = &conv.bias {
                params.register(bias.id, Tensor::<1>::from_data(TensorData::new(scaled(&grad.bias), [dims[0]]), &device));
            }
        }
        params
    }
}

/// Per-channel input normalisation, learned on the training set.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Normalization {
    pub mean: Vec<f32>,
    pub std: Vec<f32>,
}

impl Normalization {
    /// Mean and standard deviation of each of `channels` (names of [`CHANNELS`]) over every
    /// cell of `grids`.
    pub fn fit<'a>(channels: &[String], grids: impl Iterator<Item = &'a FeatureGrid>) -> Normalization {
        let mut fit = NormalizationFit::new(channels);
        grids.for_each(|g| fit.add(g));
        fit.finish()
    }
}

/// Sums for [`Normalization::fit`], one grid at a time (a data set need not be in memory).
#[derive(Debug, Clone)]
pub struct NormalizationFit {
    channels: Vec<usize>,
    sum: Vec<f64>,
    squares: Vec<f64>,
    cells: u64,
}

impl NormalizationFit {
    /// Sums for `channels`, names of [`CHANNELS`] (an unknown name is a caller's bug: configs
    /// are checked first, see [`check_channels`]).
    pub fn new(channels: &[String]) -> NormalizationFit {
        let channels: Vec<usize> = channels.iter().map(|c| channel::index(c).expect("a channel of CHANNELS")).collect();
        NormalizationFit { sum: vec![0.0; channels.len()], squares: vec![0.0; channels.len()], channels, cells: 0 }
    }

    pub fn add(&mut self, grid: &FeatureGrid) {
        for ((s, q), &k) in self.sum.iter_mut().zip(self.squares.iter_mut()).zip(&self.channels) {
            for &v in grid.channel(k) {
                *s += v as f64;
                *q += (v as f64) * (v as f64);
            }
        }
        self.cells += grid.spec.cells() as u64;
    }

    pub fn finish(&self) -> Normalization {
        let n = self.cells.max(1) as f64;
        let mean: Vec<f32> = self.sum.iter().map(|s| (s / n) as f32).collect();
        let std = self.squares.iter().zip(&mean).map(|(q, &m)| ((q / n - (m as f64).powi(2)).max(0.0).sqrt() as f32).max(1e-3)).collect();
        Normalization { mean, std }
    }
}

/// Whether `channels` can be a model's input: names of [`CHANNELS`], none twice, at least
/// one; else why not.
pub fn check_channels(channels: &[String]) -> Result<(), String> {
    if channels.is_empty() {
        return Err("no input channels".into());
    }
    if let Some(unknown) = channels.iter().find(|c| channel::index(c).is_none()) {
        return Err(format!("channel `{unknown}` is not one of {CHANNELS:?}"));
    }
    if let Some((i, twice)) = channels.iter().enumerate().find(|(i, c)| channels[..*i].contains(c)) {
        return Err(format!("channel `{twice}` is listed twice (at {i})"));
    }
    Ok(())
}

/// Width of a [`RangeOffsets`] band (m).
pub const RANGE_BAND: f32 = 0.5;
/// [`RangeOffsets`]' bands cover 0-16 m; cells farther out take the last one's.
pub const RANGE_BANDS: usize = 32;
/// [`RangeOffsets`]' bearing sectors, 45 degrees each: the first centred ahead (+x), then
/// counter-clockwise (the third is left, +y).
pub const RANGE_SECTORS: usize = 8;

/// The cost a model puts on every cell by where it lies around the vehicle, per 0.5 m band of
/// distance and 45-degree sector of bearing: the median cost of the training grids' observed
/// cells there, less their median everywhere. MEDIRL's policy starts at the vehicle's cell with
/// no heading and visits the cells near it and behind it more than the drivers do, so the
/// learned costs fall with distance and are higher beside and behind the vehicle than ahead
/// (decision 12), and a place's published value would depend on where the vehicle stands: the
/// node takes these off first. Within the footprint radius a sector takes the first calibrated
/// band's offset, beyond 16 m the last band's.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct RangeOffsets(pub [[f32; RANGE_SECTORS]; RANGE_BANDS]);

impl RangeOffsets {
    /// The band and the sector of a point `(x, y)` of the vehicle's frame (m) at `range`
    /// (`grid::range(x, y)`, which every caller has at hand: the node's hot path computes it once).
    pub fn bucket(x: f32, y: f32, range: f32) -> (usize, usize) {
        let band = ((range / RANGE_BAND) as usize).min(RANGE_BANDS - 1);
        (band, RangeOffsets::sector(x, y))
    }

    /// The sector whose centre direction is nearest the bearing of `(x, y)`: by comparing
    /// `|y|` and `|x|` against tan(22.5 degrees), the sectors' half width, instead of an
    /// `atan2` (the node looks up every cell of every frame).
    fn sector(x: f32, y: f32) -> usize {
        const _: () = assert!(RANGE_SECTORS == 8, "the comparisons below are for 45-degree sectors");
        const TAN_HALF_SECTOR: f32 = 0.414_213_57;
        let (ax, ay) = (x.abs(), y.abs());
        if ay <= TAN_HALF_SECTOR * ax {
            if x >= 0.0 {
                0
            } else {
                4
            }
        } else if ax < TAN_HALF_SECTOR * ay {
            if y > 0.0 {
                2
            } else {
                6
            }
        } else {
            match (x > 0.0, y > 0.0) {
                (true, true) => 1,
                (false, true) => 3,
                (false, false) => 5,
                (true, false) => 7,
            }
        }
    }

    /// The offset at `(x, y)` of the vehicle's frame (m), `range` from it (`grid::range(x, y)`).
    pub fn at(&self, x: f32, y: f32, range: f32) -> f32 {
        let (band, sector) = RangeOffsets::bucket(x, y, range);
        self.0[band][sector]
    }

    pub fn is_zero(&self) -> bool {
        self.0.iter().flatten().all(|&o| o == 0.0)
    }
}

impl std::fmt::Display for RangeOffsets {
    /// At 2, 4 and 8 m ahead, left, behind and right, as the node's start log shows them.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        if self.is_zero() {
            return write!(f, "none");
        }
        let at = |m: f32| {
            let [ahead, left, behind, right] = [(m, 0.0), (0.0, m), (-m, 0.0), (0.0, -m)].map(|(x, y)| self.at(x, y, m));
            format!("{m} m: ahead {ahead:+.3}, left {left:+.3}, behind {behind:+.3}, right {right:+.3}")
        };
        write!(f, "{}; {}; {}", at(2.0), at(4.0), at(8.0))
    }
}

/// A residual model's prior (docs/design.md section 3, "What no demonstration decides"): the
/// network learns a correction f(x) of the prior's logit, cost = sigmoid(logit(p') + f(x)),
/// where p' is the prior's cost p squeezed into [margin, 1 - margin] (the prior's 0 and 1
/// have no finite logit). f starts at zero, so a cell that no demonstration moves keeps the
/// prior's cost, and weight decay pulls toward the prior instead of toward 0.5.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ResidualPrior {
    pub prior: crate::prior::PriorConfig,
    pub margin: f32,
}

impl ResidualPrior {
    /// The base logit of every cell of `grid`, row-major over the whole grid (the expert
    /// prior's graded surface is a flood fill over the whole grid, so a window's logits are
    /// the whole grid's, cropped).
    pub fn logits(&self, grid: &FeatureGrid) -> Vec<f32> {
        let m = self.margin;
        self.prior
            .cost(grid)
            .into_iter()
            .map(|p| {
                let p = m + (1.0 - 2.0 * m) * p.clamp(0.0, 1.0);
                (p / (1.0 - p)).ln()
            })
            .collect()
    }

    pub fn check(&self) -> Result<(), String> {
        if !(self.margin > 0.0 && self.margin < 0.5) {
            return Err(format!("a residual margin of {}, not in (0, 0.5)", self.margin));
        }
        self.prior.check()
    }

    /// Whether the prior reads only `channels` (names of [`CHANNELS`]): the node feeds a model
    /// the channels it reads, so the prior's must be among them.
    pub fn check_reads(&self, channels: &[String]) -> Result<(), String> {
        let unread: Vec<&str> =
            self.prior.channels().into_iter().map(|c| CHANNELS[c]).filter(|c| !channels.iter().any(|m| m == c)).collect();
        if unread.is_empty() {
            Ok(())
        } else {
            Err(format!("its residual prior reads {unread:?}, which the model's channels lack"))
        }
    }
}

/// What a model file records besides the weights.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ModelHeader {
    pub format: String,
    pub net: MsFcnConfig,
    pub channels: Vec<String>,
    pub grid: GridSpec,
    /// The past revolutions each training grid held: the input the network expects.
    pub accumulation: AccumulationConfig,
    pub normalization: Normalization,
    /// Cost at and above which a cell is published as lethal.
    pub threshold: f32,
    /// Cost published as 0 (free): graded values spread from here to the threshold.
    pub free_level: f32,
    /// What the costs carry by where a cell lies around the vehicle, taken off before the
    /// threshold and the free level apply; none in older files.
    #[serde(default, skip_serializing_if = "RangeOffsets::is_zero")]
    pub range_offsets: RangeOffsets,
    pub mdp: MdpConfig,
    /// The prior the network's output corrects (mode `residual`): the cost is then
    /// sigmoid(logit of the prior's cost + the network's output); absent for a plain network.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub residual: Option<ResidualPrior>,
    /// How it was trained: `scratch` or `pretrained`, epochs, best validation NLL.
    pub training: TrainingRecord,
    /// What trained it, on what data; absent in files written before it was recorded.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub provenance: Option<Provenance>,
}

/// Where a model file came from: the trainer's command and build, and the drives it learned
/// and was validated on (the node logs it at start and serves it as `model.trained_on` and
/// `model.built_by`).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Provenance {
    /// The trainer's command line, as it was typed.
    pub command: String,
    /// The trainer's version and the project's commit it was built from (`-dirty` when the
    /// sources had uncommitted changes).
    pub built_by: String,
    pub trained_on: Vec<DriveRecord>,
    pub validated_on: Vec<DriveRecord>,
}

/// One recorded drive a model learned from or was validated on.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DriveRecord {
    /// The bag's directory name (the simulator's say scene, seed and driver: `city_s11_d03`).
    pub bag: String,
    /// How long it runs, from its `metadata.yaml` (s); absent for a bare MCAP file.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub seconds: Option<f64>,
    /// The samples it gave.
    pub samples: usize,
    /// How many times it came in every epoch (the trainer's `repeat`).
    #[serde(default = "once", skip_serializing_if = "is_once")]
    pub repeat: usize,
}

fn once() -> usize {
    1
}

fn is_once(times: &usize) -> bool {
    *times == 1
}

impl Provenance {
    /// The trainer of this build, run as `command`.
    pub fn of_this_build(command: String, trained_on: Vec<DriveRecord>, validated_on: Vec<DriveRecord>) -> Provenance {
        let built_by = format!("costmap_train {} ({})", env!("CARGO_PKG_VERSION"), env!("IRL_COSTMAP_COMMIT"));
        Provenance { command, built_by, trained_on, validated_on }
    }

    /// The drives in a line: `13 drives, 2,203 samples, 39.0 min (city_s11_d00, ..., slope_s11_d00 x6)`,
    /// each repeated drive with its repeat.
    pub fn summary(drives: &[DriveRecord]) -> String {
        let samples: usize = drives.iter().map(|d| d.samples).sum();
        let minutes = drives.iter().filter_map(|d| d.seconds).sum::<f64>() / 60.0;
        let names: Vec<String> =
            drives.iter().map(|d| if d.repeat == 1 { d.bag.clone() } else { format!("{} x{}", d.bag, d.repeat) }).collect();
        let plural = if drives.len() == 1 { "" } else { "s" };
        format!("{} drive{plural}, {samples} samples, {minutes:.1} min ({})", drives.len(), names.join(", "))
    }
}

impl ModelHeader {
    /// The header of an untrained network reading `channels` on `grid`: the default
    /// architecture, a neutral normalisation (mean 0, deviation 1), threshold 0.5 and free
    /// level 0; training fits the normalisation and calibrates the levels.
    pub fn untrained(channels: Vec<String>, grid: GridSpec, accumulation: AccumulationConfig) -> ModelHeader {
        let n = channels.len();
        ModelHeader {
            format: FORMAT.into(),
            net: MsFcnConfig { in_channels: n, ..Default::default() },
            channels,
            grid,
            accumulation,
            normalization: Normalization { mean: vec![0.0; n], std: vec![1.0; n] },
            threshold: 0.5,
            free_level: 0.0,
            range_offsets: RangeOffsets::default(),
            mdp: Default::default(),
            residual: None,
            training: Default::default(),
            provenance: None,
        }
    }

    /// The format this header is written in: version 3 for a residual model, so that a build
    /// that knows no residual (and would publish the correction alone) refuses the file.
    pub fn format_for(residual: Option<&ResidualPrior>) -> &'static str {
        if residual.is_some() {
            FORMAT_RESIDUAL
        } else {
            FORMAT
        }
    }

    /// Everything inference reads from the header, checked whole, so that a bad file fails at
    /// load and never at the first frame.
    pub fn check(&self) -> Result<(), String> {
        check_channels(&self.channels)?;
        let channels = self.channels.len();
        if self.net.in_channels != channels || self.net.width == 0 || self.net.width > MAX_WIDTH {
            return Err(format!(
                "a network of {} input channels and width {} for {channels} channels (widths 1 to {MAX_WIDTH})",
                self.net.in_channels, self.net.width
            ));
        }
        let norm = &self.normalization;
        if norm.mean.len() != channels || norm.std.len() != channels {
            return Err(format!("a normalisation of {} means and {} deviations for {channels} channels", norm.mean.len(), norm.std.len()));
        }
        if let Some(c) = (0..channels).find(|&c| !(norm.mean[c].is_finite() && norm.std[c].is_finite() && norm.std[c] > 0.0)) {
            return Err(format!("channel {} has mean {} and deviation {}", self.channels[c], norm.mean[c], norm.std[c]));
        }
        let grid = &self.grid;
        let cells = grid.rows.saturating_mul(grid.cols);
        if cells == 0 || cells > crate::grid::MAX_GRID_CELLS || !(grid.resolution.is_finite() && grid.resolution > 0.0) {
            return Err(format!("a grid of {grid}"));
        }
        crate::params::Range::UnitInterval.check(self.threshold.into()).map_err(|why| format!("a lethal threshold of {why}"))?;
        if !(self.free_level >= 0.0 && self.free_level < self.threshold) {
            return Err(format!("a free level of {}, not in [0, the threshold {})", self.free_level, self.threshold));
        }
        if let Some(o) = self.range_offsets.0.iter().flatten().find(|o| !(o.abs() < 1.0)) {
            return Err(format!("a range offset of {o}, not in (-1, 1)"));
        }
        self.accumulation.validate()?;
        if let Some(residual) = &self.residual {
            residual.check().map_err(|why| format!("its residual prior: {why}"))?;
            residual.check_reads(&self.channels)?;
        }
        self.mdp.validate().map_err(|e| e.to_string())
    }
}

#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct TrainingRecord {
    pub mode: String,
    /// The cells the prior regression fitted (`all` or `observed`), for mode `pretrained`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pretrain_cells: Option<String>,
    pub pretrain_epochs: usize,
    pub epochs: usize,
    pub best_val_nll: Option<f32>,
    pub seed: u64,
    /// How many training samples it was trained on; absent in older files.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub samples: Option<usize>,
    /// The share of the training demonstrations the lethal threshold lies above
    /// (`threshold_recall`); absent for a fixed threshold and in older files.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub threshold_recall: Option<f32>,
    /// The prior whose obstacles the threshold separates from the demonstrated cells
    /// (`threshold_rule: separation`); absent for the recall rule, a fixed threshold and in
    /// older files.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub threshold_separation: Option<crate::prior::PriorConfig>,
    /// The decay per step of the moving average of the weights that was judged and saved
    /// (from `average_epochs`); absent when the live weights were, and in older files.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub average_decay: Option<f32>,
    /// The ranking hinge beside MEDIRL, when it was on; absent otherwise and in older files.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ranking: Option<crate::learn::ranking::RankingConfig>,
    /// The prior the network was regressed to, for mode `pretrained`; absent otherwise and in
    /// older files (the manual rule's defaults then).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub prior: Option<crate::prior::PriorConfig>,
    /// The anchors toward the starting model beside MEDIRL, when they were on; absent
    /// otherwise and in older files.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub anchor: Option<crate::learn::anchor::AnchorConfig>,
}

/// The widest network a model file may declare: its header is checked before the network is
/// built, so a forged width cannot ask for more memory than this one needs (a few MB).
pub const MAX_WIDTH: usize = 256;

/// Version 2: accumulated grids (the `recency` channel, `accumulation`) and a `free_level`.
pub const FORMAT: &str = "irl_costmap-model/2";
/// Version 3: version 2 with a [`ResidualPrior`], written only by residual models.
pub const FORMAT_RESIDUAL: &str = "irl_costmap-model/3";
const METADATA_KEY: &str = "irl_costmap";

#[derive(Debug, thiserror::Error)]
pub enum ModelError {
    #[error("{path}: {source}")]
    Io { path: PathBuf, source: std::io::Error },
    #[error("{path}: not an irl_costmap model file: {why}")]
    NotAModel { path: PathBuf, why: String },
    #[error("{path}: the model reads channels {found:?}, but this build makes {expected:?}: retrain it (costmap_train train) on bags this version records")]
    Channels { path: PathBuf, found: Vec<String>, expected: Vec<String> },
    #[error("{path}: its header does not describe a usable model: {why}")]
    Header { path: PathBuf, why: String },
    #[error("{path}: weights do not load: {why}")]
    Weights { path: PathBuf, why: String },
    #[error("the model was trained at {model} m per cell, the input grid is {input} m per cell")]
    Resolution { model: f32, input: f32 },
    #[error("the input grid has a non-finite value in channel {channel} (cell {cell})")]
    NonFinite { channel: &'static str, cell: usize },
}

/// A trained cost model: the network with its header, on a device.
#[derive(Debug, Clone)]
pub struct CostModel {
    pub header: ModelHeader,
    pub net: MsFcn,
    pub device: Device,
}

impl CostModel {
    pub fn new(header: ModelHeader, device: &Device) -> CostModel {
        CostModel { net: header.net.init(device), header, device: device.clone() }
    }

    /// Normalised input tensor `[batch, channels, rows, cols]` of grids of one size, after
    /// checking their resolution and values.
    pub fn input(&self, grids: &[&FeatureGrid]) -> Result<Tensor<4>, ModelError> {
        let spec = grids[0].spec;
        let data = self.normalized(grids)?;
        let shape = [grids.len(), self.header.channels.len(), spec.rows, spec.cols];
        Ok(Tensor::from_data(TensorData::new(data, shape), &self.device))
    }

    /// The grids' channels, normalised, one after the other.
    fn normalized(&self, grids: &[&FeatureGrid]) -> Result<Vec<f32>, ModelError> {
        let mut data = Vec::with_capacity(grids.len() * self.header.channels.len() * grids[0].spec.cells());
        for g in grids {
            data.extend(self.normalized_window(g, &Window::whole(g.spec.rows, g.spec.cols))?);
        }
        Ok(data)
    }

    /// The cost of every cell of `grid`, row-major, in (0, 1): on a CPU by the plain-Rust
    /// forward pass (the same function as [`MsFcn::forward`], several times faster), on a GPU
    /// (the `wgpu` feature) by burn.
    pub fn cost(&self, grid: &FeatureGrid) -> Result<Vec<f32>, ModelError> {
        if cfg!(feature = "wgpu") {
            let out = self.forward(&[grid])?;
            return Ok(out.into_data().try_to_vec::<f32>().expect("f32 output"));
        }
        let whole = Window::whole(grid.spec.rows, grid.spec.cols);
        Ok(self.forward_pass(&CpuNet::new(&self.net), grid, &whole)?.cost)
    }

    /// The costs of `window` of `grid`, row-major over the window. On a CPU the network runs
    /// only on its [`input_window`] (the same costs as on the whole grid).
    pub fn cost_in(&self, grid: &FeatureGrid, window: &Window) -> Result<Vec<f32>, ModelError> {
        if cfg!(feature = "wgpu") {
            return Ok(window.crop(&self.cost(grid)?));
        }
        let around = input_window(window);
        let pass = self.forward_pass(&CpuNet::new(&self.net), grid, &around)?;
        Ok((0..window.rows * window.cols).map(|k| pass.cost[around.local(window.global(k))]).collect())
    }

    /// `net` (this model's weights, or a starting model's of the same header) forward on
    /// `window` of `grid`, the residual prior's logits added: the costs of the window, row-major.
    pub(crate) fn forward_pass(&self, net: &CpuNet, grid: &FeatureGrid, window: &Window) -> Result<ForwardPass, ModelError> {
        let input = self.normalized_window(grid, window)?;
        let base = self.header.residual.map(|r| window.crop(&r.logits(grid)));
        Ok(net.forward_pass(&input, base.as_deref(), window.rows, window.cols))
    }

    /// burn's forward pass over grids of one size, the residual prior's logits added (the
    /// `wgpu` path, whose autodiff trains the whole batch).
    pub fn forward(&self, grids: &[&FeatureGrid]) -> Result<Tensor<4>, ModelError> {
        let x = self.input(grids)?;
        let Some(residual) = &self.header.residual else { return Ok(self.net.forward(x)) };
        let [batch, _, rows, cols] = x.dims();
        let base: Vec<f32> = grids.iter().flat_map(|g| residual.logits(g)).collect();
        let base = Tensor::<4>::from_data(TensorData::new(base, [batch, 1, rows, cols]), &self.device);
        Ok(sigmoid(self.net.logits(x) + base))
    }

    /// The normalised input (as [`CpuNet::forward`] takes it) of `window` of `grid`.
    /// Any non-finite value of the grid is an error, inside the window or not.
    pub(crate) fn normalized_window(&self, grid: &FeatureGrid, window: &Window) -> Result<Vec<f32>, ModelError> {
        if (grid.spec.resolution - self.header.grid.resolution).abs() > 1e-6 {
            return Err(ModelError::Resolution { model: self.header.grid.resolution, input: grid.spec.resolution });
        }
        let mut data = Vec::with_capacity(self.header.channels.len() * window.rows * window.cols);
        for (i, name) in self.header.channels.iter().enumerate() {
            let c = channel::index(name).expect("checked when the model was made or loaded");
            let channel = grid.channel(c);
            if let Some(cell) = channel.iter().position(|v| !v.is_finite()) {
                return Err(ModelError::NonFinite { channel: CHANNELS[c], cell });
            }
            let (m, s) = (self.header.normalization.mean[i], self.header.normalization.std[i]);
            data.extend(window.values(channel).map(|v| (v - m) / s));
        }
        Ok(data)
    }

    /// Writes the model file: the same model gives the same bytes.
    pub fn save(&self, path: &Path) -> Result<(), ModelError> {
        let format = ModelHeader::format_for(self.header.residual.as_ref()).into();
        let header = serde_json::to_string(&ModelHeader { format, ..self.header.clone() }).expect("headers serialise");
        let weights = |e: &dyn std::fmt::Display| ModelError::Weights { path: path.into(), why: e.to_string() };
        let mut store = SafetensorsStore::from_bytes(None).metadata(METADATA_KEY, header);
        self.net.save_into(&mut store).map_err(|e| weights(&e))?;
        let bytes = store.get_bytes().map_err(|e| weights(&e))?;
        let file = with_sorted_header(&bytes).map_err(|e| weights(&e))?;
        crate::files::write_atomic(path, &file).map_err(|source| ModelError::Io { path: path.into(), source })
    }

    /// Reads a model file onto `device`, checking that it is ours and made for channels this
    /// build makes (any of them, in any order: a model of the channels before the surface
    /// ones reads those of today's grids).
    pub fn load(path: &Path, device: &Device) -> Result<CostModel, ModelError> {
        // Read once: the header and the weights come from the same bytes.
        let bytes = read_file(path)?;
        let header = header_of(path, &bytes)?;
        if check_channels(&header.channels).is_err() {
            let expected = CHANNELS.iter().map(|c| c.to_string()).collect();
            return Err(ModelError::Channels { path: path.into(), found: header.channels, expected });
        }
        header.check().map_err(|why| ModelError::Header { path: path.into(), why })?;
        // Before the network is built: a tensor the inference kernels cannot read must be refused
        // here, not panic on the node's inference thread or publish NaN costs.
        check_tensors(&bytes).map_err(|why| ModelError::Weights { path: path.into(), why })?;
        let mut model = CostModel::new(header, device);
        let mut store = SafetensorsStore::from_bytes(Some(bytes));
        let applied = model.net.load_from(&mut store).map_err(|e| ModelError::Weights { path: path.into(), why: e.to_string() })?;
        if !applied.missing.is_empty() || !applied.errors.is_empty() {
            return Err(ModelError::Weights {
                path: path.into(),
                why: format!("missing {:?}, errors {:?}", applied.missing, applied.errors),
            });
        }
        Ok(model)
    }
}

/// A SafeTensors file (as burn-store writes it) with its JSON header's keys sorted, so that
/// its bytes do not depend on the order of burn-store's metadata map (a `HashMap`); the tensor
/// data and their offsets are unchanged.
fn with_sorted_header(file: &[u8]) -> Result<Vec<u8>, String> {
    let len = file.get(..8).map(|b| u64::from_le_bytes(b.try_into().expect("8 bytes")) as usize);
    let (text, data) = len.and_then(|len| Some((file.get(8..8 + len)?, &file[8 + len..]))).ok_or("a SafeTensors file cut short")?;
    let header: BTreeMap<String, serde_json::Value> = serde_json::from_slice(text).map_err(|e| e.to_string())?;
    let sorted = |v: serde_json::Value| match v {
        serde_json::Value::Object(map) => serde_json::Value::from_iter(map.into_iter().collect::<BTreeMap<_, _>>()),
        v => v,
    };
    let header: BTreeMap<String, serde_json::Value> = header.into_iter().map(|(k, v)| (k, sorted(v))).collect();
    let mut text = serde_json::to_vec(&header).map_err(|e| e.to_string())?;
    // SafeTensors pads its header with spaces to a multiple of 8 bytes.
    text.resize(text.len().next_multiple_of(8), b' ');
    Ok([&(text.len() as u64).to_le_bytes()[..], &text, data].concat())
}

/// The [`ModelHeader`] in a SafeTensors file's metadata, after the `safetensors` crate has
/// checked the file whole (header, tensor offsets, and that the tensors fill the file: a file
/// cut short fails here, not at first use).
pub fn read_header(path: &Path) -> Result<ModelHeader, ModelError> {
    header_of(path, &read_file(path)?)
}

fn read_file(path: &Path) -> Result<Vec<u8>, ModelError> {
    std::fs::read(path).map_err(|source| ModelError::Io { path: path.into(), source })
}

/// Every tensor of a SafeTensors file is F32 with finite values; else which is not.
fn check_tensors(bytes: &[u8]) -> Result<(), String> {
    let file = safetensors::SafeTensors::deserialize(bytes).map_err(|e| e.to_string())?;
    let mut tensors = file.tensors();
    tensors.sort_by(|a, b| a.0.cmp(&b.0));
    for (name, tensor) in tensors {
        if tensor.dtype() != safetensors::Dtype::F32 {
            return Err(format!("tensor `{name}` is {:?}; model files hold F32", tensor.dtype()));
        }
        let values = tensor.data().chunks_exact(4).map(|b| f32::from_le_bytes(b.try_into().expect("4 bytes")));
        if let Some((i, v)) = values.enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(format!("tensor `{name}` holds {v} at index {i}: a model's weights must be finite"));
        }
    }
    Ok(())
}

/// [`read_header`] of a file's bytes.
fn header_of(path: &Path, bytes: &[u8]) -> Result<ModelHeader, ModelError> {
    let not = |why: String| ModelError::NotAModel { path: path.into(), why };
    let (_, metadata) = safetensors::SafeTensors::read_metadata(bytes).map_err(|e| match e {
        safetensors::SafeTensorError::MetadataIncompleteBuffer => {
            not(format!("truncated or padded: {} bytes are not what its header describes", bytes.len()))
        }
        e => not(format!("not a SafeTensors file ({} bytes): {e}", bytes.len())),
    })?;
    let text = metadata
        .metadata()
        .as_ref()
        .and_then(|m| m.get(METADATA_KEY))
        .ok_or_else(|| not("no irl_costmap header in its metadata".into()))?;
    let header: ModelHeader = serde_json::from_str(text).map_err(|e| not(format!("bad irl_costmap header: {e}")))?;
    let expected = ModelHeader::format_for(header.residual.as_ref());
    if header.format != expected {
        let what = if header.residual.is_some() { "a residual model's" } else { "a plain model's" };
        return Err(not(format!("format `{}`, where {what} is `{expected}` in this build", header.format)));
    }
    Ok(header)
}

#[cfg(test)]
mod tests {
    use super::*;
    use safetensors::{Dtype, SafeTensors};
    use std::f32::consts::{PI, TAU};

    /// A small untrained model file's bytes, rewritten: each tensor through `tensor` (name,
    /// F32 bytes -> dtype, bytes) and the irl_costmap header through `header`.
    fn rewritten(tensor: impl Fn(&str, &[u8]) -> (Dtype, Vec<u8>), header: impl Fn(&mut serde_json::Value)) -> Vec<u8> {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("m.safetensors");
        let channels = CHANNELS.iter().map(|c| c.to_string()).collect();
        let spec = GridSpec { rows: 16, cols: 16, resolution: 0.25 };
        CostModel::new(ModelHeader::untrained(channels, spec, AccumulationConfig::default()), &crate::device()).save(&path).unwrap();
        let bytes = std::fs::read(&path).unwrap();
        let file = SafeTensors::deserialize(&bytes).unwrap();
        let tensors: Vec<(String, Dtype, Vec<usize>, Vec<u8>)> = file
            .tensors()
            .into_iter()
            .map(|(name, t)| {
                let (dtype, data) = tensor(&name, t.data());
                (name, dtype, t.shape().to_vec(), data)
            })
            .collect();
        let (_, metadata) = SafeTensors::read_metadata(&bytes).unwrap();
        let mut info = metadata.metadata().clone().unwrap();
        let mut json: serde_json::Value = serde_json::from_str(&info[METADATA_KEY]).unwrap();
        header(&mut json);
        info.insert(METADATA_KEY.into(), json.to_string());
        let views = tensors
            .iter()
            .map(|(name, dtype, shape, data)| (name.clone(), safetensors::tensor::TensorView::new(*dtype, shape.clone(), data).unwrap()));
        safetensors::serialize(views, Some(info)).unwrap()
    }

    fn load(bytes: &[u8]) -> Result<CostModel, ModelError> {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("m.safetensors");
        std::fs::write(&path, bytes).unwrap();
        CostModel::load(&path, &crate::device())
    }

    #[test]
    fn a_model_file_is_refused_for_a_non_finite_weight_a_tensor_not_f32_or_an_absurd_width() {
        let same = |_: &str, data: &[u8]| (Dtype::F32, data.to_vec());
        assert!(load(&rewritten(same, |_| {})).is_ok());
        // One NaN weight: before, it loaded, and every cost came out NaN (published free).
        let poisoned = rewritten(
            |name: &str, data: &[u8]| {
                let mut data = data.to_vec();
                if name.ends_with("weight") && name.contains("full_5x5") {
                    data[4..8].copy_from_slice(&f32::NAN.to_le_bytes());
                }
                (Dtype::F32, data)
            },
            |_| {},
        );
        let err = load(&poisoned).map(drop).unwrap_err().to_string();
        assert!(err.contains("full_5x5") && err.contains("NaN at index 1"), "{err}");
        // F64 tensors of the right shapes: before, they loaded and the inference thread panicked.
        let wide = rewritten(
            |_: &str, data: &[u8]| {
                let doubles = data.chunks_exact(4).flat_map(|b| f64::from(f32::from_le_bytes(b.try_into().unwrap())).to_le_bytes());
                (Dtype::F64, doubles.collect())
            },
            |_| {},
        );
        let err = load(&wide).map(drop).unwrap_err().to_string();
        assert!(err.contains("is F64; model files hold F32"), "{err}");
        // A width of 10^5 asked for hundreds of GB before the shapes were compared.
        let huge = rewritten(same, |h| h["net"]["width"] = 100_000.into());
        let err = load(&huge).map(drop).unwrap_err().to_string();
        assert!(err.contains("widths 1 to 256"), "{err}");
    }

    /// A residual model is format 3 and a plain one format 2, so that a build that knows no
    /// residual refuses the first (it would publish the correction alone); each format is
    /// refused with the other's header, and a residual's margin is checked.
    #[test]
    fn a_residual_model_has_its_own_format_and_a_checked_margin() {
        let same = |_: &str, data: &[u8]| (Dtype::F32, data.to_vec());
        let residual = |margin: f32| {
            move |h: &mut serde_json::Value| {
                h["residual"] = serde_json::to_value(ResidualPrior { prior: Default::default(), margin }).unwrap();
                h["format"] = FORMAT_RESIDUAL.into();
            }
        };
        let model = load(&rewritten(same, residual(0.05))).unwrap();
        assert_eq!(model.header.residual.map(|r| r.margin), Some(0.05));
        let err = load(&rewritten(same, residual(0.7))).map(drop).unwrap_err().to_string();
        assert!(err.contains("a residual margin of 0.7"), "{err}");
        // A prior reading a channel the network is not fed (the node grids only the model's).
        let err = load(&rewritten(same, |h| {
            residual(0.05)(h);
            h["channels"] = serde_json::json!(["mean_z", "observed"]);
            h["net"]["in_channels"] = 2.into();
            h["normalization"] = serde_json::json!({"mean": [0.0, 0.0], "std": [1.0, 1.0]});
        }))
        .map(drop)
        .unwrap_err()
        .to_string();
        assert!(err.contains("its residual prior reads [\"range_z\"]"), "{err}");
        let err = load(&rewritten(same, |h| {
            residual(0.05)(h);
            h["format"] = FORMAT.into();
        }))
        .map(drop)
        .unwrap_err()
        .to_string();
        assert!(err.contains("a residual model's is `irl_costmap-model/3`"), "{err}");
        let err = load(&rewritten(same, |h| h["format"] = FORMAT_RESIDUAL.into())).map(drop).unwrap_err().to_string();
        assert!(err.contains("a plain model's is `irl_costmap-model/2`"), "{err}");
    }

    #[test]
    fn a_cell_lies_in_the_band_of_its_distance_and_the_sector_nearest_its_bearing() {
        let spec = GridSpec { rows: 400, cols: 400, resolution: 0.1 };
        for k in 0..spec.cells() {
            let (x, y) = spec.center_of(k);
            let (band, sector) = RangeOffsets::bucket(x, y, crate::grid::range(x, y));
            assert_eq!(band, ((x.hypot(y) / RANGE_BAND) as usize).min(RANGE_BANDS - 1), "({x}, {y})");
            let from_centre = (y.atan2(x) - sector as f32 * TAU / RANGE_SECTORS as f32 + PI).rem_euclid(TAU) - PI;
            assert!(from_centre.abs() <= PI / RANGE_SECTORS as f32 + 1e-6, "({x}, {y}) in sector {sector}");
        }
        let named =
            [(2.0, 0.0, 0), (1.0, 1.0, 1), (0.0, 2.0, 2), (-1.0, 1.0, 3), (-2.0, 0.0, 4), (-1.0, -1.0, 5), (0.0, -2.0, 6), (1.0, -1.0, 7)];
        for (x, y, sector) in named {
            assert_eq!(RangeOffsets::bucket(x, y, 2.0).1, sector, "({x}, {y})");
        }
        assert_eq!(RangeOffsets::bucket(30.0, 0.0, 30.0), (RANGE_BANDS - 1, 0), "beyond 16 m: the last band");
    }

    #[test]
    fn averaging_moves_every_weight_the_decay_s_complement_of_the_way() {
        let device = crate::device();
        let config = MsFcnConfig::default();
        let (start, live) = (config.init(&device), config.init(&device));
        let (a, l) = (weights_of(&start).concat(), weights_of(&live).concat());
        assert_eq!(a.len(), CHANNELS.len() * 16 * 25 + 3 * 16 * 16 * 9 + 32 * 16 + 16 + 5 * 16 + 1, "every weight and bias");
        let farthest = |x: &[f32], y: &[f32]| x.iter().zip(y).map(|(x, y)| (x - y).abs()).fold(0.0f32, f32::max);
        assert!(farthest(&a, &l) > 0.01, "two initialisations differ");
        let averaged = |decay: f32| {
            let mut average = WeightAverage::new(&start);
            average.update(&live, decay);
            weights_of(&average.net()).concat()
        };
        let expected: Vec<f32> = a.iter().zip(&l).map(|(a, l)| 0.75 * a + 0.25 * l).collect();
        assert!(farthest(&averaged(0.75), &expected) < 1e-7, "decay 0.75: {}", farthest(&averaged(0.75), &expected));
        assert_eq!(averaged(0.0), l, "decay 0: the live weights");
        assert_eq!(averaged(1.0), a, "decay 1: the start");
        // The network put back computes with the averaged weights, under the same ids.
        let mut to_itself = WeightAverage::new(&live);
        to_itself.update(&live, 0.9);
        let x = Tensor::<4>::random([1, config.in_channels, 12, 12], burn::tensor::Distribution::Normal(0.0, 1.0), &device);
        let (ours, theirs) = (to_itself.net().forward(x.clone()), live.forward(x));
        let gap: f32 = (ours - theirs).abs().max().into_scalar();
        assert!(gap < 1e-6, "the average of one net computes as it does: {gap}");
        assert_eq!(to_itself.net().full_5x5.weight.id, live.full_5x5.weight.id);
    }
}
