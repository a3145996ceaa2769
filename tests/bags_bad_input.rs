//! Bad bags give errors that name the file, the topic and the problem, and the messages
//! before the damage are still read.

use irl_costmap::bag::{BagError, BagReader, BagWriter, Qos};
use irl_costmap::msgs::nav_msgs::{OccupancyGrid, Odometry};
use irl_costmap::msgs::rosgraph_msgs::Clock;
use std::path::{Path, PathBuf};

const FRAMES: usize = 80;

/// A bag of `FRAMES` 200x200 occupancy grids (four MCAP chunks) plus a clock.
fn write_bag(dir: &Path) -> PathBuf {
    let bag = dir.join("bag");
    let mut writer = BagWriter::create(&bag).unwrap();
    let grids = writer.add_topic::<OccupancyGrid>("/map", &[Qos::latched()]).unwrap();
    let clock = writer.add_topic::<Clock>("/clock", &[Qos::reliable(10)]).unwrap();
    for k in 0..FRAMES {
        let grid = OccupancyGrid { data: grid_data(k), ..Default::default() };
        writer.write(grids, k as u64 * 100, &grid).unwrap();
        writer.write(clock, k as u64 * 100, &Clock::default()).unwrap();
    }
    writer.finish().unwrap();
    bag
}

/// Pseudo-random cells, so chunks do not compress to nothing.
fn grid_data(frame: usize) -> Vec<i8> {
    (0..40_000u32).map(|c| ((c.wrapping_mul(2654435761) >> 7) ^ frame as u32) as i8).collect()
}

fn mcap_file(bag: &Path) -> PathBuf {
    BagReader::open(bag).unwrap().files()[0].clone()
}

#[test]
fn truncated_mcap_yields_the_messages_before_the_cut_then_an_error() {
    let dir = tempfile::tempdir().unwrap();
    let bag = write_bag(dir.path());
    let file = mcap_file(&bag);
    let bytes = std::fs::read(&file).unwrap();
    std::fs::write(&file, &bytes[..bytes.len() * 8 / 10]).unwrap();

    let items: Vec<_> = BagReader::open(&bag).unwrap().messages(&["/map"]).collect();
    let read = items.iter().filter(|m| m.is_ok()).count();
    assert!(read > 0 && read < FRAMES, "{read} grids before the cut");
    let err = items.last().unwrap().as_ref().unwrap_err();
    assert!(matches!(err, BagError::Mcap { source: mcap::McapError::UnexpectedEof, .. }), "{err}");
    let text = err.to_string();
    assert!(text.contains("bag_0.mcap") && text.contains("ended in the middle of a record"), "{text}");
}

#[test]
fn corrupt_chunk_is_reported_with_its_file_and_offset() {
    let dir = tempfile::tempdir().unwrap();
    let bag = write_bag(dir.path());
    let file = mcap_file(&bag);
    let mut bytes = std::fs::read(&file).unwrap();
    let middle = bytes.len() * 8 / 10;
    for b in &mut bytes[middle..middle + 64] {
        *b ^= 0x5a;
    }
    std::fs::write(&file, &bytes).unwrap();

    let items: Vec<_> = BagReader::open(&bag).unwrap().messages(&[]).collect();
    let errors: Vec<_> = items.iter().filter_map(|m| m.as_ref().err()).collect();
    assert_eq!(errors.len(), 1, "one error, then the stream ends");
    let BagError::Mcap { offset, messages, .. } = errors[0] else { panic!("{}", errors[0]) };
    assert!(*offset > 0 && *messages > 0, "{}", errors[0]);
    // Every message yielded comes from an intact chunk, so it decodes to what was written.
    let good: Vec<_> = items.iter().filter_map(|m| m.as_ref().ok()).filter(|m| m.topic() == "/map").collect();
    assert!(!good.is_empty() && good.len() < FRAMES, "{} grids from the intact chunk", good.len());
    for (k, msg) in good.iter().enumerate() {
        assert_eq!(msg.decode::<OccupancyGrid>().unwrap().data, grid_data(k));
    }
}

#[test]
fn metadata_listing_a_missing_file_is_an_error() {
    let dir = tempfile::tempdir().unwrap();
    let bag = write_bag(dir.path());
    let meta = bag.join("metadata.yaml");
    let text = std::fs::read_to_string(&meta).unwrap();
    std::fs::write(&meta, text.replace("- bag_0.mcap", "- bag_0.mcap\n  - bag_1.mcap")).unwrap();
    let err = BagReader::open(&bag).unwrap_err();
    assert!(matches!(&err, BagError::MissingFile { file, .. } if file == "bag_1.mcap"), "{err}");
    assert!(err.to_string().contains("lists `bag_1.mcap`, which does not exist"));
}

#[test]
fn unparsable_or_foreign_metadata_is_an_error() {
    let dir = tempfile::tempdir().unwrap();
    let bag = write_bag(dir.path());
    let meta = bag.join("metadata.yaml");
    let text = std::fs::read_to_string(&meta).unwrap();
    std::fs::write(&meta, text.replace("storage_identifier: mcap", "storage_identifier: sqlite3")).unwrap();
    assert!(BagReader::open(&bag).unwrap_err().to_string().contains("storage `sqlite3`"));
    std::fs::write(&meta, "rosbag2_bagfile_information: [1, 2").unwrap();
    assert!(matches!(BagReader::open(&bag), Err(BagError::Metadata { .. })));
    assert!(matches!(BagReader::open(dir.path().join("nowhere")), Err(BagError::Io { .. })));
}

#[test]
fn schema_that_does_not_match_the_expected_type_is_an_error() {
    let dir = tempfile::tempdir().unwrap();
    let bag = write_bag(dir.path());
    let msg = BagReader::open(&bag).unwrap().messages(&["/map"]).next().unwrap().unwrap();
    let err = msg.decode::<Odometry>().unwrap_err();
    assert!(
        err.to_string().contains("topic /map has type nav_msgs/msg/OccupancyGrid (cdr encoded), expected nav_msgs/msg/Odometry"),
        "{err}"
    );
}

#[test]
fn payload_that_does_not_match_its_schema_names_topic_and_message() {
    let dir = tempfile::tempdir().unwrap();
    let bag = write_bag(dir.path());
    let mut msg = BagReader::open(&bag).unwrap().messages(&["/map"]).nth(3).unwrap().unwrap();
    msg.data.truncate(60);
    let err = msg.decode::<OccupancyGrid>().unwrap_err();
    assert!(matches!(err, BagError::Decode { index: 6, .. }), "{err}");
    assert!(err.to_string().contains("topic /map, message #6 (log time 300 ns)"), "{err}");
}

#[test]
fn existing_bags_are_never_overwritten() {
    let dir = tempfile::tempdir().unwrap();
    let bag = write_bag(dir.path());
    assert!(matches!(BagWriter::create(&bag), Err(BagError::Exists { .. })));
}
