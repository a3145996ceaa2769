//! Learning the cost map (docs/design.md section 3): dense MSE regression of the network to the
//! manual prior (pretraining), then MaxEnt deep IRL refinement on the demonstrations, with
//! Adam, weight decay, early stopping on the validation NLL, a checkpoint each epoch and
//! resuming from it. The training loop lives here, apart from the model.

use super::anchor::AnchorConfig;
use super::calibrate::{calibrate, ThresholdRule};
use crate::grid::{channel, Window, CHANNELS};
use crate::learn::dataset::{DatasetConfig, DatasetError, RepeatRule, Sample, SampleSet};
use crate::learn::mdp::{DemoMdp, MdpConfig, MdpError};
use crate::learn::ranking::RankingConfig;
use crate::model::{
    input_window, CostModel, CpuNet, ModelError, ModelHeader, MsFcn, MsFcnConfig, NetGradients, NormalizationFit, ResidualPrior,
    TrainingRecord, WeightAverage,
};
use crate::msgs::nav_msgs::occupancy::LETHAL;
use crate::params::Range;
use crate::prior::PriorConfig;
use burn::optim::decay::WeightDecayConfig;
use burn::optim::{AdamConfig, GradientsParams, ModuleOptimizer};
use burn::tensor::{Device, Tensor, TensorData};
use rand::seq::SliceRandom;
use rand::SeedableRng;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum Mode {
    /// MEDIRL from a random initialisation.
    Scratch,
    /// Regression to the manual prior, then MEDIRL.
    Pretrained,
    /// MEDIRL on a correction of the prior: cost = sigmoid(logit of the prior's cost + f(x)),
    /// the network's f starting at zero ([`crate::model::ResidualPrior`]).
    Residual,
    /// An oracle, never shipped: regression to the simulator's ground truth
    /// (`/ground_truth/cost`), to show what the features allow (docs/design.md section 3).
    Supervised,
}

impl Mode {
    pub fn name(self) -> &'static str {
        match self {
            Mode::Scratch => "scratch",
            Mode::Pretrained => "pretrained",
            Mode::Residual => "residual",
            Mode::Supervised => "supervised",
        }
    }
}

/// Which cells the prior regression fits (docs/design.md section 3: chosen by validation, recorded
/// in the model file).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum PretrainCells {
    /// Every cell: unobserved ones to the prior's `unknown_cost`.
    All,
    /// Only cells the lidar observed: the network's unobserved cost is left to MEDIRL.
    Observed,
    /// Every cell of the sample's MDP window, the cells MEDIRL reads: the network runs on that
    /// window (grown by its receptive field) only, as in a MEDIRL step.
    Window,
}

impl PretrainCells {
    pub fn name(self) -> &'static str {
        match self {
            PretrainCells::All => "all",
            PretrainCells::Observed => "observed",
            PretrainCells::Window => "window",
        }
    }
}

/// Everything training depends on; `params/train.yaml` holds the defaults.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TrainConfig {
    pub mode: Mode,
    /// MEDIRL epochs (at most; early stopping may end sooner).
    pub epochs: usize,
    /// Prior-regression epochs before MEDIRL (mode `pretrained`).
    pub pretrain_epochs: usize,
    pub lr: f64,
    pub pretrain_lr: f64,
    pub pretrain_cells: PretrainCells,
    pub weight_decay: f32,
    pub batch_size: usize,
    /// MEDIRL epochs without a better validation NLL before stopping.
    pub patience: usize,
    /// Above 0, each MEDIRL (or oracle) step also moves an exponential moving average of the
    /// weights towards them, over a horizon of this many epochs (a decay per step of
    /// exp(-1 / (average_epochs * steps per epoch)), so that it means the same on any data
    /// size), and the average, not the live weights, is validated and saved: it smooths the
    /// step-to-step wander that early stopping otherwise picks from (E54: 0.71 cut it by 60 %
    /// and the held-out NLL by 0.4-0.8 nats, in 11 of 12 runs). 0: the live weights.
    pub average_epochs: f32,
    pub seed: u64,
    /// Cost at and above which the node publishes a cell as lethal; absent: calibrated on the
    /// training demonstrations (see `threshold_recall`).
    pub threshold: Option<f32>,
    /// The share of training demonstrations that must stay below the calibrated threshold:
    /// it is set just above the costliest cell of that share of them, so what the node calls
    /// lethal is costlier than nearly everything the drivers drove over.
    pub threshold_recall: f32,
    /// How the threshold is calibrated: `recall` (`threshold_recall`) or `separation` (the
    /// demonstrated cells told apart from `prior`'s obstacles; [`ThresholdRule`]).
    pub threshold_rule: ThresholdRule,
    /// Calibrate range offsets ([`RangeOffsets`]); without them the node publishes by
    /// docs/design.md section 2's formula exactly.
    pub range_offsets: bool,
    /// The feature channels the network reads, names of [`CHANNELS`] in its order: all of them
    /// by default; the channels before the surface ones ([`crate::grid::HEIGHT_CHANNELS`])
    /// train a model as the ones before them were.
    pub channels: Vec<String>,
    /// The network; its input channels are `channels`' count, whatever it says.
    pub net: MsFcnConfig,
    pub mdp: MdpConfig,
    pub prior: PriorConfig,
    /// Mode `residual`: the prior's costs are squeezed into [margin, 1 - margin] before their
    /// logit is taken (its 0 and 1 have none): the start's contrast, logit(1 - margin) * 2.
    pub residual_margin: f32,
    /// The prior's obstacles ranked above the driven cells beside MEDIRL's NLL (mode scratch and
    /// pretrained; weight 0: off).
    pub ranking: RankingConfig,
    /// What pulls MEDIRL back toward the model it starts from where the demonstrations are
    /// silent (mode scratch and pretrained; both terms 0: off, the paper).
    pub anchor: AnchorConfig,
    pub dataset: DatasetConfig,
    /// Training drives that come several times in every epoch (and in the calibration), as if
    /// recorded that often: `PATTERN=N` on the bag's directory name (`slope_*=6`); the rare
    /// scenes of a set weigh more in its loss. Validation drives come once.
    pub repeat: Vec<RepeatRule>,
}

