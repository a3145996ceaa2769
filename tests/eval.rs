//! Evaluation against independent computations from the docs/design.md definitions.

use irl_costmap::eval::metrics::{evaluate, EvalConfig};
use irl_costmap::eval::report::Report;
use irl_costmap::grid::channel;
use irl_costmap::learn::dataset::{DatasetConfig, Sample};
use irl_costmap::learn::mdp::MdpConfig;
use irl_costmap::learn::train::TrainConfig;
use irl_costmap::pipeline::CostFunction;
use irl_costmap::prior::PriorConfig;
use irl_costmap::sim::{Scene, SimConfig};
use std::process::Command;

/// The NLL of a demonstration by the book: soft value iteration in f64, Jacobi sweeps until
/// nothing moves by 1e-9, the policy from the converged values, -sum log pi.
fn reference_nll(cost: &[f32], rows: usize, cols: usize, demo: &[usize], mdp: &MdpConfig) -> f64 {
    let moves: Vec<(i64, i64, f64)> = [(-1, -1), (-1, 0), (-1, 1), (0, -1), (0, 1), (1, -1), (1, 0), (1, 1)]
        .iter()
        .map(|&(r, c)| (r, c, if r != 0 && c != 0 { 2f64.sqrt() } else { 1.0 }))
        .collect();
    let goal = *demo.last().unwrap();
    let neighbours = |s: usize| {
        let (r, c) = ((s / cols) as i64, (s % cols) as i64);
        moves.iter().filter_map(move |&(dr, dc, len)| {
            let (nr, nc) = (r + dr, c + dc);
            (nr >= 0 && nc >= 0 && nr < rows as i64 && nc < cols as i64).then(|| (nr as usize * cols + nc as usize, len))
        })
    };
    let reward = |n: usize, len: f64| -len * (mdp.beta as f64 + mdp.alpha as f64 * cost[n] as f64);
    let mut v = vec![f64::NEG_INFINITY; rows * cols];
    v[goal] = 0.0;
    loop {
        let mut next = v.clone();
        let mut delta = 0.0f64;
        for s in 0..rows * cols {
            if s == goal {
                continue;
            }
            let terms: Vec<f64> = neighbours(s).map(|(n, len)| reward(n, len) + v[n]).collect();
            let m = terms.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
            if m == f64::NEG_INFINITY {
                continue;
            }
            next[s] = m + terms.iter().map(|t| (t - m).exp()).sum::<f64>().ln();
            delta = delta.max(if v[s].is_finite() { (next[s] - v[s]).abs() } else { f64::INFINITY });
        }
        v = next;
        if delta < 1e-9 {
            break;
        }
    }
    demo.windows(2).map(|w| -(reward(w[1], neighbours(w[0]).find(|&(n, _)| n == w[1]).unwrap().1) + v[w[1]] - v[w[0]])).sum()
}

fn samples() -> (tempfile::TempDir, Vec<Sample>) {
    let dir = tempfile::tempdir().unwrap();
    let sim = SimConfig { scene: Scene::Stairs, seed: 4, duration: 16.0, drivers: 1, ..Default::default() };
    let bags = sim.run(dir.path(), &|| {}).unwrap();
    let drive = DatasetConfig { sample_period: 3.0, ..Default::default() }.load_drive(&bags[0]).unwrap();
    (dir, drive.samples)
}

