//! Learning from simulated drives: both modes beat the manual prior on validation NLL, the
//! pretrained start is better than the scratch one, model files round-trip bit for bit, and
//! bad inputs are clear errors.

use irl_costmap::bag::{BagWriter, Qos};
use irl_costmap::grid::{channel, CHANNELS};
use irl_costmap::learn::dataset::{DatasetConfig, DatasetError, SampleSet, Selection, Split};
use irl_costmap::learn::train::{train, EpochReport, Mode, Progress, RunFiles, TrainConfig};
use irl_costmap::model::{CostModel, ModelError};
use irl_costmap::msgs::rosgraph_msgs::Clock;
use irl_costmap::sim::{Scene, SimConfig};
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

struct Quiet;
impl Progress for Quiet {
    fn start_epoch(&mut self, _: &str, _: usize, _: usize) {}
    fn batch(&mut self, _: f32, _: usize) {}
    fn validate(&mut self, _: usize) {}
    fn end_epoch(&mut self, r: &EpochReport) {
        eprintln!("{} {} train {:.4} val {:.3}", r.phase, r.epoch, r.train_loss, r.val_nll);
    }
}

/// Five 20 s city drives, loaded once for every test of this file.
fn split() -> &'static (tempfile::TempDir, Split, DatasetConfig) {
    static DATA: OnceLock<(tempfile::TempDir, Split, DatasetConfig)> = OnceLock::new();
    DATA.get_or_init(|| {
        let dir = tempfile::tempdir().unwrap();
        let sim = SimConfig { scene: Scene::City, seed: 1, duration: 20.0, drivers: 5, ..Default::default() };
        let bags = sim.run(dir.path(), &|| {}).unwrap();
        let config = DatasetConfig { sample_period: 1.0, ..Default::default() };
        let drives = bags.iter().map(|b| config.load_drive(b).unwrap()).collect();
        let split = config.split(drives).unwrap();
        (dir, split, config)
    })
}

/// Burn's CPU backend seeds one global generator: tests that initialise networks take turns,
/// so each initialisation is the one its seed gives.
static INIT: std::sync::Mutex<()> = std::sync::Mutex::new(());

fn run(mode: Mode, out: &Path) -> irl_costmap::learn::train::TrainOutcome {
    let (_, split, dataset) = split();
    let config = TrainConfig { mode, epochs: 3, pretrain_epochs: 2, patience: 3, dataset: dataset.clone(), ..Default::default() };
    let _turn = INIT.lock().unwrap_or_else(|e| e.into_inner());
    train(&config, &split.train, &split.val, &RunFiles::to(out), &irl_costmap::device().autodiff(), &mut Quiet).unwrap()
}

fn all_channels() -> Vec<String> {
    CHANNELS.iter().map(|c| c.to_string()).collect()
}

/// Mean validation NLL of freshly initialised networks over `seeds`: where MEDIRL from scratch
/// starts, on average.
fn random_init_val_nll(seeds: std::ops::Range<u64>) -> f32 {
    let (_, split, _) = split();
    let train_samples: Vec<_> = Split::samples(&split.train).collect();
    let header = irl_costmap::model::ModelHeader {
        normalization: irl_costmap::model::Normalization::fit(&all_channels(), train_samples.iter().map(|s| &s.features)),
        ..irl_costmap::model::ModelHeader::untrained(all_channels(), train_samples[0].features.spec, Default::default())
    };
    let device = irl_costmap::device();
    let n = seeds.end - seeds.start;
    let total: f32 = seeds
        .map(|seed| {
            let model = {
                let _turn = INIT.lock().unwrap_or_else(|e| e.into_inner());
                device.seed(seed);
                CostModel::new(header.clone(), &device)
            };
            irl_costmap::learn::train::mean_nll(&split.val, |s, window| Ok(model.cost_in(&s.features, window)?), &Default::default())
                .unwrap()
        })
        .sum();
    total / n as f32
}

