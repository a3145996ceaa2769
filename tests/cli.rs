//! The binaries as a user runs them.

use irl_costmap::bag::{BagWriter, Qos};
use irl_costmap::msgs::builtin_interfaces::Time;
use irl_costmap::msgs::nav_msgs::Odometry;
use irl_costmap::msgs::rosgraph_msgs::Clock;
use std::process::Command;

#[test]
fn bags_info_prints_topics_types_counts_and_span() {
    let dir = tempfile::tempdir().unwrap();
    let bag = dir.path().join("drive");
    let mut writer = BagWriter::create(&bag).unwrap();
    let odom = writer.add_topic::<Odometry>("/odom", &[Qos::reliable(50)]).unwrap();
    let clock = writer.add_topic::<Clock>("/clock", &[Qos::reliable(1)]).unwrap();
    for k in 0..101u64 {
        let t = 5_000_000_000 + k * 20_000_000; // 50 Hz for 2 s
        writer.write(odom, t, &Odometry::default()).unwrap();
        if k % 10 == 0 {
            writer.write(clock, t, &Clock { clock: Time::from_nanos(t) }).unwrap();
        }
    }
    writer.finish().unwrap();

    let out = Command::new(env!("CARGO_BIN_EXE_costmap_train")).args(["bags", "info"]).arg(&bag).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(text.contains("Messages:  112"), "{text}");
    assert!(text.contains("Time span: 5.000 s .. 7.000 s (2.000 s)"), "{text}");
    let odom_line = text.lines().find(|l| l.starts_with("/odom")).unwrap();
    let cols: Vec<&str> = odom_line.split_whitespace().collect();
    assert_eq!(cols, ["/odom", "nav_msgs/msg/Odometry", "101", "2.000", "50.00"]);
    assert!(text.contains("rosgraph_msgs/msg/Clock"));
}

#[test]
fn bags_info_on_a_missing_bag_fails_with_the_path() {
    let out = Command::new(env!("CARGO_BIN_EXE_costmap_train")).args(["bags", "info", "/no/such/bag"]).output().unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8(out.stderr).unwrap();
    assert!(err.contains("/no/such/bag/metadata.yaml: No such file"), "{err}");
}

#[test]
fn bags_frame_draws_a_frame_and_names_a_missing_one() {
    let dir = tempfile::tempdir().unwrap();
    let png = dir.path().join("frame.png");
    let root = env!("CARGO_MANIFEST_DIR");
    let (bag, model) = (format!("{root}/bags/city_s7_d00"), format!("{root}/models/shipped.safetensors"));
    let frame = |index: &str| {
        Command::new(env!("CARGO_BIN_EXE_costmap_train"))
            .args(["bags", "frame", &bag, "--index", index, "--model", &model, "--png"])
            .arg(&png)
            .output()
            .unwrap()
    };
    let out = frame("5");
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let picture = image::open(&png).unwrap();
    // Six panels of 200 x 200 cells at 2 px, 6 px apart: max_z, range_z, intensity, the
    // truth, the prior, the model.
    assert_eq!((picture.width(), picture.height()), (6 * 400 + 5 * 6, 400));
    let out = frame("100000");
    assert!(!out.status.success());
    let err = String::from_utf8(out.stderr).unwrap();
    assert!(err.contains("city_s7_d00 has no input frame #100000"), "{err}");
}