#[test]
fn eval_nll_of_the_manual_model_equals_the_definition() {
    let (_dir, samples) = samples();
    let samples: Vec<&Sample> = samples.iter().take(2).collect();
    assert_eq!(samples.len(), 2);
    let (prior, mdp) = (PriorConfig::default(), MdpConfig::default());
    let report =
        evaluate("manual", &CostFunction::Manual(prior), &mdp, &samples, &EvalConfig { mhd_samples: 10, ..Default::default() }).unwrap();
    let spec = samples[0].features.spec;
    for (s, &got) in samples.iter().zip(&report.demo_nll) {
        let reference = reference_nll(&prior.cost(&s.features), spec.rows, spec.cols, &s.demo, &mdp);
        assert!((got as f64 - reference).abs() < 2e-3 * reference, "eval {got} vs the definition {reference}");
    }
    let mean = |v: &[f32]| v.iter().sum::<f32>() / v.len() as f32;
    assert_eq!(report.n_demos, 2);
    assert!((report.nll_per_trajectory - mean(&report.demo_nll)).abs() < 1e-4, "the mean of the demonstrations' NLL");
    assert!((report.mhd_m - mean(&report.demo_mhd)).abs() < 1e-5, "the mean of the demonstrations' MHD");
    assert!(report.gt_roc_auc_inside.is_some() && report.n_gt_cells_inside > 1000);
    // The prior inflates what it sees by 0.6 m: free cells at an obstacle's edge cost it most,
    // and leaving them out ranks the rest better.
    let bands = &report.free_by_clearance;
    assert_eq!(bands.first().map(|b| b.from_m), Some(0.0));
    assert!(bands[0].mean_cost > 0.5 && bands.last().unwrap().mean_cost < 0.1, "{bands:?}");
    // It marks lethal what it sees jump, inflated: the stairs' edges, not the treads deep inside
    // the flight (81 % of the truly lethal cells within 0.5 m of free ones, none 2 m or deeper).
    let depth = &report.lethal_by_depth;
    assert!(depth[0].from_m == 0.0 && depth[0].lethal_share > 0.6 && depth.last().unwrap().lethal_share < 0.2, "{depth:?}");
    assert!(
        report.gt_roc_auc_inside_clear > report.gt_roc_auc_inside,
        "{:?} {:?}",
        report.gt_roc_auc_inside_clear,
        report.gt_roc_auc_inside
    );
    // What the prior does not see costs it its unknown cost, or 1 where an inflated obstacle
    // reaches in: it ranks the unobserved cells worse than the observed ones (0.81 and 0.75 on
    // this drive).
    let (seen, unseen) = (report.gt_roc_auc_inside_observed.unwrap(), report.gt_roc_auc_inside_unobserved.unwrap());
    assert!(seen > unseen + 0.02, "observed {seen}, unobserved {unseen}");
    let groups = &report.inside_by_observation;
    assert_eq!(groups.len(), 4, "{groups:?}");
    assert!(groups.iter().filter(|g| !g.observed).all(|g| (0.5..=1.0).contains(&g.mean_cost)), "{groups:?}");
    let free_seen = groups.iter().find(|g| !g.lethal && g.observed).unwrap();
    assert!(free_seen.mean_cost < 0.5, "{free_seen:?}");
    assert_eq!(groups.iter().map(|g| g.cells).sum::<usize>(), report.n_gt_cells_inside);
}

#[test]
fn demonstrations_stepping_on_lethal_cells_are_counted_on_the_published_grid() {
    let (_dir, samples) = samples();
    let manual = CostFunction::Manual(PriorConfig::default());
    // The same frames with a wall on each demonstration 5 m or more from the vehicle, where
    // the node never clears cells as its footprint: every one of them now steps on a lethal cell.
    let walled: Vec<Sample> = samples
        .iter()
        .cloned()
        .map(|mut s| {
            let spec = s.features.spec;
            let k = *s.demo.iter().find(|&&k| spec.distance_from_vehicle(k) >= 5.0).expect("demos are 15 m long");
            s.features.channel_mut(channel::OBSERVED)[k] = 1.0;
            s.features.channel_mut(channel::RANGE_Z)[k] = 1.0;
            s
        })
        .collect();
    let config = EvalConfig { mhd_samples: 2, ..Default::default() };
    let mut counts = Vec::new();
    for set in [&samples, &walled] {
        let set: Vec<&Sample> = set.iter().collect();
        let report = evaluate("manual", &manual, &MdpConfig::default(), &set, &config).unwrap();
        // Independently, from the OccupancyGrid the node would publish.
        let published = set
            .iter()
            .filter(|s| {
                let grid = manual.output().occupancy_grid(&s.features, &manual.cost(&s.features).unwrap());
                s.demo.iter().any(|&k| grid.data[k] == 100)
            })
            .count();
        assert_eq!(report.n_demos_crossing_lethal, Some(published));
        let on_truth = set.iter().filter(|s| s.demo.iter().any(|&k| s.truth.as_ref().unwrap().data[k] == 100)).count();
        assert_eq!(report.n_demos_on_truly_lethal, Some(on_truth), "the walls are in the features, not the truth");
        counts.push((published, set.len()));
    }
    assert!(counts[0].0 < counts[0].1, "the drivers keep off what the prior publishes lethal: {counts:?}");
    assert_eq!(counts[1].0, counts[1].1, "a wall on every demonstration: {counts:?}");
}

