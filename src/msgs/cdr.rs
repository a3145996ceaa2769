//! CDR payloads as ROS 2 puts them on the wire and in bags: a 4-byte encapsulation header
//! (`00 01 00 00` = plain CDR, little endian) followed by the XCDR1 body, whose alignment
//! counts from the first byte after the header.

use byteorder::{BigEndian, LittleEndian};

/// Bytes a serialised message may carry after its last field: rmw implementations pad the
/// payload to a multiple of 4 (plus the 4-byte header, up to 8 in all).
const MAX_TRAILING_PADDING: usize = 8;

#[derive(Debug, thiserror::Error)]
pub enum CdrError {
    #[error("payload of {len} bytes is shorter than the 4-byte CDR encapsulation header")]
    NoHeader { len: usize },
    #[error("unsupported CDR encapsulation {0:02x} {1:02x} (expected 00 01 = CDR little endian or 00 00 = CDR big endian)")]
    Encapsulation(u8, u8),
    #[error("decoding {type_name} from {len} bytes: {source}")]
    Decode { type_name: &'static str, len: usize, source: cdr_encoding::Error },
    #[error("decoding {type_name}: {left} bytes left over after the message ({len} in all): is the schema right?")]
    TrailingBytes { type_name: &'static str, left: usize, len: usize },
    #[error("encoding {type_name}: {source}")]
    Encode { type_name: &'static str, source: cdr_encoding::Error },
}

/// Serialises `msg` as a little-endian CDR payload with its encapsulation header.
pub fn encode<T: super::RosMessage>(msg: &T) -> Result<Vec<u8>, CdrError> {
    let mut buf = Vec::with_capacity(64);
    encode_into(msg, &mut buf)?;
    Ok(buf)
}

/// Like [`encode`], into a reused buffer (cleared first).
pub fn encode_into<T: super::RosMessage>(msg: &T, buf: &mut Vec<u8>) -> Result<(), CdrError> {
    buf.clear();
    buf.extend_from_slice(&[0x00, 0x01, 0x00, 0x00]);
    cdr_encoding::to_writer::<T, LittleEndian, _>(&mut *buf, msg).map_err(|source| CdrError::Encode { type_name: T::TYPE_NAME, source })
}

/// Deserialises a CDR payload (either byte order) that starts with its encapsulation header.
pub fn decode<T: super::RosMessage>(payload: &[u8]) -> Result<T, CdrError> {
    let (msg, left) = decode_prefix::<T>(payload)?;
    if left > MAX_TRAILING_PADDING {
        return Err(CdrError::TrailingBytes { type_name: T::TYPE_NAME, left, len: payload.len() });
    }
    Ok(msg)
}

/// The `T` a payload starts with (a stamped message's `std_msgs/Header`), and the bytes left.
pub fn decode_prefix<T: super::RosMessage>(payload: &[u8]) -> Result<(T, usize), CdrError> {
    let (type_name, len) = (T::TYPE_NAME, payload.len());
    if len < 4 {
        return Err(CdrError::NoHeader { len });
    }
    let body = &payload[4..];
    let decoded = match (payload[0], payload[1]) {
        (0x00, 0x01) => cdr_encoding::from_bytes::<T, LittleEndian>(body),
        (0x00, 0x00) => cdr_encoding::from_bytes::<T, BigEndian>(body),
        (a, b) => return Err(CdrError::Encapsulation(a, b)),
    };
    let (msg, used) = decoded.map_err(|source| CdrError::Decode { type_name, len, source })?;
    Ok((msg, body.len() - used))
}

/// `float32[]` fields. CDR has no block primitive for them in serde, so the sequence is written
/// element by element; the reader reserves from the remaining input instead of trusting the
/// declared count (a corrupt count of 10^9 must not allocate 4 GB).
pub mod f32_block {
    use serde::de::{SeqAccess, Visitor};
    use serde::{Deserializer, Serializer};
    use std::fmt;

    pub fn serialize<S: Serializer>(values: &[f32], s: S) -> Result<S::Ok, S::Error> {
        s.collect_seq(values)
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<f32>, D::Error> {
        struct F32s;
        impl<'de> Visitor<'de> for F32s {
            type Value = Vec<f32>;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a sequence of float32")
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Vec<f32>, A::Error> {
                let mut out = Vec::with_capacity(seq.size_hint().unwrap_or(0).min(1 << 20));
                while let Some(v) = seq.next_element::<f32>()? {
                    out.push(v);
                }
                Ok(out)
            }
        }
        d.deserialize_seq(F32s)
    }
}

/// `int8[]` fields: in CDR a length and the raw bytes, read and written as one block; in
/// human-readable formats (JSON, YAML) a list of signed numbers.
pub mod i8_block {
    use serde::de::{Error, SeqAccess, Visitor};
    use serde::{Deserializer, Serializer};
    use std::fmt;

    pub fn serialize<S: Serializer>(values: &[i8], s: S) -> Result<S::Ok, S::Error> {
        if s.is_human_readable() {
            s.collect_seq(values)
        } else {
            s.serialize_bytes(bytemuck::cast_slice(values))
        }
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<i8>, D::Error> {
        struct I8s;
        impl<'de> Visitor<'de> for I8s {
            type Value = Vec<i8>;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("int8 bytes or a sequence of int8")
            }
            fn visit_bytes<E: Error>(self, v: &[u8]) -> Result<Vec<i8>, E> {
                Ok(bytemuck::cast_slice(v).to_vec())
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Vec<i8>, A::Error> {
                let mut out = Vec::with_capacity(seq.size_hint().unwrap_or(0).min(1 << 20));
                while let Some(v) = seq.next_element::<i8>()? {
                    out.push(v);
                }
                Ok(out)
            }
        }
        if d.is_human_readable() {
            d.deserialize_seq(I8s)
        } else {
            d.deserialize_bytes(I8s)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::msgs::builtin_interfaces::Time;
    use crate::msgs::nav_msgs::OccupancyGrid;
    use crate::msgs::std_msgs::Header;

    #[test]
    fn header_layout_matches_ros2() {
        let h = Header { stamp: Time { sec: 1, nanosec: 2 }, frame_id: "map".into() };
        let bytes = encode(&h).unwrap();
        // encapsulation, sec, nanosec, string length 4 (with NUL), "map\0"
        assert_eq!(bytes, [0, 1, 0, 0, 1, 0, 0, 0, 2, 0, 0, 0, 4, 0, 0, 0, b'm', b'a', b'p', 0]);
        assert_eq!(decode::<Header>(&bytes).unwrap(), h);
    }

    #[test]
    fn int8_block_round_trips_negative_values() {
        let g = OccupancyGrid { data: vec![-1, 0, 100, -128, 127], ..Default::default() };
        let back: OccupancyGrid = decode(&encode(&g).unwrap()).unwrap();
        assert_eq!(back.data, g.data);
        let json = serde_json::to_string(&g.data.iter().collect::<Vec<_>>()).unwrap();
        assert_eq!(json, "[-1,0,100,-128,127]");
    }

    #[test]
    fn big_endian_payloads_decode() {
        let bytes = [0, 0, 0, 0, 0, 0, 0, 7, 0, 0, 0, 9];
        assert_eq!(decode::<Time>(&bytes).unwrap(), Time { sec: 7, nanosec: 9 });
    }

    #[test]
    fn bad_payloads_are_errors() {
        assert!(matches!(decode::<Time>(&[0, 1]), Err(CdrError::NoHeader { len: 2 })));
        assert!(matches!(decode::<Time>(&[9, 9, 0, 0, 1]), Err(CdrError::Encapsulation(9, 9))));
        let cut = decode::<Header>(&[0, 1, 0, 0, 1, 0, 0, 0]).unwrap_err();
        assert!(cut.to_string().contains("std_msgs/msg/Header"), "{cut}");
        let long = [0u8, 1, 0, 0, 1, 0, 0, 0, 2, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0];
        assert!(matches!(decode::<Time>(&long), Err(CdrError::TrailingBytes { left: 12, .. })));
    }

    #[test]
    fn huge_declared_count_fails_without_allocating() {
        // An OccupancyGrid claiming 10^9 cells in a few bytes.
        let mut g = encode(&OccupancyGrid::default()).unwrap();
        let n = g.len();
        g[n - 4..].copy_from_slice(&1_000_000_000u32.to_le_bytes());
        assert!(matches!(decode::<OccupancyGrid>(&g), Err(CdrError::Decode { .. })));
    }
}
