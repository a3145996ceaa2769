//! costmap_node end to end: over real DDS with an Eclipse Cyclone DDS peer and with real rclpy on
//! Fast DDS (each in a private network namespace, docs/design.md section 5), and `replay`.

mod common;

use common::{memory_mib, rosbags_json, NetNs, Running};
use irl_costmap::bag::BagReader;
use irl_costmap::msgs::nav_msgs::OccupancyGrid;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;

const NODE: &str = env!("CARGO_BIN_EXE_costmap_node");
const MODEL: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/models/shipped.safetensors");

fn sample_bag() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("bags/city_s7_d00")
}

fn costmap_node(args: &[&str]) -> std::process::Output {
    Command::new(NODE).args(args).output().unwrap()
}

/// `costmap_node replay --bag BAG --out OUT --ros-args -p P...` for each of `params`.
fn replay(bag: &Path, out: &Path, params: &[&str]) -> std::process::Output {
    let mut args = vec!["replay", "--bag", bag.to_str().unwrap(), "--out", out.to_str().unwrap(), "--ros-args"];
    for p in params {
        args.extend(["-p", p]);
    }
    costmap_node(&args)
}

/// A simulated drive on the slope scene, recorded with its point clouds (`/lidar/points`) and
/// `/odom` beside the grids.
fn points_bag(dir: &Path, seconds: f32) -> PathBuf {
    let sim = irl_costmap::sim::SimConfig {
        scene: irl_costmap::sim::Scene::Slope,
        seed: 5,
        duration: seconds,
        drivers: 1,
        points: true,
        ..Default::default()
    };
    sim.run(&dir.join("bags"), &|| {}).unwrap().remove(0)
}

/// An untrained network of every feature channel, in `dir`: the node maps with whatever
/// weights a file has, and `replay` with the same file gives the same maps. Its weights are
/// drawn anew each run, so its costs may sit anywhere in (0, 1): lethal only at 0.99, so that
/// its maps are graded and a lower threshold set while the node runs always shows.
fn surface_model(dir: &Path) -> String {
    use irl_costmap::grid::{AccumulationConfig, GridSpec, CHANNELS};
    use irl_costmap::model::{CostModel, ModelHeader};
    let channels: Vec<String> = CHANNELS.iter().map(|c| c.to_string()).collect();
    let untrained = ModelHeader::untrained(channels, GridSpec::default(), AccumulationConfig::default());
    let header = ModelHeader { threshold: 0.99, free_level: 0.0, ..untrained };
    let path = dir.join("surfaces.safetensors");
    CostModel::new(header, &irl_costmap::device()).save(&path).unwrap();
    path.display().to_string()
}

/// `rclpy_peer.py COMMAND... --bag BAG --out OUT` inside `ns`, on Fast DDS (ROS 2's default RMW).
fn rclpy_peer(ns: &NetNs, command: &[&str], bag: &Path, out: &Path) -> std::process::Output {
    ns.command("python3")
        .arg(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/peers/rclpy_peer.py"))
        .args(command)
        .arg("--bag")
        .arg(bag)
        .arg("--out")
        .arg(out)
        .env("RMW_IMPLEMENTATION", "rmw_fastrtps_cpp")
        .output()
        .expect("python3 with rclpy and the message wheels (CI: .ci/run's pip line)")
}

/// The cost maps of a replayed bag, by their stamp.
fn replayed_maps(out: &Path) -> BTreeMap<(i32, u32), OccupancyGrid> {
    BagReader::open(out)
        .unwrap()
        .messages(&["/irl_costmap/costmap"])
        .map(|m| m.unwrap().decode::<OccupancyGrid>().unwrap())
        .map(|m| ((m.header.stamp.sec, m.header.stamp.nanosec), m))
        .collect()
}

/// The cells of a map a peer recorded (its `data_hex`), as bytes.
fn map_bytes(record: &serde_json::Value) -> Vec<u8> {
    let hex = record["data_hex"].as_str().unwrap();
    (0..hex.len() / 2).map(|k| u8::from_str_radix(&hex[2 * k..2 * k + 2], 16).unwrap()).collect()
}

#[test]
fn replay_writes_the_input_and_its_cost_maps_with_the_input_stamps() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("replayed");
    let run = replay(&sample_bag(), &out, &[&format!("model:={MODEL}"), "publish_raw:=true"]);
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    assert!(String::from_utf8_lossy(&run.stdout).contains("30 frames of /lidar/grid -> 30 cost maps on /irl_costmap/costmap (0 dropped)"));
    // rosbags reads what replay wrote: the input, the map and the raw map, stamp for stamp.
    let summary = rosbags_json("summary", &out);
    assert_eq!(summary["topics"]["/irl_costmap/costmap"]["type"], "nav_msgs/msg/OccupancyGrid");
    assert_eq!(summary["topics"]["/irl_costmap/costmap_raw"]["type"], "nav2_msgs/msg/Costmap");
    let input = &summary["stamps"]["/lidar/grid"];
    assert_eq!(input.as_array().unwrap().len(), 30);
    assert_eq!(&summary["stamps"]["/irl_costmap/costmap"], input, "log time, stamp and frame of every map are its input's");
    assert_eq!(&summary["stamps"]["/irl_costmap/costmap_raw"], input);
    let maps = replayed_maps(&out);
    let first = maps.values().next().unwrap();
    assert_eq!((first.info.width, first.info.height, first.info.resolution), (200, 200, 0.25));
    assert!(first.data.iter().all(|&v| v == -1 || (0..=100).contains(&v)));
    assert!(first.data.contains(&-1) && first.data.iter().any(|&v| v > 0), "unknown cells far out, graded costs near");
}

#[test]
fn replay_drops_and_counts_a_message_that_does_not_decode_as_the_node_does() {
    use irl_costmap::bag::{BagWriter, Qos};
    use irl_costmap::msgs::grid_map_msgs::GridMap;
    let dir = tempfile::tempdir().unwrap();
    let (bag, out) = (dir.path().join("damaged"), dir.path().join("replayed"));
    let mut writer = BagWriter::create(&bag).unwrap();
    let topic = writer.add_topic::<GridMap>("/lidar/grid", &[Qos::sensor_data(5)]).unwrap();
    for (k, msg) in BagReader::open(sample_bag()).unwrap().messages(&["/lidar/grid"]).take(3).enumerate() {
        let msg = msg.unwrap();
        let payload = if k == 1 { &msg.data[..40] } else { &msg.data[..] };
        writer.write_serialized(topic, msg.log_time, payload).unwrap();
    }
    writer.finish().unwrap();
    let run = replay(&bag, &out, &[&format!("model:={MODEL}")]);
    let (stdout, stderr) = (String::from_utf8_lossy(&run.stdout), String::from_utf8_lossy(&run.stderr));
    assert!(run.status.success(), "{stderr}");
    assert!(stdout.contains("3 frames of /lidar/grid -> 2 cost maps on /irl_costmap/costmap (1 dropped)"), "{stdout}");
    assert!(stderr.contains("dropped /lidar/grid message 1:"), "{stderr}");
    assert_eq!(replayed_maps(&out).len(), 2);
    let copied: Vec<Vec<u8>> = BagReader::open(&out).unwrap().messages(&["/lidar/grid"]).map(|m| m.unwrap().data).collect();
    assert_eq!(copied.len(), 3, "the input is copied as recorded, the bad message too");
}