#[test]
fn both_modes_beat_the_prior_and_pretraining_starts_lower() {
    let dir = tempfile::tempdir().unwrap();
    let scratch = run(Mode::Scratch, &dir.path().join("scratch.safetensors"));
    let pretrained = run(Mode::Pretrained, &dir.path().join("pretrained.safetensors"));
    for (name, outcome) in [("scratch", &scratch), ("pretrained", &pretrained)] {
        assert!(
            outcome.best_val_nll < outcome.prior_val_nll,
            "{name}: best val NLL {} vs prior {}",
            outcome.best_val_nll,
            outcome.prior_val_nll
        );
        // MEDIRL itself lowered it, from random weights or from the prior's regression.
        assert!(
            outcome.best_val_nll < outcome.medirl_start_val_nll,
            "{name}: best val NLL {} vs MEDIRL's start {}",
            outcome.best_val_nll,
            outcome.medirl_start_val_nll
        );
    }
    // The validation NLL that MEDIRL starts from: pretrained weights vs. random ones (a single
    // random start varies a lot, so against the mean of several).
    let random_start = random_init_val_nll(0..6);
    eprintln!(
        "MEDIRL starts: pretrained {}, scratch (seed 0) {}, random mean {random_start}",
        pretrained.medirl_start_val_nll, scratch.medirl_start_val_nll
    );
    assert!(
        pretrained.medirl_start_val_nll < random_start,
        "pretrained starts MEDIRL at {}, random initialisations at {random_start} on average",
        pretrained.medirl_start_val_nll
    );
    let model = CostModel::load(&dir.path().join("pretrained.safetensors"), &irl_costmap::device()).unwrap();
    assert_eq!(model.header.training.mode, "pretrained");
    assert_eq!(model.header.training.best_val_nll, Some(pretrained.best_val_nll));
    assert_eq!(model.header.training.samples, Some(split().1.train.iter().map(|d| d.samples.len()).sum()));
    // The lethal threshold is calibrated: at least `threshold_recall` of the training
    // demonstrations lie wholly below it beyond the node's footprint (never lethal), their
    // costs less the range offsets, and it sits just above the costliest such cell of the last
    // of them.
    let (_, split, _) = split();
    let footprint = irl_costmap::pipeline::OutputConfig::default().footprint_radius;
    let offsets = model.header.range_offsets;
    let worst: Vec<f32> = Split::samples(&split.train)
        .map(|s| {
            let cost = model.cost(&s.features).unwrap();
            let spec = s.features.spec;
            let beyond = s.demo.iter().filter(|&&k| spec.distance_from_vehicle(k) >= footprint);
            beyond
                .map(|&k| {
                    let (x, y) = spec.center_of(k);
                    cost[k] - offsets.at(x, y, spec.distance_from_vehicle(k))
                })
                .fold(f32::MIN, f32::max)
        })
        .collect();
    let t = model.header.threshold;
    let below = worst.iter().filter(|&&w| w < t).count();
    let recall = model.header.training.threshold_recall.unwrap();
    assert_eq!(recall, TrainConfig::default().threshold_recall);
    assert!(below as f32 >= recall * worst.len() as f32, "{below} of {} demonstrations below {t}", worst.len());
    assert!(worst.iter().any(|&w| w < t && w.next_up() >= t), "threshold {t} is just above a demonstration's costliest cell");
}

/// Mode residual starts MEDIRL at its prior exactly (the network's correction is zero: the
/// validation NLL is the squeezed prior's), learns from there, and its file carries the prior.
#[test]
fn a_residual_model_starts_at_its_prior_and_learns_from_it() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("residual.safetensors");
    let outcome = run(Mode::Residual, &out);
    let (_, split, _) = split();
    let residual = irl_costmap::model::ResidualPrior { prior: Default::default(), margin: TrainConfig::default().residual_margin };
    let squeezed = |s: &irl_costmap::learn::dataset::Sample, window: &irl_costmap::grid::Window| {
        Ok(window.crop(&residual.logits(&s.features)).into_iter().map(|z| 1.0 / (1.0 + (-z).exp())).collect())
    };
    let prior_start = irl_costmap::learn::train::mean_nll(&split.val, squeezed, &Default::default()).unwrap();
    let off = (outcome.medirl_start_val_nll - prior_start).abs();
    assert!(off < 1e-4 * prior_start, "MEDIRL starts at {}, the squeezed prior's NLL is {prior_start}", outcome.medirl_start_val_nll);
    assert!(
        outcome.best_val_nll < outcome.medirl_start_val_nll,
        "best val NLL {} vs the prior's start {}",
        outcome.best_val_nll,
        outcome.medirl_start_val_nll
    );
    let model = CostModel::load(&out, &irl_costmap::device()).unwrap();
    assert_eq!((model.header.training.mode.as_str(), model.header.residual), ("residual", Some(residual)));
    assert_eq!(model.header.format, irl_costmap::model::FORMAT_RESIDUAL);
    // Trained, the costs are the prior's corrected, not the prior's: the network moved.
    let grid = &split.test[0].samples[0].features;
    let (cost, start) = (model.cost(grid).unwrap(), residual.logits(grid));
    let moved = cost.iter().zip(&start).filter(|(c, z)| (**c - 1.0 / (1.0 + (-**z).exp())).abs() > 1e-3).count();
    assert!(moved > 0, "no cell moved off the prior");
}

