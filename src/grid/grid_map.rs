//! [`FeatureGrid`] <-> `grid_map_msgs/GridMap`.
//!
//! grid_map's convention, which differs from ours in three ways:
//! - index (0, 0) is the cell at the map's +x/+y corner; the first index runs toward -x, the
//!   second toward -y. So grid_map index (a, b) is our cell (row = rows-1-b, col = cols-1-a).
//! - each layer is an Eigen matrix of size(0) = cells along x by size(1) = cells along y,
//!   stored column-major in a Float32MultiArray (dim[0] "column_index", dim[1] "row_index").
//! - the matrix is a circular buffer: storage index s holds grid_map index
//!   (s - start) mod size, with `outer_start_index` for the first axis, `inner_start_index`
//!   for the second.

use super::{FeatureGrid, GridError, GridSpec, CHANNELS};
use crate::msgs::grid_map_msgs::{GridMap, GridMapInfo};
use crate::msgs::std_msgs::{Float32MultiArray, MultiArrayDimension, MultiArrayLayout};

/// The most cells a GridMap may declare (4096 x 4096); a corrupt or hostile size must not make
/// the reader allocate gigabytes.
pub const MAX_GRID_CELLS: usize = 1 << 24;

/// A feature value's magnitude stays below this: the largest f16, the sample cache's type (a
/// layer of 3e38 would overflow every sum the network makes). Refused beyond, as NaN is.
pub const MAX_FEATURE_VALUE: f32 = 65504.0;

/// Storage position in a grid_map layer of our cell (row, col), honouring the start indices.
#[inline]
fn storage_index(spec: &GridSpec, row: usize, col: usize, outer_start: usize, inner_start: usize) -> usize {
    let (size_x, size_y) = (spec.cols, spec.rows);
    let a = (size_x - 1 - col + outer_start) % size_x;
    let b = (size_y - 1 - row + inner_start) % size_y;
    b * size_x + a
}

impl FeatureGrid {
    /// The grid as a GridMap with one layer per channel, named as in [`CHANNELS`], start
    /// indices 0.
    pub fn to_grid_map(&self) -> GridMap {
        let spec = self.spec;
        let (size_x, size_y) = (spec.cols, spec.rows);
        let layout = MultiArrayLayout {
            dim: vec![
                MultiArrayDimension { label: "column_index".into(), size: size_y as u32, stride: (size_x * size_y) as u32 },
                MultiArrayDimension { label: "row_index".into(), size: size_x as u32, stride: size_x as u32 },
            ],
            data_offset: 0,
        };
        let data = (0..CHANNELS.len())
            .map(|c| {
                let plane = self.channel(c);
                let mut out = vec![0.0f32; spec.cells()];
                for row in 0..spec.rows {
                    for col in 0..spec.cols {
                        out[storage_index(&spec, row, col, 0, 0)] = plane[row * spec.cols + col];
                    }
                }
                Float32MultiArray { layout: layout.clone(), data: out }
            })
            .collect();
        GridMap {
            header: self.header.clone(),
            info: GridMapInfo {
                resolution: spec.resolution as f64,
                length_x: size_x as f64 * spec.resolution as f64,
                length_y: size_y as f64 * spec.resolution as f64,
                pose: self.center,
            },
            layers: CHANNELS.iter().map(|c| c.to_string()).collect(),
            basic_layers: Vec::new(),
            data,
            outer_start_index: 0,
            inner_start_index: 0,
        }
    }

    /// Reads the feature layers of a GridMap (other layers are ignored). Checks everything a
    /// sender can get wrong: missing layers, sizes, layouts, start indices, values out of range.
    /// The `required` channels (indices of [`CHANNELS`]) must be there; a channel that is not
    /// required and not there is NaN in the grid, so that nothing can read it as a value.
    /// NaN in a layer is grid_map's "no data": that cell is read as unobserved (0 in every
    /// layer the message has, `observed` 0), as the gridder leaves a cell no beam reached; an
    /// infinity or a magnitude of [`MAX_FEATURE_VALUE`] or more is an error.
    pub fn from_grid_map(msg: &GridMap, required: &[usize]) -> Result<FeatureGrid, GridError> {
        Self::from_grid_map_layers(msg, required, &CHANNELS)
    }

