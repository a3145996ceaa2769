//! costmap_train: the offline side of irl_costmap: inspect bags (and, as the project grows,
//! pretrain, refine, evaluate and report).

use anyhow::Context;
use clap::{Parser, Subcommand};
use irl_costmap::bag::BagReader;
use irl_costmap::eval::curve::{write_curve, CurvePoint};
use irl_costmap::eval::metrics::EvalConfig;
use irl_costmap::grid::AccumulationConfig;
use irl_costmap::learn::calibrate::ThresholdRule;
use irl_costmap::learn::dataset::{repeats, DatasetConfig, RepeatRule, SampleCache, SampleSet, Selection, Split};
use irl_costmap::learn::train::{Mode, PretrainCells, RunFiles, TrainConfig};
use irl_costmap::model::{CostModel, DriveRecord, Provenance};
use irl_costmap::params::set_from_flag;
use irl_costmap::pipeline::CostFunction;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

#[derive(Parser)]
#[command(version, about = "Train and evaluate learned cost maps from rosbag2 MCAP bags")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Train a cost model from bags: prior regression then MEDIRL (`pretrained`), MEDIRL
    /// from random weights (`scratch`), or MEDIRL on a correction of the prior (`residual`).
    /// Writes the model with the best validation NLL.
    Train(TrainArgs),
    /// Evaluate a model (or the manual prior) on held-out drives: NLL, MHD of sampled paths,
    /// trajectory classification (PR AUC, precision at 90 % recall) and, with ground truth,
    /// per-cell ROC AUC; the numbers as JSON.
    Eval(EvalArgs),
    /// Set a trained model's lethal threshold, free level and range offsets again from the demonstrations of
    /// the training drives of BAGS (split as training splits them), e.g. with another
    /// `--recall`; the model file is rewritten, its weights unchanged.
    Calibrate(CalibrateArgs),
    /// Compare models on the same held-out samples: the paper's table (Markdown and JSON) with
    /// paired bootstrap intervals, the PR curves of all models on one plot, and the corner cases
    /// (pictures, mean costs, shares published lethal).
    Report(ReportArgs),
    /// Score the maps a node published (`costmap_node replay`'s output bags, or bags recorded
    /// beside the node) against the ground truth of the simulator drives they were made from:
    /// over the observed cells within the demonstration radius, the shares of the truly lethal
    /// and truly free cells published lethal, the free cells' median value, and per corner case
    /// the share published lethal. Markdown on stdout.
    Published(PublishedArgs),
    /// Pool the reports of several simulator seeds (the same models in each): the differences'
    /// intervals over all their demonstrations, the other numbers averaged.
    Pool {
        /// Report directories (each with its report.json).
        #[arg(long, num_args = 1.., required = true)]
        reports: Vec<PathBuf>,
        /// Folder for pooled.md and pooled.json.
        #[arg(long)]
        out: PathBuf,
    },
    /// The learning curve: the reports of the same models trained on more and more samples
    /// as curve.md (the numbers and every difference's interval per size) and curve.png.
    Curve {
        /// SAMPLES=FILE: a report.json or pooled.json of models trained on SAMPLES samples.
        #[arg(long = "point", num_args = 1.., required = true, value_parser = parse_point)]
        points: Vec<(usize, PathBuf)>,
        /// Folder for curve.md and curve.png.
        #[arg(long)]
        out: PathBuf,
    },
    /// Inspect recorded bags.
    Bags {
        #[command(subcommand)]
        command: BagsCommand,
    },
}

#[derive(Subcommand)]
enum BagsCommand {
    /// Topics, types, message counts and time span of a bag (a rosbag2 directory or a .mcap
    /// file), from a full scan of its messages.
    Info {
        /// The bag directory (with metadata.yaml) or one .mcap file.
        bag: PathBuf,
    },
    /// Render one /lidar/grid frame as a PNG: max_z, range_z, intensity, the ground truth (if
    /// recorded), the manual prior's cost map and, with --model, the model's; cost maps drawn
    /// with the path driven next and the vehicle (obstacles blue, traversable yellow).
    Frame {
        /// The bag directory (with metadata.yaml) or one .mcap file.
        bag: PathBuf,
        /// Which grid frame (0 = the first).
        #[arg(long, default_value_t = 0)]
        index: usize,
        /// Length of the driven path to draw (m).
        #[arg(long, default_value_t = 15.0)]
        demo_length: f32,
        /// Where to write the PNG.
        #[arg(long)]
        png: PathBuf,
        /// A model file whose cost map to draw too.
        #[arg(long)]
        model: Option<PathBuf>,
        /// The manual prior's parameters.
        #[arg(long, default_value = concat!(env!("CARGO_MANIFEST_DIR"), "/params/prior.yaml"))]
        prior: PathBuf,
    },
}

