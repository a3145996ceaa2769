//! ROS 2 messages the project reads and writes: serde structs whose field names and order are
//! the `.msg` definitions in `msg/`, CDR (de)serialisation with the 4-byte encapsulation header,
//! and the schema text written into bags.
//!
//! The `.msg` files are the one source of truth: [`RosMessage::schema_text`] builds the
//! rosbag2 schema (the message's text, then each dependency after a line of 80 `=` and
//! `MSG: pkg/Type`) from the same files that document the types.

mod cdr;
mod schema;

pub mod bond;
pub mod builtin_interfaces;
pub mod diagnostic_msgs;
pub mod geometry_msgs;
pub mod grid_map_msgs;
pub mod lifecycle_msgs;
pub mod nav2_msgs;
pub mod nav_msgs;
pub mod rosgraph_msgs;
pub mod sensor_msgs;
pub mod std_msgs;
pub mod tf2_msgs;

pub use cdr::{decode, decode_prefix, encode, encode_into, CdrError};
pub use schema::{msg_text, schema_text};

/// A ROS 2 message type with its fully qualified name.
pub trait RosMessage: serde::Serialize + serde::de::DeserializeOwned {
    /// `pkg/msg/Type`, as rosbag2 names schemas and metadata.yaml names topic types.
    const TYPE_NAME: &'static str;

    /// (`pkg`, `Type`).
    fn type_parts() -> (&'static str, &'static str) {
        split_type_name(Self::TYPE_NAME)
    }

    /// The rosbag2 `ros2msg` schema text: this type's `.msg` text plus its dependencies.
    fn schema_text() -> String {
        schema_text(Self::TYPE_NAME).expect("every RosMessage has a vendored .msg file")
    }
}

/// `pkg/msg/Type` or `pkg/Type` -> (`pkg`, `Type`).
fn split_type_name(name: &str) -> (&str, &str) {
    let (pkg, rest) = name.split_once('/').unwrap_or(("", name));
    (pkg, rest.rsplit('/').next().unwrap_or(rest))
}

/// Implements [`RosMessage`] for a struct of package `$pkg`.
macro_rules! ros_message {
    ($pkg:literal, $($ty:ident),+ $(,)?) => {
        $(impl $crate::msgs::RosMessage for $ty {
            const TYPE_NAME: &'static str = concat!($pkg, "/msg/", stringify!($ty));
        })+
    };
}
use ros_message;