    /// As [`Self::from_grid_map`], channel `c` read from the layer named `layers[c]`: a mapper's
    /// own layer names (the node's `input.layers`).
    pub fn from_grid_map_layers(msg: &GridMap, required: &[usize], layers: &[&str; CHANNELS.len()]) -> Result<FeatureGrid, GridError> {
        let info = &msg.info;
        if !(info.resolution.is_finite() && info.resolution > 0.0) {
            return Err(GridError::BadResolution(info.resolution));
        }
        let cells_x = (info.length_x / info.resolution).round();
        let cells_y = (info.length_y / info.resolution).round();
        let cells = cells_x * cells_y;
        if !(cells_x >= 1.0 && cells_y >= 1.0 && cells <= MAX_GRID_CELLS as f64) {
            return Err(GridError::TooLarge {
                length_x: info.length_x,
                length_y: info.length_y,
                resolution: info.resolution,
                cells,
                max: MAX_GRID_CELLS,
            });
        }
        let spec = GridSpec { rows: cells_y as usize, cols: cells_x as usize, resolution: info.resolution as f32 };
        let (size_x, size_y) = (spec.cols, spec.rows);
        if msg.layers.len() != msg.data.len() {
            return Err(GridError::LayerCount { layers: msg.layers.len(), arrays: msg.data.len() });
        }
        let layer_of = |name: &str| msg.layers.iter().position(|l| l == name);
        let missing: Vec<String> = required.iter().map(|&c| layers[c]).filter(|l| layer_of(l).is_none()).map(String::from).collect();
        if !missing.is_empty() {
            return Err(GridError::MissingLayers { missing, present: msg.layers.clone() });
        }
        let (outer, inner) = (msg.outer_start_index as usize, msg.inner_start_index as usize);
        if outer >= size_x || inner >= size_y {
            return Err(GridError::StartIndex { outer: msg.outer_start_index, inner: msg.inner_start_index, size_x, size_y });
        }
        // Every layer's length is checked before the grid is allocated: a message that only
        // declares a large grid costs nothing.
        let layers = layers
            .iter()
            .enumerate()
            .filter_map(|(c, name)| layer_of(name).map(|layer| (c, name, &msg.data[layer])))
            .map(|(c, name, array)| Ok((c, *name, array, layer_values(name, array, size_x, size_y)?)))
            .collect::<Result<Vec<_>, GridError>>()?;
        let mut grid = FeatureGrid { center: info.pose, ..FeatureGrid::empty(msg.header.clone(), spec) };
        for c in (0..CHANNELS.len()).filter(|c| layers.iter().all(|l| l.0 != *c)) {
            grid.channel_mut(c).fill(f32::NAN);
        }
        // storage_index split into its column and row parts (no division per cell): cell (row,
        // col) is at b * size_x + a, or a * size_y + b when the layer is stored row-major.
        let a_of_col: Vec<usize> = (0..size_x).map(|col| storage_index(&spec, 0, col, outer, inner) % size_x).collect();
        let mut no_data = vec![false; spec.cells()];
        let present: Vec<usize> = layers.iter().map(|l| l.0).collect();
        for (c, name, array, values) in layers {
            let row_major = array.layout.dim.first().is_some_and(|d| d.label == "row_index");
            let (col_step, row_step) = if row_major { (size_y, 1) } else { (1, size_x) };
            let plane = grid.channel_mut(c);
            let mut bad = 0;
            let mut first_bad = (0, 0);
            for row in 0..spec.rows {
                let b = storage_index(&spec, row, 0, outer, inner) / size_x;
                for (col, &a) in a_of_col.iter().enumerate() {
                    let v = values[a * col_step + b * row_step];
                    if v.is_nan() {
                        no_data[row * spec.cols + col] = true;
                    } else if !(v.abs() < MAX_FEATURE_VALUE) {
                        if bad == 0 {
                            first_bad = (row, col);
                        }
                        bad += 1;
                    }
                    plane[row * spec.cols + col] = v;
                }
            }
            if bad > 0 {
                return Err(GridError::NonFinite { layer: name.to_string(), count: bad, row: first_bad.0, col: first_bad.1 });
            }
        }
        for c in present {
            let plane = grid.channel_mut(c);
            no_data.iter().zip(plane.iter_mut()).filter(|(n, _)| **n).for_each(|(_, v)| *v = 0.0);
        }
        Ok(grid)
    }
}

/// The `size_x * size_y` values of a layer, after checking its length and layout.
fn layer_values<'a>(name: &str, array: &'a Float32MultiArray, size_x: usize, size_y: usize) -> Result<&'a [f32], GridError> {
    let expected = size_x * size_y;
    let offset = array.layout.data_offset as usize;
    let len = array.data.len().saturating_sub(offset);
    if len != expected {
        return Err(GridError::LayerSize { layer: name.to_string(), len, offset, expected, size_x, size_y });
    }
    let dims = &array.layout.dim;
    let labels: Vec<String> = dims.iter().map(|d| d.label.clone()).collect();
    let layout_ok = match dims.as_slice() {
        [] => true,
        [outer, inner] => match (outer.label.as_str(), inner.label.as_str()) {
            ("column_index", "row_index") => outer.size as usize == size_y && inner.size as usize == size_x,
            ("row_index", "column_index") => outer.size as usize == size_x && inner.size as usize == size_y,
            _ => false,
        },
        _ => false,
    };
    if !layout_ok {
        return Err(GridError::Layout { layer: name.to_string(), labels, size_x, size_y });
    }
    Ok(&array.data[offset..])
}