#[test]
fn replay_drops_every_point_cloud_of_a_bag_without_odometry_and_says_why() {
    use irl_costmap::bag::{BagWriter, Qos};
    use irl_costmap::msgs::builtin_interfaces::Time;
    use irl_costmap::msgs::sensor_msgs::PointCloud2;
    use irl_costmap::msgs::std_msgs::Header;
    let dir = tempfile::tempdir().unwrap();
    let (bag, out) = (dir.path().join("no_odom"), dir.path().join("replayed"));
    let mut writer = BagWriter::create(&bag).unwrap();
    let topic = writer.add_topic::<PointCloud2>("/lidar/points", &[Qos::sensor_data(5)]).unwrap();
    for k in 0..3u64 {
        let t = 1_700_000_000_000_000_000 + k * 100_000_000;
        let header = Header { stamp: Time::from_nanos(t), frame_id: "base_link".into() };
        writer.write(topic, t, &irl_costmap::grid::point_cloud(header, &[[5.0, 0.0, 1.0, 10.0]])).unwrap();
    }
    writer.finish().unwrap();
    let run = replay(&bag, &out, &["input.kind:=point_cloud"]);
    let (stdout, stderr) = (String::from_utf8_lossy(&run.stdout), String::from_utf8_lossy(&run.stderr));
    assert!(run.status.success(), "the bag goes on, as the node does: {stderr}");
    assert!(stdout.contains("3 frames of /lidar/points -> 0 cost maps on /irl_costmap/costmap (3 dropped)"), "{stdout}");
    assert!(
        stderr.contains(
            "dropped /lidar/points message 0: no odometry within 0.1 s of the cloud stamped 1700000000000000000 ns (none received yet)"
        ),
        "{stderr}"
    );
    assert!(replayed_maps(&out).is_empty(), "no map placed nowhere");
}

#[test]
fn replay_refuses_a_bag_without_the_input_topic() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("replayed");
    let run = replay(&sample_bag(), &out, &["input.kind:=point_cloud"]);
    assert!(!run.status.success());
    let err = String::from_utf8_lossy(&run.stderr);
    assert!(err.contains("no topic /lidar/points to replay") && err.contains("/lidar/grid"), "{err}");
    assert!(!out.exists(), "nothing written for a refused bag");
}

#[test]
fn a_missing_or_mismatched_model_stops_the_node_at_start() {
    let dir = tempfile::tempdir().unwrap();
    let start = |model: &Path| {
        let run = costmap_node(&["--ros-args", "-p", &format!("model:={}", model.display())]);
        assert!(!run.status.success(), "the node must not run without its model");
        String::from_utf8_lossy(&run.stderr).into_owned()
    };
    let err = start(&dir.path().join("missing.safetensors"));
    assert!(err.contains("parameter `model`") && err.contains("missing.safetensors"), "{err}");
    let cut = dir.path().join("cut.safetensors");
    let bytes = std::fs::read(MODEL).unwrap();
    std::fs::write(&cut, &bytes[..bytes.len() / 2]).unwrap();
    assert!(start(&cut).contains("not an irl_costmap model file"));
    let run = costmap_node(&["--ros-args", "-p", &format!("model:={MODEL}"), "-p", "grid.resolution:=0.1"]);
    assert!(String::from_utf8_lossy(&run.stderr).contains("trained at 0.25 m"));
    // A model trained on grids of another window than the node would feed it.
    let run = costmap_node(&["--ros-args", "-p", &format!("model:={MODEL}"), "-p", "input.accumulation.window:=0.5"]);
    let err = String::from_utf8_lossy(&run.stderr);
    assert!(!run.status.success() && err.contains("a window of 0.5 s, but the model was trained on grids of 2 s"), "{err}");
    // An argument rcl does not know stops it, as rcl's UnknownROSArgsError does.
    let run = costmap_node(&["--ros-args", "--encalve", "/x"]);
    assert!(!run.status.success() && String::from_utf8_lossy(&run.stderr).contains("unknown ROS argument `--encalve`"));
}

