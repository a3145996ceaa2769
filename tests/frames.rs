//! A robot's lidar in its own frame (docs/design.md section 2, "Frames"): the simulator records
//! the same drive with its clouds in `base_link` and in the lidar's frame with `/tf_static`;
//! the node's replay and the trainer grid both alike, and a cloud without a transform is
//! dropped, never gridded as the vehicle's.

mod common;

use irl_costmap::bag::BagReader;
use irl_costmap::grid::CHANNELS;
use irl_costmap::learn::dataset::DatasetConfig;
use irl_costmap::msgs::nav_msgs::OccupancyGrid;
use std::path::{Path, PathBuf};
use std::process::Command;

/// A lidar 1.9 m up and 0.4 m ahead, turned round and pitched 3 degrees.
const MOUNT: [&str; 6] = ["0.4", "0", "1.9", "0", "0.05235987755982988", "3.141592653589793"];

/// One 3 s bollard drive of seed 5 with its point clouds, in `frame` (`None`: `base_link`).
fn simulate(dir: &Path, frame: Option<&str>) -> PathBuf {
    let out = dir.join(frame.unwrap_or("base_link"));
    let mut sim = Command::new(env!("CARGO_BIN_EXE_costmap_sim"));
    sim.args(["--scene", "bollards", "--seed", "5", "--duration", "3", "--drivers", "1", "--points", "--sensor-pose"]).args(MOUNT);
    if let Some(frame) = frame {
        sim.args(["--sensor-frame", frame]);
    }
    let run = sim.arg("--out").arg(&out).output().unwrap();
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    out.join("bollards_s5_d00")
}

/// `costmap_node replay` of a bag's point clouds with the prior; its stderr.
fn replay(bag: &Path, out: &Path, params: &[&str]) -> String {
    let mut args = vec!["replay", "--bag", bag.to_str().unwrap(), "--out", out.to_str().unwrap(), "--ros-args"];
    for p in ["model:=manual", "input.kind:=point_cloud"].iter().chain(params) {
        args.extend(["-p", p]);
    }
    let run = Command::new(env!("CARGO_BIN_EXE_costmap_node")).args(&args).output().unwrap();
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    String::from_utf8_lossy(&run.stderr).into_owned()
}

fn maps(bag: &Path) -> Vec<OccupancyGrid> {
    let reader = BagReader::open(bag).unwrap();
    reader.messages(&["/irl_costmap/costmap"]).map(|m| m.unwrap().decode().unwrap()).collect()
}

/// The share of cells whose values differ between two runs' maps, frame by frame.
fn differing_share(a: &[OccupancyGrid], b: &[OccupancyGrid]) -> f64 {
    assert_eq!(a.len(), b.len());
    let (mut differ, mut cells) = (0usize, 0usize);
    for (a, b) in a.iter().zip(b) {
        assert_eq!((a.header.stamp, &a.info), (b.header.stamp, &b.info));
        differ += a.data.iter().zip(&b.data).filter(|(u, v)| u != v).count();
        cells += a.data.len();
    }
    differ as f64 / cells as f64
}

#[test]
fn clouds_in_the_lidars_frame_map_and_train_as_the_same_clouds_in_base_link() {
    let dir = tempfile::tempdir().unwrap();
    let (in_base, in_sensor) = (simulate(dir.path(), None), simulate(dir.path(), Some("velodyne")));

    // The bag says where its clouds are: `bags info` lists the frames.
    let info = Command::new(env!("CARGO_BIN_EXE_costmap_train")).args(["bags", "info"]).arg(&in_sensor).output().unwrap();
    let info = String::from_utf8(info.stdout).unwrap();
    assert!(info.contains("frames: velodyne") && info.contains("frames: base_link <- velodyne"), "{info}");
    // rosbags reads the transform as rosbag2 records it.
    let summary = common::rosbags_json("summary", &in_sensor);
    let tf_static = &summary["topics"]["/tf_static"];
    assert_eq!((tf_static["type"].as_str(), tf_static["count"].as_u64()), (Some("tf2_msgs/msg/TFMessage"), Some(1)));
    let edge = &tf_static["transforms"][0];
    assert_eq!((edge[0].as_str(), edge[1].as_str()), (Some("base_link"), Some("velodyne")));
    // Turned round: the quaternion's w is cos(pi / 2) = 0 (pitch aside, to within 1e-3).
    assert!((edge[2].as_f64().unwrap() - 0.4).abs() < 1e-9 && (edge[3].as_f64().unwrap() - 1.9).abs() < 1e-9);
    assert!(edge[4].as_f64().unwrap().abs() < 1e-3, "{edge}");

    let by_base = maps(&{
        let out = dir.path().join("replay_base");
        replay(&in_base, &out, &[]);
        out
    });
    let by_tf = maps(&{
        let out = dir.path().join("replay_tf");
        replay(&in_sensor, &out, &[]);
        out
    });
    assert_eq!(by_base.len(), 30, "every frame of 3 s at 10 Hz is mapped");
    assert!(by_tf.iter().all(|m| m.header.frame_id == "base_link"), "maps are in the vehicle frame, not the lidar's");
    // The points went to the lidar's frame and back in f32: a return on a cell's edge may
    // change cells, nothing else.
    let differ = differing_share(&by_base, &by_tf);
    assert!(differ < 1e-3, "{:.4} % of the cells differ", 100.0 * differ);
    // The pose as a parameter stands in for /tf_static.
    let by_param = maps(&{
        let out = dir.path().join("replay_param");
        let pose = format!("input.sensor_pose:=[{}]", MOUNT.join(", "));
        replay(&in_sensor, &out, &[&pose]);
        out
    });
    assert!(differing_share(&by_tf, &by_param) < 1e-4);

    // The trainer reads the same transforms from the bag, and its samples are the same.
    let config = DatasetConfig { grid_topic: "/no_grid".into(), demo_length: 2.0, sample_period: 0.5, ..DatasetConfig::default() };
    let (a, b) = (config.load_drive(&in_base).unwrap(), config.load_drive(&in_sensor).unwrap());
    assert_eq!(a.samples.len(), b.samples.len());
    assert!(a.samples.len() >= 4, "{} samples", a.samples.len());
    for (sa, sb) in a.samples.iter().zip(&b.samples) {
        assert_eq!(sa.demo, sb.demo);
        for (c, name) in CHANNELS.iter().enumerate() {
            let (u, v) = (sa.features.channel(c), sb.features.channel(c));
            let far = u.iter().zip(v).filter(|(x, y)| (*x - *y).abs() > 1e-3).count();
            assert!(far as f64 <= 1e-3 * u.len() as f64, "{name}: {far} cells differ");
        }
    }
}

