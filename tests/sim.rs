//! The simulator's bags: readable by rosbags, the configured grid, continuous odometry, ground
//! truth aligned with what the lidar sees, deterministic, and the manual prior wrong on each
//! corner case in the paper's way.

mod common;

use irl_costmap::bag::BagReader;
use irl_costmap::grid::{channel, FeatureGrid, CHANNELS};
use irl_costmap::msgs::grid_map_msgs::GridMap;
use irl_costmap::msgs::nav_msgs::OccupancyGrid;
use irl_costmap::prior::PriorConfig;
use irl_costmap::sim::{CornerCase, Scene, SimConfig, SimWorld};
use std::path::{Path, PathBuf};

fn simulate(dir: &Path, scene: Scene, seed: u64, duration: f32, drivers: usize, points: bool) -> Vec<PathBuf> {
    let config = SimConfig { scene, seed, duration, drivers, points, ..Default::default() };
    config.run(&dir.join(scene.name()), &|| {}).unwrap()
}

/// Every grid frame of a bag with its ground truth and corner-case labels.
fn frames(bag: &Path) -> Vec<(FeatureGrid, OccupancyGrid, OccupancyGrid)> {
    let reader = BagReader::open(bag).unwrap();
    let grids: Vec<FeatureGrid> = reader
        .messages(&["/lidar/grid"])
        .map(|m| FeatureGrid::from_grid_map(&m.unwrap().decode::<GridMap>().unwrap(), &irl_costmap::grid::channel::ALL).unwrap())
        .collect();
    let occupancy = |topic| reader.messages(&[topic]).map(|m| m.unwrap().decode::<OccupancyGrid>().unwrap()).collect::<Vec<_>>();
    let (truths, corners) = (occupancy("/ground_truth/cost"), occupancy("/ground_truth/corner_cases"));
    assert_eq!((grids.len(), truths.len()), (corners.len(), corners.len()));
    grids.into_iter().zip(truths).zip(corners).map(|((g, t), c)| (g, t, c)).collect()
}

#[test]
fn simulated_bag_reads_in_rosbags_with_the_configured_grid() {
    let dir = tempfile::tempdir().unwrap();
    let bag = &simulate(dir.path(), Scene::Stairs, 3, 2.0, 1, true)[0];
    let summary = common::rosbags_json("summary", bag);
    let topics = &summary["topics"];
    assert_eq!(topics["/lidar/grid"]["type"], "grid_map_msgs/msg/GridMap");
    assert_eq!(topics["/lidar/grid"]["count"], 20, "10 Hz for 2 s");
    assert_eq!(topics["/odom"]["count"], 100, "50 Hz for 2 s");
    assert_eq!(topics["/ground_truth/cost"]["count"], 20);
    assert_eq!(topics["/clock"]["type"], "rosgraph_msgs/msg/Clock");
    assert!(topics["/lidar/points"]["points"].as_u64().unwrap() > 20_000, "a full revolution of points");
    let grid = &summary["grid"];
    assert_eq!(grid["layers"], serde_json::json!(CHANNELS));
    assert_eq!(grid["resolution"], 0.25);
    assert_eq!(grid["length"], serde_json::json!([50.0, 50.0]));
    assert!(grid["layer_sizes"].as_array().unwrap().iter().all(|n| n == 40_000));

    // Ground truth has its grid's stamp and frame.
    let stamps = &summary["stamps"];
    assert_eq!(stamps["/lidar/grid"], stamps["/ground_truth/cost"]);
    assert_eq!(stamps["/lidar/grid"][0][2], "base_link");
    // Odometry is continuous: 20 ms apart and never more than a fast step apart.
    let odom = summary["odom"].as_array().unwrap();
    for pair in odom.windows(2) {
        let (a, b) = (&pair[0], &pair[1]);
        let step =
            ((b[0].as_f64().unwrap() - a[0].as_f64().unwrap()).powi(2) + (b[1].as_f64().unwrap() - a[1].as_f64().unwrap()).powi(2)).sqrt();
        assert!(step < 2.5 * 0.02 * 1.01, "odometry jumps {step} m in one step");
    }
    let times: Vec<u64> = stamps["/odom"].as_array().unwrap().iter().map(|s| s[1].as_u64().unwrap()).collect();
    assert!(times.windows(2).all(|w| w[1] - w[0] == 20_000_000));
}