/// The whole node over DDS: frames from a sample bag published by Cyclone DDS come back as the
/// same cost maps `replay` writes; bad frames (and bytes that do not decode) are dropped with a
/// (throttled) warning while good ones keep flowing; diagnostics follow the peer's `/clock`; a late joiner gets the last map.
#[test]
fn the_node_serves_a_cyclone_dds_peer() {
    let dir = tempfile::tempdir().unwrap();
    let replayed = dir.path().join("replayed");
    let run = replay(&sample_bag(), &replayed, &[&format!("model:={MODEL}")]);
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    let expected = replayed_maps(&replayed);

    let ns = NetNs::new("node");
    let grid_log = dir.path().join("grid_node.log");
    let points_log = dir.path().join("points_node.log");
    let params = concat!(env!("CARGO_MANIFEST_DIR"), "/params/costmap_node.yaml");
    // The grid node serves its parameters as rmw_cyclonedds expects; the point-cloud node as
    // Fast DDS does (RMW_IMPLEMENTATION unset).
    let grid_node = Running::spawn(
        ns.command(NODE)
            .args(["--ros-args", "--params-file", params, "-p", &format!("model:={MODEL}"), "-p", "use_sim_time:=true"])
            .env("RMW_IMPLEMENTATION", "rmw_cyclonedds_cpp"),
        &grid_log,
    );
    let points_node = Running::spawn(
        ns.command(NODE)
            .args(["--ros-args", "-p", "model:=manual", "-p", "input.kind:=point_cloud", "-r", "__node:=irl_costmap_points"])
            .env_remove("RMW_IMPLEMENTATION"),
        &points_log,
    );
    let result = dir.path().join("peer.json");
    let peer = ns
        .command("python3")
        .arg(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/peers/cyclone_peer.py"))
        .args(["check", "--frames", "5", "--points-node", "irl_costmap_points", "--parameters", "--bag"])
        .arg(sample_bag())
        .arg("--out")
        .arg(&result)
        .output()
        .expect("python3 with cyclonedds (CI: pip install cyclonedds)");
    let grid_status = grid_node.stop();
    let points_status = points_node.stop();
    let grid_stderr = std::fs::read_to_string(&grid_log).unwrap();
    let points_stderr = std::fs::read_to_string(&points_log).unwrap();
    assert!(
        peer.status.success(),
        "peer failed:\n{}\nnode:\n{grid_stderr}\npoints node:\n{points_stderr}",
        String::from_utf8_lossy(&peer.stderr)
    );
    assert!(grid_status.success() && points_status.success(), "both nodes exit cleanly on SIGINT:\n{grid_stderr}\n{points_stderr}");
    let r: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&result).unwrap()).unwrap();

    // Every frame's map: the input's stamp and frame, the configured grid, replay's values.
    let maps = r["costmaps"].as_array().unwrap();
    assert_eq!(maps.len(), 5);
    for m in maps {
        let stamp = (m["stamp"][0].as_i64().unwrap() as i32, m["stamp"][1].as_u64().unwrap() as u32);
        let want = &expected[&stamp];
        assert_eq!(m["frame_id"], want.header.frame_id.as_str());
        assert_eq!((m["width"].as_u64(), m["height"].as_u64(), m["resolution"].as_f64()), (Some(200), Some(200), Some(0.25)));
        assert_eq!(
            (m["origin"][0].as_f64(), m["origin"][1].as_f64()),
            (Some(want.info.origin.position.x), Some(want.info.origin.position.y))
        );
        let data: Vec<i8> = map_bytes(m).into_iter().map(|b| b as i8).collect();
        assert_eq!(data, want.data, "DDS map of {stamp:?} equals replay's");
    }
    // The bad frames between them produced no maps, one throttled warning, and counts.
    let raw = &r["raw"];
    let good: Vec<&serde_json::Value> = maps.iter().chain([&raw["costmap"]]).map(|m| &m["stamp"]).collect();
    assert!(r["all_costmap_stamps"].as_array().unwrap().iter().all(|s| good.contains(&s)), "no map for a bad frame");
    let warning_lines: Vec<&serde_json::Value> =
        r["rosout"].as_array().unwrap().iter().filter(|l| l["name"] == "irl_costmap" && l["level"] == 30).collect();
    let (parameter_lines, frame_lines): (Vec<&serde_json::Value>, Vec<&serde_json::Value>) =
        warning_lines.iter().partition(|l| l["file"] == "src/node/parameter_services.rs");
    assert_eq!(parameter_lines.len(), 2, "{parameter_lines:?}");
    assert!(parameter_lines[0]["msg"].as_str().unwrap().starts_with("refused to set grid.resolution: "));
    assert_eq!(parameter_lines[1]["msg"], "refused to set trust_radius, threshold: parameter `threshold`: 1.5: must be in (0, 1]");
    // /rosout names where each was logged, not the logger's own file.
    for l in &frame_lines {
        assert!(l["file"] == "src/node/dds.rs" && l["line"].as_u64().unwrap() > 0, "{l}");
    }
    let warnings: Vec<&str> = frame_lines.iter().map(|l| l["msg"].as_str().unwrap()).collect();
    let (bad_frames, undecodable): (Vec<&str>, Vec<&str>) = warnings.iter().partition(|w| w.contains("dropped the frame stamped"));
    // Four bad frames about a diagnostics period apart, warnings at most one per 5 s: fewer
    // warnings than frames, the first one naming what was wrong.
    assert!((1..4).contains(&bad_frames.len()), "{warnings:?}");
    assert!(bad_frames[0].contains("lacks layer(s) [\"intensity\"]"), "{}", bad_frames[0]);
    // The peer stops sending undecodable bytes once it reads this warning.
    assert!(undecodable.len() == 1 && undecodable[0].contains("does not decode"), "{warnings:?}");
    assert!(grid_stderr.contains("[WARN]") && grid_stderr.contains("dropped the frame stamped"));
    let ours: Vec<&serde_json::Value> =
        r["diagnostics"].as_array().unwrap().iter().filter(|d| d["status"][0]["name"] == "irl_costmap: cost map pipeline").collect();
    let last = &ours.last().expect("diagnostics arrive")["status"][0]["values"];
    // Missing layer, short data, an infinity, 10^9 cells, each sent until counted, then the truncated
    // bytes until the node logged them (a best-effort reader may miss the first from a writer
    // it does not know yet): each counted once for every time it arrived.
    let bad: u64 = last["bad_frames_total"].as_str().unwrap().parse().unwrap();
    let sent = r["bad_sent"].as_u64().unwrap() + r["truncated_sent"].as_u64().unwrap();
    assert!((5..=sent).contains(&bad), "{last}: {sent} sent");
    assert_eq!(last["maps_published_total"], "6");
    // Where a frame's time went, by stage, within its arrival-to-publication latency.
    let with_maps =
        ours.iter().rev().map(|d| &d["status"][0]["values"]).find(|v| v["latency_ms_max"] != "n/a").expect("a period with maps");
    let stage = |key: &str| with_maps[key].as_str().unwrap().parse::<f64>().unwrap_or_else(|_| panic!("{key}: {with_maps}"));
    let max = stage("latency_ms_max");
    assert!(stage("forward_ms_p50") > 0.0, "{with_maps}");
    for key in ["decode_ms_p50", "features_ms_p50", "forward_ms_p50", "values_ms_p50", "publish_ms_p50"] {
        assert!((0.0..=max).contains(&stage(key)), "{key}: {with_maps}");
    }

    assert_eq!(last["model"], MODEL);
    // Sim time: with use_sim_time the diagnostics are stamped from the peer's /clock.
    let clock_last = r["clock_range"][1][0].as_i64().unwrap();
    for d in &ours {
        let sec = d["stamp"][0].as_i64().unwrap();
        assert!(sec == 0 || (1000..=clock_last).contains(&sec), "diagnostics stamp {sec} is not from /clock (1000..={clock_last})");
    }
    assert!(ours.iter().filter(|d| d["stamp"][0].as_i64().unwrap() >= 1000).count() >= 2);
    // Transient local: a subscriber that joins after the last frame ends on that map. (RustDDS
    // prunes acknowledged samples from a writer's history every 6 s, so a joiner within 6 s
    // may first get the maps before it, in order.)
    let late = r["late_joiner_stamps"].as_array().unwrap();
    assert_eq!(late.last(), Some(&raw["costmap"]["stamp"]));
    assert!(late.iter().all(|s| good.contains(&s)) && late.windows(2).all(|w| w[0] != w[1]), "{late:?}");

    // Parameters over rmw_cyclonedds's service mapping: listed, read, one set, one refused.
    let p = &r["parameters"];
    assert!(p["names"].as_array().unwrap().len() >= 20 && p["names"].as_array().unwrap().contains(&"grid.resolution".into()), "{p}");
    assert_eq!((p["model"].as_str(), p["trust_radius"].as_f64()), (Some(MODEL), Some(10.0)));
    assert_eq!(p["set"][0], serde_json::json!([true, ""]));
    assert_eq!(p["set"][1][0], false);
    assert!(p["set"][1][1].as_str().unwrap().contains("read only"), "{p}");
    assert_eq!(p["trust_radius_after"], 8.0);
    // set_parameters_atomically: one value out of range refuses the whole set, naming it.
    assert_eq!(p["atomic_refused"][0], false);
    assert!(p["atomic_refused"][1].as_str().unwrap().contains("threshold"), "{p}");
    assert_eq!(p["after_refused"], 8.0, "nothing of a refused set is applied");
    assert_eq!((&p["atomic_accepted"], &p["after_accepted"]), (&serde_json::json!([true, ""]), &serde_json::json!(9.0)));
    // publish_raw set while the node runs: the next frame's nav2_msgs/Costmap comes beside its
    // OccupancyGrid, cell for cell the same map on Nav2's scale (254 lethal, 255 unknown).
    assert_eq!(raw["set"][0], serde_json::json!([true, ""]));
    let (occupancy, nav2) = (map_bytes(&raw["costmap"]), map_bytes(&raw["raw"]));
    assert_eq!(
        (&raw["raw"]["stamp"], &raw["raw"]["layer"], &raw["raw"]["size"]),
        (&raw["costmap"]["stamp"], &"irl_costmap".into(), &serde_json::json!([200, 200]))
    );
    assert_eq!(nav2.len(), occupancy.len());
    for (&o, &n) in occupancy.iter().zip(&nav2) {
        match o as i8 {
            100 => assert_eq!(n, 254),
            -1 => assert_eq!(n, 255),
            v => assert!((n as f32 / 252.0 - v as f32 / 98.0).abs() <= 0.5 / 252.0 + 0.5 / 98.0 + 1e-6, "{v} published {n} raw"),
        }
    }
    assert!(occupancy.iter().any(|&o| o as i8 == 100) && occupancy.iter().any(|&o| (1..98).contains(&(o as i8))));

    // The point-cloud node places the clouds by the peer's latched /tf_static (a lidar 0.4 m
    // ahead, 1.9 m up, turned round), grids them itself, drops one whose frame has no transform
    // (saying so) and one with a bad point step, and goes on.
    assert!(
        points_stderr.contains("no transform from `os_sensor` to `base_link` (transforms held: base_link <- velodyne (static))"),
        "{points_stderr}"
    );
    assert!(
        points_stderr.contains("no odometry within 0.1 s of the cloud stamped 1990000000000 ns (odometry held from 2000000000000"),
        "{points_stderr}"
    );
    let points = &r["points"];
    assert_eq!(points["stamps"], serde_json::json!([[2000, 0], [2002, 0]]));
    assert_eq!(points["first"]["frame_id"], "base_link", "the cloud came in the lidar's frame, the map is the vehicle's");
    let wall = points["first"]["data_hex"].as_str().unwrap();
    // The wall 5 m ahead (x = 5..5.2 m, y = -3..3 m): row 100 (y = 0.125 m), column 120.
    assert_eq!(&wall[2 * (100 * 200 + 120)..2 * (100 * 200 + 120) + 2], "64", "the wall is lethal (100)");
    assert!(points_stderr.contains("does not fit in point_step 8"), "{points_stderr}");
}