#[derive(clap::Args)]
struct TrainArgs {
    /// scratch | pretrained | residual | supervised (an oracle: regression to the simulator's
    /// ground truth, never to be shipped)
    #[arg(long, value_enum)]
    mode: Option<Mode>,
    /// Bags, or folders of bags; each bag is one drive (splits never cut a drive).
    #[arg(long, num_args = 1.., required = true)]
    bags: Vec<PathBuf>,
    #[command(flatten)]
    split: SplitArgs,
    /// The model file to write (SafeTensors); its checkpoint goes beside it.
    #[arg(long)]
    out: PathBuf,
    /// Directory of the sample caches (one file per bag, built in one pass over it, rebuilt
    /// when the bag or the dataset parameters change); default: OUT.samples beside the model.
    #[arg(long)]
    cache: Option<PathBuf>,
    /// MEDIRL epochs (at most).
    #[arg(long)]
    epochs: Option<usize>,
    /// MEDIRL epochs without a better validation NLL before stopping (at --epochs or more: none).
    #[arg(long)]
    patience: Option<usize>,
    /// Prior-regression epochs (mode pretrained).
    #[arg(long)]
    pretrain_epochs: Option<usize>,
    /// The cells the prior regression fits.
    #[arg(long, value_enum)]
    pretrain_cells: Option<PretrainCells>,
    /// MEDIRL learning rate.
    #[arg(long)]
    lr: Option<f64>,
    #[arg(long)]
    batch_size: Option<usize>,
    /// Validate and save an exponential moving average of the weights over this many epochs
    /// (0: the live weights).
    #[arg(long)]
    average_epochs: Option<f32>,
    /// Seed of the initialisation and the shuffling.
    #[arg(long)]
    seed: Option<u64>,
    /// Seconds of drive between samples (0: every grid frame).
    #[arg(long, value_name = "SECONDS")]
    sample_period: Option<f32>,
    /// Training drives whose bag's name matches PATTERN (a glob) come N times in every epoch
    /// and in the calibration, as if recorded N times (`repeat`; given once or more, these
    /// replace the params files' rules; the last rule matching a bag decides): --repeat
    /// 'slope_*=6'.
    #[arg(long, value_name = "PATTERN=N", num_args = 1..)]
    repeat: Option<Vec<RepeatRule>>,
    /// Train on at most N of the training samples, drawn at random with the seed (validation
    /// keeps all of its own): a learning curve's smaller sets from one set of drives.
    #[arg(long, value_name = "N")]
    max_samples: Option<usize>,
    /// Continue from the checkpoint beside --out.
    #[arg(long)]
    resume: bool,
    /// Replace --out if it exists (without it, an existing model file is refused, so that a
    /// mistyped path does not overwrite a model).
    #[arg(long)]
    force: bool,
    /// Also write every MEDIRL (or oracle) epoch's model, calibrated as the best one is, to
    /// DIR/epoch_NN.safetensors: `report --models` over them shows how the map changes with the
    /// epochs.
    #[arg(long, value_name = "DIR")]
    epoch_models: Option<PathBuf>,
    #[command(flatten)]
    params: TrainParams,
}

#[derive(clap::Args)]
struct EvalArgs {
    /// The model file to evaluate.
    #[arg(long, required_unless_present = "manual", conflicts_with = "manual")]
    model: Option<PathBuf>,
    /// Evaluate the manual prior of params/prior.yaml instead of a model.
    #[arg(long)]
    manual: bool,
    /// Where to write every number as JSON.
    #[arg(long)]
    json: PathBuf,
    /// A folder for pictures of the first evaluated frames.
    #[arg(long)]
    pictures: Option<PathBuf>,
    #[command(flatten)]
    data: EvalData,
}

/// The training parameters (dataset, split, MDP, ...), from one params file or several layered.
#[derive(clap::Args)]
struct TrainParams {
    /// Parameter file (ROS 2 layout, section `costmap_train`). Given more than once, later files
    /// override earlier ones: `--params params/train.yaml --params params/alpha20.yaml`.
    /// Flags override the files.
    #[arg(long = "params", default_value = concat!(env!("CARGO_MANIFEST_DIR"), "/params/train.yaml"))]
    files: Vec<PathBuf>,
}