#[test]
fn eval_command_writes_every_named_number() {
    let dir = tempfile::tempdir().unwrap();
    let sim = SimConfig { scene: Scene::Grass, seed: 5, duration: 16.0, drivers: 3, ..Default::default() };
    sim.run(&dir.path().join("bags"), &|| {}).unwrap();
    let json = dir.path().join("eval.json");
    let out = Command::new(env!("CARGO_BIN_EXE_costmap_train"))
        .args(["eval", "--manual", "--split", "all", "--bags"])
        .arg(dir.path().join("bags"))
        .arg("--json")
        .arg(&json)
        .arg("--pictures")
        .arg(dir.path().join("pics"))
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let written: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    // The same evaluation through the library, on the same drives: every number the command
    // wrote is the library's.
    let params = |file| std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("params").join(file);
    let config: TrainConfig = irl_costmap::params::load(&params("train.yaml"), "costmap_train").unwrap();
    let prior: PriorConfig = irl_costmap::params::load(&params("prior.yaml"), "costmap_train").unwrap();
    let bags = DatasetConfig::find_bags(&[dir.path().join("bags")]).unwrap();
    let drives: Vec<_> = bags.iter().map(|b| config.dataset.load_drive(b).unwrap()).collect();
    let samples: Vec<&Sample> = drives.iter().flat_map(|d| d.samples.iter()).collect();
    let eval = EvalConfig { demo_radius: config.dataset.demo_length, ..Default::default() };
    let manual = CostFunction::Manual(prior);
    let expected = evaluate("manual", &manual, &irl_costmap::eval::metrics::mdp_of(&manual, config.mdp), &samples, &eval).unwrap();
    // Through text, as the command wrote it (f32 numbers at their shortest).
    let expected: serde_json::Value = serde_json::from_str(&serde_json::to_string(&expected).unwrap()).unwrap();
    for key in [
        "nll_per_trajectory",
        "nll_per_step",
        "mhd_m",
        "pr_auc",
        "precision_at_90_recall",
        "gt_roc_auc_inside",
        "gt_roc_auc_outside",
        "gt_roc_auc_inside_clear",
        "gt_roc_auc_inside_observed",
        "gt_roc_auc_inside_unobserved",
        "inside_by_observation",
        "free_by_clearance",
        "lethal_by_depth",
        "n_demos",
        "n_demos_crossing_lethal",
        "n_demos_on_truly_lethal",
        "n_collision_trajectories",
        "published",
        "demo_plans",
        "case_steps",
    ] {
        assert_eq!(written[key], expected[key], "{key}");
    }
    assert!(written["n_demos"].as_u64().unwrap() >= 3);
    assert!(dir.path().join("pics/frame_00.png").is_file());
}

