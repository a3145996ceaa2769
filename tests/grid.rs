//! The gridding and the GridMap convention, against hand-computed cells.

use irl_costmap::grid::{channel, grid_points, point_cloud, FeatureGrid, GridError, GridSpec, CHANNELS};
use irl_costmap::msgs::grid_map_msgs::GridMap;
use irl_costmap::msgs::sensor_msgs::{PointCloud2, PointField};
use irl_costmap::msgs::std_msgs::Header;

fn header() -> Header {
    Header { frame_id: "base_link".into(), ..Default::default() }
}

/// 4 x 4 cells of 1 m: origin (-2, -2), so x = 0.5 is column 2 and y = -1.5 is row 0.
const SPEC: GridSpec = GridSpec { rows: 4, cols: 4, resolution: 1.0 };

fn sample_points() -> Vec<[f32; 4]> {
    vec![
        [0.5, 0.5, 1.0, 10.0],
        [0.7, 0.2, 0.2, 20.0],
        [0.9, 0.9, 0.6, 30.0],
        [-1.5, 1.9, 0.3, 5.0],
        [2.0, 0.0, 9.0, 1.0],      // x = 2 is past the last column
        [f32::NAN, 0.0, 9.0, 1.0], // NaN points are skipped
        [0.5, 0.5, f32::NAN, 1.0],
    ]
}

fn cell(grid: &FeatureGrid, row: usize, col: usize) -> Vec<f32> {
    (0..CHANNELS.len()).map(|c| grid.channel(c)[row * grid.spec.cols + col]).collect()
}

#[test]
fn gridding_matches_hand_computed_cells() {
    let grid = grid_points(&point_cloud(header(), &sample_points()), SPEC, 0.0, 2.0).unwrap();
    let c = cell(&grid, 2, 2);
    // A lone revolution is seen now: recency 1. Its three heights lie 0.4 m apart, more than
    // the 0.3 m that splits returns this near: three intervals, the top one the surface with
    // 0.4 m free below it.
    let expect = [1.0, 0.2, 0.6, 0.8, 4f32.ln(), 20.0, 1.0, 1.0, 1.0, 0.0, 4.0, 0.4];
    for (k, (got, want)) in c.iter().zip(expect).enumerate() {
        assert!((got - want).abs() < 1e-6, "channel {}: {got} != {want}", CHANNELS[k]);
    }
    assert_eq!(cell(&grid, 3, 0), [0.3, 0.3, 0.3, 0.0, 2f32.ln(), 5.0, 1.0, 1.0, 0.3, 0.0, 4.0, 0.0]);
    let observed: f32 = grid.channel(channel::OBSERVED).iter().sum();
    assert_eq!(observed, 2.0, "only two cells saw points");
    assert_eq!(cell(&grid, 0, 0), [0.0; CHANNELS.len()], "empty cells are all zero");
    assert_eq!(grid.header.frame_id, "base_link");
}

#[test]
fn heights_are_relative_to_the_ground_plane() {
    let grid = grid_points(&point_cloud(header(), &sample_points()), SPEC, -1.5, 2.0).unwrap();
    assert!((cell(&grid, 3, 0)[channel::MAX_Z] - 1.8).abs() < 1e-6);
    assert!((cell(&grid, 2, 2)[channel::RANGE_Z] - 0.8).abs() < 1e-6, "ranges do not move");
}

/// The same points in an unusual layout: big endian, fields shuffled, float64 intensity, a
/// padded point step, two rows with padded row steps.
fn unusual_cloud(points: &[[f32; 4]]) -> PointCloud2 {
    let f = |name: &str, offset, datatype| PointField { name: name.into(), offset, datatype, count: 1 };
    let (point_step, width) = (28u32, points.len().div_ceil(2) as u32);
    let row_step = point_step * width + 5;
    let mut data = vec![0u8; (row_step * 2) as usize];
    for (k, p) in points.iter().enumerate() {
        let base = (k / width as usize) * row_step as usize + (k % width as usize) * point_step as usize;
        data[base..base + 8].copy_from_slice(&(p[3] as f64).to_be_bytes());
        data[base + 12..base + 16].copy_from_slice(&p[2].to_be_bytes());
        data[base + 16..base + 20].copy_from_slice(&p[0].to_be_bytes());
        data[base + 20..base + 24].copy_from_slice(&p[1].to_be_bytes());
    }
    PointCloud2 {
        header: header(),
        height: 2,
        width,
        fields: vec![
            f("intensity", 0, PointField::FLOAT64),
            f("z", 12, PointField::FLOAT32),
            f("x", 16, PointField::FLOAT32),
            f("y", 20, PointField::FLOAT32),
        ],
        is_bigendian: true,
        point_step,
        row_step,
        data,
        is_dense: false,
    }
}