impl TrainParams {
    fn load(&self) -> anyhow::Result<TrainConfig> {
        Ok(irl_costmap::params::load_layers(&self.files, "costmap_train")?)
    }
}

/// What an evaluation runs on.
#[derive(clap::Args)]
struct EvalData {
    /// Bags, or folders of bags (split by drive as in training).
    #[arg(long, num_args = 1.., required = true)]
    bags: Vec<PathBuf>,
    /// `test`: the held-out test drives of the training split; `all`: every sample.
    #[arg(long, value_enum, default_value_t = SplitChoice::Test)]
    split: SplitChoice,
    #[command(flatten)]
    params: TrainParams,
    /// The manual prior's parameters.
    #[arg(long, default_value = concat!(env!("CARGO_MANIFEST_DIR"), "/params/prior.yaml"))]
    prior: PathBuf,
}

impl EvalData {
    /// The training config, the cost functions of `models` (`manual` or model files; each one
    /// checked against the data's accumulation before a bag is read) and the bags to evaluate
    /// on.
    fn sources(&self, models: &[String]) -> anyhow::Result<(TrainConfig, Vec<CostFunction>, Vec<PathBuf>)> {
        let config = self.params.load()?;
        let prior = irl_costmap::params::load(&self.prior, "costmap_train")?;
        let device = irl_costmap::device();
        let sources = models
            .iter()
            .map(|name| {
                let source = CostFunction::load(name, prior, &device)?;
                check_accumulation(
                    name,
                    source.accumulation(config.dataset.accumulation),
                    source.model_channels(),
                    &config.dataset,
                    &self.params,
                )?;
                Ok(source)
            })
            .collect::<anyhow::Result<Vec<_>>>()?;
        let bags = DatasetConfig::find_bags(&self.bags)?;
        let bags = match self.split {
            SplitChoice::Test => config.dataset.split_by_drive(bags, |b| b.as_path())?.test,
            SplitChoice::All => bags,
        };
        Ok((config, sources, bags))
    }

    /// [`EvalData::sources`], with the bags read into drives.
    fn load(&self, models: &[String]) -> anyhow::Result<(TrainConfig, Vec<CostFunction>, Vec<irl_costmap::learn::dataset::Drive>)> {
        let (config, sources, bags) = self.sources(models)?;
        let drives = config.dataset.load_drives(&bags)?;
        Ok((config, sources, drives))
    }
}

/// Refuses a model trained on grids accumulated over another window than the data's (`config`'s,
/// read from `params`: what the bags' grids hold, and how their point clouds are accumulated).
fn check_accumulation(
    name: &str,
    trained: AccumulationConfig,
    channels: &[String],
    config: &DatasetConfig,
    params: &TrainParams,
) -> anyhow::Result<()> {
    config.accumulation.accepts(&trained, channels).map_err(|why| {
        let files = irl_costmap::params::describe(&params.files);
        anyhow::anyhow!("{name}: the bags' grids have {why} (dataset.accumulation in {files})")
    })
}

#[derive(clap::Args)]
struct CalibrateArgs {
    /// The model file (rewritten).
    #[arg(long)]
    model: PathBuf,
    /// The bags the model was trained on, or folders of them.
    #[arg(long, num_args = 1.., required = true)]
    bags: Vec<PathBuf>,
    /// The split it was trained with (`train --val-bags --test-fraction`), if any: BAGS'
    /// validation share then trained too, so it is calibrated on as well.
    #[command(flatten)]
    split: SplitArgs,
    /// The share of the training demonstrations the threshold lies above (`threshold_recall`).
    #[arg(long)]
    recall: Option<f32>,
    /// How the threshold is drawn (`threshold_rule`): recall, or separation from the prior's
    /// obstacles (the params' `prior`).
    #[arg(long, value_enum)]
    threshold_rule: Option<ThresholdRule>,
    /// The repeats it was trained with (`train --repeat`), if any: a repeated drive counts as
    /// often in the calibration.
    #[arg(long, value_name = "PATTERN=N", num_args = 1..)]
    repeat: Option<Vec<RepeatRule>>,
    #[command(flatten)]
    params: TrainParams,
}