/// `ros2 bag play --loop`, and one odometry message from 2038: a point-cloud drive replayed
/// twice in a row (the second pass stamped as the first, so time goes back), with one `/odom`
/// of the first pass stamped twelve years ahead. Before the time line, every odometry message
/// after the 2038 one was ignored as older (the clouds then found none and were dropped), and
/// the second pass's clouds were refused as out of order: no map after either. Now each is time
/// going back: the histories are cleared, and maps resume within a second.
#[test]
fn a_bag_played_twice_and_a_stamp_from_the_future_do_not_stop_the_maps() {
    use irl_costmap::bag::{BagWriter, Qos};
    use irl_costmap::msgs::nav_msgs::Odometry;
    use irl_costmap::msgs::sensor_msgs::PointCloud2;
    let dir = tempfile::tempdir().unwrap();
    let bag = points_bag(dir.path(), 3.0);
    let messages: Vec<_> = BagReader::open(&bag).unwrap().messages(&["/lidar/points", "/odom"]).map(Result::unwrap).collect();
    let looped = dir.path().join("looped");
    let mut writer = BagWriter::create(&looped).unwrap();
    let points = writer.add_topic::<PointCloud2>("/lidar/points", &[Qos::sensor_data(5)]).unwrap();
    let odom = writer.add_topic::<Odometry>("/odom", &[Qos::sensor_data(50)]).unwrap();
    let (first, last) = (messages[0].log_time, messages.last().unwrap().log_time);
    let mut pass_starts = Vec::new();
    for pass in 0..2u64 {
        let mut cloud_stamps = Vec::new();
        for (k, msg) in messages.iter().enumerate() {
            let at = msg.log_time + pass * (last - first + 100_000_000);
            if msg.topic() == "/lidar/points" {
                writer.write_serialized(points, at, &msg.data).unwrap();
                cloud_stamps.push(msg.header().unwrap().stamp);
            } else {
                writer.write_serialized(odom, at, &msg.data).unwrap();
            }
            if pass == 0 && k == messages.len() / 3 {
                let mut future = msg.decode::<Odometry>().unwrap();
                future.header.stamp.sec += 12 * 365 * 86_400;
                writer.write(odom, at, &future).unwrap();
            }
        }
        pass_starts.push(cloud_stamps[0]);
    }
    writer.finish().unwrap();
    let out = dir.path().join("out");
    let run = replay(&looped, &out, &["model:=manual", "input.kind:=point_cloud"]);
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(run.status.success(), "{stderr}");
    assert!(stderr.contains("time went back 2 times"), "{stderr}");
    // The maps in the order they were published: the second pass's start is where the stamps go back.
    let stamps: Vec<f64> = BagReader::open(&out)
        .unwrap()
        .messages(&["/irl_costmap/costmap"])
        .map(|m| m.unwrap().header().unwrap().stamp)
        .map(|t| t.sec as f64 + t.nanosec as f64 * 1e-9)
        .collect();
    let back = stamps.windows(2).position(|w| w[1] < w[0]).expect("maps of the second pass") + 1;
    let start = |k: usize| pass_starts[k].sec as f64 + pass_starts[k].nanosec as f64 * 1e-9;
    assert!(stamps[back] - start(1) < 1.0, "the second pass maps from {:.2} s, its clouds from {:.2} s", stamps[back], start(1));
    // And the first pass goes on past the future stamp: maps until its end.
    assert!(stamps[back - 1] > start(0) + 2.0, "the first pass's maps end at {:.2} s", stamps[back - 1]);
}

/// The same through DDS with sim time, as `ros2 bag play --loop --clock` plays it to a robot:
/// rclpy on Fast DDS sends a point-cloud drive twice in a row with `/clock` following the
/// clouds' stamps, and one `/odom` of the first pass stamped twelve years ahead. The node's
/// clock refuses the 2038 stamp (more than `input.max_stamp_ahead` ahead), and the second
/// pass is time going back: before the time line its clouds were refused as out of order and
/// no map came back; now the second pass maps from its first clouds on.
#[test]
fn the_node_maps_a_looped_bag_with_sim_time_and_refuses_a_stamp_from_the_future() {
    let dir = tempfile::tempdir().unwrap();
    let bag = points_bag(dir.path(), 2.0);
    let ns = NetNs::new("looped");
    let node_log = dir.path().join("node.log");
    let mut node_command = ns.command(NODE);
    node_command.args(["--ros-args", "-p", "model:=manual", "-p", "input.kind:=point_cloud", "-p", "use_sim_time:=true"]);
    let node = Running::spawn(node_command.env_remove("RMW_IMPLEMENTATION"), &node_log);
    let result = dir.path().join("peer.json");
    let peer = rclpy_peer(&ns, &["loop"], &bag, &result);
    drop(node);
    let node_stderr = std::fs::read_to_string(&node_log).unwrap();
    assert!(peer.status.success(), "peer failed:\n{}\nnode:\n{node_stderr}", String::from_utf8_lossy(&peer.stderr));
    let r: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&result).unwrap()).unwrap();
    let mapped =
        |pass: usize| -> Vec<bool> { r["passes"][pass].as_array().unwrap().iter().map(|c| c["mapped"].as_bool().unwrap()).collect() };
    let (first, second) = (mapped(0), mapped(1));
    assert!(first.iter().all(|&m| m), "every cloud of the first pass mapped, after the 2038 stamp too: {first:?}");
    // The clouds of the second pass's first second (10 Hz) map, and all the rest.
    assert!(second.iter().skip(1).all(|&m| m), "the second pass maps from its second cloud on: {second:?}\n{node_stderr}");
    assert!(node_stderr.contains("ignored odometry: a stamp") && node_stderr.contains("ahead of the clock"), "{node_stderr}");
    assert!(node_stderr.contains("time went back from"), "{node_stderr}");
}