#[test]
fn any_field_order_step_and_byte_order_grid_the_same() {
    let mut points = sample_points();
    points.push([0.1, 0.1, 0.4, 7.0]); // an even count fills both rows
    let plain = grid_points(&point_cloud(header(), &points), SPEC, 0.0, 2.0).unwrap();
    let unusual = grid_points(&unusual_cloud(&points), SPEC, 0.0, 2.0).unwrap();
    assert_eq!(plain, unusual);
}

#[test]
fn clouds_without_z_or_with_short_data_are_errors() {
    let mut cloud = point_cloud(header(), &sample_points());
    cloud.fields.retain(|f| f.name != "z");
    assert_eq!(grid_points(&cloud, SPEC, 0.0, 2.0).unwrap_err(), GridError::MissingField("z", "x, y, intensity".into()));

    let mut cloud = point_cloud(header(), &sample_points());
    cloud.width += 1;
    let err = grid_points(&cloud, SPEC, 0.0, 2.0).unwrap_err();
    assert!(matches!(err, GridError::BadStep { .. }), "{err}");
    cloud.row_step += 16;
    let err = grid_points(&cloud, SPEC, 0.0, 2.0).unwrap_err();
    assert_eq!(err, GridError::ShortData { width: 8, height: 1, needed: 128, len: 112 });
    assert!(err.to_string().contains("declares 8 x 1 points"), "{err}");

    let mut cloud = point_cloud(header(), &sample_points());
    cloud.point_step = 14; // the intensity float at 12 no longer fits
    assert!(matches!(grid_points(&cloud, SPEC, 0.0, 2.0), Err(GridError::FieldOutsidePoint { .. })));
}

/// Features whose every value tells its channel and cell apart.
fn distinct_features(spec: GridSpec) -> FeatureGrid {
    let mut grid = FeatureGrid::empty(header(), spec);
    for (k, v) in grid.data.iter_mut().enumerate() {
        *v = k as f32 * 0.5 - 3.0;
    }
    grid
}

#[test]
fn grid_map_uses_the_grid_map_index_convention() {
    // 2 rows (y) x 3 columns (x).
    let spec = GridSpec { rows: 2, cols: 3, resolution: 0.5 };
    let grid = distinct_features(spec);
    let msg = grid.to_grid_map();
    assert_eq!((msg.info.length_x, msg.info.length_y), (1.5, 1.0));
    assert_eq!(msg.layers, CHANNELS);
    let layer = &msg.data[channel::MAX_Z];
    assert_eq!(layer.layout.dim[0].label, "column_index");
    assert_eq!((layer.layout.dim[0].size, layer.layout.dim[1].size), (2, 3));
    let ours = grid.channel(channel::MAX_Z);
    // grid_map index (0, 0), stored first, is the +x/+y corner: our row 1, column 2.
    assert_eq!(layer.data[0], ours[3 + 2]);
    // The first index runs toward -x: storage 1 is our row 1, column 1.
    assert_eq!(layer.data[1], ours[3 + 1]);
    // The second index (the outer one, column-major) runs toward -y: storage 3 is row 0, column 2.
    assert_eq!(layer.data[3], ours[2]);
    // Our cell (0, 0), the -x/-y corner, is stored last.
    assert_eq!(layer.data[5], ours[0]);
}

#[test]
fn grid_map_round_trips() {
    let grid = distinct_features(GridSpec { rows: 5, cols: 7, resolution: 0.25 });
    assert_eq!(FeatureGrid::from_grid_map(&grid.to_grid_map(), &irl_costmap::grid::channel::ALL).unwrap(), grid);
}

