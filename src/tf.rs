//! Frames (docs/design.md section 2, "Frames"): rigid transforms, the tree of them that
//! `/tf_static` and `/tf` announce, and where a point cloud's frame sits in the vehicle frame.
//!
//! Lookups follow tf2: the chain from a frame up to where it meets the other frame's chain,
//! each edge taken at the cloud's stamp (static edges at any stamp, dynamic ones interpolated
//! between the two messages around it). Memory is bounded: [`MAX_FRAMES`] frames, and
//! [`DYNAMIC_KEPT`] messages of each dynamic edge.

use crate::msgs::geometry_msgs::{Quaternion, Transform, TransformStamped, Vector3};
use crate::msgs::tf2_msgs::TFMessage;
use std::collections::{HashMap, VecDeque};

/// A rigid transform: where a child frame sits in its parent, mapping points given in the
/// child into the parent (`p_parent = rotation * p_child + translation`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rigid {
    /// Row-major rotation matrix.
    pub rotation: [[f64; 3]; 3],
    pub translation: [f64; 3],
}

/// tf2 refuses a quaternion whose norm is farther than this from 1 (and normalises the rest).
const QUATERNION_TOLERANCE: f64 = 1e-2;

/// The norm of a finite rotation quaternion that tf2 would take (within
/// [`QUATERNION_TOLERANCE`] of 1); else why not.
pub fn unit_norm(q: &Quaternion) -> Result<f64, String> {
    let norm = (q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w).sqrt();
    if !(norm.is_finite() && (norm - 1.0).abs() <= QUATERNION_TOLERANCE) {
        return Err(format!("a rotation quaternion of norm {norm:.4}, not 1"));
    }
    Ok(norm)
}