/// Clouds as a lidar driver sends them from rclpy (best effort, SensorDataQoS's depth 5, 10 Hz,
/// nobody waiting for maps): every revolution is taken, and each is either mapped or counted
/// as dropped (replaced by a newer one before the model was free, a resend, bad).
#[test]
fn a_lidar_drivers_best_effort_clouds_are_each_mapped_or_counted() {
    let dir = tempfile::tempdir().unwrap();
    let bag = points_bag(dir.path(), 3.0);
    let ns = NetNs::new("driver");
    let node_log = dir.path().join("node.log");
    let mut node_command = ns.command(NODE);
    node_command.args(["--ros-args", "-p", "model:=manual", "-p", "input.kind:=point_cloud"]);
    let node = Running::spawn(node_command.env_remove("RMW_IMPLEMENTATION"), &node_log);
    let result = dir.path().join("peer.json");
    let peer = rclpy_peer(&ns, &["drive"], &bag, &result);
    drop(node);
    let node_stderr = std::fs::read_to_string(&node_log).unwrap();
    assert!(peer.status.success(), "peer failed:\n{}\nnode:\n{node_stderr}", String::from_utf8_lossy(&peer.stderr));
    let r: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&result).unwrap()).unwrap();
    let count = |key: &str| r["counts"][key].as_str().unwrap().parse::<u64>().unwrap();
    let sent = r["sent"].as_u64().unwrap();
    assert!(sent >= 25, "{r}");
    assert_eq!(count("frames_received_total"), sent, "every revolution taken on loopback: {r}");
    let accounted = count("maps_published_total")
        + count("dropped_frames_total")
        + count("duplicate_frames_total")
        + count("bad_frames_total")
        + count("queue_full_dropped_total");
    assert_eq!(accounted, sent, "each mapped or counted: {r}");
}

/// A managed node (`lifecycle:=true`) driven from real rclpy as Nav2's lifecycle manager drives
/// one: unconfigured at start (no subscriptions, no maps), a request its state does not offer
/// refused, configure opens the topics but maps nothing, activate maps, deactivate stops, cleanup
/// and shutdown end in finalized; each transition's two edges on `~/transition_event`; while
/// active, heartbeats on `/bond` that a Cyclone DDS listener (the lifecycle manager's side)
/// receives, and one that breaks the bond on deactivation.
#[test]
fn a_managed_node_follows_its_lifecycle_manager_and_keeps_the_bond_while_active() {
    let dir = tempfile::tempdir().unwrap();
    let bag = points_bag(dir.path(), 2.0);
    let ns = NetNs::new("lifecycle");
    let node_log = dir.path().join("node.log");
    let mut node_command = ns.command(NODE);
    node_command.args(["--ros-args", "-p", "lifecycle:=true", "-p", "model:=manual", "-p", "input.kind:=point_cloud"]);
    let node = Running::spawn(node_command.env_remove("RMW_IMPLEMENTATION"), &node_log);
    let bond_out = dir.path().join("bond.json");
    let bond_log = dir.path().join("bond.log");
    let mut bond = Running::spawn(
        ns.command("python3")
            .arg(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/peers/cyclone_peer.py"))
            .args(["bond", "--out"])
            .arg(&bond_out),
        &bond_log,
    );
    let result = dir.path().join("peer.json");
    let peer = rclpy_peer(&ns, &["lifecycle"], &bag, &result);
    let status = node.stop();
    let node_stderr = std::fs::read_to_string(&node_log).unwrap();
    assert!(peer.status.success(), "peer failed:\n{}\nnode:\n{node_stderr}", String::from_utf8_lossy(&peer.stderr));
    assert!(status.success(), "the node exits cleanly on SIGINT, finalized:\n{node_stderr}");
    let r: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&result).unwrap()).unwrap();

    let steps = r["steps"].as_array().unwrap();
    let step = |k: usize| (steps[k]["asked"].clone(), steps[k]["success"].clone(), steps[k]["state"].as_str().unwrap().to_string());
    let offered = |k: usize| steps[k]["offered"].clone();
    let mapped = |k: usize| steps[k]["cloud"]["mapped"].as_bool().unwrap();
    assert_eq!(step(0).2, "unconfigured");
    assert_eq!(offered(0), serde_json::json!(["configure", "shutdown"]));
    assert!(!mapped(0), "no map before configure");
    assert_eq!(step(1), (serde_json::json!("activate"), serde_json::json!(false), "unconfigured".into()), "refused: not offered");
    assert_eq!(step(2), (serde_json::json!(1), serde_json::json!(true), "inactive".into()), "configure by id");
    assert_eq!(offered(2), serde_json::json!(["cleanup", "activate", "shutdown"]));
    assert!(!mapped(2), "inactive: no map");
    assert_eq!(step(3), (serde_json::json!("activate"), serde_json::json!(true), "active".into()));
    assert!(mapped(3));
    assert_eq!(step(4).2, "inactive");
    assert!(!mapped(4), "deactivated: no map");
    assert_eq!(step(5).2, "unconfigured");
    assert_eq!((step(6).1, step(6).2), (serde_json::json!(true), "finalized".into()));
    assert_eq!(offered(6), serde_json::json!([]));

    // rcl_lifecycle's states and graph; each transition taken as two events.
    let states: Vec<&str> = r["available_states"].as_array().unwrap().iter().map(|s| s[1].as_str().unwrap()).collect();
    assert_eq!(states.len(), 11);
    assert_eq!(&states[..5], ["unknown", "unconfigured", "inactive", "active", "finalized"]);
    assert_eq!(r["graph"].as_array().unwrap().len(), 25);
    let events: Vec<(u64, String, String)> = r["events"]
        .as_array()
        .unwrap()
        .iter()
        .map(|e| (e[0].as_u64().unwrap(), e[2].as_str().unwrap().to_string(), e[3].as_str().unwrap().to_string()))
        .collect();
    let path: Vec<(u64, &str, &str)> = events.iter().map(|(id, a, b)| (*id, a.as_str(), b.as_str())).collect();
    assert_eq!(
        path,
        [
            (1, "unconfigured", "configuring"),
            (10, "configuring", "inactive"),
            (3, "inactive", "activating"),
            (30, "activating", "active"),
            (4, "active", "deactivating"),
            (40, "deactivating", "inactive"),
            (2, "inactive", "cleaningup"),
            (20, "cleaningup", "unconfigured"),
            (5, "unconfigured", "shuttingdown"),
            (50, "shuttingdown", "finalized"),
        ]
    );
    assert!(r["publishers"]["/bond"] == serde_json::json!(["bond/msg/Status"]), "{}", r["publishers"]);

    // The bond: heartbeats named after the node, one instance, Nav2's period and timeout, then
    // one that breaks it.
    let ended = bond.exits_within(std::time::Duration::from_secs(10));
    let bond_stderr = std::fs::read_to_string(&bond_log).unwrap();
    assert!(ended.is_some_and(|s| s.success()), "the listener ends when the bond breaks:\n{bond_stderr}\nnode:\n{node_stderr}");
    let b: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&bond_out).unwrap()).unwrap();
    let beats = b["heartbeats"].as_array().unwrap();
    let active: Vec<&serde_json::Value> = beats.iter().filter(|h| h["active"] == true).collect();
    assert!(active.len() >= 5, "a second and more active, heartbeats every 0.1 s: {} heard\n{node_stderr}", active.len());
    assert!(beats.iter().all(|h| h["id"] == "irl_costmap" && h["instance_id"] == beats[0]["instance_id"]), "{b}");
    assert!(active.iter().all(|h| h["heartbeat_period"].as_f64() == Some(0.1f32 as f64) && h["heartbeat_timeout"] == 4.0), "{b}");
    assert_eq!(b["broken"], true, "deactivation breaks the bond: {b}");
    assert!(node_stderr.contains("refused: no transition `activate` from unconfigured"), "{node_stderr}");
}

