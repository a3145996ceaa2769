//! Reading x, y, z, intensity out of a `sensor_msgs/PointCloud2`, whatever its field order,
//! datatypes, point step, row padding and byte order; and building one.

use super::GridError;
use crate::msgs::sensor_msgs::{PointCloud2, PointField};
use crate::msgs::std_msgs::Header;

#[derive(Debug, Clone, Copy)]
struct Field {
    offset: usize,
    datatype: u8,
}

impl Field {
    fn find(cloud: &PointCloud2, name: &'static str) -> Result<Field, GridError> {
        let field = cloud.fields.iter().find(|f| f.name == name).ok_or_else(|| {
            let names: Vec<&str> = cloud.fields.iter().map(|f| f.name.as_str()).collect();
            GridError::MissingField(name, names.join(", "))
        })?;
        let size =
            PointField::datatype_size(field.datatype).ok_or(GridError::FieldType { name: field.name.clone(), datatype: field.datatype })?;
        if field.offset as u64 + size as u64 > cloud.point_step as u64 {
            return Err(GridError::FieldOutsidePoint {
                name: field.name.clone(),
                offset: field.offset,
                size,
                point_step: cloud.point_step,
            });
        }
        Ok(Field { offset: field.offset as usize, datatype: field.datatype })
    }

    /// The value of this field in `point` (which is at least `point_step` long) as f32.
    #[inline]
    fn read(&self, point: &[u8], big_endian: bool) -> f32 {
        let b = &point[self.offset..];
        macro_rules! num {
            ($t:ty, $n:literal) => {{
                let bytes: [u8; $n] = b[..$n].try_into().unwrap();
                (if big_endian { <$t>::from_be_bytes(bytes) } else { <$t>::from_le_bytes(bytes) }) as f32
            }};
        }
        match self.datatype {
            PointField::FLOAT32 => num!(f32, 4),
            PointField::FLOAT64 => num!(f64, 8),
            PointField::INT8 => b[0] as i8 as f32,
            PointField::UINT8 => b[0] as f32,
            PointField::INT16 => num!(i16, 2),
            PointField::UINT16 => num!(u16, 2),
            PointField::INT32 => num!(i32, 4),
            PointField::UINT32 => num!(u32, 4),
            _ => unreachable!("datatypes are checked in Field::find"),
        }
    }
}

/// A validated view of a cloud's points: [`CloudPoints::iter`] yields `[x, y, z, intensity]`.
#[derive(Debug, Clone)]
pub struct CloudPoints<'a> {
    cloud: &'a PointCloud2,
    fields: [Field; 4],
}

impl<'a> CloudPoints<'a> {
    /// Checks that the cloud has x, y, z and intensity fields inside its point step, and that
    /// its data holds every point it declares.
    pub fn new(cloud: &'a PointCloud2) -> Result<CloudPoints<'a>, GridError> {
        let fields = [Field::find(cloud, "x")?, Field::find(cloud, "y")?, Field::find(cloud, "z")?, Field::find(cloud, "intensity")?];
        let (w, h) = (cloud.width as u64, cloud.height as u64);
        let row_bytes = w * cloud.point_step as u64;
        if (cloud.row_step as u64) < row_bytes {
            return Err(GridError::BadStep {
                point_step: cloud.point_step,
                width: cloud.width,
                row_step: cloud.row_step,
                needed: row_bytes,
            });
        }
        let needed = if h == 0 || w == 0 { 0 } else { (h - 1) * cloud.row_step as u64 + row_bytes };
        if needed > cloud.data.len() as u64 {
            return Err(GridError::ShortData { width: cloud.width, height: cloud.height, needed, len: cloud.data.len() });
        }
        Ok(CloudPoints { cloud, fields })
    }

    pub fn len(&self) -> usize {
        self.cloud.width as usize * self.cloud.height as usize
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Every point as `[x, y, z, intensity]`, NaNs included (the gridding skips them) and
    /// the points at the sensor's origin that stand for no return (Ouster's organised clouds
    /// keep every beam so, as x = y = z = 0) left out: no return lies exactly there.
    pub fn iter(&self) -> impl Iterator<Item = [f32; 4]> + '_ {
        let c = self.cloud;
        let (step, row_step) = (c.point_step as usize, c.row_step as usize);
        let big = c.is_bigendian;
        // A cloud of no columns has no points, however many rows it declares (and its rows
        // need not lie in its data: `new` checked none).
        let rows = if c.width == 0 { 0 } else { c.height as usize };
        (0..rows)
            .flat_map(move |row| {
                let row_data = &c.data[row * row_step..];
                (0..c.width as usize).map(move |col| {
                    let p = &row_data[col * step..col * step + step];
                    self.fields.map(|f| f.read(p, big))
                })
            })
            .filter(|&[x, y, z, _]| x != 0.0 || y != 0.0 || z != 0.0)
    }
}

/// A dense, little-endian cloud of `[x, y, z, intensity]` float32 points, 16 bytes each, as
/// lidar drivers publish it.
pub fn point_cloud(header: Header, points: &[[f32; 4]]) -> PointCloud2 {
    let field = |name: &str, offset| PointField { name: name.into(), offset, datatype: PointField::FLOAT32, count: 1 };
    let data: Vec<u8> = bytemuck::cast_slice::<[f32; 4], u8>(points).to_vec();
    PointCloud2 {
        header,
        height: 1,
        width: points.len() as u32,
        fields: vec![field("x", 0), field("y", 4), field("z", 8), field("intensity", 12)],
        is_bigendian: cfg!(target_endian = "big"),
        point_step: 16,
        row_step: 16 * points.len() as u32,
        data,
        is_dense: points.iter().all(|p| p.iter().all(|v| v.is_finite())),
    }
}