/// Bytes of a bag directory's files.
fn bag_bytes(bag: &Path) -> u64 {
    std::fs::read_dir(bag).unwrap().map(|e| e.unwrap().metadata().unwrap().len()).sum()
}

/// A drive recorded with grids at 1 Hz holds every tenth grid of the same drive at 10 Hz, bit
/// for bit, and training takes the same samples from both: the drives made for training
/// record only those.
#[test]
fn grids_at_one_hertz_are_the_samples_of_grids_at_ten() {
    let dir = tempfile::tempdir().unwrap();
    let config = SimConfig { scene: Scene::City, seed: 5, duration: 20.0, drivers: 1, ..Default::default() };
    let bag = |grid_rate: u32| SimConfig { grid_rate, ..config.clone() }.run(&dir.path().join(grid_rate.to_string()), &|| {}).unwrap();
    let (at_10, at_1) = (&bag(10)[0], &bag(1)[0]);
    let (every, tenth) = (frames(at_10), frames(at_1));
    assert_eq!((every.len(), tenth.len()), (200, 20));
    for (i, (grid, truth, corners)) in tenth.iter().enumerate() {
        assert!(every[10 * i] == (grid.clone(), truth.clone(), corners.clone()), "grid {i} at 1 Hz is not grid {} at 10 Hz", 10 * i);
    }
    assert!(bag_bytes(at_1) * 5 < bag_bytes(at_10), "{} bytes at 1 Hz against {} at 10 Hz", bag_bytes(at_1), bag_bytes(at_10));

    let dataset = irl_costmap::learn::dataset::DatasetConfig::default();
    let (from_10, from_1) = (dataset.load_drive(at_10).unwrap().samples, dataset.load_drive(at_1).unwrap().samples);
    assert!(from_10.len() >= 5, "{} samples", from_10.len());
    assert_eq!(from_10.len(), from_1.len());
    for (a, b) in from_10.iter().zip(&from_1) {
        assert_eq!((&a.features, &a.demo, &a.truth), (&b.features, &b.demo, &b.truth));
    }
}

#[test]
fn ground_truth_is_lethal_where_the_lidar_sees_walls_and_cars() {
    let dir = tempfile::tempdir().unwrap();
    let (mut tall, mut tall_lethal, mut lethal, mut cells) = (0usize, 0usize, 0usize, 0usize);
    for bag in simulate(dir.path(), Scene::City, 5, 3.0, 2, false) {
        for (grid, truth, _) in frames(&bag) {
            let (max_z, min_z, observed) = (grid.channel(channel::MAX_Z), grid.channel(channel::MIN_Z), grid.channel(channel::OBSERVED));
            for k in 0..grid.spec.cells() {
                // Walls, buildings, cars: returns well above the ground from the cell's floor up.
                if observed[k] > 0.0 && max_z[k] > 1.0 && min_z[k] < 0.5 {
                    tall += 1;
                    tall_lethal += (truth.data[k] == 100) as usize;
                }
                lethal += (truth.data[k] == 100) as usize;
                cells += (truth.data[k] >= 0) as usize;
            }
        }
    }
    assert!(tall > 1_000, "{tall} tall cells seen");
    assert!(tall_lethal as f64 > 0.97 * tall as f64, "{tall_lethal} of {tall} tall cells lethal in truth");
    let share = lethal as f64 / cells as f64;
    assert!((0.05..0.6).contains(&share), "lethal share {share}");
}