#[test]
fn calibrate_resets_the_levels_of_a_trained_model_and_keeps_its_weights() {
    use irl_costmap::model::{read_header, CostModel};
    let dir = tempfile::tempdir().unwrap();
    let root = env!("CARGO_MANIFEST_DIR");
    let sim = irl_costmap::sim::SimConfig { seed: 3, duration: 12.0, drivers: 3, ..Default::default() };
    let bags = sim.run(&dir.path().join("bags"), &|| {}).unwrap();
    let model = dir.path().join("model.safetensors");
    std::fs::copy(format!("{root}/models/shipped.safetensors"), &model).unwrap();
    let calibrate_with = |recall: &str, extra: &[&str]| {
        let out = Command::new(env!("CARGO_BIN_EXE_costmap_train"))
            .args(["calibrate", "--recall", recall, "--model"])
            .arg(&model)
            .arg("--bags")
            .arg(dir.path().join("bags"))
            .args(extra)
            .output()
            .unwrap();
        (out.status.success(), String::from_utf8_lossy(&out.stdout).into_owned() + &String::from_utf8_lossy(&out.stderr))
    };
    let calibrate = |recall: &str| calibrate_with(recall, &[]);
    let device = irl_costmap::device();
    let frame = irl_costmap::learn::dataset::DatasetConfig::default().frame(&bags[0], 50).unwrap().unwrap().features;
    let cost_before = CostModel::load(&model, &device).unwrap().cost(&frame).unwrap();

    let shipped = read_header(&model).unwrap();
    let (ok, said) = calibrate("1.0");
    assert!(ok, "{said}");
    let all = read_header(&model).unwrap();
    assert!(said.contains(&format!("lethal threshold {} -> {}", shipped.threshold, all.threshold)), "{said}");
    let (ok, said) = calibrate("0.5");
    assert!(ok, "{said}");
    let half = read_header(&model).unwrap();
    assert!(half.threshold < all.threshold, "above half the demonstrations' maxima is below all of them: {half:?}");
    assert_eq!((all.training.threshold_recall, half.training.threshold_recall), (Some(1.0), Some(0.5)));
    // The free level is the median demonstration cell's cost, kept below the threshold.
    assert!(half.free_level <= all.free_level && half.free_level < half.threshold, "{half:?}");
    assert_eq!(CostModel::load(&model, &device).unwrap().cost(&frame).unwrap(), cost_before, "weights unchanged");

    let (ok, said) = calibrate("1.5");
    assert!(!ok && said.contains("threshold_recall 1.5: must be in (0, 1]"), "{said}");

    // A model trained with --val-bags trained on BAGS' validation share too: calibrated on it.
    let config: irl_costmap::learn::train::TrainConfig =
        irl_costmap::params::load(format!("{root}/params/train.yaml").as_ref(), "costmap_train").unwrap();
    let split = config.dataset.split_by_drive(bags.clone(), |b| b.as_path()).unwrap();
    assert!(!split.val.is_empty(), "the case needs a validation share");
    let drives = |said: &str| said.rsplit_once("recall 0.5, ").and_then(|(_, n)| n.split(' ').next()?.parse::<usize>().ok());
    assert_eq!(drives(&calibrate("0.5").1), Some(split.train.len()));
    let (ok, said) = calibrate_with("0.5", &["--val-bags", &format!("{root}/bags/city_s7_d00")]);
    assert!(ok, "{said}");
    assert_eq!(drives(&said), Some(split.train.len() + split.val.len()), "{said}");
    // With no test share (`train --test-fraction 0`) it trained on all of BAGS.
    let (ok, said) = calibrate_with("0.5", &["--val-bags", &format!("{root}/bags/city_s7_d00"), "--test-fraction", "0"]);
    assert!(ok, "{said}");
    assert_eq!(drives(&said), Some(bags.len()), "{said}");
    let (ok, said) = calibrate_with("0.5", &["--test-fraction", "0"]);
    assert!(!ok && said.contains("a test fraction of 0 needs validation drives of their own (--val-bags)"), "{said}");
    // A model trained with --repeat is calibrated with its drives repeated as they trained.
    let val_city = ["--val-bags", &format!("{root}/bags/city_s7_d00"), "--test-fraction", "0"];
    let once = read_header(&model).unwrap();
    let first = bags[0].file_name().unwrap().to_string_lossy().into_owned();
    let (ok, said) = calibrate_with("0.5", &[&val_city[..], &["--repeat", &format!("{first}=20")]].concat());
    assert!(ok, "{said}");
    let repeated = read_header(&model).unwrap();
    assert_ne!((repeated.threshold, repeated.free_level), (once.threshold, once.free_level), "one drive twenty times moves the levels");
    let (ok, said) = calibrate_with("0.5", &[&val_city[..], &["--repeat", "slope_*=3"]].concat());
    assert!(!ok && said.contains("repeat \"slope_*=3\" matches none of the training drives"), "{said}");
}

#[test]
fn eval_report_and_calibrate_refuse_a_model_trained_on_another_window() {
    let dir = tempfile::tempdir().unwrap();
    let root = env!("CARGO_MANIFEST_DIR");
    // The shipped model was trained on 2 s grids; a layer over the defaults says the bags hold 3 s.
    let three = dir.path().join("train_3s.yaml");
    std::fs::write(&three, "costmap_train:\n  ros__parameters:\n    dataset.accumulation.window: 3.0\n").unwrap();
    let defaults = format!("{root}/params/train.yaml");
    let model = format!("{root}/models/shipped.safetensors");
    let bag = format!("{root}/bags/city_s7_d00");
    let run = |args: &[&str]| {
        let out = Command::new(env!("CARGO_BIN_EXE_costmap_train"))
            .args(args)
            .args(["--params", &defaults, "--params"])
            .arg(&three)
            .output()
            .unwrap();
        (out.status.success(), String::from_utf8_lossy(&out.stderr).into_owned())
    };
    let json = dir.path().join("eval.json").display().to_string();
    let report = dir.path().join("report").display().to_string();
    for (ok, said) in [
        run(&["eval", "--model", &model, "--split", "all", "--bags", &bag, "--json", &json]),
        run(&["report", "--models", &format!("manual,{model}"), "--split", "all", "--bags", &bag, "--out", &report]),
        run(&["calibrate", "--model", &model, "--bags", &bag]),
    ] {
        assert!(!ok, "{said}");
        assert!(
            said.contains("shipped.safetensors: the bags' grids have a window of 3 s, but the model was trained on grids of 2 s"),
            "{said}"
        );
        assert!(said.contains("train.yaml + ") && said.contains("train_3s.yaml"), "names the parameter files: {said}");
    }
    assert!(!std::path::Path::new(&json).exists(), "nothing written");
}