/// `input.kind: point_cloud` accumulates clouds with `/odom` exactly as the simulator's
/// `/lidar/grid` does: replaying a drive's clouds gives the maps of replaying its grids.
#[test]
fn replayed_point_clouds_accumulate_into_the_simulators_grids() {
    let dir = tempfile::tempdir().unwrap();
    let bag = &points_bag(dir.path(), 4.0);
    let replay_as = |kind: &str| {
        let out = dir.path().join(kind);
        let run = replay(bag, &out, &[&format!("model:={MODEL}"), &format!("input.kind:={kind}")]);
        assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
        replayed_maps(&out)
    };
    let (grids, clouds) = (replay_as("grid_map"), replay_as("point_cloud"));
    assert_eq!(grids.len(), 40);
    assert_eq!(grids.keys().collect::<Vec<_>>(), clouds.keys().collect::<Vec<_>>(), "a map for every frame, at its stamp");
    for (stamp, grid_map) in &grids {
        let cloud_map = &clouds[stamp];
        // Points that fall on a cell boundary may land on either side after the odometry's
        // round trip (f64 in the message, f32 here): allow a few cells in a thousand.
        let differ = grid_map.data.iter().zip(&cloud_map.data).filter(|(a, b)| a != b).count();
        assert!(differ * 1000 < grid_map.data.len() * 3, "{stamp:?}: {differ} of {} cells differ", grid_map.data.len());
    }
}