#[test]
fn same_seed_same_bag_and_another_seed_another() {
    let dir = tempfile::tempdir().unwrap();
    let read = |bag: &Path| {
        let reader = BagReader::open(bag).unwrap();
        (std::fs::read(&reader.files()[0]).unwrap(), std::fs::read(bag.join("metadata.yaml")).unwrap())
    };
    let a = simulate(&dir.path().join("a"), Scene::Bollards, 11, 1.0, 1, false);
    let b = simulate(&dir.path().join("b"), Scene::Bollards, 11, 1.0, 1, false);
    let c = simulate(&dir.path().join("c"), Scene::Bollards, 12, 1.0, 1, false);
    assert!(read(&a[0]) == read(&b[0]), "same seed, same bytes");
    assert!(read(&a[0]).0 != read(&c[0]).0);
}

/// Over every frame of a corner-case scene: how many observed cells of `case` the prior calls
/// free (cost 0) and how many it calls obstacles (cost 1), how many of them the truth calls
/// lethal, and how many span more than the prior's 0.3 m of height against how many have a
/// surface interval that thick.
struct Verdicts {
    prior_free: usize,
    prior_obstacle: usize,
    truth_lethal: usize,
    cells: usize,
    tall: usize,
    thick: usize,
}

impl Verdicts {
    fn share(&self, n: usize) -> f64 {
        n as f64 / self.cells as f64
    }
}

fn prior_on(scene: Scene, case: CornerCase) -> Verdicts {
    let dir = tempfile::tempdir().unwrap();
    let prior = PriorConfig::default();
    let mut v = Verdicts { prior_free: 0, prior_obstacle: 0, truth_lethal: 0, cells: 0, tall: 0, thick: 0 };
    for bag in simulate(dir.path(), scene, 21, 6.0, 3, false) {
        for (grid, truth, corners) in frames(&bag) {
            let cost = prior.cost(&grid);
            let observed = grid.channel(channel::OBSERVED);
            for k in 0..grid.spec.cells() {
                if CornerCase::from_code(corners.data[k]) != case || observed[k] == 0.0 {
                    continue;
                }
                v.cells += 1;
                v.prior_free += (cost[k] == 0.0) as usize;
                v.prior_obstacle += (cost[k] == 1.0) as usize;
                v.truth_lethal += (truth.data[k] == 100) as usize;
                v.tall += (grid.channel(channel::RANGE_Z)[k] > prior.height_threshold) as usize;
                v.thick += (grid.channel(channel::THICKNESS)[k] > prior.height_threshold) as usize;
            }
        }
    }
    eprintln!(
        "{:?} {}: {} cells, prior free {}, prior obstacle {}, truth lethal {}, height range over 0.3 m {}, surface thicker {}",
        scene,
        case.name(),
        v.cells,
        v.prior_free,
        v.prior_obstacle,
        v.truth_lethal,
        v.tall,
        v.thick
    );
    v
}

#[test]
fn prior_calls_stairs_free() {
    let v = prior_on(Scene::Stairs, CornerCase::Stairs);
    assert!(v.cells > 300 && v.truth_lethal == v.cells, "stairs are lethal in truth");
    assert!(v.prior_free as f64 > 0.6 * v.cells as f64, "the prior calls most stairs free");
}

#[test]
fn prior_calls_grass_free() {
    let v = prior_on(Scene::Grass, CornerCase::Grass);
    assert!(v.cells > 300 && v.truth_lethal == v.cells, "grass is lethal in truth");
    assert!(v.prior_free as f64 > 0.9 * v.cells as f64, "the prior calls grass free");
}