fn run_calibrate(args: CalibrateArgs) -> anyhow::Result<()> {
    let mut config = args.params.load()?;
    set_from_flag(&mut config.threshold_recall, args.recall);
    set_from_flag(&mut config.threshold_rule, args.threshold_rule);
    set_from_flag(&mut config.repeat, args.repeat);
    config.validate()?;
    let mut model = irl_costmap::model::CostModel::load(&args.model, &irl_costmap::device())?;
    check_accumulation(
        &args.model.display().to_string(),
        model.header.accumulation,
        &model.header.channels,
        &config.dataset,
        &args.params,
    )?;
    let before = (model.header.threshold, model.header.free_level);
    let train_bags =
        config.dataset.split_bags(DatasetConfig::find_bags(&args.bags)?, &args.split.val_bags, args.split.test_fraction)?.train;
    let repeats = repeats(&config.repeat, &train_bags)?;
    let train = config.dataset.load_drives(&train_bags)?;
    let drive_samples: Vec<usize> = train.iter().map(|d| d.samples.len()).collect();
    irl_costmap::learn::calibrate::calibrate(&mut model, &Selection::repeated(&train, &drive_samples, &repeats), &config)?;
    model.save(&args.model)?;
    println!(
        "{}: lethal threshold {} -> {}, free level {} -> {}, range offsets {} ({}, {} training drives)",
        args.model.display(),
        before.0,
        model.header.threshold,
        before.1,
        model.header.free_level,
        model.header.range_offsets,
        match config.threshold_rule {
            ThresholdRule::Recall => format!("recall {}", config.threshold_recall),
            ThresholdRule::Separation => format!("separated from the {} prior's obstacles", config.prior.rules.name()),
        },
        train.len()
    );
    Ok(())
}

#[derive(clap::Args)]
struct ReportArgs {
    /// Comma-separated models: `manual` for the prior, or model files.
    #[arg(long, value_delimiter = ',', required = true)]
    models: Vec<String>,
    /// Folder for report.md, report.json, pr_curves.png and the corner-case pictures.
    #[arg(long)]
    out: PathBuf,
    #[command(flatten)]
    data: EvalData,
}

fn run_report(args: ReportArgs) -> anyhow::Result<()> {
    let (config, sources, drives) = args.data.load(&args.models)?;
    let entries: Vec<irl_costmap::eval::report::Entry> = args
        .models
        .iter()
        .zip(sources)
        .map(|(name, source)| {
            // A model is named by its file's stem, so that reports of several seeds pool by name.
            let short = Path::new(name).file_stem().map_or(name.clone(), |s| s.to_string_lossy().into_owned());
            irl_costmap::eval::report::Entry { name: short, mdp: irl_costmap::eval::metrics::mdp_of(&source, config.mdp), source }
        })
        .collect();
    let eval = EvalConfig { demo_radius: config.dataset.demo_length, ..Default::default() };
    irl_costmap::eval::report::report(&entries, &drives, &eval, &args.out)?;
    let md = args.out.join("report.md");
    print!("{}", std::fs::read_to_string(&md).with_context(|| md.display().to_string())?);
    Ok(())
}

#[derive(clap::Args)]
struct PublishedArgs {
    /// Bags of maps, or folders of them (sorted by path), one per drive.
    #[arg(long, num_args = 1.., required = true)]
    maps: Vec<PathBuf>,
    /// The simulator drives the maps were made from, or folders of them, in the same order.
    #[arg(long, num_args = 1.., required = true)]
    drives: Vec<PathBuf>,
    /// The topic of the maps (nav_msgs/OccupancyGrid).
    #[arg(long, default_value = "/irl_costmap/costmap")]
    map_topic: String,
    /// Where to write every count as JSON.
    #[arg(long)]
    json: Option<PathBuf>,
    /// The drives' topics and the demonstration radius (`dataset.demo_length`).
    #[command(flatten)]
    params: TrainParams,
}

fn run_published(args: PublishedArgs) -> anyhow::Result<()> {
    let dataset = args.params.load()?.dataset;
    let (maps, drives) = (DatasetConfig::find_bags(&args.maps)?, DatasetConfig::find_bags(&args.drives)?);
    let bar = irl_costmap::progress::count_bar(maps.len() as u64, "scoring");
    let report = irl_costmap::eval::published::score(&maps, &drives, &args.map_topic, &dataset, |done, _| bar.set_position(done as u64))?;
    bar.finish_and_clear();
    if let Some(json) = &args.json {
        std::fs::write(json, serde_json::to_string_pretty(&report)?).with_context(|| json.display().to_string())?;
    }
    print!("{}", report.markdown());
    Ok(())
}