/// Rewrites a start-0 GridMap as the same map in a circular buffer started at (outer, inner).
fn shift_start(msg: &GridMap, outer: usize, inner: usize) -> GridMap {
    let (sx, sy) = ((msg.info.length_x / msg.info.resolution) as usize, (msg.info.length_y / msg.info.resolution) as usize);
    let mut out = msg.clone();
    for (layer, shifted) in msg.data.iter().zip(out.data.iter_mut()) {
        for b in 0..sy {
            for a in 0..sx {
                shifted.data[((b + inner) % sy) * sx + (a + outer) % sx] = layer.data[b * sx + a];
            }
        }
    }
    out.outer_start_index = outer as u16;
    out.inner_start_index = inner as u16;
    out
}

#[test]
fn circular_start_indices_are_honoured() {
    let grid = distinct_features(GridSpec { rows: 5, cols: 7, resolution: 0.25 });
    let shifted = shift_start(&grid.to_grid_map(), 3, 2);
    assert_ne!(shifted.data, grid.to_grid_map().data);
    assert_eq!(FeatureGrid::from_grid_map(&shifted, &irl_costmap::grid::channel::ALL).unwrap(), grid);
}

#[test]
fn row_major_layers_are_read_too() {
    let grid = distinct_features(GridSpec { rows: 3, cols: 4, resolution: 1.0 });
    let mut msg = grid.to_grid_map();
    for layer in &mut msg.data {
        let (sx, sy) = (4, 3);
        let col_major = layer.data.clone();
        for b in 0..sy {
            for a in 0..sx {
                layer.data[a * sy + b] = col_major[b * sx + a];
            }
        }
        layer.layout.dim.swap(0, 1);
        layer.layout.dim[0].size = sx as u32;
        layer.layout.dim[1].size = sy as u32;
    }
    assert_eq!(FeatureGrid::from_grid_map(&msg, &irl_costmap::grid::channel::ALL).unwrap(), grid);
}

/// NaN is grid_map's "no data" (elevation_mapping fills its unmapped cells with it): the cell
/// reads as one no beam reached, 0 in every layer and unobserved, the other cells unchanged.
#[test]
fn nan_in_a_grid_map_is_a_cell_without_data() {
    let features = distinct_features(GridSpec { rows: 4, cols: 4, resolution: 0.5 });
    let mut msg = features.to_grid_map();
    msg.data[3].data[5] = f32::NAN; // range_z of the cell at row 2, col 2
    let grid = FeatureGrid::from_grid_map(&msg, &irl_costmap::grid::channel::ALL).unwrap();
    let cell = 2 * 4 + 2;
    for c in 0..irl_costmap::grid::CHANNELS.len() {
        for k in 0..16 {
            let expected = if k == cell { 0.0 } else { features.channel(c)[k] };
            assert_eq!(grid.channel(c)[k], expected, "channel {c}, cell {k}");
        }
    }
    assert_eq!(grid.channel(channel::OBSERVED)[cell], 0.0);
}