#[test]
fn prior_calls_slopes_obstacles_whose_surface_is_thin() {
    let v = prior_on(Scene::Slope, CornerCase::Slope);
    assert!(v.cells > 300 && v.truth_lethal == 0, "grated ramps are drivable in truth");
    // Where the deck is more than 0.3 m up and the cell saw both deck and ground: 21 % of the
    // observed ramp on these drives, 32-55 % over six drivers of seeds 21-23 (how much of the
    // high deck a route sees from beside it varies).
    assert!(v.prior_obstacle > 3000 && v.prior_obstacle as f64 > 0.15 * v.cells as f64, "the prior calls ramp cells obstacles");
    // Their surface (the deck, or the ground where no deck was seen) is thin: the gap between
    // deck and ground splits the cell's returns (docs/design.md section 2, surfaces). Seed 21:
    // 1,533 of 28,891 cells span more than 0.3 m, 485 have a surface that thick (far cells,
    // where the beams are too sparse to see the gap).
    assert!(v.share(v.thick) < 0.1 && v.thick * 2 < v.tall, "thick surfaces {} of {} cells, tall {}", v.thick, v.cells, v.tall);
}

#[test]
fn prior_calls_underpass_floors_obstacles_whose_surface_is_thin() {
    let v = prior_on(Scene::Underpass, CornerCase::UnderpassFloor);
    assert!(v.cells > 300 && v.truth_lethal == 0, "the floor under the deck is drivable in truth");
    assert!(v.prior_obstacle as f64 > 0.5 * v.cells as f64, "the prior calls it an obstacle");
    // The floor is the surface, thin, with the deck's headroom above it (seed 21: 21,379 of
    // 62,558 cells span more than 0.3 m, 433 have a surface that thick).
    assert!(v.share(v.thick) < 0.1 && v.thick * 4 < v.tall, "thick surfaces {} of {} cells, tall {}", v.thick, v.cells, v.tall);
}

#[test]
fn prior_inflates_bollards_shut() {
    let v = prior_on(Scene::Bollards, CornerCase::BollardSurroundings);
    // 0.55 m to 1 m from a bollard: free in truth, inside the prior's inflation whenever the
    // bollard was seen.
    assert!(v.cells > 300 && v.truth_lethal == 0);
    assert!(v.prior_obstacle > 300 && v.prior_obstacle as f64 > 0.4 * v.cells as f64, "the prior calls the surroundings obstacles");
    let cores = prior_on(Scene::Bollards, CornerCase::BollardCore);
    assert!(cores.cells > 30 && cores.share(cores.thick) > 0.9, "a post is a thick surface: {} of {}", cores.thick, cores.cells);
}

/// The share of the observed cells within 15 m of the vehicle, over the frames after the
/// first `skip` (the accumulation window fills first).
fn observed_share_within_15_m(bag: &Path, skip: usize) -> f32 {
    let (mut observed, mut cells) = (0usize, 0usize);
    for (grid, _, _) in frames(bag).into_iter().skip(skip) {
        let spec = grid.spec;
        let plane = grid.channel(channel::OBSERVED);
        for (k, &seen) in plane.iter().enumerate() {
            if spec.distance_from_vehicle(k) <= 15.0 {
                cells += 1;
                observed += (seen > 0.0) as usize;
            }
        }
    }
    observed as f32 / cells as f32
}

#[test]
fn accumulated_grids_observe_most_cells_near_the_vehicle() {
    let dir = tempfile::tempdir().unwrap();
    let run = |window: f32| {
        let accumulation = irl_costmap::grid::AccumulationConfig { window, ..Default::default() };
        let config = SimConfig { scene: Scene::City, seed: 31, duration: 8.0, drivers: 1, accumulation, ..Default::default() };
        let bag = &config.run(&dir.path().join(format!("w{window}")), &|| {}).unwrap()[0];
        observed_share_within_15_m(bag, 30)
    };
    let (one, accumulated) = (run(0.0), run(2.0));
    // Measured: one revolution 28 %, 2 s 75 % (city seed 31, 30 s drives).
    assert!(one < 0.4, "one revolution sees {one}");
    assert!(accumulated > 0.5, "2 s of revolutions see {accumulated}");
}