#[derive(Clone, Copy, clap::ValueEnum)]
enum SplitChoice {
    Test,
    All,
}

/// How many of the first evaluated frames `eval --pictures` draws.
const PICTURED_FRAMES: usize = 6;

fn run_eval(args: EvalArgs) -> anyhow::Result<()> {
    let name = args.model.as_ref().map_or("manual".to_string(), |m| m.display().to_string());
    let (config, sources, bags) = args.data.sources(std::slice::from_ref(&name))?;
    let source = sources.into_iter().next().expect("one cost function per name");
    let mdp = irl_costmap::eval::metrics::mdp_of(&source, config.mdp);
    let eval = EvalConfig { demo_radius: config.dataset.demo_length, ..Default::default() };
    // A drive at a time: memory holds one drive's samples, however many drives there are.
    let (mut demos, mut pictured) = (irl_costmap::eval::metrics::Demos::default(), Vec::new());
    let bar = irl_costmap::progress::count_bar(bags.len() as u64, "evaluating drives");
    for bag in &bags {
        let drive = config.dataset.load_drive(bag)?;
        demos.add(&source, &mdp, &drive.samples.iter().collect::<Vec<_>>(), &eval)?;
        if args.pictures.is_some() {
            pictured.extend(drive.samples.into_iter().take(PICTURED_FRAMES.saturating_sub(pictured.len())));
        }
        bar.inc(1);
    }
    bar.finish_and_clear();
    let report = demos.report(&name, &source, &eval)?;
    std::fs::write(&args.json, serde_json::to_string_pretty(&report)?).with_context(|| args.json.display().to_string())?;
    if let Some(dir) = &args.pictures {
        irl_costmap::eval::viz::save_sample_pictures(dir, &pictured.iter().collect::<Vec<_>>(), &source)?;
    }
    println!("{} -> {}", report.summary(), args.json.display());
    Ok(())
}

/// How `train` splits BAGS into training, validation and test drives (and `calibrate` finds
/// the training drives again).
#[derive(clap::Args)]
struct SplitArgs {
    /// Validation drives (bags or folders) instead of BAGS' validation share, which then
    /// trains: e.g. drives of other places, so that early stopping and the best epoch are
    /// judged where the model was not trained. BAGS' test share stays held out, unless
    /// --test-fraction is 0.
    #[arg(long, num_args = 1..)]
    val_bags: Vec<PathBuf>,
    /// Share of BAGS held out as test drives (`test_fraction`); 0, with --val-bags only, trains
    /// on all of them, for when the test drives are other bags.
    #[arg(long)]
    test_fraction: Option<f32>,
}

/// Trains on `train`, its drives (of `drive_samples` samples each) each as many times as
/// `repeats` says, and at most `max_samples` of those.
#[allow(clippy::too_many_arguments)]
fn train_on(
    config: &TrainConfig,
    train: &dyn SampleSet,
    (drive_samples, repeats): (&[usize], &[usize]),
    max_samples: Option<usize>,
    val: &dyn SampleSet,
    files: &RunFiles,
    device: &burn::tensor::Device,
    bars: &mut irl_costmap::progress::EpochBars,
) -> anyhow::Result<irl_costmap::learn::train::TrainOutcome> {
    let repeated = Selection::repeated(train, drive_samples, repeats);
    if repeated.len() != train.len() {
        let more = repeats.iter().filter(|&&r| r > 1).count();
        eprintln!(
            "repeat: {more} of the training drives come more than once, {} samples an epoch instead of {}",
            repeated.len(),
            train.len()
        );
    }
    let train: &dyn SampleSet = &repeated;
    let subset = max_samples.map(|n| Selection::random(train, n, config.seed));
    if let Some(subset) = &subset {
        eprintln!("training on {} of the {} training samples (--max-samples, seed {})", subset.len(), train.len(), config.seed);
    }
    let train: &dyn SampleSet = subset.as_ref().map_or(train, |s| s as &dyn SampleSet);
    Ok(irl_costmap::learn::train::train(config, train, val, files, device, bars)?)
}