#[test]
fn report_and_pool_commands_compare_models_and_pool_seeds() {
    let dir = tempfile::tempdir().unwrap();
    let sim = SimConfig { scene: Scene::Grass, seed: 6, duration: 16.0, drivers: 3, ..Default::default() };
    sim.run(&dir.path().join("bags"), &|| {}).unwrap();
    let (report, pooled) = (dir.path().join("report"), dir.path().join("pooled"));
    let costmap_train = |args: &[&str]| {
        let out = Command::new(env!("CARGO_BIN_EXE_costmap_train")).current_dir(dir.path()).args(args).output().unwrap();
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    };
    costmap_train(&["report", "--models", "manual", "--split", "all", "--bags", "bags", "--out", "report"]);
    for file in ["report.md", "report.json", "pr_curves.png", "corner_grass.png"] {
        assert!(report.join(file).is_file(), "{file}");
    }
    // A report pooled with itself: twice the demonstrations, the same means.
    costmap_train(&["pool", "--reports", "report", "report", "--out", "pooled"]);
    let read = |path: std::path::PathBuf| -> Report { serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap() };
    let (one, two) = (read(report.join("report.json")), read(pooled.join("pooled.json")));
    let (a, b) = (&one.models[0], &two.models[0]);
    assert_eq!(b.metrics.n_demos, 2 * a.metrics.n_demos);
    assert!((b.metrics.nll_per_trajectory - a.metrics.nll_per_trajectory).abs() < 1e-3 * a.metrics.nll_per_trajectory);
    assert!((b.metrics.mhd_m - a.metrics.mhd_m).abs() < 1e-4);
    assert_eq!(b.metrics.pr_auc, a.metrics.pr_auc);
    let grass = |r: &irl_costmap::eval::report::ModelReport| r.corner_cases.iter().find(|c| c.case == "grass").unwrap().clone();
    let (g1, g2) = (grass(a), grass(b));
    assert!(g1.cells > 0 && g2.cells == 2 * g1.cells);
    assert_eq!(g2.lethal_share, g1.lethal_share);
    assert!(g1.cells_inside > 0 && g1.cells_inside < g1.cells && g2.cells_inside == 2 * g1.cells_inside, "{g1:?}");
    assert_eq!(g2.lethal_share_inside, g1.lethal_share_inside);
    assert!(g1.arcs > 0 && g2.arcs == 2 * g1.arcs && g1.arcs_barred.is_some(), "{g1:?}");
    assert_eq!(g2.arcs_barred, g1.arcs_barred);
    let steps = |r: &irl_costmap::eval::report::ModelReport| r.metrics.case_steps.iter().find(|c| c.case == "grass").unwrap().clone();
    let (s1, s2) = (steps(a), steps(b));
    assert!(s1.demos > 0 && s2.demos == 2 * s1.demos && s1.policy_stepping.is_some(), "{s1:?}");
    assert_eq!((s2.demos_stepping, s2.policy_stepping), (s1.demos_stepping, s1.policy_stepping));
    let (c1, c2) = (&a.metrics.free_by_clearance, &b.metrics.free_by_clearance);
    assert!(!c1.is_empty() && c1.len() == c2.len());
    let (d1, d2) = (&a.metrics.lethal_by_depth, &b.metrics.lethal_by_depth);
    assert!(!d1.is_empty() && d1.len() == d2.len());
    for (x, y) in c1.iter().zip(c2).chain(d1.iter().zip(d2)) {
        assert!(y.cells == 2 * x.cells && (y.mean_cost - x.mean_cost).abs() < 1e-5 && (y.lethal_share - x.lethal_share).abs() < 1e-6);
    }
    assert_eq!(b.metrics.gt_roc_auc_inside_clear, a.metrics.gt_roc_auc_inside_clear);
    assert!(a.metrics.gt_roc_auc_inside_observed.is_some());
    assert_eq!(b.metrics.gt_roc_auc_inside_observed, a.metrics.gt_roc_auc_inside_observed);
    assert_eq!(b.metrics.gt_roc_auc_inside_unobserved, a.metrics.gt_roc_auc_inside_unobserved);
    let (o1, o2) = (&a.metrics.inside_by_observation, &b.metrics.inside_by_observation);
    assert_eq!(o1.len(), 4, "a drive has lethal and free cells, seen and unseen: {o1:?}");
    for (x, y) in o1.iter().zip(o2) {
        assert!(y.cells == 2 * x.cells && (y.mean_cost - x.mean_cost).abs() < 1e-5, "{x:?} {y:?}");
    }
    let md = std::fs::read_to_string(pooled.join("pooled.md")).unwrap();
    assert!(md.contains("| truly free cells by clearance") && md.contains("| manual | "), "{md}");
    assert!(md.contains("| truth cells inside the demonstration radius: mean cost |"), "{md}");
    assert!(md.contains("| grass (") && md.contains("| the drivers step on it | manual: the policy's paths / plans |"), "{md}");
    // Plans: every demonstration planned, the pooled shares the report's.
    assert_eq!((a.metrics.demo_plans.len(), b.metrics.demo_plans.len()), (a.metrics.n_demos, b.metrics.n_demos));
    let (p1, p2) = (a.metrics.plans().unwrap(), b.metrics.plans().unwrap());
    assert!(p1.truth_ways > 0 && p2.truth_ways == 2 * p1.truth_ways, "{p1:?}");
    assert_eq!((p2.no_way, p2.touching, p2.deep, p2.driven_touching), (p1.no_way, p1.touching, p1.deep, p1.driven_touching));
    assert!(md.contains("| plans on the published map") && md.contains("| the drivers' own paths |"), "{md}");
    assert!(s1.plans_stepping.is_some() && s2.plans_stepping == s1.plans_stepping, "{s1:?}");
    // Three drives, twice; each one's demonstrations in order, and their NLL is the model's.
    assert_eq!(one.drives.len(), 3, "{:?}", one.drives);
    assert_eq!(two.drives.len(), 6);
    assert_eq!(one.drives.iter().map(|d| d.demos).sum::<usize>(), a.metrics.n_demos);
    let first = &one.drives[0];
    let nll = a.metrics.demo_nll[..first.demos].iter().sum::<f32>() / first.demos as f32;
    let report_md = std::fs::read_to_string(report.join("report.md")).unwrap();
    assert!(report_md.contains(&format!("| {} ({}) | {nll:.2} |", first.drive, first.demos)), "{report_md}");
    assert!(first.drive.starts_with("grass_s6_d0"), "{first:?}");
}