impl Rigid {
    pub const IDENTITY: Rigid = Rigid { rotation: [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]], translation: [0.0; 3] };

    /// The pose `x y z` (m), `roll pitch yaw` (rad) as URDF and `static_transform_publisher`
    /// read it: rotations about the parent's fixed x, y and z axes, in that order.
    pub fn from_xyz_rpy([x, y, z, roll, pitch, yaw]: [f64; 6]) -> Rigid {
        let (sr, cr) = roll.sin_cos();
        let (sp, cp) = pitch.sin_cos();
        let (sy, cy) = yaw.sin_cos();
        Rigid {
            rotation: [
                [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
                [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
                [-sp, cp * sr, cp * cr],
            ],
            translation: [x, y, z],
        }
    }

    /// A message's transform, its quaternion normalised; refused when a value is not finite
    /// or the quaternion's norm is off 1 by more than tf2 accepts.
    pub fn from_msg(t: &Transform) -> Result<Rigid, String> {
        let Vector3 { x, y, z } = t.translation;
        let Quaternion { x: qx, y: qy, z: qz, w: qw } = t.rotation;
        if ![x, y, z, qx, qy, qz, qw].iter().all(|v| v.is_finite()) {
            return Err(format!("a value that is not finite ({t:?})"));
        }
        let norm = unit_norm(&t.rotation)?;
        let (qx, qy, qz, qw) = (qx / norm, qy / norm, qz / norm, qw / norm);
        Ok(Rigid {
            rotation: [
                [1.0 - 2.0 * (qy * qy + qz * qz), 2.0 * (qx * qy - qz * qw), 2.0 * (qx * qz + qy * qw)],
                [2.0 * (qx * qy + qz * qw), 1.0 - 2.0 * (qx * qx + qz * qz), 2.0 * (qy * qz - qx * qw)],
                [2.0 * (qx * qz - qy * qw), 2.0 * (qy * qz + qx * qw), 1.0 - 2.0 * (qx * qx + qy * qy)],
            ],
            translation: [x, y, z],
        })
    }

    /// The message of this transform (its rotation as a unit quaternion).
    pub fn to_msg(&self) -> Transform {
        let r = &self.rotation;
        // Shepperd's method: divide by the largest of the four candidates, never by a small one.
        let trace = r[0][0] + r[1][1] + r[2][2];
        let (x, y, z, w) = if trace > 0.0 {
            let s = 2.0 * (trace + 1.0).sqrt();
            ((r[2][1] - r[1][2]) / s, (r[0][2] - r[2][0]) / s, (r[1][0] - r[0][1]) / s, s / 4.0)
        } else if r[0][0] > r[1][1] && r[0][0] > r[2][2] {
            let s = 2.0 * (1.0 + r[0][0] - r[1][1] - r[2][2]).sqrt();
            (s / 4.0, (r[0][1] + r[1][0]) / s, (r[0][2] + r[2][0]) / s, (r[2][1] - r[1][2]) / s)
        } else if r[1][1] > r[2][2] {
            let s = 2.0 * (1.0 + r[1][1] - r[0][0] - r[2][2]).sqrt();
            ((r[0][1] + r[1][0]) / s, s / 4.0, (r[1][2] + r[2][1]) / s, (r[0][2] - r[2][0]) / s)
        } else {
            let s = 2.0 * (1.0 + r[2][2] - r[0][0] - r[1][1]).sqrt();
            ((r[0][2] + r[2][0]) / s, (r[1][2] + r[2][1]) / s, s / 4.0, (r[1][0] - r[0][1]) / s)
        };
        let [tx, ty, tz] = self.translation;
        Transform { translation: Vector3 { x: tx, y: ty, z: tz }, rotation: Quaternion { x, y, z, w } }
    }

    /// `self` after `child`: where `child`'s frame sits in `self`'s parent.
    pub fn then(&self, child: &Rigid) -> Rigid {
        let (a, b) = (&self.rotation, &child.rotation);
        let rotation = std::array::from_fn(|i| std::array::from_fn(|j| (0..3).map(|k| a[i][k] * b[k][j]).sum()));
        Rigid { rotation, translation: self.apply(child.translation) }
    }

    /// Where the parent sits in the child.
    pub fn inverse(&self) -> Rigid {
        let r = &self.rotation;
        let rotation: [[f64; 3]; 3] = std::array::from_fn(|i| std::array::from_fn(|j| r[j][i]));
        let t = self.translation;
        let translation = std::array::from_fn(|i| -(0..3).map(|k| rotation[i][k] * t[k]).sum::<f64>());
        Rigid { rotation, translation }
    }

    /// A point of the child frame in the parent.
    pub fn apply(&self, p: [f64; 3]) -> [f64; 3] {
        let r = &self.rotation;
        std::array::from_fn(|i| r[i][0] * p[0] + r[i][1] * p[1] + r[i][2] * p[2] + self.translation[i])
    }

    /// The transform in single precision, to move a revolution's points.
    pub fn single(&self) -> PointTransform {
        PointTransform { rotation: self.rotation.map(|row| row.map(|v| v as f32)), translation: self.translation.map(|v| v as f32) }
    }

    /// `x y z` (m) and `roll pitch yaw` (degrees), as a log line shows a sensor's pose.
    pub fn describe(&self) -> String {
        let r = &self.rotation;
        let pitch = (-r[2][0]).clamp(-1.0, 1.0).asin();
        let (roll, yaw) = (r[2][1].atan2(r[2][2]), r[1][0].atan2(r[0][0]));
        let [x, y, z] = self.translation;
        let deg = |a: f64| a.to_degrees();
        format!("at {x:.3} {y:.3} {z:.3} m, roll {:.2} pitch {:.2} yaw {:.2} deg", deg(roll), deg(pitch), deg(yaw))
    }
}

/// A [`Rigid`] in `f32`, applied to every point of a revolution.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PointTransform {
    rotation: [[f32; 3]; 3],
    translation: [f32; 3],
}

impl PointTransform {
    #[inline]
    pub fn apply(&self, [x, y, z]: [f32; 3]) -> [f32; 3] {
        let r = &self.rotation;
        std::array::from_fn(|i| r[i][0] * x + r[i][1] * y + r[i][2] * z + self.translation[i])
    }

    /// A direction of the child frame in the parent (the rotation alone).
    #[inline]
    pub fn rotate(&self, [x, y, z]: [f32; 3]) -> [f32; 3] {
        let r = &self.rotation;
        std::array::from_fn(|i| r[i][0] * x + r[i][1] * y + r[i][2] * z)
    }