#[test]
fn bad_grid_maps_are_errors() {
    let good = distinct_features(GridSpec { rows: 4, cols: 4, resolution: 0.5 }).to_grid_map();

    let mut msg = good.clone();
    msg.layers.retain(|l| l != "intensity" && l != "count");
    msg.data.truncate(msg.layers.len());
    let err = FeatureGrid::from_grid_map(&msg, &irl_costmap::grid::channel::ALL).unwrap_err();
    assert!(matches!(&err, GridError::MissingLayers { missing, .. } if missing == &["count", "intensity"]), "{err}");

    let mut msg = good.clone();
    msg.data[2].data.pop();
    assert!(matches!(
        FeatureGrid::from_grid_map(&msg, &irl_costmap::grid::channel::ALL),
        Err(GridError::LayerSize { len: 15, expected: 16, .. })
    ));

    let mut msg = good.clone();
    msg.data[3].data[5] = f32::INFINITY;
    let err = FeatureGrid::from_grid_map(&msg, &irl_costmap::grid::channel::ALL).unwrap_err();
    assert_eq!(err, GridError::NonFinite { layer: "range_z".into(), count: 1, row: 2, col: 2 });
    // A finite value beyond f16, which the trainer's sample cache refuses, is refused here too
    // (it passed before: only NaN and the infinities were).
    msg.data[3].data[5] = 3e38;
    msg.data[3].data[6] = -65504.0;
    let err = FeatureGrid::from_grid_map(&msg, &irl_costmap::grid::channel::ALL).unwrap_err();
    assert!(matches!(err, GridError::NonFinite { count: 2, .. }), "{err}");

    let mut msg = good.clone();
    msg.info.length_x = 1e5;
    msg.info.length_y = 1e5;
    msg.info.resolution = 0.1;
    assert!(matches!(FeatureGrid::from_grid_map(&msg, &irl_costmap::grid::channel::ALL), Err(GridError::TooLarge { .. })), "10^12 cells");

    let mut msg = good.clone();
    msg.info.resolution = f64::NAN;
    assert!(matches!(FeatureGrid::from_grid_map(&msg, &irl_costmap::grid::channel::ALL), Err(GridError::BadResolution(_))));

    let mut msg = good;
    msg.outer_start_index = 4;
    assert!(matches!(FeatureGrid::from_grid_map(&msg, &irl_costmap::grid::channel::ALL), Err(GridError::StartIndex { .. })));
}

#[test]
fn corner_pose_is_the_occupancy_grid_origin() {
    let grid = FeatureGrid::empty(header(), GridSpec::default());
    let corner = grid.corner_pose();
    assert_eq!((corner.position.x, corner.position.y), (-25.0, -25.0));
    assert_eq!(GridSpec::default().cell_of(0.0, 0.0), Some((100, 100)), "the vehicle is in the centre cell");
    assert_eq!(GridSpec::default().cell_center(100, 100), (0.125, 0.125));
    // By row-major index: cell (100, 103) is 0.875 m ahead and 0.125 m to the left.
    let spec = GridSpec::default();
    assert_eq!(spec.center_of(100 * 200 + 103), (0.875, 0.125));
    assert_eq!(spec.distance_from_vehicle(100 * 200 + 103), 0.875f32.hypot(0.125));
}

/// A cloud laid out as a driver sends it: `fields` (name, offset, datatype), `point_step`,
/// organised as `height` rows; each point written by `write` (the point, its index, its bytes).
fn driver_cloud(
    fields: &[(&str, u32, u8)],
    point_step: u32,
    height: u32,
    points: &[[f32; 4]],
    write: impl Fn([f32; 4], usize, &mut [u8]),
) -> PointCloud2 {
    let width = points.len() as u32 / height;
    let mut data = vec![0u8; (point_step * width * height) as usize];
    for (k, p) in points.iter().enumerate() {
        write(*p, k, &mut data[k * point_step as usize..(k + 1) * point_step as usize]);
    }
    PointCloud2 {
        header: header(),
        height,
        width,
        fields: fields.iter().map(|&(name, offset, datatype)| PointField { name: name.into(), offset, datatype, count: 1 }).collect(),
        is_bigendian: false,
        point_step,
        row_step: point_step * width,
        data,
        is_dense: false,
    }
}

fn put(bytes: &mut [u8], offset: usize, value: &[u8]) {
    bytes[offset..offset + value.len()].copy_from_slice(value);
}