fn run_train(args: TrainArgs) -> anyhow::Result<()> {
    let mut config = args.params.load()?;
    set_from_flag(&mut config.mode, args.mode);
    set_from_flag(&mut config.epochs, args.epochs);
    set_from_flag(&mut config.patience, args.patience);
    set_from_flag(&mut config.pretrain_epochs, args.pretrain_epochs);
    set_from_flag(&mut config.pretrain_cells, args.pretrain_cells);
    set_from_flag(&mut config.lr, args.lr);
    set_from_flag(&mut config.batch_size, args.batch_size);
    set_from_flag(&mut config.average_epochs, args.average_epochs);
    set_from_flag(&mut config.seed, args.seed);
    set_from_flag(&mut config.dataset.sample_period, args.sample_period);
    set_from_flag(&mut config.repeat, args.repeat);
    config.validate()?;
    if args.out.exists() && !args.resume && !args.force {
        anyhow::bail!("{} exists: pass --force to replace it, or --resume to continue its run", args.out.display());
    }

    let bags = DatasetConfig::find_bags(&args.bags)?;
    let n_bags = bags.len();
    let Split { train: train_bags, val: val_bags, test: test_bags } =
        config.dataset.split_bags(bags, &args.split.val_bags, args.split.test_fraction)?;
    let repeats = repeats(&config.repeat, &train_bags)?;
    let held_out = match test_bags.iter().map(|b| b.display().to_string()).collect::<Vec<_>>() {
        names if names.is_empty() => "test drives: none (all of BAGS train)".to_string(),
        names => format!("test drives (held out): {}", names.join(", ")),
    };
    let device = irl_costmap::device().autodiff();
    let mut bars = irl_costmap::progress::EpochBars::default();
    let files = RunFiles { out: &args.out, resume: args.resume, epoch_models: args.epoch_models.as_deref() };
    let (outcome, trained_on, validated_on) = if config.mode == Mode::Supervised {
        // The oracle needs the ground truth, which the sample caches leave out: in memory.
        let (train, val) = (config.dataset.load_drives(&train_bags)?, config.dataset.load_drives(&val_bags)?);
        let samples = |d: &[irl_costmap::learn::dataset::Drive]| d.iter().map(|d| d.samples.len()).sum::<usize>();
        eprintln!(
            "{n_bags} bags: train {} drives / {} samples, validation {} / {}, test {} drives (in memory, with ground truth)",
            train.len(),
            samples(&train),
            val.len(),
            samples(&val),
            test_bags.len()
        );
        eprintln!("{held_out}");
        let records = |drives: &[irl_costmap::learn::dataset::Drive], repeats: &[usize]| -> anyhow::Result<Vec<DriveRecord>> {
            drives.iter().zip(repeats).map(|(d, &r)| drive_record(&d.bag, d.samples.len(), r)).collect()
        };
        let drive_samples: Vec<usize> = train.iter().map(|d| d.samples.len()).collect();
        (
            train_on(&config, &train, (&drive_samples, &repeats), args.max_samples, &val, &files, &device, &mut bars)?,
            records(&train, &repeats)?,
            records(&val, &vec![1; val.len()])?,
        )
    } else {
        let cache_dir = args.cache.clone().unwrap_or_else(|| PathBuf::from(format!("{}.samples", args.out.display())));
        let train = SampleCache::open_all(&cache_dir, &train_bags, &config.dataset)?;
        let val = SampleCache::open_all(&cache_dir, &val_bags, &config.dataset)?;
        let skipped: usize = train.iter().chain(&val).map(|c| c.skipped_short).sum();
        let count = |c: &[SampleCache]| (c.len(), c.iter().map(SampleCache::len).sum::<usize>());
        let ((tr, trs), (va, vas)) = (count(&train), count(&val));
        eprintln!(
            "{n_bags} bags: train {tr} drives / {trs} samples, validation {va} / {vas}, test {} drives; {skipped} frames skipped (less than {} m of future path); sample caches in {}",
            test_bags.len(),
            config.dataset.demo_length,
            cache_dir.display()
        );
        eprintln!("{held_out}");
        let records = |caches: &[SampleCache], repeats: &[usize]| -> anyhow::Result<Vec<DriveRecord>> {
            caches.iter().zip(repeats).map(|(c, &r)| drive_record(&c.bag, c.len(), r)).collect()
        };
        let drive_samples: Vec<usize> = train.iter().map(SampleCache::len).collect();
        (
            train_on(&config, &train, (&drive_samples, &repeats), args.max_samples, &val, &files, &device, &mut bars)?,
            records(&train, &repeats)?,
            records(&val, &vec![1; val.len()])?,
        )
    };
    // What trained the model, on what, into the file it wrote.
    let mut model = CostModel::load(&args.out, &device)?;
    let command = std::env::args().collect::<Vec<_>>().join(" ");
    model.header.provenance = Some(Provenance::of_this_build(command, trained_on, validated_on));
    model.save(&args.out)?;
    println!(
        "best validation NLL {:.3} per demonstration (MEDIRL started at {:.3}; manual prior {:.3}), {} mode -> {}",
        outcome.best_val_nll,
        outcome.medirl_start_val_nll,
        outcome.prior_val_nll,
        config.mode.name(),
        args.out.display()
    );
    Ok(())
}