#[test]
fn a_saved_model_predicts_the_same_map_bit_for_bit() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("m.safetensors");
    let (_, split, _) = split();
    let grid = &split.test[0].samples[0].features;
    let header = irl_costmap::model::ModelHeader {
        normalization: irl_costmap::model::Normalization::fit(&all_channels(), std::iter::once(grid)),
        range_offsets: irl_costmap::model::RangeOffsets(std::array::from_fn(|band| {
            std::array::from_fn(|sector| 0.01 * (8.0 - band as f32).max(0.0) + 0.002 * sector as f32)
        })),
        ..irl_costmap::model::ModelHeader::untrained(all_channels(), grid.spec, Default::default())
    };
    let device = irl_costmap::device();
    let model = {
        let _turn = INIT.lock().unwrap_or_else(|e| e.into_inner());
        CostModel::new(header, &device)
    };
    let before = model.cost(grid).unwrap();
    model.save(&path).unwrap();
    // The same model, the same bytes (burn-store keeps its metadata in a map of no fixed order).
    let first = std::fs::read(&path).unwrap();
    for _ in 0..4 {
        model.save(&path).unwrap();
        assert!(std::fs::read(&path).unwrap() == first, "saving the model again wrote other bytes");
    }
    let loaded = CostModel::load(&path, &device).unwrap();
    assert_eq!(loaded.header, model.header);
    let after = loaded.cost(grid).unwrap();
    assert_eq!(before.len(), grid.spec.cells());
    assert!(before.iter().zip(&after).all(|(a, b)| a.to_bits() == b.to_bits()), "bit for bit");
    assert!(before.iter().all(|c| *c > 0.0 && *c < 1.0));
    // The costs of a demonstration's MDP window, with the network run only around it.
    let sample = &split.test[0].samples[0];
    let window = irl_costmap::learn::mdp::MdpConfig::default().window(&sample.demo, grid.spec.rows, grid.spec.cols);
    let part = loaded.cost_in(grid, &window).unwrap();
    let worst = part.iter().zip(window.crop(&after)).map(|(a, b)| (a - b).abs()).fold(0.0f32, f32::max);
    assert!(window.rows * window.cols < grid.spec.cells() && worst < 1e-6, "{window:?}: {worst}");

    // Truncated, foreign, and made for other channels: clear errors.
    let bytes = std::fs::read(&path).unwrap();
    let cut = dir.path().join("cut.safetensors");
    std::fs::write(&cut, &bytes[..bytes.len() - 100]).unwrap();
    let err = CostModel::load(&cut, &device).unwrap_err();
    assert!(err.to_string().contains("truncated"), "{err}");
    std::fs::write(&cut, b"not a model").unwrap();
    assert!(matches!(CostModel::load(&cut, &device), Err(ModelError::NotAModel { .. })));
    let other = dir.path().join("other.safetensors");
    let mut foreign = {
        let _turn = INIT.lock().unwrap_or_else(|e| e.into_inner());
        CostModel::new(model.header.clone(), &device)
    };
    foreign.header.channels[6] = "reflectivity".into();
    foreign.save(&other).unwrap();
    let err = CostModel::load(&other, &device).unwrap_err();
    assert!(matches!(err, ModelError::Channels { .. }), "{err}");
    assert!(matches!(CostModel::load(&dir.path().join("missing"), &device), Err(ModelError::Io { .. })));
    // A header that does not fit its network (a normalisation short of a channel, a zero
    // deviation): refused at load, naming what is wrong, not a panic at the first frame.
    let short_mean: fn(&mut irl_costmap::model::ModelHeader) = |h| {
        h.normalization.mean.pop();
    };
    let zero_std: fn(&mut irl_costmap::model::ModelHeader) = |h| h.normalization.std[2] = 0.0;
    let big_offset: fn(&mut irl_costmap::model::ModelHeader) = |h| h.range_offsets.0[3][5] = 1.5;
    for (broken, expected) in [
        (short_mean, "11 means and 12 deviations for 12 channels"),
        (zero_std, "channel mean_z has mean"),
        (big_offset, "a range offset of 1.5"),
    ] {
        let mut bad = CostModel { header: model.header.clone(), net: loaded.net.clone(), device: device.clone() };
        broken(&mut bad.header);
        bad.save(&other).unwrap();
        let err = CostModel::load(&other, &device).unwrap_err();
        assert!(matches!(err, ModelError::Header { .. }) && err.to_string().contains(expected), "{err}");
    }

    // NaN in the grid, and another resolution.
    let mut bad = grid.clone();
    bad.channel_mut(channel::MEAN_Z)[123] = f32::NAN;
    assert!(matches!(loaded.cost(&bad), Err(ModelError::NonFinite { channel: "mean_z", cell: 123 })));
    let mut coarse = grid.clone();
    coarse.spec.resolution = 0.5;
    assert!(matches!(loaded.cost(&coarse), Err(ModelError::Resolution { .. })));
}