    /// Where the child frame's origin is in the parent (a sensor's, for the ranges).
    pub fn origin(&self) -> [f32; 3] {
        self.translation
    }
}

/// At most this many frames are held: a tree that grows beyond it is refused, not stored.
pub const MAX_FRAMES: usize = 256;
/// The messages held of each dynamic edge: 10 s at 100 Hz, tf2's default cache length.
pub const DYNAMIC_KEPT: usize = 1000;

/// Why a transform could not be stored or found.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TfError {
    #[error("transform {parent} <- {child}: {why}")]
    Invalid { parent: String, child: String, why: String },
    #[error("transform {parent} <- {child}: more than {MAX_FRAMES} frames; not stored")]
    TooManyFrames { parent: String, child: String },
    #[error("no transform from `{from}` to `{to}` ({held})")]
    Unconnected { from: String, to: String, held: String },
    #[error("the transform {parent} <- {child} at {stamp} ns is not held ({held})")]
    NotAt { parent: String, child: String, stamp: u64, held: String },
}

#[derive(Debug, Clone)]
enum Edge {
    Static(Rigid),
    /// Messages in stamp order.
    Dynamic(VecDeque<(u64, Transform)>),
}

/// The frames `/tf_static` and `/tf` announce: each child's parent and where it sits there.
#[derive(Debug, Clone, Default)]
pub struct TfTree {
    /// child -> (parent, edge).
    edges: HashMap<String, (String, Edge)>,
}

/// tf2 ignores a leading slash in a frame id.
fn frame_name(id: &str) -> &str {
    id.trim_start_matches('/')
}

impl TfTree {
    /// Stores every transform of a `/tf_static` (`is_static`) or `/tf` message; the first bad
    /// one is the error (the ones before it are kept).
    pub fn add(&mut self, msg: &TFMessage, is_static: bool) -> Result<(), TfError> {
        msg.transforms.iter().try_for_each(|t| self.add_one(t, is_static))
    }

    fn add_one(&mut self, t: &TransformStamped, is_static: bool) -> Result<(), TfError> {
        let (parent, child) = (frame_name(&t.header.frame_id).to_string(), frame_name(&t.child_frame_id).to_string());
        let invalid = |why: String| TfError::Invalid { parent: parent.clone(), child: child.clone(), why };
        if parent.is_empty() || child.is_empty() || parent == child {
            return Err(invalid("a transform needs two different, named frames".into()));
        }
        let rigid = Rigid::from_msg(&t.transform).map_err(invalid)?;
        if !self.edges.contains_key(&child) && self.edges.len() >= MAX_FRAMES {
            return Err(TfError::TooManyFrames { parent, child });
        }
        let stamp = t.header.stamp.as_nanos();
        match self.edges.get_mut(&child) {
            Some((held, Edge::Dynamic(history))) if !is_static && *held == parent => {
                // Out-of-order messages are dropped, as the odometry's are.
                if history.back().is_none_or(|&(last, _)| last < stamp) {
                    if history.len() == DYNAMIC_KEPT {
                        history.pop_front();
                    }
                    history.push_back((stamp, t.transform));
                }
            }
            // A new edge, or one announced anew (static, or with another parent): the newest wins.
            _ => {
                let edge = if is_static { Edge::Static(rigid) } else { Edge::Dynamic(VecDeque::from([(stamp, t.transform)])) };
                self.edges.insert(child, (parent, edge));
            }
        }
        Ok(())
    }

    /// Where `from` sits in `to` at `stamp`: a dynamic edge is interpolated between the
    /// messages around `stamp`, or taken from the nearest within `tolerance_ns`.
    pub fn lookup(&self, to: &str, from: &str, stamp: u64, tolerance_ns: u64) -> Result<Rigid, TfError> {
        let (to, from) = (frame_name(to), frame_name(from));
        let up = self.ancestors(from);
        let down = self.ancestors(to);
        let Some(meet) = up.iter().find(|f| down.contains(f)) else {
            return Err(TfError::Unconnected { from: from.into(), to: to.into(), held: self.describe() });
        };
        let from_in_meet = self.chain(from, meet, stamp, tolerance_ns)?;
        let to_in_meet = self.chain(to, meet, stamp, tolerance_ns)?;
        Ok(to_in_meet.inverse().then(&from_in_meet))
    }