fn main() -> ExitCode {
    match run(Cli::parse()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(err) => {
            eprintln!("costmap_train: {}", irl_costmap::error_chain(err.as_ref()));
            ExitCode::FAILURE
        }
    }
}

/// A drive a model learned from or was validated on, with the samples it gave.
fn drive_record(bag: &Path, samples: usize, repeat: usize) -> anyhow::Result<DriveRecord> {
    let reader = BagReader::open(bag)?;
    let name = bag.file_name().map_or_else(|| bag.display().to_string(), |n| n.to_string_lossy().into_owned());
    Ok(DriveRecord { bag: name, seconds: reader.metadata().map(|m| m.duration.nanoseconds as f64 * 1e-9), samples, repeat })
}

/// A learning-curve point, `SAMPLES=FILE`.
fn parse_point(text: &str) -> Result<(usize, PathBuf), String> {
    let (n, path) = text.split_once('=').ok_or_else(|| format!("{text:?}: expected SAMPLES=FILE"))?;
    Ok((n.parse().map_err(|e| format!("{n:?}: {e}"))?, PathBuf::from(path)))
}

fn run(cli: Cli) -> anyhow::Result<()> {
    match cli.command {
        Command::Train(args) => run_train(args)?,
        Command::Eval(args) => run_eval(args)?,
        Command::Calibrate(args) => run_calibrate(args)?,
        Command::Report(args) => run_report(args)?,
        Command::Published(args) => run_published(args)?,
        Command::Pool { reports, out } => {
            irl_costmap::eval::report::pool(&reports, &out)?;
            let md = out.join("pooled.md");
            print!("{}", std::fs::read_to_string(&md).with_context(|| md.display().to_string())?);
        }
        Command::Curve { points, out } => {
            let mut points = points.iter().map(|(n, path)| CurvePoint::read(*n, path)).collect::<Result<Vec<_>, _>>()?;
            write_curve(&mut points, &out)?;
            let md = out.join("curve.md");
            print!("{}", std::fs::read_to_string(&md).with_context(|| md.display().to_string())?);
        }
        Command::Bags { command: BagsCommand::Info { bag } } => {
            let reader = BagReader::open(&bag)?;
            let bar = irl_costmap::progress::bytes_bar("scanning");
            let info = reader.info(|done, total| {
                bar.set_length(total);
                bar.set_position(done);
            })?;
            bar.finish_and_clear();
            print!("{info}");
        }
        Command::Bags { command: BagsCommand::Frame { bag, index, demo_length, png, model, prior } } => {
            let prior: irl_costmap::prior::PriorConfig = irl_costmap::params::load(&prior, "costmap_train")?;
            let model = model
                .map(|m| irl_costmap::model::CostModel::load(&m, &irl_costmap::device()))
                .transpose()?
                .map(|m| CostFunction::Model(Box::new(m)));
            // A bag of point clouds is accumulated as the model was trained.
            let accumulation = model.as_ref().map_or(AccumulationConfig::default(), |m| m.accumulation(AccumulationConfig::default()));
            let config = DatasetConfig { demo_length, accumulation, ..DatasetConfig::default() };
            let frame = config.frame(&bag, index)?.ok_or_else(|| anyhow::anyhow!("{} has no input frame #{index}", bag.display()))?;
            irl_costmap::eval::viz::frame_with_costs(&frame, &prior, model.as_ref())?
                .save(&png)
                .map_err(|e| anyhow::anyhow!("{}: {e}", png.display()))?;
            println!("{}", png.display());
        }
    }
    Ok(())
}