impl Default for TrainConfig {
    fn default() -> Self {
        TrainConfig {
            mode: Mode::Pretrained,
            epochs: 20,
            pretrain_epochs: 4,
            lr: 3e-3,
            pretrain_lr: 3e-3,
            pretrain_cells: PretrainCells::All,
            weight_decay: 1e-5,
            batch_size: 4,
            patience: 8,
            average_epochs: 0.71,
            seed: 0,
            threshold: None,
            threshold_recall: 0.85,
            threshold_rule: ThresholdRule::Recall,
            range_offsets: true,
            channels: CHANNELS.iter().map(|c| c.to_string()).collect(),
            net: MsFcnConfig::default(),
            mdp: MdpConfig::default(),
            prior: PriorConfig::default(),
            residual_margin: 0.05,
            ranking: RankingConfig::default(),
            anchor: AnchorConfig::default(),
            dataset: DatasetConfig::default(),
            repeat: Vec::new(),
        }
    }
}

#[derive(Debug, thiserror::Error)]
pub enum TrainError {
    #[error(transparent)]
    Model(#[from] ModelError),
    #[error(transparent)]
    Mdp(#[from] MdpError),
    #[error("{0}")]
    Config(String),
    #[error("{path}: {why}")]
    Checkpoint { path: PathBuf, why: String },
    #[error(transparent)]
    Dataset(#[from] DatasetError),
    #[error("the {0} split has no samples (every frame lacked enough future path?)")]
    Empty(&'static str),
    #[error("mode supervised regresses to the ground truth, but a {0} sample has none (not a simulator bag?)")]
    NoTruth(&'static str),
}

/// One finished epoch.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct EpochReport {
    /// `pretrain`, `medirl` or `supervised`.
    pub phase: String,
    /// 1-based, counted within the phase.
    pub epoch: usize,
    /// Mean training loss: MSE to the prior (or, supervised, to the truth), or NLL per
    /// demonstration (with the ranking hinge, when it is on).
    pub train_loss: f32,
    /// Mean NLL per validation demonstration.
    pub val_nll: f32,
    pub seconds: f32,
    /// Training samples per second in this epoch's steps (validation not counted).
    pub samples_per_second: f32,
    /// Whether this epoch's model became the best (and was written).
    pub best: bool,
}

/// Where a run stands; saved beside the checkpoint so `--resume` continues.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
struct RunState {
    /// Validation NLL of the weights MEDIRL starts from (random, or pretrained).
    medirl_start_val_nll: Option<f32>,
    pretrain_done: usize,
    medirl_done: usize,
    best_val_nll: Option<f32>,
    /// What the best epoch was chosen by: its validation NLL, or for the oracle its validation
    /// MSE to the truth.
    best_score: Option<f32>,
    bad_epochs: usize,
    history: Vec<EpochReport>,
    /// The CRC-32 of every other file of the checkpoint, by file name: this state is written
    /// last, so a crash between the files leaves a checkpoint that `--resume` refuses instead
    /// of resuming one epoch's weights with another's optimiser state. Empty in older states.
    #[serde(default)]
    files: std::collections::BTreeMap<String, u32>,
}

/// The outcome of a run.
#[derive(Debug, Clone)]
pub struct TrainOutcome {
    pub prior_val_nll: f32,
    /// Validation NLL of the weights MEDIRL started from.
    pub medirl_start_val_nll: f32,
    pub best_val_nll: f32,
    pub history: Vec<EpochReport>,
}

/// Callbacks for progress: batches within an epoch, and finished epochs.
pub trait Progress {
    /// An epoch over `samples` training samples begins.
    fn start_epoch(&mut self, phase: &str, epoch: usize, samples: usize);
    /// A batch of `samples` samples is done, with its mean loss.
    fn batch(&mut self, loss: f32, samples: usize);
    /// The validation pass over `samples` samples begins.
    fn validate(&mut self, samples: usize);
    fn end_epoch(&mut self, report: &EpochReport);
}

impl TrainConfig {
    pub fn validate(&self) -> Result<(), TrainError> {
        self.mdp.validate()?;
        crate::model::check_channels(&self.channels).map_err(|why| TrainError::Config(format!("channels: {why}")))?;
        if self.batch_size == 0 || !(self.lr > 0.0) || !(self.pretrain_lr > 0.0) {
            return Err(TrainError::Config(format!(
                "batch_size ({}) and learning rates ({}, {}) must be positive",
                self.batch_size, self.lr, self.pretrain_lr
            )));
        }
        if let Some(t) = self.threshold {
            Range::UnitInterval.check(t.into()).map_err(|why| TrainError::Config(format!("threshold {why}")))?;
        }
        if !(self.average_epochs >= 0.0 && self.average_epochs.is_finite()) {
            return Err(TrainError::Config(format!("average_epochs {} must be 0 or more", self.average_epochs)));
        }
        if !(self.dataset.sample_period >= 0.0 && self.dataset.sample_period.is_finite()) {
            return Err(TrainError::Config(format!("dataset.sample_period {} must be 0 or more seconds", self.dataset.sample_period)));
        }
        Range::UnitInterval.check(self.threshold_recall.into()).map_err(|why| TrainError::Config(format!("threshold_recall {why}")))?;
        self.prior.check().map_err(TrainError::Config)?;
        let residual = ResidualPrior { prior: self.prior, margin: self.residual_margin };
        residual.check().map_err(TrainError::Config)?;
        if self.mode == Mode::Residual {
            residual.check_reads(&self.channels).map_err(|why| TrainError::Config(format!("mode residual: {why}")))?;
        }
        self.anchor.check().map_err(TrainError::Config)?;
        if cfg!(feature = "wgpu") && self.anchor.weights > 0.0 {
            return Err(TrainError::Config("anchor.weights (L2-SP) is computed by the CPU backward pass; the wgpu build has none".into()));
        }
        let r = &self.ranking;
        if ![r.weight, r.margin, r.demo_clearance, r.shadow_depth].iter().all(|v| *v >= 0.0 && v.is_finite()) {
            return Err(TrainError::Config(format!(
                "ranking weight ({}), margin ({}), demo_clearance ({}) and shadow_depth ({}) must be 0 or more",
                r.weight, r.margin, r.demo_clearance, r.shadow_depth
            )));
        }
        Ok(())
    }
}

/// Mean NLL per demonstration of `set` under the MDP of the costs `cost(sample, window)` gives
/// over each demonstration's MDP window, in parallel, one sample in memory per thread.
pub fn mean_nll(
    set: &dyn SampleSet,
    cost: impl Fn(&Sample, &Window) -> Result<Vec<f32>, TrainError> + Sync,
    mdp: &MdpConfig,
) -> Result<f32, TrainError> {
    let nlls = (0..set.len())
        .into_par_iter()
        .map(|i| {
            let s = set.get(i)?;
            let window = mdp.window(&s.demo, s.features.spec.rows, s.features.spec.cols);
            Ok(DemoMdp::within(&cost(&s, &window)?, &window, &s.demo, *mdp)?.nll()?)
        })
        .collect::<Result<Vec<f32>, TrainError>>()?;
    Ok(nlls.iter().sum::<f32>() / nlls.len().max(1) as f32)
}

fn checkpoint_error(path: &Path, why: impl std::fmt::Display) -> TrainError {
    TrainError::Checkpoint { path: path.into(), why: why.to_string() }
}

/// Beside the model file `out`: the checkpoint's live weights, optimiser state, run state,
/// moving average of the weights, best model so far (not yet calibrated) and the model MEDIRL
/// started from (kept for the anchors).
fn checkpoint_paths(out: &Path) -> [PathBuf; 6] {
    let with = |ext: &str| {
        let mut p = out.as_os_str().to_owned();
        p.push(ext);
        PathBuf::from(p)
    };
    [
        with(".checkpoint.safetensors"),
        with(".checkpoint.optim"),
        with(".checkpoint.json"),
        with(".checkpoint.average.safetensors"),
        with(".checkpoint.best.safetensors"),
        with(".checkpoint.start.safetensors"),
    ]
}

/// The CRC-32 of each of `paths` that exists, by file name.
fn checkpoint_crcs(paths: &[&Path]) -> Result<std::collections::BTreeMap<String, u32>, TrainError> {
    let mut crcs = std::collections::BTreeMap::new();
    for path in paths.iter().filter(|p| p.exists()) {
        let bytes = std::fs::read(path).map_err(|e| checkpoint_error(path, e))?;
        crcs.insert(file_name(path), crc32fast::hash(&bytes));
    }
    Ok(crcs)
}

fn file_name(path: &Path) -> String {
    path.file_name().map_or_else(String::new, |n| n.to_string_lossy().into_owned())
}

impl RunState {
    /// Whether every file this state lists beside `state_path` is the one it was written with.
    fn check_files(&self, state_path: &Path) -> Result<(), TrainError> {
        let dir = state_path.parent().unwrap_or(Path::new("."));
        for (name, crc) in &self.files {
            let path = dir.join(name);
            let bytes = std::fs::read(&path).map_err(|e| checkpoint_error(&path, e))?;
            if crc32fast::hash(&bytes) != *crc {
                return Err(checkpoint_error(
                    &path,
                    format!(
                        "not the file {} was written with (a run stopped between the checkpoint's files): start again without --resume",
                        file_name(state_path)
                    ),
                ));
            }
        }
        Ok(())
    }
}

/// Where a run writes, and how it starts.
#[derive(Debug, Clone, Copy)]
pub struct RunFiles<'a> {
    /// The best model; the checkpoint lies beside it.
    pub out: &'a Path,
    /// Continue from that checkpoint.
    pub resume: bool,
    /// A folder for every MEDIRL (or oracle) epoch's model, `epoch_NN.safetensors`, calibrated
    /// as the best one is: how the map changes with the epochs (E56: the ranking against the
    /// truth peaks well before the likelihood does).
    pub epoch_models: Option<&'a Path>,
}

impl<'a> RunFiles<'a> {
    /// A fresh run writing its best model to `out`, and nothing else but the checkpoint.
    pub fn to(out: &'a Path) -> RunFiles<'a> {
        RunFiles { out, resume: false, epoch_models: None }
    }
}

/// Trains on `train`, early-stops on `val`, writes the best model to `files.out` (and a
/// checkpoint beside it each epoch). With `files.resume`, continues from that checkpoint.
pub fn train(
    config: &TrainConfig,
    train: &dyn SampleSet,
    val: &dyn SampleSet,
    files: &RunFiles,
    device: &Device,
    progress: &mut dyn Progress,
) -> Result<TrainOutcome, TrainError> {
    let (out, resume) = (files.out, files.resume);
    config.validate()?;
    if train.is_empty() {
        return Err(TrainError::Empty("training"));
    }
    if val.is_empty() {
        return Err(TrainError::Empty("validation"));
    }
    let prior_val_nll = mean_nll(val, |s, window| Ok(window.crop(&config.prior.cost(&s.features))), &config.mdp)?;

    let [ckpt_model, ckpt_optim, ckpt_state, ckpt_average, ckpt_best, ckpt_start] = checkpoint_paths(out);
    if let Some(dir) = files.epoch_models {
        std::fs::create_dir_all(dir).map_err(|e| checkpoint_error(dir, e))?;
    }
    // Burn seeds its initialisers from its own RNG.
    device.seed(config.seed);
    let adam = || AdamConfig::new().with_weight_decay(Some(WeightDecayConfig::new(config.weight_decay))).init();
    let (mut model, mut optim, mut state) = if resume {
        let model = CostModel::load(&ckpt_model, device)?;
        let optim = adam().load(&ckpt_optim).map_err(|e| checkpoint_error(&ckpt_optim, e))?;
        let text = std::fs::read_to_string(&ckpt_state).map_err(|e| checkpoint_error(&ckpt_state, e))?;
        let state: RunState = serde_json::from_str(&text).map_err(|e| checkpoint_error(&ckpt_state, e))?;
        state.check_files(&ckpt_state)?;
        (model, optim, state)
    } else {
        (new_model(config, train, device)?, adam(), RunState::default())
    };

    let pretrain_epochs = if config.mode == Mode::Pretrained { config.pretrain_epochs } else { 0 };
    // The moving average starts with the first MEDIRL (or oracle) step, from the weights it
    // takes.
    let averaging = config.average_epochs > 0.0;
    let decay = (-1.0 / (config.average_epochs * train.len().div_ceil(config.batch_size) as f32)).exp();
    let mut average = if resume && averaging && state.pretrain_done >= pretrain_epochs && state.medirl_done > 0 {
        Some(WeightAverage::new(&CostModel::load(&ckpt_average, device)?.net))
    } else {
        None
    };
    // The model the anchors pull toward, from the first MEDIRL epoch on.
    let anchoring = config.anchor.is_on() && config.mode != Mode::Supervised;
    let mut start_net = if resume && anchoring && state.medirl_start_val_nll.is_some() {
        Some(CpuNet::new(&CostModel::load(&ckpt_start, device)?.net))
    } else {
        None
    };
    if config.mode == Mode::Supervised {
        for (set, name) in [(train, "training"), (val, "validation")] {
            if set.get(0)?.truth.is_none() {
                return Err(TrainError::NoTruth(name));
            }
        }
    }
    let mut order: Vec<usize> = (0..train.len()).collect();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(config.seed);
    for _ in 0..state.pretrain_done + state.medirl_done {
        order.shuffle(&mut rng); // replay the shuffles of the epochs already done
    }
    loop {
        let pretraining = state.pretrain_done < pretrain_epochs;
        if !pretraining && (state.medirl_done >= config.epochs || (state.medirl_done > 0 && state.bad_epochs >= config.patience)) {
            break;
        }
        if !pretraining && state.medirl_start_val_nll.is_none() {
            // After pretraining, its last epoch already measured these weights.
            let pretrained = state.history.last().filter(|r| r.phase == "pretrain").map(|r| r.val_nll);
            state.medirl_start_val_nll = Some(match pretrained {
                Some(nll) => nll,
                None => validation_nll(&model, val, &config.mdp)?,
            });
            if anchoring {
                model.save(&ckpt_start)?;
                start_net = Some(CpuNet::new(&model.net));
            }
        }
        let phase = match config.mode {
            _ if pretraining => "pretrain",
            Mode::Supervised => "supervised",
            Mode::Scratch | Mode::Pretrained | Mode::Residual => "medirl",
        };
        let epoch = if pretraining { state.pretrain_done + 1 } else { state.medirl_done + 1 };
        let start = std::time::Instant::now();
        order.shuffle(&mut rng);
        progress.start_epoch(phase, epoch, train.len());
        if averaging && !pretraining && average.is_none() {
            average = Some(WeightAverage::new(&model.net));
        }
        let average_with = average.as_mut().map(|average| (average, decay));
        let train_loss =
            train_epoch(&mut model, &mut optim, average_with, start_net.as_ref(), train, &order, pretraining, config, progress)?;
        let samples_per_second = train.len() as f32 / start.elapsed().as_secs_f32();
        progress.validate(val.len());
        model.header.training.pretrain_epochs = state.pretrain_done + pretraining as usize;
        model.header.training.epochs = state.medirl_done + !pretraining as usize;
        // What the epoch is judged by and, if best, saved: the moving average when there is one.
        let mut judged = CostModel {
            header: model.header.clone(),
            net: average.as_ref().map_or_else(|| model.net.clone(), WeightAverage::net),
            device: model.device.clone(),
        };
        let val_nll = validation_nll(&judged, val, &config.mdp)?;
        // The best model is judged during MEDIRL only (pretraining targets the prior, not the
        // demonstrations), by validation NLL; the oracle by its own target, the truth.
        let score = match config.mode {
            Mode::Supervised => validation_truth_mse(&judged, val)?,
            Mode::Scratch | Mode::Pretrained | Mode::Residual => val_nll,
        };
        let best = !pretraining && state.best_score.is_none_or(|b| score < b);
        if pretraining {
            state.pretrain_done += 1;
        } else {
            state.medirl_done += 1;
            if best {
                state.best_val_nll = Some(val_nll);
                state.best_score = Some(score);
                state.bad_epochs = 0;
            } else {
                state.bad_epochs += 1;
            }
        }
        judged.header.training.best_val_nll = if best { state.best_val_nll } else { None };
        judged.header.training.average_decay = average.is_some().then_some(decay);
        if best {
            // Calibrated once, at the end: a calibration is a forward pass over every training
            // demonstration, a quarter of a MEDIRL epoch, and most epochs are best.
            judged.save(&ckpt_best)?;
        }
        if let Some(dir) = files.epoch_models.filter(|_| !pretraining) {
            let mut kept = judged.clone();
            calibrate(&mut kept, train, config)?;
            kept.save(&dir.join(format!("epoch_{:02}.safetensors", state.medirl_done)))?;
        }
        let report = EpochReport {
            phase: phase.into(),
            epoch,
            train_loss,
            val_nll,
            seconds: start.elapsed().as_secs_f32(),
            samples_per_second,
            best,
        };
        progress.end_epoch(&report);
        state.history.push(report);
        model.save(&ckpt_model)?;
        if average.is_some() {
            judged.save(&ckpt_average)?;
        }
        let partial = ckpt_optim.with_extension("optim.partial");
        optim.save(&partial).map_err(|e| checkpoint_error(&ckpt_optim, e))?;
        std::fs::rename(&partial, &ckpt_optim).map_err(|e| checkpoint_error(&ckpt_optim, e))?;
        state.files = checkpoint_crcs(&[&ckpt_model, &ckpt_optim, &ckpt_average, &ckpt_best, &ckpt_start])?;
        crate::files::write_atomic(&ckpt_state, serde_json::to_string_pretty(&state).expect("state serialises").as_bytes())
            .map_err(|e| checkpoint_error(&ckpt_state, e))?;
    }
    let best_val_nll = state.best_val_nll.ok_or_else(|| TrainError::Config("no MEDIRL epoch ran (epochs = 0?)".into()))?;
    // A checkpoint of a version before this file kept its best model, calibrated, at `out`.
    let mut best = CostModel::load(if ckpt_best.exists() { &ckpt_best } else { out }, device)?;
    calibrate(&mut best, train, config)?;
    best.save(out)?;
    let medirl_start_val_nll = state.medirl_start_val_nll.expect("set before the first MEDIRL epoch");
    Ok(TrainOutcome { prior_val_nll, medirl_start_val_nll, best_val_nll, history: state.history })
}

/// A new model for `config`, its normalisation fitted on the training samples.
fn new_model(config: &TrainConfig, train: &dyn SampleSet, device: &Device) -> Result<CostModel, TrainError> {
    let mut fit = NormalizationFit::new(&config.channels);
    for i in 0..train.len() {
        fit.add(&train.get(i)?.features);
    }
    let residual = (config.mode == Mode::Residual).then_some(ResidualPrior { prior: config.prior, margin: config.residual_margin });
    let header = ModelHeader {
        net: MsFcnConfig { in_channels: config.channels.len(), ..config.net },
        residual,
        normalization: fit.finish(),
        threshold: config.threshold.unwrap_or(0.5),
        mdp: config.mdp,
        training: TrainingRecord {
            mode: config.mode.name().into(),
            pretrain_cells: (config.mode == Mode::Pretrained).then(|| config.pretrain_cells.name().into()),
            seed: config.seed,
            samples: Some(train.len()),
            ranking: (config.mode != Mode::Supervised && config.ranking.weight > 0.0).then_some(config.ranking),
            prior: (config.mode == Mode::Pretrained).then_some(config.prior),
            anchor: (config.mode != Mode::Supervised && config.anchor.is_on()).then_some(config.anchor),
            ..Default::default()
        },
        ..ModelHeader::untrained(config.channels.clone(), train.get(0)?.features.spec, config.dataset.accumulation)
    };
    let mut model = CostModel::new(header, device);
    if residual.is_some() {
        model.net = model.net.with_zero_output();
    }
    Ok(model)
}

/// One pass over the training samples in `order`, a step per batch (of the pretraining or of
/// the mode), each moving `average` (if any, with its decay) towards the new weights, MEDIRL's
/// anchored to `start` (when the anchors are on); the mean training loss.
#[allow(clippy::too_many_arguments)]
fn train_epoch(
    model: &mut CostModel,
    optim: &mut ModuleOptimizer,
    mut average: Option<(&mut WeightAverage, f32)>,
    start: Option<&CpuNet>,
    train: &dyn SampleSet,
    order: &[usize],
    pretraining: bool,
    config: &TrainConfig,
    progress: &mut dyn Progress,
) -> Result<f32, TrainError> {
    let mut loss_sum = 0.0f32;
    for batch in order.chunks(config.batch_size) {
        let samples = batch.par_iter().map(|&i| train.get(i)).collect::<Result<Vec<_>, _>>()?;
        let samples: Vec<&Sample> = samples.iter().map(|s| s.as_ref()).collect();
        let (net, loss) = match config.mode {
            _ if pretraining => pretrain_step(model, optim, &samples, config)?,
            Mode::Supervised => supervised_step(model, optim, &samples, config)?,
            Mode::Scratch | Mode::Pretrained | Mode::Residual => medirl_step(model, optim, &samples, config, start)?,
        };
        model.net = net;
        if let Some((average, decay)) = average.as_mut() {
            average.update(&model.net, *decay);
        }
        loss_sum += loss * samples.len() as f32;
        progress.batch(loss, samples.len());
    }
    Ok(loss_sum / train.len() as f32)
}

/// Mean MSE of the model's costs to the ground truth over the validation samples.
fn validation_truth_mse(model: &CostModel, val: &dyn SampleSet) -> Result<f32, TrainError> {
    let losses = (0..val.len())
        .into_par_iter()
        .map(|i| {
            let s = val.get(i)?;
            let cost = model.cost(&s.features)?;
            let loss = mse(&cost, truth_targets(&s)?).0;
            Ok(loss)
        })
        .collect::<Result<Vec<f32>, TrainError>>()?;
    Ok(losses.iter().sum::<f32>() / losses.len().max(1) as f32)
}

/// Mean NLL per validation demonstration under the model's costs.
fn validation_nll(model: &CostModel, val: &dyn SampleSet, mdp: &MdpConfig) -> Result<f32, TrainError> {
    mean_nll(val, |s, window| Ok(model.cost_in(&s.features, window)?), mdp)
}

/// A sample's loss and its gradient with respect to each cell's cost (of the cells it was
/// given).
type SampleLoss = (f32, Vec<f32>);

/// One optimiser step on `samples` for the mean of a per-sample loss. `loss(b, cost, window)`
/// gives sample b's loss and gradient from its costs over `window` of its grid (row-major);
/// on a CPU that is `region(sample)` when the loss reads no other cells, and the network runs
/// only there (grown by its receptive field), forward and back in plain Rust
/// (`model/backward.rs`, decision 7). On a GPU (the `wgpu` feature) burn autodiff runs the
/// whole batch on whole grids, the gradient injected as sum(c * g.detach()). `l2sp`: the
/// L2-SP term toward those weights with that lambda, added once per step (CPU only).
#[allow(clippy::too_many_arguments)]
fn step(
    model: &CostModel,
    optim: &mut ModuleOptimizer,
    lr: f64,
    samples: &[&Sample],
    region: impl Fn(&Sample) -> Option<Window> + Sync,
    loss: impl Fn(usize, &[f32], &Window) -> Result<SampleLoss, TrainError> + Sync,
    l2sp: Option<(&CpuNet, f32)>,
) -> Result<(MsFcn, f32), TrainError> {
    let spec = samples[0].features.spec;
    let whole = Window::whole(spec.rows, spec.cols);
    let scale = 1.0 / samples.len() as f32;
    let (losses, grads) = if cfg!(feature = "wgpu") {
        let n = spec.cells();
        let cost = model.forward(&samples.iter().map(|s| &s.features).collect::<Vec<_>>())?;
        let values: Vec<f32> = cost.clone().detach().into_data().try_to_vec::<f32>().expect("f32 costs");
        let losses =
            (0..samples.len()).into_par_iter().map(|b| loss(b, &values[b * n..(b + 1) * n], &whole)).collect::<Result<Vec<_>, _>>()?;
        let g: Vec<f32> = losses.iter().flat_map(|(_, g)| g.iter().map(|v| v * scale)).collect();
        let g = Tensor::<4>::from_data(TensorData::new(g, [samples.len(), 1, spec.rows, spec.cols]), &model.device);
        (losses.iter().map(|(loss, _)| *loss).collect::<Vec<f32>>(), GradientsParams::from_grads((cost * g).sum().backward(), &model.net))
    } else {
        let cpu = CpuNet::new(&model.net);
        // Each sample forward, through its loss and back on its own (the batch's samples in
        // parallel, not only the rows of each layer: two cores idled at a third of the time
        // between the layers of one window); their gradients are then added in the batch's
        // order, which gives the same sums as adding each into one accumulator in turn.
        let per_sample = samples
            .par_iter()
            .enumerate()
            .map(|(b, s)| {
                // The costs inside the region equal the whole grid's when the network sees its
                // input window.
                let window = region(s).map_or(whole, |w| input_window(&w));
                let pass = model.forward_pass(&cpu, &s.features, &window)?;
                let (loss, g) = loss(b, &pass.cost, &window)?;
                let mut grads = NetGradients::zeros(&cpu);
                cpu.backward(&pass, &g, &mut grads);
                Ok((loss, grads))
            })
            .collect::<Result<Vec<_>, TrainError>>()?;
        let mut grads = NetGradients::zeros(&cpu);
        per_sample.iter().for_each(|(_, g)| grads.add(g));
        let mut losses: Vec<f32> = per_sample.iter().map(|(loss, _)| *loss).collect();
        if let Some((start, weight)) = l2sp {
            // The batch's sum is scaled by 1 / batch below; the term, once a step, is not.
            losses.push(grads.add_l2sp(&cpu, start, weight / scale));
        }
        (losses, model.net.gradients_params(&grads, scale))
    };
    let mean = losses.iter().sum::<f32>() * scale;
    Ok((optim.step(lr, model.net.clone(), grads), mean))
}

/// One step of dense MSE regression to the manual prior, over the cells `pretrain_cells` says.
fn pretrain_step(
    model: &CostModel,
    optim: &mut ModuleOptimizer,
    samples: &[&Sample],
    config: &TrainConfig,
) -> Result<(MsFcn, f32), TrainError> {
    let spec = samples[0].features.spec;
    let region = |s: &Sample| (config.pretrain_cells == PretrainCells::Window).then(|| config.mdp.window(&s.demo, spec.rows, spec.cols));
    step(model, optim, config.pretrain_lr, samples, region, |b, cost, part| Ok(pretrain_loss(config, samples[b], cost, part)), None)
}

/// The prior regression's loss of a sample and its gradient, from the costs `cost` of `part`
/// of its grid: the MSE to the manual prior over the cells `pretrain_cells` says, which must
/// lie in `part` (the same numbers to the bit as from the whole grid's costs).
fn pretrain_loss(config: &TrainConfig, sample: &Sample, cost: &[f32], part: &Window) -> SampleLoss {
    let features = &sample.features;
    let (target, observed) = (config.prior.cost(features), features.channel(channel::OBSERVED));
    let spec = features.spec;
    let window = config.mdp.window(&sample.demo, spec.rows, spec.cols);
    let fit = |k: usize| match config.pretrain_cells {
        PretrainCells::All => true,
        PretrainCells::Observed => observed[k] > 0.0,
        PretrainCells::Window => window.contains(k),
    };
    mse(cost, (0..cost.len()).map(|i| part.global(i)).map(|k| fit(k).then_some(target[k])))
}

/// The oracle's step: regression to the ground truth (1 lethal, 0 free; cells outside the
/// world left out), at the MEDIRL learning rate.
fn supervised_step(
    model: &CostModel,
    optim: &mut ModuleOptimizer,
    samples: &[&Sample],
    config: &TrainConfig,
) -> Result<(MsFcn, f32), TrainError> {
    step(model, optim, config.lr, samples, |_| None, |b, cost, _| Ok(mse(cost, truth_targets(samples[b])?)), None)
}

/// The oracle's regression targets: 1 where the truth is lethal, 0 where it is free, none
/// outside the world.
fn truth_targets(sample: &Sample) -> Result<impl Iterator<Item = Option<f32>> + '_, TrainError> {
    let truth = sample.truth.as_ref().ok_or(TrainError::NoTruth("training or validation"))?;
    Ok(truth.data.iter().map(|&t| (t >= 0).then_some(if t == LETHAL { 1.0 } else { 0.0 })))
}

/// The mean squared error of `cost` to the targets it has (`None`: no target) and its
/// gradient.
fn mse(cost: &[f32], target: impl Iterator<Item = Option<f32>>) -> SampleLoss {
    let diff: Vec<Option<f32>> = cost.iter().zip(target).map(|(c, t)| t.map(|t| c - t)).collect();
    let n = diff.iter().flatten().count().max(1) as f32;
    let loss = diff.iter().flatten().map(|d| d * d).sum::<f32>() / n;
    (loss, diff.iter().map(|d| d.map_or(0.0, |d| 2.0 * d / n)).collect())
}

/// One MEDIRL step on a batch: the MDP's NLL and gradient per demonstration, on its window,
/// with the anchors toward `start` when they are on; returns the updated network and the
/// batch's mean loss.
pub fn medirl_step(
    model: &CostModel,
    optim: &mut ModuleOptimizer,
    samples: &[&Sample],
    config: &TrainConfig,
    start: Option<&CpuNet>,
) -> Result<(MsFcn, f32), TrainError> {
    let spec = samples[0].features.spec;
    // Where the MDP reads costs: its window.
    let mdp_window = |s: &Sample| Some(config.mdp.window(&s.demo, spec.rows, spec.cols));
    let anchor = &config.anchor;
    let l2sp = start.filter(|_| anchor.weights > 0.0).map(|start| (start, anchor.weights));
    let loss = |b: usize, cost: &[f32], window: &Window| {
        let demo_mdp = DemoMdp::within(cost, window, &samples[b].demo, config.mdp)?;
        let mut loss = demo_mdp.loss()?;
        if config.ranking.weight > 0.0 {
            loss.nll += add_ranking(&demo_mdp, cost, window, samples[b], config, &mut loss.grad);
        }
        if let Some(start) = start.filter(|_| anchor.cost > 0.0) {
            let start_cost = model.forward_pass(start, &samples[b].features, window)?.cost;
            let cells = (0..demo_mdp.window.rows * demo_mdp.window.cols).map(|k| demo_mdp.window.global(k));
            loss.nll += anchor.add_cost_term(cost, &start_cost, &loss.visits, cells, &mut loss.grad);
        }
        Ok((loss.nll, loss.grad))
    };
    step(model, optim, config.lr, samples, mdp_window, loss, l2sp)
}

/// The ranking hinge ([`RankingConfig::loss`]) on a demonstration's MDP window: returns its
/// value and adds its gradient to `grad` (over `part`, the cells the step computed).
fn add_ranking(demo_mdp: &DemoMdp, cost: &[f32], part: &Window, sample: &Sample, config: &TrainConfig, grad: &mut [f32]) -> f32 {
    let window = &demo_mdp.window;
    let cells: Vec<usize> = (0..window.rows * window.cols).map(|k| part.global(window.global(k))).collect();
    let obstacle = config.ranking.ranked_cells(&config.prior, &sample.features, &cells);
    let (hinge, hinge_grad) =
        config.ranking.loss(&window.crop(cost), window.rows, window.cols, &obstacle, &demo_mdp.demo, sample.features.spec.resolution);
    for (k, g) in hinge_grad.iter().enumerate() {
        grad[window.global(k)] += g;
    }
    hinge
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::FeatureGrid;
    use crate::grid::GridSpec;
    use crate::msgs::std_msgs::Header;

    #[test]
    fn each_params_layer_changes_only_its_own_knob_of_the_shipped_defaults() {
        let params = |file: &str| std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("params").join(file);
        let defaults: TrainConfig = crate::params::load(&params("train.yaml"), "costmap_train").unwrap();
        let layered =
            |file: &str| -> TrainConfig { crate::params::load_layers(&[params("train.yaml"), params(file)], "costmap_train").unwrap() };
        let mut alpha20 = layered("alpha20.yaml");
        assert_eq!((defaults.mdp.alpha, alpha20.mdp.alpha), (10.0, 20.0), "the design's default, and the layer's");
        alpha20.mdp.alpha = defaults.mdp.alpha;
        assert_eq!(alpha20, defaults);
        let mut ranking = layered("ranking.yaml");
        assert_eq!((defaults.ranking.weight, ranking.ranking.weight), (0.0, 100.0), "MEDIRL alone, and the hinge");
        ranking.ranking.weight = defaults.ranking.weight;
        assert_eq!(ranking, defaults);
        ranking.ranking.margin = -0.1;
        assert!(matches!(ranking.validate(), Err(TrainError::Config(m)) if m.contains("margin (-0.1)")));
        let mut shadow = layered("ranking_shadow.yaml");
        assert_eq!((shadow.ranking.weight, shadow.ranking.shadow_depth), (100.0, 1.0), "the hinge, with the shadows");
        (shadow.ranking.weight, shadow.ranking.shadow_depth) = (defaults.ranking.weight, defaults.ranking.shadow_depth);
        assert_eq!(shadow, defaults);
        let mut observed = layered("ranking_shadow2_observed.yaml");
        assert_eq!(
            (observed.ranking.weight, observed.ranking.shadow_depth, observed.pretrain_cells),
            (100.0, 2.0, PretrainCells::Observed),
            "the hinge, 2 m shadows, the prior fitted on observed cells"
        );
        (observed.ranking.weight, observed.ranking.shadow_depth, observed.pretrain_cells) =
            (defaults.ranking.weight, defaults.ranking.shadow_depth, defaults.pretrain_cells);
        assert_eq!(observed, defaults);
        ranking.ranking.margin = defaults.ranking.margin;
        ranking.ranking.shadow_depth = f32::NAN;
        assert!(matches!(ranking.validate(), Err(TrainError::Config(m)) if m.contains("shadow_depth (NaN)")));
    }

    /// Pretraining on the MDP window reads the window's costs only, so computing it from the
    /// costs of a larger part (the input window the step runs the network on) gives the loss of
    /// the whole grid's costs to the bit, and its gradient at the same cells.
    #[test]
    fn the_window_s_prior_regression_is_the_whole_grid_s_over_the_window() {
        let spec = GridSpec { rows: 60, cols: 60, resolution: 0.25 };
        let mut features = FeatureGrid::empty(Header::default(), spec);
        for k in (0..spec.cells()).step_by(3) {
            features.channel_mut(channel::OBSERVED)[k] = 1.0;
            features.channel_mut(channel::RANGE_Z)[k] = (k % 7) as f32 * 0.1;
        }
        let demo: Vec<usize> = (10..=30).map(|c| 30 * 60 + c).collect();
        let sample = Sample { features, demo: demo.clone(), demo_path: Vec::new(), truth: None, corner_cases: None };
        let config = TrainConfig { pretrain_cells: PretrainCells::Window, ..TrainConfig::default() };
        let cost: Vec<f32> = (0..spec.cells()).map(|k| ((k * 7919) % 101) as f32 / 101.0).collect();
        let whole = Window::whole(spec.rows, spec.cols);
        let (loss, grad) = pretrain_loss(&config, &sample, &cost, &whole);

        let mdp = config.mdp.window(&demo, spec.rows, spec.cols);
        let part = input_window(&mdp);
        assert!(mdp.rows * mdp.cols < spec.cells() && part.rows * part.cols > mdp.rows * mdp.cols, "{mdp:?} in {part:?}");
        let (part_loss, part_grad) = pretrain_loss(&config, &sample, &part.crop(&cost), &part);
        assert_eq!(part_loss.to_bits(), loss.to_bits());
        assert!(loss > 0.0);
        for k in 0..spec.cells() {
            let inside = if part.contains(k) { part_grad[part.local(k)] } else { 0.0 };
            assert_eq!(inside.to_bits(), grad[k].to_bits(), "cell {k}");
            assert!(mdp.contains(k) || grad[k] == 0.0, "cell {k} outside the MDP window has a gradient");
        }
    }

    #[test]
    fn the_ranking_hinge_lands_on_the_obstacles_of_the_demonstration_s_window() {
        // 60 x 60 cells of 0.25 m; the demonstration along row 30 from column 10 to 30, so its
        // MDP window (24 cells around it) is rows 6-54 and columns 0-54.
        let spec = GridSpec { rows: 60, cols: 60, resolution: 0.25 };
        let mut features = FeatureGrid::empty(Header::default(), spec);
        let wall: Vec<usize> = (20..40).map(|r| r * 60 + 35).collect(); // 1.25 m beyond the end
        let beside = 31 * 60 + 20; // 0.25 m from the driven line: the driver says it is free
        let outside = 55 * 60 + 20; // beyond the MDP window
        for &k in wall.iter().chain([&beside, &outside]) {
            features.channel_mut(channel::OBSERVED)[k] = 1.0;
            features.channel_mut(channel::RANGE_Z)[k] = 1.0;
        }
        let demo: Vec<usize> = (10..=30).map(|c| 30 * 60 + c).collect();
        let sample = Sample { features, demo: demo.clone(), demo_path: Vec::new(), truth: None, corner_cases: None };
        let mut config = TrainConfig::default();
        config.ranking.weight = 1.0;
        // The step computes the costs of a part of the grid larger than the MDP's window.
        let part = Window::around(&demo, 60, 60, 26);
        let cost = vec![0.2; part.rows * part.cols];
        let demo_mdp = DemoMdp::within(&cost, &part, &demo, config.mdp).unwrap();
        let mut grad = vec![0.0; cost.len()];
        let hinge = add_ranking(&demo_mdp, &cost, &part, &sample, &config, &mut grad);
        // Every constrained cell falls short by the whole margin.
        assert!((hinge - config.ranking.margin.powi(2)).abs() < 1e-6, "{hinge}");
        let pushed_up: Vec<usize> = (0..cost.len()).filter(|&k| grad[k] < 0.0).map(|k| part.global(k)).collect();
        let pushed_down: Vec<usize> = (0..cost.len()).filter(|&k| grad[k] > 0.0).map(|k| part.global(k)).collect();
        assert_eq!(pushed_up, wall, "the wall only: not the cell beside the line, nor the one outside the window");
        assert_eq!(pushed_down, demo);
    }
}