    /// `frame`, its parent, its parent's parent... (at most [`MAX_FRAMES`]: a loop ends there).
    fn ancestors<'a>(&'a self, frame: &'a str) -> Vec<&'a str> {
        let mut chain = vec![frame];
        while let Some((parent, _)) = self.edges.get(*chain.last().expect("never empty")) {
            if chain.len() > MAX_FRAMES {
                break;
            }
            chain.push(parent);
        }
        chain
    }

    /// Where `frame` sits in its ancestor `top`.
    fn chain(&self, frame: &str, top: &str, stamp: u64, tolerance_ns: u64) -> Result<Rigid, TfError> {
        let mut pose = Rigid::IDENTITY;
        let mut here = frame;
        while here != top {
            let (parent, edge) = &self.edges[here];
            pose = self.edge_at(parent, here, edge, stamp, tolerance_ns)?.then(&pose);
            here = parent;
        }
        Ok(pose)
    }

    fn edge_at(&self, parent: &str, child: &str, edge: &Edge, stamp: u64, tolerance_ns: u64) -> Result<Rigid, TfError> {
        let history = match edge {
            Edge::Static(rigid) => return Ok(*rigid),
            Edge::Dynamic(history) => history,
        };
        let i = history.partition_point(|&(t, _)| t < stamp);
        let transform = match (i.checked_sub(1).and_then(|j| history.get(j)), history.get(i)) {
            (_, Some((t, b))) if *t == stamp => *b,
            (Some((t0, a)), Some((t1, b))) => interpolate(a, b, (stamp - t0) as f64 / (t1 - t0) as f64),
            (before, after) => {
                let near = [before, after].into_iter().flatten().find(|(t, _)| t.abs_diff(stamp) <= tolerance_ns);
                match near {
                    Some((_, t)) => *t,
                    None => {
                        let held = match (history.front(), history.back()) {
                            (Some((first, _)), Some((last, _))) => format!("held from {first} to {last} ns"),
                            _ => "none held".into(),
                        };
                        return Err(TfError::NotAt { parent: parent.into(), child: child.into(), stamp, held });
                    }
                }
            }
        };
        Rigid::from_msg(&transform).map_err(|why| TfError::Invalid { parent: parent.into(), child: child.into(), why })
    }

    /// Every edge held, `parent <- child (static)` or `(dynamic)`, sorted; or `no transforms
    /// held`.
    pub fn describe(&self) -> String {
        let mut edges: Vec<String> = self
            .edges
            .iter()
            .map(|(child, (parent, edge))| {
                format!("{parent} <- {child} ({})", if matches!(edge, Edge::Static(_)) { "static" } else { "dynamic" })
            })
            .collect();
        edges.sort();
        match edges.is_empty() {
            true => "no transforms held".into(),
            false => format!("transforms held: {}", edges.join(", ")),
        }
    }
}

/// The transform a fraction `f` of the way from `a` to `b`: the translation linearly, the
/// rotation along the short arc (normalised linear interpolation, as close to tf2's slerp as
/// a lidar's 10 Hz between two messages needs).
fn interpolate(a: &Transform, b: &Transform, f: f64) -> Transform {
    let lerp = |x: f64, y: f64| x + f * (y - x);
    let (qa, mut qb) = (a.rotation, b.rotation);
    if qa.x * qb.x + qa.y * qb.y + qa.z * qb.z + qa.w * qb.w < 0.0 {
        qb = Quaternion { x: -qb.x, y: -qb.y, z: -qb.z, w: -qb.w };
    }
    let q = [lerp(qa.x, qb.x), lerp(qa.y, qb.y), lerp(qa.z, qb.z), lerp(qa.w, qb.w)];
    let n = q.iter().map(|v| v * v).sum::<f64>().sqrt();
    Transform {
        translation: Vector3 {
            x: lerp(a.translation.x, b.translation.x),
            y: lerp(a.translation.y, b.translation.y),
            z: lerp(a.translation.z, b.translation.z),
        },
        rotation: Quaternion { x: q[0] / n, y: q[1] / n, z: q[2] / n, w: q[3] / n },
    }
}