#[test]
fn a_bag_without_odometry_is_a_clear_error() {
    let dir = tempfile::tempdir().unwrap();
    let bag: PathBuf = dir.path().join("no_odom");
    let mut writer = BagWriter::create(&bag).unwrap();
    let clock = writer.add_topic::<Clock>("/clock", &[Qos::reliable(1)]).unwrap();
    writer.write(clock, 1, &Clock::default()).unwrap();
    writer.finish().unwrap();
    let err = DatasetConfig::default().load_drive(&bag).unwrap_err();
    assert!(matches!(err, DatasetError::NoOdometry { .. }), "{err}");
    assert!(err.to_string().contains("no odometry on /odom") && err.to_string().contains("/clock"), "{err}");
}

#[test]
fn too_few_drives_cannot_be_split() {
    let err = DatasetConfig::default().split(Vec::new()).unwrap_err();
    assert!(err.to_string().contains("at least 3 drives"));
}

#[test]
fn validation_drives_of_other_places_replace_the_validation_share() {
    let config = DatasetConfig::default();
    let bags: Vec<PathBuf> = (0..10).map(|i| PathBuf::from(format!("/drives/city_d{i:02}"))).collect();
    let val_bags = vec![PathBuf::from("/other/grass_d00"), PathBuf::from("/other/slope_d00")];
    let split = config.split_by_drive(bags.clone(), |b| b.as_path()).unwrap();
    let other = config.split_validating_on(bags.clone(), val_bags.clone()).unwrap();
    assert_eq!(other.val, val_bags);
    assert_eq!(other.test, split.test, "the test drives stay held out");
    assert_eq!(other.train, [split.train, split.val].concat(), "the validation share trains");
    let err = config.split_validating_on(bags.clone(), vec![bags[3].clone()]).unwrap_err();
    assert!(matches!(err, DatasetError::ValidationOverlap(ref b) if *b == bags[3]), "{err}");
    assert!(err.to_string().contains("/drives/city_d03 is both a validation drive"), "{err}");
    let all = DatasetConfig { test_fraction: 0.0, ..config };
    let every = all.split_validating_on(bags.clone(), val_bags.clone()).unwrap();
    assert_eq!((every.train, every.val, every.test.len()), (bags.clone(), val_bags, 0), "with no test share all of BAGS train");
    assert!(matches!(all.split_validating_on(bags.clone(), vec![bags[0].clone()]), Err(DatasetError::ValidationOverlap(_))));
}

