//! Planar poses: the vehicle in the odometry frame, and moves between that frame and the
//! vehicle's own (x forward, y left).

use crate::msgs::geometry_msgs::Pose;

/// A position (m) and heading (rad) in the plane.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Pose2 {
    pub x: f32,
    pub y: f32,
    pub yaw: f32,
}

/// A [`Pose2`] ready to move points between its frame and the parent's: a revolution's tens
/// of thousands of points share one sine and cosine (the same numbers as `Pose2`'s moves).
#[derive(Debug, Clone, Copy)]
pub struct Frame2 {
    x: f32,
    y: f32,
    sin: f32,
    cos: f32,
}

impl Frame2 {
    pub fn to_parent(&self, x: f32, y: f32) -> (f32, f32) {
        (self.x + self.cos * x - self.sin * y, self.y + self.sin * x + self.cos * y)
    }

    pub fn to_local(&self, x: f32, y: f32) -> (f32, f32) {
        let (dx, dy) = (x - self.x, y - self.y);
        (self.cos * dx + self.sin * dy, -self.sin * dx + self.cos * dy)
    }
}

impl Pose2 {
    /// The planar part of a 3D pose (roll and pitch dropped).
    pub fn from_pose(pose: &Pose) -> Pose2 {
        Pose2 { x: pose.position.x as f32, y: pose.position.y as f32, yaw: pose.orientation.yaw() as f32 }
    }

    /// A point given in this pose's frame, in the parent frame.
    pub fn to_parent(&self, x: f32, y: f32) -> (f32, f32) {
        self.frame().to_parent(x, y)
    }

    /// A point given in the parent frame, in this pose's frame.
    pub fn to_local(&self, x: f32, y: f32) -> (f32, f32) {
        self.frame().to_local(x, y)
    }

    /// The pose with its heading's sine and cosine computed once, to move many points.
    pub fn frame(&self) -> Frame2 {
        let (sin, cos) = self.yaw.sin_cos();
        Frame2 { x: self.x, y: self.y, sin, cos }
    }

    /// The pose a fraction `t` of the way from `self` to `other` (heading the short way round).
    pub fn lerp(&self, other: &Pose2, t: f32) -> Pose2 {
        let dyaw = (other.yaw - self.yaw + std::f32::consts::PI).rem_euclid(std::f32::consts::TAU) - std::f32::consts::PI;
        Pose2 { x: self.x + t * (other.x - self.x), y: self.y + t * (other.y - self.y), yaw: self.yaw + t * dyaw }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn local_and_parent_are_inverse() {
        let p = Pose2 { x: 3.0, y: -1.0, yaw: 2.5 };
        let (lx, ly) = p.to_local(7.0, 4.0);
        let (x, y) = p.to_parent(lx, ly);
        assert!((x - 7.0).abs() < 1e-5 && (y - 4.0).abs() < 1e-5);
        let ahead = Pose2 { yaw: std::f32::consts::FRAC_PI_2, ..Default::default() }.to_local(0.0, 2.0);
        assert!((ahead.0 - 2.0).abs() < 1e-6 && ahead.1.abs() < 1e-6, "facing +y, +y is ahead");
    }

    #[test]
    fn lerp_turns_the_short_way() {
        let a = Pose2 { yaw: 3.0, ..Default::default() };
        let b = Pose2 { yaw: -3.0, ..Default::default() };
        let mid = a.lerp(&b, 0.5).yaw;
        assert!((mid.abs() - std::f32::consts::PI).abs() < 1e-3, "{mid}");
    }
}