/// How point clouds are placed in the vehicle frame: `sensor_pose` (x y z roll pitch yaw, m
/// and rad) for every cloud, or else each cloud's frame looked up in TF (the node's
/// `input.base_frame` and `input.sensor_pose`, the trainer's `dataset.*`).
#[derive(Debug, Clone, PartialEq)]
pub struct FramesConfig {
    /// The vehicle frame: clouds are gridded and maps published in it; its z = 0 plane is the
    /// ground (a `base_footprint`-style frame; `ground_z` says otherwise).
    pub base_frame: String,
    /// The clouds' frame in the vehicle frame, standing in for `/tf_static` (whatever the
    /// clouds' frame id); absent: TF.
    pub sensor_pose: Option<[f64; 6]>,
}

impl Default for FramesConfig {
    fn default() -> Self {
        FramesConfig { base_frame: "base_link".into(), sensor_pose: None }
    }
}

impl FramesConfig {
    pub fn validate(&self) -> Result<(), String> {
        if frame_name(&self.base_frame).is_empty() {
            return Err("an empty base frame".into());
        }
        match self.sensor_pose {
            Some(pose) if !pose.iter().all(|v| v.is_finite()) => Err(format!("a sensor pose of {pose:?}")),
            _ => Ok(()),
        }
    }
}

/// Where each cloud's frame sits in the vehicle frame: [`FramesConfig`] and the transforms
/// received so far.
#[derive(Debug, Clone, Default)]
pub struct SensorFrames {
    config: FramesConfig,
    tree: TfTree,
}

impl SensorFrames {
    pub fn new(config: FramesConfig) -> SensorFrames {
        SensorFrames { config, tree: TfTree::default() }
    }

    pub fn base_frame(&self) -> &str {
        frame_name(&self.config.base_frame)
    }

    /// Stores a `/tf_static` or `/tf` message.
    pub fn transforms(&mut self, msg: &TFMessage, is_static: bool) -> Result<(), TfError> {
        self.tree.add(msg, is_static)
    }

    /// Forgets every `/tf` edge and keeps the static ones, as tf2's buffer does when the clock
    /// jumps back.
    pub fn clear_dynamic(&mut self) {
        self.tree.edges.retain(|_, (_, edge)| matches!(edge, Edge::Static(_)));
    }