#[test]
fn the_moving_average_of_the_weights_is_judged_saved_and_resumed() {
    let dir = tempfile::tempdir().unwrap();
    let (_, split, dataset) = split();
    let config =
        TrainConfig { mode: Mode::Scratch, epochs: 2, average_epochs: 0.5, dataset: dataset.clone(), seed: 5, ..Default::default() };
    let device = irl_costmap::device().autodiff();
    let _turn = INIT.lock().unwrap_or_else(|e| e.into_inner());
    let at = |name: &str| dir.path().join(name);
    let averaged = train(&config, &split.train, &split.val, &RunFiles::to(&at("averaged.safetensors")), &device, &mut Quiet).unwrap();
    let live_config = TrainConfig { average_epochs: 0.0, ..config.clone() };
    let live = train(&live_config, &split.train, &split.val, &RunFiles::to(&at("live.safetensors")), &device, &mut Quiet).unwrap();
    assert_eq!(averaged.history[0].train_loss, live.history[0].train_loss, "the average leaves the steps as they were");
    assert_ne!(averaged.history[0].val_nll, live.history[0].val_nll, "the average is validated, not the live weights");
    let header = |name: &str| CostModel::load(&at(name), &irl_costmap::device()).unwrap().header.training;
    // Half an epoch of its steps: each step keeps exp(-1 / (0.5 steps)) of the average.
    let steps = Split::samples(&split.train).count().div_ceil(config.batch_size) as f32;
    let decay = header("averaged.safetensors").average_decay.unwrap();
    assert!((decay - (-2.0 / steps).exp()).abs() < 1e-6, "decay {decay} over {steps} steps per epoch");
    assert_eq!(header("live.safetensors").average_decay, None);
    // One epoch, then resumed: the same second epoch as without the interruption.
    let first = TrainConfig { epochs: 1, ..config.clone() };
    train(&first, &split.train, &split.val, &RunFiles::to(&at("resumed.safetensors")), &device, &mut Quiet).unwrap();
    let resumed = train(
        &config,
        &split.train,
        &split.val,
        &RunFiles { resume: true, ..RunFiles::to(&at("resumed.safetensors")) },
        &device,
        &mut Quiet,
    )
    .unwrap();
    assert_eq!(resumed.history[1].val_nll, averaged.history[1].val_nll, "the average resumes from the checkpoint");
}

#[test]
fn every_epoch_s_model_is_kept_calibrated_on_request() {
    let dir = tempfile::tempdir().unwrap();
    let (out, epochs) = (dir.path().join("best.safetensors"), dir.path().join("epochs"));
    let (_, split, dataset) = split();
    let config =
        TrainConfig { mode: Mode::Pretrained, epochs: 3, pretrain_epochs: 1, dataset: dataset.clone(), seed: 4, ..Default::default() };
    let _turn = INIT.lock().unwrap_or_else(|e| e.into_inner());
    let files = RunFiles { epoch_models: Some(&epochs), ..RunFiles::to(&out) };
    let outcome = train(&config, &split.train, &split.val, &files, &irl_costmap::device().autodiff(), &mut Quiet).unwrap();
    let mut names: Vec<String> = std::fs::read_dir(&epochs).unwrap().map(|e| e.unwrap().file_name().into_string().unwrap()).collect();
    names.sort();
    assert_eq!(names, ["epoch_01.safetensors", "epoch_02.safetensors", "epoch_03.safetensors"], "MEDIRL's epochs, not the regression's");
    let medirl: Vec<&EpochReport> = outcome.history.iter().filter(|r| r.phase == "medirl").collect();
    let best = medirl.iter().rposition(|r| r.best).unwrap() + 1;
    let read = |path: PathBuf| std::fs::read(path).unwrap();
    assert_eq!(read(epochs.join(format!("epoch_{best:02}.safetensors"))), read(out.clone()), "the best epoch's file is the model's");
    for (k, report) in medirl.iter().enumerate() {
        let header = CostModel::load(&epochs.join(&names[k]), &irl_costmap::device()).unwrap().header;
        assert_eq!(header.training.epochs, k + 1);
        assert_eq!(header.training.best_val_nll, report.best.then_some(report.val_nll), "a best epoch's own validation NLL");
        assert_eq!(header.training.threshold_recall, Some(config.threshold_recall), "calibrated");
        assert!(header.free_level > 0.0 && header.threshold > header.free_level, "{} {}", header.free_level, header.threshold);
    }
}