#[test]
fn a_cloud_whose_frame_has_no_transform_is_dropped_and_says_why() {
    let dir = tempfile::tempdir().unwrap();
    let bag = simulate(dir.path(), Some("velodyne"));
    // The vehicle frame the node is told of is not in the bag's tree.
    let out = dir.path().join("replayed");
    let log = replay(&bag, &out, &["input.base_frame:=base_footprint"]);
    assert!(maps(&out).is_empty(), "no map, never a wrong one");
    assert!(log.contains("no transform from `velodyne` to `base_footprint` (transforms held: base_link <- velodyne (static))"), "{log}");
    // The trainer names the bag and the message.
    let config = DatasetConfig { grid_topic: "/no_grid".into(), base_frame: "base_footprint".into(), ..DatasetConfig::default() };
    let err = config.load_drive(&bag).unwrap_err().to_string();
    assert!(
        err.contains("bollards_s5_d00") && err.contains("/lidar/points message #") && err.contains("no transform from `velodyne`"),
        "{err}"
    );
}

/// `output.frame: odom` (docs/design.md section 2, the output frame): a turning drive's posts
/// stay where they stand. Each map is axis-aligned in the odometry frame, its origin on the
/// resolution's lattice, with the input's stamp; a lethal cell of one map is lethal at the same
/// place a second later, where the vehicle-frame maps have moved and turned under it.
#[test]
fn in_the_odometry_frame_a_turning_drives_obstacles_stay_where_they_are() {
    let dir = tempfile::tempdir().unwrap();
    let mut sim = Command::new(env!("CARGO_BIN_EXE_costmap_sim"));
    // Seed 5's bollard drive turns by 0.8 rad in its 6 s and moves 8 m.
    sim.args(["--scene", "bollards", "--seed", "5", "--duration", "6", "--drivers", "1", "--points"]);
    let run = sim.arg("--out").arg(dir.path().join("bags")).output().unwrap();
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    let bag = dir.path().join("bags/bollards_s5_d00");
    replay(&bag, &dir.path().join("vehicle"), &[]);
    replay(&bag, &dir.path().join("odom"), &["output.frame:=odom"]);
    let (vehicle, odom) = (maps(&dir.path().join("vehicle")), maps(&dir.path().join("odom")));
    assert_eq!(vehicle.len(), odom.len());
    assert!(odom.len() > 40, "{} maps", odom.len());
    for (v, o) in vehicle.iter().zip(&odom) {
        assert_eq!((o.header.stamp, o.header.frame_id.as_str(), v.header.frame_id.as_str()), (v.header.stamp, "odom", "base_link"));
        assert_eq!((o.info.width, o.info.height, o.info.resolution), (v.info.width, v.info.height, v.info.resolution));
        let res = o.info.resolution as f64;
        let on_lattice = |c: f64| ((c / res) - (c / res).round()).abs() < 1e-6;
        assert!(on_lattice(o.info.origin.position.x) && on_lattice(o.info.origin.position.y), "{:?}", o.info.origin);
        assert_eq!(o.info.origin.orientation.w, 1.0);
    }
    // The lethal cells of a map, by their place: in the map's frame (the cell's centre).
    let lethal = |m: &OccupancyGrid| -> std::collections::HashSet<(i64, i64)> {
        let (res, x0, y0) = (m.info.resolution as f64, m.info.origin.position.x, m.info.origin.position.y);
        let w = m.info.width as usize;
        m.data
            .iter()
            .enumerate()
            .filter(|(_, &v)| v == 100)
            .map(|(k, _)| {
                (((x0 + ((k % w) as f64 + 0.5) * res) / res).floor() as i64, ((y0 + ((k / w) as f64 + 0.5) * res) / res).floor() as i64)
            })
            .collect()
    };
    // Of the lethal cells of each map, the share lethal a second (ten maps) later at that place.
    let kept = |maps: &[OccupancyGrid]| -> f64 {
        let (mut kept, mut all) = (0usize, 0usize);
        for (a, b) in maps.iter().zip(&maps[10..]) {
            let (a, b) = (lethal(a), lethal(b));
            kept += a.intersection(&b).count();
            all += a.len();
        }
        assert!(all > 1000, "{all} lethal cells: the drive passes the posts");
        kept as f64 / all as f64
    };
    let (in_odom, in_vehicle) = (kept(&odom), kept(&vehicle));
    // Measured: 0.82 against 0.30 (new ground comes into view; a turned lattice aliases by up to
    // half a cell).
    assert!(in_odom > 0.7, "in the odometry frame {in_odom:.2} of the lethal cells stay");
    assert!(in_vehicle < in_odom - 0.3, "in the vehicle frame {in_vehicle:.2} stay, in odom {in_odom:.2}");
}