/// `train` records in the model file what trained it on what: the bags with their samples,
/// minutes and repeats, the trainer's build and command; the node serves it read only. A
/// repeat rule that matches no training drive is refused before anything is read.
#[test]
fn train_records_its_drives_repeats_and_build_in_the_model_and_the_node_serves_them() {
    use irl_costmap::model::CostModel;
    use irl_costmap::sim::{Scene, SimConfig};
    let dir = tempfile::tempdir().unwrap();
    // Two drives long enough for 15 m of future path: one to train on, one to validate.
    let sim = SimConfig { scene: Scene::Grass, seed: 6, duration: 20.0, drivers: 2, ..Default::default() };
    sim.run(&dir.path().join("bags"), &|| {}).unwrap();
    let model = dir.path().join("model.safetensors");
    let train = |repeat: &str| {
        Command::new(env!("CARGO_BIN_EXE_costmap_train"))
            .args(["train", "--mode", "scratch", "--epochs", "1", "--test-fraction", "0", "--repeat", repeat, "--bags"])
            .arg(dir.path().join("bags/grass_s6_d00"))
            .arg("--val-bags")
            .arg(dir.path().join("bags/grass_s6_d01"))
            .arg("--cache")
            .arg(dir.path().join("samples"))
            .arg("--out")
            .arg(&model)
            .output()
            .unwrap()
    };
    let refused = train("slope_*=3");
    let said = String::from_utf8_lossy(&refused.stderr);
    assert!(!refused.status.success() && said.contains("repeat \"slope_*=3\" matches none of the training drives"), "{said}");
    assert!(!model.exists() && !dir.path().join("samples").exists(), "refused before reading a bag");

    let out = train("grass_*=3");
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let header = CostModel::load(&model, &irl_costmap::device()).unwrap().header;
    let p = header.provenance.expect("a provenance record");
    assert!(p.command.contains("train --mode scratch --epochs 1") && p.command.contains("grass_s6_d00"), "{}", p.command);
    assert!(p.built_by.starts_with(&format!("costmap_train {} (", env!("CARGO_PKG_VERSION"))), "{}", p.built_by);
    let (trained, validated) = (&p.trained_on, &p.validated_on);
    assert_eq!((trained.len(), trained[0].bag.as_str(), validated[0].bag.as_str()), (1, "grass_s6_d00", "grass_s6_d01"));
    assert_eq!((trained[0].repeat, validated[0].repeat), (3, 1), "the training drive three times, validation once");
    assert_eq!(Some(3 * trained[0].samples), header.training.samples, "an epoch holds the drive's samples three times");
    assert!(trained[0].samples > 0 && (19.0..20.0).contains(&trained[0].seconds.unwrap()), "{trained:?}");
    // A second run to the same --out is refused and leaves the model as it was (it used to
    // overwrite it without a word).
    let before = std::fs::read(&model).unwrap();
    let again = train("grass_*=3");
    let said = String::from_utf8_lossy(&again.stderr);
    assert!(!again.status.success() && said.contains("exists: pass --force to replace it, or --resume"), "{said}");
    assert!(std::fs::read(&model).unwrap() == before);

    let line = format!("n --ros-args -p model:={}", model.display());
    let (_, ros) = irl_costmap::node::ros_args::split(line.split_whitespace().map(Into::into)).unwrap();
    let node = irl_costmap::node::configure(&ros, &irl_costmap::device()).unwrap();
    let names = ["model.trained_on".to_string(), "model.built_by".to_string()];
    let served: Vec<String> =
        node.parameters.get(&names).into_iter().map(|v| format!("{:?}", ros2_client::ParameterValue::from(v))).collect();
    let summary = format!("1 drive, {} samples, 0.3 min (grass_s6_d00 x3)", trained[0].samples);
    assert!(served[0].contains(&summary) && served[1].contains(&p.built_by), "{served:?}");
}