#[test]
fn a_random_subset_of_the_training_samples_is_drawn_by_the_seed_and_recorded() {
    let (_, split, dataset) = split();
    let demos = |set: &Selection| (0..set.len()).map(|i| set.get(i).unwrap().demo.clone()).collect::<Vec<_>>();
    let (a, again, other) =
        (Selection::random(&split.train, 6, 1), Selection::random(&split.train, 6, 1), Selection::random(&split.train, 6, 2));
    assert_eq!(a.len(), 6);
    assert_eq!(demos(&a), demos(&again), "the seed decides");
    assert_ne!(demos(&a), demos(&other));
    let all: Vec<Vec<usize>> = Split::samples(&split.train).map(|s| s.demo.clone()).collect();
    assert!(demos(&a).iter().all(|d| all.contains(d)), "samples of the set");
    assert_eq!(Selection::random(&split.train, 10_000, 1).len(), all.len(), "at most the whole set");
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("six.safetensors");
    let config = TrainConfig { mode: Mode::Scratch, epochs: 1, dataset: dataset.clone(), ..Default::default() };
    let _turn = INIT.lock().unwrap_or_else(|e| e.into_inner());
    train(&config, &a, &split.val, &RunFiles::to(&out), &irl_costmap::device().autodiff(), &mut Quiet).unwrap();
    assert_eq!(CostModel::load(&out, &irl_costmap::device()).unwrap().header.training.samples, Some(6));
}

#[test]
fn training_resumes_from_its_checkpoint() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("resumed.safetensors");
    let (_, split, dataset) = split();
    let config = TrainConfig { mode: Mode::Scratch, epochs: 1, dataset: dataset.clone(), seed: 3, ..Default::default() };
    let device = irl_costmap::device().autodiff();
    let _turn = INIT.lock().unwrap_or_else(|e| e.into_inner());
    let first = train(&config, &split.train, &split.val, &RunFiles::to(&out), &device, &mut Quiet).unwrap();
    assert_eq!(first.history.len(), 1);
    let more = TrainConfig { epochs: 2, ..config };
    let resumed = train(&more, &split.train, &split.val, &RunFiles { resume: true, ..RunFiles::to(&out) }, &device, &mut Quiet).unwrap();
    assert_eq!(resumed.history.len(), 2, "one epoch more, not two from scratch");
    assert_eq!(resumed.history[0].val_nll, first.history[0].val_nll, "the first epoch is kept, not redone");
    assert_eq!(CostModel::load(&out, &irl_costmap::device()).unwrap().header.training.epochs, if resumed.history[1].best { 2 } else { 1 });
    // The optimiser's state comes back with the weights: the same second epoch as without the
    // interruption (its Adam moments once stayed behind, keyed by parameter ids that a loaded
    // model did not have).
    let straight_out = dir.path().join("straight.safetensors");
    let straight = train(&more, &split.train, &split.val, &RunFiles::to(&straight_out), &device, &mut Quiet).unwrap();
    let epoch2 = |h: &[EpochReport]| (h[1].train_loss, h[1].val_nll);
    assert_eq!(epoch2(&resumed.history), epoch2(&straight.history));
    // The best model is calibrated when the run ends, interrupted or not: the same file.
    assert_eq!(CostModel::load(&out, &irl_costmap::device()).unwrap().header.training.threshold_recall, Some(config.threshold_recall));
    assert!(std::fs::read(&out).unwrap() == std::fs::read(&straight_out).unwrap(), "the resumed run writes the straight run's model");
    // A checkpoint torn between its files (a crash after the weights, before the state): its
    // state's CRC-32s no longer match, and --resume refuses instead of resuming one epoch's
    // weights with another's optimiser state.
    let mut checkpoint = out.as_os_str().to_owned();
    checkpoint.push(".checkpoint.safetensors");
    std::fs::write(&checkpoint, std::fs::read(&straight_out).unwrap()).unwrap();
    let err = train(
        &TrainConfig { epochs: 3, ..more },
        &split.train,
        &split.val,
        &RunFiles { resume: true, ..RunFiles::to(&out) },
        &device,
        &mut Quiet,
    )
    .unwrap_err()
    .to_string();
    assert!(err.contains("not the file") && err.contains("start again without --resume"), "{err}");
}