/// A node whose inference thread ends (only a bug can end it: here a fail point, which test
/// builds compile in) says why and exits with an error instead of looking alive, so that a
/// launch file's respawn restarts it.
#[test]
fn the_node_exits_with_an_error_when_its_inference_thread_ends() {
    let dir = tempfile::tempdir().unwrap();
    let ns = NetNs::new("ended");
    let log = dir.path().join("node.log");
    let mut node = Running::spawn(ns.command(NODE).args(["--ros-args", "-p", "model:=manual"]).env("FAILPOINTS", "inference=panic"), &log);
    // Frames until the node is gone: the first it maps ends the thread.
    let peer = ns
        .command("python3")
        .arg(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/peers/cyclone_peer.py"))
        .args(["bench", "--rate", "10", "--seconds", "3", "--bag"])
        .arg(sample_bag())
        .arg("--out")
        .arg(dir.path().join("peer.json"))
        .output()
        .expect("python3 with cyclonedds");
    assert!(peer.status.success(), "{}", String::from_utf8_lossy(&peer.stderr));
    let status = node.exits_within(std::time::Duration::from_secs(10));
    let stderr = std::fs::read_to_string(&log).unwrap();
    assert_eq!(status.and_then(|s| s.code()), Some(1), "{stderr}");
    assert!(stderr.contains("the inference thread ended (panicked: "), "{stderr}");
    assert!(stderr.contains("no cost maps can be published any more"), "{stderr}");
}

/// The node against the Cyclone DDS peer's `bench` (frames at `rate` for `seconds`), with
/// the fail points `failpoints`: the peer's result and the node's log.
fn bench_with_failpoints(name: &str, failpoints: &str, rate: u32, seconds: u32) -> (serde_json::Value, String) {
    let dir = tempfile::tempdir().unwrap();
    let ns = NetNs::new(name);
    let log = dir.path().join("node.log");
    let params = ["--ros-args", "-p", "model:=manual", "-p", "diagnostics_period:=0.5"];
    let node = Running::spawn(ns.command(NODE).args(params).env("FAILPOINTS", failpoints), &log);
    let result = peer_bench(&ns, rate, seconds);
    drop(node);
    (result, std::fs::read_to_string(&log).unwrap())
}

/// The Cyclone DDS peer's `bench` in `ns` against the node running there: its result.
fn peer_bench(ns: &NetNs, rate: u32, seconds: u32) -> serde_json::Value {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("peer.json");
    let peer = ns
        .command("python3")
        .arg(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/peers/cyclone_peer.py"))
        .args(["bench", "--rate", &rate.to_string(), "--seconds", &seconds.to_string(), "--bag"])
        .arg(sample_bag())
        .arg("--out")
        .arg(&out)
        .output()
        .expect("python3 with cyclonedds");
    assert!(peer.status.success(), "{}", String::from_utf8_lossy(&peer.stderr));
    serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap()
}

/// A stalled inference (a fail point holds every frame 4 s) leaves the last map latched and
/// looking current: `/diagnostics` turns to ERROR within two periods and the log says why.
/// Before the watchdog it stayed at WARN ("frames dropped").
#[test]
fn a_stalled_inference_turns_the_diagnostics_to_error() {
    let (result, stderr) = bench_with_failpoints("stalled", "inference=sleep(4000)", 10, 3);
    let status = result["node_status"].as_array().unwrap();
    let stalled = status.iter().any(|s| s[0] == 2 && s[1].as_str().unwrap().starts_with("inference stalled"));
    assert!(stalled, "{status:?}");
    assert!(stderr.contains("inference stalled: one frame held"), "{stderr}");
}

/// Input faster than the node makes features (a fail point holds each frame 100 ms on the
/// features thread against 50 frames a second) is counted, not lost: the DDS thread takes
/// every frame and hands it on, and what finds the queue full is dropped and reported. When
/// the features were made on the DDS thread, its reader of depth 1 was overwritten while it
/// worked: with the fail point there, the frames arriving meanwhile vanished uncounted.
#[test]
fn input_the_node_cannot_keep_up_with_is_counted_not_lost() {
    let (result, stderr) = bench_with_failpoints("flood", "features=sleep(100)", 50, 5);
    let sent = result["sent"].as_u64().unwrap();
    let last = result["node_status"].as_array().unwrap().last().expect("diagnostics").clone();
    let total = |key: &str| last[2][key].as_str().unwrap().parse::<u64>().unwrap();
    let received = total("frames_received_total");
    assert!(received * 10 >= sent * 9, "{received} of {sent} frames taken from DDS: {last}");
    assert!(total("queue_full_dropped_total") > 0, "the queue filled and said so: {last}");
    assert!(stderr.contains("the features thread is behind"), "{stderr}");
}

/// A stranger's DATA_FRAG declares the size of the sample it opens, and RustDDS 0.15.1 allocated
/// and zeroed that size before any data arrived: six forged fragments declaring 512 MiB and
/// eight declaring 60 MiB, to the node's discovery reader, raised its peak resident memory from
/// 16 MB to 0.5-1.5 GB (three runs; not every datagram is taken). With the patch (docs/decisions/0017) samples over 64 MiB are refused and all
/// assembly buffers together hold at most 256 MiB; the node goes on mapping.
#[test]
fn forged_fragments_cannot_make_the_node_allocate_what_they_declare() {
    let dir = tempfile::tempdir().unwrap();
    let ns = NetNs::new("forged");
    let log = dir.path().join("node.log");
    let mut node = Running::spawn(ns.command(NODE).args(["--ros-args", "-p", "model:=manual"]), &log);
    std::thread::sleep(std::time::Duration::from_secs(2));
    let before = memory_mib(node.pid(), "VmRSS");
    let forger = ns
        .command("python3")
        .arg(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/peers/forge_datafrag.py"))
        .args(["--sizes", &format!("{}x6", 512 << 20), &format!("{}x8", 60 << 20)])
        .output()
        .expect("python3");
    assert!(forger.status.success(), "{}", String::from_utf8_lossy(&forger.stderr));
    std::thread::sleep(std::time::Duration::from_millis(500));
    let peak = memory_mib(node.pid(), "VmHWM");
    let stderr = std::fs::read_to_string(&log).unwrap();
    assert!(peak - before < 300.0, "resident memory {before:.0} -> peak {peak:.0} MiB\n{stderr}");
    assert!(node.exits_within(std::time::Duration::from_millis(100)).is_none(), "{stderr}");
    // Still a node: it maps what a peer sends.
    let result = peer_bench(&ns, 10, 2);
    assert!(result["received"].as_u64().unwrap() > 0, "{result}");
}

/// A ROS 2 user's rclpy on Fast DDS (rmw_fastrtps_cpp, ROS 2's default RMW) against the
/// point-cloud node: the node in rclpy's graph with its topics and types; every parameter
/// listed, read, described and typed through rclpy's parameter client; output parameters set
/// while it runs take effect on the next map, the others are refused with a reason; each map
/// (received with Nav2's StaticLayer QoS) equals `replay`'s with the same parameters; a late
/// joiner gets the last map; diagnostics follow `/clock`; the change is on `/rosout`.
#[test]
fn the_node_serves_rclpy_on_fast_dds() {
    use irl_costmap::node::{configure, ros_args};
    let dir = tempfile::tempdir().unwrap();
    let bag = points_bag(dir.path(), 1.0);
    // A network of all twelve channels: the surface channels gridded from point clouds too.
    let model = surface_model(dir.path());
    let params = [format!("model:={model}"), "input.kind:=point_cloud".into(), "use_sim_time:=true".into()];
    let replay_with = |name: &str, extra: &[&str]| {
        let out = dir.path().join(name);
        let all: Vec<&str> = params.iter().map(String::as_str).chain(extra.iter().copied()).collect();
        let run = replay(&bag, &out, &all);
        assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
        replayed_maps(&out)
    };
    let (before, after) = (replay_with("before", &[]), replay_with("after", &["threshold:=0.3", "trinary:=true"]));

    let ns = NetNs::new("rclpy");
    let node_log = dir.path().join("node.log");
    let mut node_command = ns.command(NODE);
    node_command.arg("--ros-args").env_remove("RMW_IMPLEMENTATION");
    for p in &params {
        node_command.args(["-p", p]);
    }
    let node = Running::spawn(&mut node_command, &node_log);
    let result = dir.path().join("peer.json");
    let peer = rclpy_peer(&ns, &["check", "--frames", "5"], &bag, &result);
    let status = node.stop();
    let node_stderr = std::fs::read_to_string(&node_log).unwrap();
    assert!(peer.status.success(), "peer failed:\n{}\nnode:\n{node_stderr}", String::from_utf8_lossy(&peer.stderr));
    assert!(status.success(), "the node exits cleanly on SIGINT:\n{node_stderr}");
    let r: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&result).unwrap()).unwrap();

    // The graph as rclpy sees it.
    let graph = &r["graph"];
    assert!(graph["nodes"].as_array().unwrap().contains(&serde_json::json!(["irl_costmap", "/"])), "{graph}");
    let types = |side: &str, topic: &str| graph[side][topic].clone();
    assert_eq!(types("publishers", "/irl_costmap/costmap"), serde_json::json!(["nav_msgs/msg/OccupancyGrid"]));
    assert_eq!(types("publishers", "/irl_costmap/costmap_raw"), serde_json::json!(["nav2_msgs/msg/Costmap"]));
    assert_eq!(types("publishers", "/diagnostics"), serde_json::json!(["diagnostic_msgs/msg/DiagnosticArray"]));
    assert_eq!(types("publishers", "/rosout"), serde_json::json!(["rcl_interfaces/msg/Log"]));
    assert_eq!(types("subscriptions", "/lidar/points"), serde_json::json!(["sensor_msgs/msg/PointCloud2"]));
    assert_eq!(types("subscriptions", "/odom"), serde_json::json!(["nav_msgs/msg/Odometry"]));
    assert_eq!(types("subscriptions", "/clock"), serde_json::json!(["rosgraph_msgs/msg/Clock"]));
    // One type on /clock over the whole graph, the client library's own reader included (before
    // decision 19 it was typed builtin_interfaces/msg/Time, and `ros2 bag record -a` skipped
    // /clock for having two types).
    assert_eq!(types("topics", "/clock"), serde_json::json!(["rosgraph_msgs/msg/Clock"]));

    // Every parameter the node runs with, as the library's table has it, and its description.
    let line = format!("n --ros-args {}", params.iter().map(|p| format!("-p {p}")).collect::<Vec<_>>().join(" "));
    let (_, ros) = ros_args::split(line.split_whitespace().map(Into::into)).unwrap();
    let table = configure(&ros, &irl_costmap::device()).unwrap().parameters;
    let listed = r["parameters"].as_object().unwrap();
    assert_eq!(listed.keys().map(String::as_str).collect::<Vec<_>>(), table.names().collect::<Vec<_>>());
    assert_eq!(listed["model"]["value"], model.as_str());
    assert_eq!(listed["input.kind"]["value"], "point_cloud");
    assert_eq!((listed["grid.rows"]["value"].as_u64(), listed["grid.rows"]["type"].as_u64()), (Some(200), Some(2)));
    assert_eq!(listed["trust_radius"]["value"], 10.0);
    assert!(listed.values().all(|p| !p["description"].as_str().unwrap().is_empty()));
    let tunable: Vec<&str> = listed.iter().filter(|(_, p)| p["read_only"] == false).map(|(n, _)| n.as_str()).collect();
    assert_eq!(tunable, ["footprint_radius", "free_level", "non_finite_cost", "publish_raw", "threshold", "trinary", "trust_radius"]);
    let set = &r["parameters_set"];
    assert_eq!(set["accepted"], serde_json::json!([[true, ""], [true, ""]]));
    let refused: Vec<&str> = set["refused"].as_array().unwrap().iter().map(|o| o[1].as_str().unwrap()).collect();
    assert!(set["refused"].as_array().unwrap().iter().all(|o| o[0] == false));
    assert!(refused[0].contains("`model` is read only"), "{refused:?}");
    assert!(refused[1].contains("of type double, not integer"), "{refused:?}");
    assert!(refused[2].contains("trust_radius") && refused[2].contains("non-negative"), "{refused:?}");
    assert_eq!(set["threshold_after"], 0.3);
    // Each accepted change is announced on /parameter_events, stamped from the /clock of the
    // five frames before it; the refused ones are not.
    let events = r["parameter_events"].as_array().unwrap();
    let changed: Vec<&serde_json::Value> = events.iter().map(|e| &e["changed"]).collect();
    assert_eq!(changed, [&serde_json::json!([["threshold", 0.3]]), &serde_json::json!([["trinary", true]])], "{events:?}");
    let clock_stamps = &r["clock_stamps"].as_array().unwrap()[..5];
    assert!(events.iter().all(|e| clock_stamps.contains(&e["stamp"]) && e["new"] == 0 && e["deleted"] == 0), "{events:?}");

    // Maps: replay's with the parameters of the moment, the last one after the change.
    let maps = r["costmaps"].as_array().unwrap();
    assert_eq!(maps.len(), 6);
    for (k, m) in maps.iter().enumerate() {
        let stamp = (m["stamp"][0].as_i64().unwrap() as i32, m["stamp"][1].as_u64().unwrap() as u32);
        let data: Vec<i8> = map_bytes(m).into_iter().map(|b| b as i8).collect();
        assert_eq!(m["frame_id"], before[&stamp].header.frame_id.as_str());
        let want = if k < 5 { &before[&stamp] } else { &after[&stamp] };
        assert_eq!(data, want.data, "map {k} ({stamp:?}) equals replay's");
        if k == 5 {
            assert_ne!(data, before[&stamp].data, "the change shows in the map");
        }
    }
    assert_eq!(r["late_joiner_stamps"].as_array().unwrap().last(), Some(&maps[5]["stamp"]));
    let ours: Vec<&serde_json::Value> =
        r["diagnostics"].as_array().unwrap().iter().filter(|d| d["status"][0]["name"] == "irl_costmap: cost map pipeline").collect();
    assert!(ours.iter().any(|d| d["stamp"][0].as_i64().unwrap() >= 1_700_000_000), "stamped from /clock: {ours:?}");
    // The peer sends each cloud (after its odometry) until its map comes back: a resend that
    // reached the node was dropped as one (counted, no map), a cloud whose odometry was lost
    // on the way refused for it; so six frames made it, and the maps are replay's.
    let last =
        &ours.iter().rfind(|d| d["status"][0]["values"]["maps_published_total"] == "6").expect("6 maps counted")["status"][0]["values"];
    let count = |key: &str| last[key].as_str().unwrap().parse::<u64>().unwrap();
    assert_eq!(count("frames_received_total"), 6, "{last}");
    assert!(
        count("duplicate_frames_total") + count("bad_frames_total") <= r["sends"].as_u64().unwrap() - 6,
        "{last}, {} sends",
        r["sends"]
    );
    assert!(count("bad_frames_total") == 0 || last["last_bad_frame"].as_str().unwrap().contains("no odometry"), "{last}");
    let logged: Vec<&serde_json::Value> = r["rosout"].as_array().unwrap().iter().filter(|l| l["name"] == "irl_costmap").collect();
    assert!(
        logged.iter().any(|l| l["msg"] == "parameters set: threshold = 0.3" && l["file"] == "src/node/parameter_services.rs"),
        "{logged:?}"
    );
}

/// What the shipped model publishes on the sample drives, against their ground truth: over the
/// observed cells between the footprint (2 m) and 15 m, the share of the truly lethal ones
/// published lethal and of the truly free ones published lethal, and the free ones' median.
#[test]
fn the_shipped_model_on_the_sample_drives_is_bounded_against_their_ground_truth() {
    use irl_costmap::grid::{channel, FeatureGrid};
    let dir = tempfile::tempdir().unwrap();
    let (mut lethal, mut free, mut free_values) = ((0usize, 0usize), (0usize, 0usize), Vec::new());
    let bags = std::fs::read_dir(concat!(env!("CARGO_MANIFEST_DIR"), "/bags")).unwrap();
    for bag in bags.map(|b| b.unwrap().path()) {
        let out = dir.path().join(bag.file_name().unwrap());
        let run = replay(&bag, &out, &[&format!("model:={MODEL}")]);
        assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
        let maps = replayed_maps(&out);
        let reader = BagReader::open(&bag).unwrap();
        let mut grids = BTreeMap::new();
        for msg in reader.messages(&["/lidar/grid", "/ground_truth/cost"]) {
            let msg = msg.unwrap();
            if msg.topic() == "/lidar/grid" {
                let grid = FeatureGrid::from_grid_map(&msg.decode().unwrap(), &[channel::OBSERVED]).unwrap();
                grids.insert((grid.header.stamp.sec, grid.header.stamp.nanosec), grid);
            } else {
                let truth: OccupancyGrid = msg.decode().unwrap();
                let stamp = (truth.header.stamp.sec, truth.header.stamp.nanosec);
                let (grid, map) = (&grids[&stamp], &maps[&stamp]);
                for k in 0..truth.data.len() {
                    let (x, y) = grid.spec.center_of(k);
                    let r = x.hypot(y);
                    if grid.channel(channel::OBSERVED)[k] == 0.0 || !(2.0..15.0).contains(&r) {
                        continue;
                    }
                    let published = map.data[k];
                    match truth.data[k] {
                        100 => lethal = (lethal.0 + (published == 100) as usize, lethal.1 + 1),
                        0 => {
                            free = (free.0 + (published == 100) as usize, free.1 + 1);
                            free_values.push(published);
                        }
                        _ => {}
                    }
                }
            }
        }
    }
    free_values.sort();
    let (lethal_share, free_share) = (lethal.0 as f64 / lethal.1 as f64, free.0 as f64 / free.1 as f64);
    let median = free_values[free_values.len() / 2];
    eprintln!(
        "truly lethal {} cells, {:.3} lethal; truly free {} cells, {:.3} lethal, median {median}",
        lethal.1, lethal_share, free.1, free_share
    );
    assert!(lethal.1 > 40_000 && free.1 > 400_000, "{lethal:?} {free:?}");
    // Measured at 9d5835c: 94.6 % of 48,694 truly lethal cells, 7.7 % of 520,804 truly free
    // ones, their median 0. The bounds leave room for a retrained model, not for a broken one.
    assert!(lethal_share >= 0.90, "{:.1} % of the truly lethal cells published lethal", 100.0 * lethal_share);
    assert!(free_share <= 0.12, "{:.1} % of the truly free cells published lethal", 100.0 * free_share);
    assert!(median <= 5, "the truly free cells' median value is {median}");
}
