//! Demonstrations: the vehicle's driven path from `/odom`, and for a grid taken at time t the
//! path it drove next (until `length` metres), in that grid's frame (docs/design.md section 2).

use crate::bag::{BagError, BagReader};
use crate::grid::GridSpec;
use crate::msgs::nav_msgs::Odometry;
use crate::pose::Pose2;

/// The poses of one drive, in time order.
#[derive(Debug, Clone, Default)]
pub struct Trajectory {
    /// Stamps (ns) of the odometry messages.
    pub times: Vec<u64>,
    pub poses: Vec<Pose2>,
}

impl Trajectory {
    /// Reads every odometry message on `topic`, ordered by header stamp.
    pub fn from_bag(reader: &BagReader, topic: &str) -> Result<Trajectory, BagError> {
        let mut samples = Vec::new();
        for msg in reader.messages(&[topic]) {
            let odom: Odometry = msg?.decode()?;
            samples.push((odom.header.stamp.as_nanos(), Pose2::from_pose(&odom.pose.pose)));
        }
        Ok(Trajectory::from_stamped(samples))
    }

    /// Poses with their stamps (ns), in any order.
    pub fn from_stamped(mut samples: Vec<(u64, Pose2)>) -> Trajectory {
        samples.sort_by_key(|s| s.0);
        Trajectory { times: samples.iter().map(|s| s.0).collect(), poses: samples.into_iter().map(|s| s.1).collect() }
    }

    pub fn is_empty(&self) -> bool {
        self.times.is_empty()
    }

    /// The pose at `time`, interpolated between the odometry around it; `None` outside the
    /// recorded span.
    pub fn pose_at(&self, time: u64) -> Option<Pose2> {
        let i = self.times.partition_point(|&t| t < time);
        if i == self.times.len() {
            return None;
        }
        if self.times[i] == time {
            return Some(self.poses[i]);
        }
        if i == 0 {
            return None;
        }
        let (t0, t1) = (self.times[i - 1], self.times[i]);
        Some(self.poses[i - 1].lerp(&self.poses[i], (time - t0) as f32 / (t1 - t0) as f32))
    }

    /// The path driven from `time` until `length` metres further, in the vehicle frame at
    /// `time` (so it starts at the origin); `None` when the recording ends first.
    pub fn future_path(&self, time: u64, length: f32) -> Option<Vec<(f32, f32)>> {
        let here = self.pose_at(time)?;
        let first = self.times.partition_point(|&t| t <= time);
        let mut path = vec![(0.0, 0.0)];
        let mut driven = 0.0;
        let (mut px, mut py) = (here.x, here.y);
        for pose in &self.poses[first..] {
            let step = ((pose.x - px).powi(2) + (pose.y - py).powi(2)).sqrt();
            if driven + step >= length {
                // Stop exactly at `length` metres.
                let f = (length - driven) / step;
                path.push(here.to_local(px + f * (pose.x - px), py + f * (pose.y - py)));
                return Some(path);
            }
            driven += step;
            (px, py) = (pose.x, pose.y);
            path.push(here.to_local(px, py));
        }
        None
    }
}

/// A path (grid-frame metres) as an 8-connected cell path, cut where it leaves the grid.
pub fn rasterize(points: &[(f32, f32)], spec: &GridSpec) -> Vec<usize> {
    let mut cells: Vec<(i64, i64)> = Vec::new();
    for &(x, y) in points {
        let Some((r, c)) = spec.cell_of(x, y) else { break };
        let (r, c) = (r as i64, c as i64);
        match cells.last().copied() {
            None => cells.push((r, c)),
            Some((pr, pc)) => {
                let n = (r - pr).abs().max((c - pc).abs());
                for k in 1..=n {
                    let step = (
                        pr + ((r - pr) as f64 * k as f64 / n as f64).round() as i64,
                        pc + ((c - pc) as f64 * k as f64 / n as f64).round() as i64,
                    );
                    cells.push(step);
                }
            }
        }
    }
    cells.dedup();
    cells.into_iter().map(|(r, c)| r as usize * spec.cols + c as usize).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Driving +y at 1 m/s from (5, 0), one pose a second.
    fn straight() -> Trajectory {
        Trajectory {
            times: (0..30).map(|s| s * 1_000_000_000).collect(),
            poses: (0..30).map(|s| Pose2 { x: 5.0, y: s as f32, yaw: std::f32::consts::FRAC_PI_2 }).collect(),
        }
    }

    #[test]
    fn future_path_is_in_the_vehicle_frame_and_stops_at_its_length() {
        let path = straight().future_path(2_500_000_000, 15.0).unwrap();
        assert_eq!(path[0], (0.0, 0.0));
        let (x, y) = *path.last().unwrap();
        assert!((x - 15.0).abs() < 1e-4 && y.abs() < 1e-4, "straight ahead, 15 m: {x} {y}");
        assert!(path.windows(2).all(|w| w[1].0 > w[0].0));
    }

    #[test]
    fn too_little_future_is_none() {
        assert!(straight().future_path(20_000_000_000, 15.0).is_none());
        assert!(straight().pose_at(40_000_000_000).is_none());
    }
}