    /// Where a cloud of frame `frame_id` stamped `stamp` sits in the vehicle frame.
    pub fn sensor_in_base(&self, frame_id: &str, stamp: u64, tolerance_ns: u64) -> Result<Rigid, TfError> {
        match self.config.sensor_pose {
            Some(pose) => Ok(Rigid::from_xyz_rpy(pose)),
            None => self.tree.lookup(self.base_frame(), frame_id, stamp, tolerance_ns),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::msgs::builtin_interfaces::Time;
    use crate::msgs::std_msgs::Header;

    fn close(a: [f64; 3], b: [f64; 3]) -> bool {
        a.iter().zip(b).all(|(x, y)| (x - y).abs() < 1e-9)
    }

    fn stamped(parent: &str, child: &str, sec: i32, pose: [f64; 6]) -> TransformStamped {
        TransformStamped {
            header: Header { stamp: Time { sec, nanosec: 0 }, frame_id: parent.into() },
            child_frame_id: child.into(),
            transform: Rigid::from_xyz_rpy(pose).to_msg(),
        }
    }

    #[test]
    fn roll_pitch_yaw_turn_about_the_fixed_axes_in_that_order() {
        let half = std::f64::consts::FRAC_PI_2;
        // Yaw 90 degrees: the child's x is the parent's y.
        assert!(close(Rigid::from_xyz_rpy([1.0, 2.0, 3.0, 0.0, 0.0, half]).apply([1.0, 0.0, 0.0]), [1.0, 3.0, 3.0]));
        // Pitch 90 degrees: the child's x points down.
        assert!(close(Rigid::from_xyz_rpy([0.0, 0.0, 0.0, 0.0, half, 0.0]).apply([1.0, 0.0, 0.0]), [0.0, 0.0, -1.0]));
        // Roll, then yaw (about the fixed z): the child's y goes to z, and stays there.
        assert!(close(Rigid::from_xyz_rpy([0.0, 0.0, 0.0, half, 0.0, half]).apply([0.0, 1.0, 0.0]), [0.0, 0.0, 1.0]));
        let pose = Rigid::from_xyz_rpy([0.4, -0.1, 1.9, 0.02, 0.0524, 3.1]);
        assert_eq!(
            pose.describe(),
            format!(
                "at 0.400 -0.100 1.900 m, roll {:.2} pitch {:.2} yaw {:.2} deg",
                0.02f64.to_degrees(),
                0.0524f64.to_degrees(),
                3.1f64.to_degrees()
            )
        );
    }

    #[test]
    fn quaternions_round_trip_and_compose_with_inverses() {
        for pose in [[0.4, 0.0, 1.9, 0.0, 0.0524, std::f64::consts::PI], [1.0, 2.0, 3.0, 0.3, -0.2, 0.1], [0.0, 0.0, 0.0, 3.0, 0.1, -2.9]] {
            let rigid = Rigid::from_xyz_rpy(pose);
            let back = Rigid::from_msg(&rigid.to_msg()).unwrap();
            let p = [0.7, -1.3, 2.2];
            assert!(close(back.apply(p), rigid.apply(p)), "{pose:?}");
            assert!(close(rigid.inverse().apply(rigid.apply(p)), p));
            assert!(close(rigid.then(&rigid.inverse()).apply(p), p));
        }
    }

    #[test]
    fn bad_transforms_are_refused_by_name() {
        let mut tree = TfTree::default();
        let mut t = stamped("base_link", "lidar", 0, [0.0; 6]);
        t.transform.rotation.w = 2.0;
        let err = tree.add(&TFMessage { transforms: vec![t.clone()] }, true).unwrap_err().to_string();
        assert_eq!(err, "transform base_link <- lidar: a rotation quaternion of norm 2.0000, not 1");
        t.transform.rotation.w = 1.0;
        t.transform.translation.x = f64::NAN;
        assert!(tree.add(&TFMessage { transforms: vec![t] }, true).unwrap_err().to_string().contains("not finite"));
        let err = tree.add(&TFMessage { transforms: vec![stamped("a", "a", 0, [0.0; 6])] }, true).unwrap_err();
        assert!(matches!(err, TfError::Invalid { .. }));
        for i in 0..MAX_FRAMES {
            tree.add(&TFMessage { transforms: vec![stamped("base_link", &format!("f{i}"), 0, [0.0; 6])] }, true).unwrap();
        }
        let err = tree.add(&TFMessage { transforms: vec![stamped("base_link", "one_more", 0, [0.0; 6])] }, true).unwrap_err();
        assert!(matches!(err, TfError::TooManyFrames { .. }));
    }

    #[test]
    fn a_chain_of_static_transforms_composes_and_siblings_meet_at_their_parent() {
        let mut tree = TfTree::default();
        let msg = TFMessage {
            transforms: vec![
                stamped("/base_footprint", "base_link", 0, [0.0, 0.0, 0.3, 0.0, 0.0, 0.0]),
                stamped("base_link", "lidar_mount", 0, [0.4, 0.0, 1.6, 0.0, 0.0, std::f64::consts::PI]),
                stamped("lidar_mount", "velodyne", 0, [0.0, 0.0, 0.0, 0.0, 0.0524, 0.0]),
                stamped("base_link", "camera", 0, [0.5, 0.1, 1.0, 0.0, 0.0, 0.0]),
            ],
        };
        tree.add(&msg, true).unwrap();
        let lidar = tree.lookup("base_footprint", "velodyne", 5, 0).unwrap();
        let expected = Rigid::from_xyz_rpy([0.4, 0.0, 1.9, 0.0, 0.0, std::f64::consts::PI])
            .then(&Rigid::from_xyz_rpy([0.0, 0.0, 0.0, 0.0, 0.0524, 0.0]));
        assert!(close(lidar.apply([10.0, 0.0, 0.0]), expected.apply([10.0, 0.0, 0.0])));
        // 10 m ahead of a lidar turned round is 9.6 m behind the vehicle, pitched down 3 degrees
        // (in the lidar's frame, whose x points back).
        let p = lidar.apply([10.0, 0.0, 0.0]);
        assert!((p[0] + 10.0 * 0.0524f64.cos() - 0.4).abs() < 1e-9 && (p[2] - (1.9 - 10.0 * 0.0524f64.sin())).abs() < 1e-9, "{p:?}");
        // Siblings: the camera in the lidar's frame goes through base_link, not the root.
        let camera = tree.lookup("velodyne", "camera", 0, 0).unwrap();
        let direct = tree.lookup("base_link", "velodyne", 0, 0).unwrap().inverse().then(&tree.lookup("base_link", "camera", 0, 0).unwrap());
        assert!(close(camera.apply([1.0, 2.0, 3.0]), direct.apply([1.0, 2.0, 3.0])));
        assert_eq!(tree.lookup("base_link", "base_link", 0, 0).unwrap(), Rigid::IDENTITY);
        let err = tree.lookup("base_link", "os_sensor", 0, 0).unwrap_err().to_string();
        assert_eq!(
            err,
            "no transform from `os_sensor` to `base_link` (transforms held: base_footprint <- base_link (static), \
             base_link <- camera (static), base_link <- lidar_mount (static), lidar_mount <- velodyne (static))"
        );
    }

    #[test]
    fn a_dynamic_edge_is_interpolated_at_the_stamp_and_never_extrapolated_beyond_the_tolerance() {
        let mut tree = TfTree::default();
        tree.add(&TFMessage { transforms: vec![stamped("base_link", "gimbal", 0, [0.5, 0.0, 1.0, 0.0, 0.0, 0.0])] }, true).unwrap();
        for (sec, yaw) in [(1, 0.0), (2, 0.4), (3, 0.8)] {
            tree.add(&TFMessage { transforms: vec![stamped("gimbal", "lidar", sec, [0.0, 0.0, 0.0, 0.0, 0.0, yaw])] }, false).unwrap();
        }
        // An older message than the newest is dropped.
        tree.add(&TFMessage { transforms: vec![stamped("gimbal", "lidar", 1, [0.0, 0.0, 0.0, 0.0, 0.0, 3.0])] }, false).unwrap();
        let at = |ns: u64, tol: u64| tree.lookup("base_link", "lidar", ns, tol);
        let mid = at(2_500_000_000, 0).unwrap();
        assert!(close(mid.apply([1.0, 0.0, 0.0]), [0.5 + 0.6f64.cos(), 0.6f64.sin(), 1.0]), "half way: yaw 0.6");
        assert!(close(at(2_000_000_000, 0).unwrap().apply([1.0, 0.0, 0.0]), [0.5 + 0.4f64.cos(), 0.4f64.sin(), 1.0]));
        assert!(at(3_050_000_000, 100_000_000).is_ok(), "within the tolerance of the newest");
        let err = at(3_500_000_000, 100_000_000).unwrap_err();
        assert_eq!(err.to_string(), "the transform gimbal <- lidar at 3500000000 ns is not held (held from 1000000000 to 3000000000 ns)");
        assert!(tree.describe().contains("gimbal <- lidar (dynamic)"));
    }

    #[test]
    fn a_fixed_sensor_pose_stands_in_for_tf() {
        let frames = SensorFrames::new(FramesConfig { sensor_pose: Some([0.4, 0.0, 1.9, 0.0, 0.0, 0.0]), ..Default::default() });
        let p = frames.sensor_in_base("anything", 0, 0).unwrap().apply([1.0, 0.0, 0.0]);
        assert!(close(p, [1.4, 0.0, 1.9]));
        let by_tf = SensorFrames::new(FramesConfig::default());
        assert!(matches!(by_tf.sensor_in_base("velodyne", 0, 0), Err(TfError::Unconnected { .. })));
        assert_eq!(by_tf.sensor_in_base("base_link", 0, 0).unwrap(), Rigid::IDENTITY, "a cloud in the vehicle frame needs no transform");
    }
}