/// ROC AUC, PR AUC (average precision), precision at 90 % recall and the MHD against a
/// brute-force numpy computation of their definitions (`tests/peers/metrics_peer.py`), on
/// scores with many ties and two paths of different lengths.
#[test]
fn the_metrics_equal_an_independent_numpy_computation() {
    use irl_costmap::eval::metrics::{modified_hausdorff, pr_auc, pr_curve, precision_at_recall, roc_auc};
    use rand::{Rng, SeedableRng};
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(9);
    // Scores in steps of 0.05: a tenth of the pairs tie.
    let mut score = |shift: f32| ((rng.random_range(0.0f32..1.0) + shift).min(1.0) * 20.0).round() / 20.0;
    let positive: Vec<f32> = (0..150).map(|_| score(0.3)).collect();
    let negative: Vec<f32> = (0..230).map(|_| score(0.0)).collect();
    let a: Vec<(f32, f32)> = (0..40).map(|i| (i as f32 * 0.25, (i as f32 * 0.2).sin())).collect();
    let b: Vec<(f32, f32)> = (0..55).map(|i| (i as f32 * 0.2 - 0.5, 0.3 + (i as f32 * 0.15).cos())).collect();
    let dir = tempfile::tempdir().unwrap();
    let (given, out) = (dir.path().join("in.json"), dir.path().join("out.json"));
    let json = serde_json::json!({"positive": positive, "negative": negative, "a": a, "b": b});
    std::fs::write(&given, json.to_string()).unwrap();
    let run = Command::new("python3")
        .arg(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/peers/metrics_peer.py"))
        .args([&given, &out])
        .output()
        .expect("python3 with numpy");
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    let want: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    let labels: Vec<bool> = positive.iter().map(|_| true).chain(negative.iter().map(|_| false)).collect();
    let scores: Vec<f32> = positive.iter().chain(&negative).copied().collect();
    let curve = pr_curve(&positive, &negative);
    let ours = [
        ("roc_auc", roc_auc(&scores, &labels).unwrap()),
        ("pr_auc", pr_auc(&curve)),
        ("precision_at_90_recall", precision_at_recall(&curve, 0.9)),
        ("mhd", modified_hausdorff(&a, &b)),
    ];
    for (name, got) in ours {
        let expected = want[name].as_f64().unwrap();
        assert!((got as f64 - expected).abs() < 1e-5, "{name}: ours {got}, numpy {expected}");
    }
    assert!(want["roc_auc"].as_f64().unwrap() > 0.6, "the case separates the classes, but not perfectly: {want}");
}

/// `costmap_train published` scores the maps of a bag against the drive they were made from:
/// the truth itself, published as the maps, scores perfectly; the maps `costmap_node replay`
/// makes are each paired with their grid and judged on the same cells; the replay of another
/// drive (whose stamps are the same: every simulated drive starts at one time) is refused.
#[test]
fn published_maps_are_scored_against_the_drive_they_were_made_from() {
    use irl_costmap::bag::{BagReader, BagWriter, Qos};
    use irl_costmap::eval::published::PublishedReport;
    use irl_costmap::msgs::nav_msgs::OccupancyGrid;
    let dir = tempfile::tempdir().unwrap();
    let sim = SimConfig { scene: Scene::Grass, seed: 6, duration: 12.0, drivers: 2, grid_rate: 1, ..Default::default() };
    let bags = sim.run(&dir.path().join("bags"), &|| {}).unwrap();
    // The truth as maps; with `cut`, the fifth map a row short.
    let truth_as_maps = |name: &str, cut: bool| {
        let path = dir.path().join(name);
        let mut writer = BagWriter::create(&path).unwrap();
        let topic = writer.add_topic::<OccupancyGrid>("/irl_costmap/costmap", &[Qos::latched()]).unwrap();
        for (i, msg) in BagReader::open(&bags[0]).unwrap().messages(&["/ground_truth/cost"]).enumerate() {
            let msg = msg.unwrap();
            let mut map: OccupancyGrid = msg.decode().unwrap();
            if cut && i == 4 {
                map.data.truncate(map.data.len() - map.info.width as usize);
            }
            writer.write(topic, msg.log_time, &map).unwrap();
        }
        writer.finish().unwrap();
        path
    };
    let truth_maps = truth_as_maps("truth_maps", false);
    let published = |maps: &std::path::Path, drive: &std::path::Path| {
        let json = dir.path().join("published.json");
        let out = Command::new(env!("CARGO_BIN_EXE_costmap_train"))
            .args(["published", "--maps", maps.to_str().unwrap(), "--drives", drive.to_str().unwrap(), "--json", json.to_str().unwrap()])
            .output()
            .unwrap();
        let report =
            out.status.success().then(|| serde_json::from_str::<PublishedReport>(&std::fs::read_to_string(&json).unwrap()).unwrap());
        (report, String::from_utf8_lossy(&out.stdout).into_owned(), String::from_utf8_lossy(&out.stderr).into_owned())
    };
    let (truth, md, stderr) = published(&truth_maps, &bags[0]);
    let truth = truth.unwrap_or_else(|| panic!("{stderr}"));
    assert_eq!((truth.truly_free, truth.free_median), (truth.total.truly_free(), truth.total.free_median()));
    let truth = truth.total;
    assert_eq!(truth.maps, 12, "one map a second");
    assert!(truth.truly_lethal.cells > 0 && truth.truly_lethal.share() == Some(1.0), "{truth:?}");
    assert!(truth.truly_free().cells > 0 && truth.truly_free().share() == Some(0.0), "{truth:?}");
    assert_eq!(truth.free_median(), Some(0));
    let grass = truth.cases.iter().find(|c| c.case == "grass").unwrap();
    assert!(grass.inside.cells > 0 && grass.observed.cells > grass.inside.cells && grass.observed.share() == Some(1.0), "{grass:?}");
    assert!(md.contains("| all | 12 |") && md.contains("| grass | lethal |"), "{md}");

    let replayed: Vec<_> = (0..2).map(|i| dir.path().join(format!("replayed_{i}"))).collect();
    for (bag, out) in bags.iter().zip(&replayed) {
        let model = concat!(env!("CARGO_MANIFEST_DIR"), "/models/shipped.safetensors");
        let run = Command::new(env!("CARGO_BIN_EXE_costmap_node"))
            .args([
                "replay",
                "--bag",
                bag.to_str().unwrap(),
                "--out",
                out.to_str().unwrap(),
                "--ros-args",
                "-p",
                &format!("model:={model}"),
            ])
            .output()
            .unwrap();
        assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    }
    let (node, _, stderr) = published(&replayed[0], &bags[0]);
    let node = node.unwrap_or_else(|| panic!("{stderr}")).total;
    // The same maps' worth of cells, judged by what the model published.
    assert_eq!((node.maps, node.truly_lethal.cells, node.truly_free().cells), (12, truth.truly_lethal.cells, truth.truly_free().cells));
    let lethal = node.truly_lethal.share().unwrap();
    assert!(lethal > node.truly_free().share().unwrap(), "the model tells lethal from free: {node:?}");
    let (other, _, stderr) = published(&replayed[1], &bags[0]);
    assert!(other.is_none() && stderr.contains("made from another drive"), "{stderr}");
    let (cut, _, stderr) = published(&truth_as_maps("cut_maps", true), &bags[0]);
    assert!(cut.is_none() && stderr.contains("has 39800 cells, the grid it was made from 40000"), "{stderr}");
}