#[test]
fn clouds_laid_out_as_lidar_drivers_send_them_grid_as_the_plain_cloud() {
    // Whole-number intensities, so that the integer layouts carry them exactly.
    let valid: Vec<[f32; 4]> =
        vec![[0.5, 0.5, 1.0, 10.0], [0.7, 0.2, 0.2, 20.0], [0.9, 0.9, 0.6, 30.0], [-1.5, 1.9, 0.3, 5.0], [1.2, -0.4, 0.1, 7.0]];
    let plain = grid_points(&point_cloud(header(), &valid), SPEC, 0.0, 2.0).unwrap();
    // Organised clouds keep a place for every beam and firing: the invalid returns are NaN
    // (velodyne_pointcloud's organize_cloud) or all zero (ouster-ros).
    let mut with_nan = valid.clone();
    with_nan.insert(2, [f32::NAN, f32::NAN, f32::NAN, 0.0]);
    let mut with_zero = valid.clone();
    with_zero.insert(1, [0.0, 0.0, 0.0, 0.0]);
    use PointField as F;
    let layouts: Vec<(&str, PointCloud2)> = vec![
        (
            // velodyne_pointcloud's PointXYZIRT: x y z intensity float32, ring uint16 at 16, time
            // float32 at 18 (packed, so unaligned), organised as 2 rings x 3 firings.
            "velodyne XYZIRT, organised with NaN",
            driver_cloud(
                &[
                    ("x", 0, F::FLOAT32),
                    ("y", 4, F::FLOAT32),
                    ("z", 8, F::FLOAT32),
                    ("intensity", 12, F::FLOAT32),
                    ("ring", 16, F::UINT16),
                    ("time", 18, F::FLOAT32),
                ],
                22,
                2,
                &with_nan,
                |[x, y, z, i], k, b| {
                    for (o, v) in [(0, x), (4, y), (8, z), (12, i)] {
                        put(b, o, &v.to_le_bytes());
                    }
                    put(b, 16, &(k as u16 % 2).to_le_bytes());
                    put(b, 18, &(k as f32 * 1e-4).to_le_bytes());
                },
            ),
        ),
        (
            // ouster-ros's original point: x y z float32, 4 bytes of padding, intensity float32
            // at 16, t uint32, reflectivity and ring and ambient uint16, padding, range uint32
            // at 32, a 48-byte step; 2 rows x 3 columns with a no-return as zeros.
            "ouster, organised with a zero point",
            driver_cloud(
                &[
                    ("x", 0, F::FLOAT32),
                    ("y", 4, F::FLOAT32),
                    ("z", 8, F::FLOAT32),
                    ("intensity", 16, F::FLOAT32),
                    ("t", 20, F::UINT32),
                    ("reflectivity", 24, F::UINT16),
                    ("ring", 26, F::UINT16),
                    ("ambient", 28, F::UINT16),
                    ("range", 32, F::UINT32),
                ],
                48,
                2,
                &with_zero,
                |[x, y, z, i], k, b| {
                    for (o, v) in [(0, x), (4, y), (8, z), (16, i)] {
                        put(b, o, &v.to_le_bytes());
                    }
                    put(b, 20, &(k as u32 * 48_828).to_le_bytes());
                    put(b, 24, &(i as u16 * 3).to_le_bytes());
                    put(b, 32, &((x * x + y * y + z * z).sqrt() as u32 * 1000).to_le_bytes());
                },
            ),
        ),
        (
            // Hesai's and RoboSense's: intensity uint8 after x y z, ring uint16, timestamp float64.
            "uint8 intensity, float64 timestamp",
            driver_cloud(
                &[
                    ("x", 0, F::FLOAT32),
                    ("y", 4, F::FLOAT32),
                    ("z", 8, F::FLOAT32),
                    ("intensity", 12, F::UINT8),
                    ("ring", 13, F::UINT16),
                    ("timestamp", 15, F::FLOAT64),
                ],
                23,
                1,
                &valid,
                |[x, y, z, i], k, b| {
                    for (o, v) in [(0, x), (4, y), (8, z)] {
                        put(b, o, &v.to_le_bytes());
                    }
                    b[12] = i as u8;
                    put(b, 15, &(1.7e9 + k as f64 * 1e-5).to_le_bytes());
                },
            ),
        ),
        (
            // Intensity as uint16 first, then the coordinates: field order is the message's.
            "uint16 intensity first",
            driver_cloud(
                &[("intensity", 0, F::UINT16), ("x", 4, F::FLOAT32), ("y", 8, F::FLOAT32), ("z", 12, F::FLOAT32)],
                16,
                1,
                &valid,
                |[x, y, z, i], _, b| {
                    put(b, 0, &(i as u16).to_le_bytes());
                    for (o, v) in [(4, x), (8, y), (12, z)] {
                        put(b, o, &v.to_le_bytes());
                    }
                },
            ),
        ),
    ];
    for (name, cloud) in layouts {
        let grid = grid_points(&cloud, SPEC, 0.0, 2.0).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!(grid, plain, "{name}");
    }
}