#[test]
fn drivers_chain_routes_without_stopping_to_pivot() {
    let dir = tempfile::tempdir().unwrap();
    for bag in simulate(dir.path(), Scene::City, 13, 60.0, 3, false) {
        let reader = BagReader::open(&bag).unwrap();
        let trajectory = irl_costmap::learn::demo::Trajectory::from_bag(&reader, "/odom").unwrap();
        // Speed over each second after the first two (the start from standstill).
        let poses = &trajectory.poses;
        let slow: Vec<usize> =
            (100..poses.len()).step_by(50).filter(|&i| (poses[i].x - poses[i - 50].x).hypot(poses[i].y - poses[i - 50].y) < 0.5).collect();
        assert!(slow.is_empty(), "{}: slower than 0.5 m/s in the seconds ending at odometry {slow:?}", bag.display());
    }
}

#[test]
fn corner_scenes_of_one_seed_drive_their_own_routes() {
    // The yards are the same size: drivers seeded by seed and index alone drove the same
    // routes in every single-case scene, so held-out corner demonstrations counted twice.
    let route = |scene: Scene, driver: usize| {
        let config = SimConfig { scene, seed: 12, drivers: 2, ..Default::default() };
        let sim = SimWorld::new(&config);
        let (mut drive, mut rng) = config.driver(&sim, driver);
        let dt = 1.0 / config.odom_rate as f32;
        let mut poses = vec![drive.pose];
        for _ in 0..(5.0 / dt) as usize {
            drive.step(dt, &mut rng);
            poses.push(drive.pose);
        }
        poses
    };
    let scenes = [Scene::Stairs, Scene::Bollards, Scene::Grass, Scene::Underpass, Scene::Slope];
    for driver in 0..2 {
        let routes: Vec<_> = scenes.iter().map(|&scene| route(scene, driver)).collect();
        for (i, a) in routes.iter().enumerate() {
            assert_eq!(a, &route(scenes[i], driver), "{:?} driver {driver}: the same seed drives the same route", scenes[i]);
            for (j, b) in routes.iter().enumerate().skip(i + 1) {
                let apart = a.iter().zip(b).map(|(p, q)| (p.x - q.x).hypot(p.y - q.y)).fold(0.0f32, f32::max);
                assert!(apart > 1.0, "{:?} and {:?} driver {driver}: routes at most {apart:.2} m apart", scenes[i], scenes[j]);
            }
        }
    }
}

#[test]
fn drivers_stay_inside_the_world_and_off_the_lethal_region() {
    // Seed 41's long drives once left the world: a new route that started behind the driver
    // was pursued straight on, into the edge wall. Seed 24's driver 0 cut a hairpin route into a
    // wall, and drivers hugging the lethal region's rim stepped onto it when cutting corners.
    // The stairs scene's seed 13 driver 3 stepped onto it beside the platform's railing; seed
    // 41's driver 4 cut a junction that turned sharply just after a turn, into a bollard; the
    // bollards scene's seed 45 drivers 5 and 8 cut the turn just past a gap into its post.
    let cases = [(Scene::City, 41, 13, 120.0), (Scene::City, 24, 3, 50.0), (Scene::Stairs, 13, 9, 50.0), (Scene::Bollards, 45, 9, 20.0)];
    for (scene, seed, drivers, duration) in cases {
        let config = SimConfig { scene, seed, duration, drivers, ..Default::default() };
        let sim = SimWorld::new(&config);
        let dt = 1.0 / config.odom_rate as f32;
        for d in 0..config.drivers {
            let (mut drive, mut rng) = config.driver(&sim, d);
            for step in 0..(config.duration / dt) as usize {
                let p = drive.pose;
                // The lethal mask is the obstacles inflated by the vehicle's half width and the
                // clearance a careful driver keeps: a centre on it is a route a planner on the
                // true map would refuse.
                let on_lethal = sim.world.cell(p.x, p.y).map(|k| sim.lethal[k]);
                assert!(
                    on_lethal == Some(false),
                    "{scene:?} seed {seed} driver {d} at {:.2} s, ({:.2}, {:.2}): {}",
                    step as f32 * dt,
                    p.x,
                    p.y,
                    if on_lethal.is_none() { "outside the world" } else { "on the true lethal region" }
                );
                drive.step(dt, &mut rng);
            }
        }
    }
}
