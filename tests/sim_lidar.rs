//! The simulated lidar against worlds whose answers are known.

use irl_costmap::pose::Pose2;
use irl_costmap::sim::{Blocks, LidarConfig, Material, World};

fn lidar() -> LidarConfig {
    LidarConfig { range_noise: 0.0, intensity_noise: 0.0, dropout: 0.0, ..Default::default() }
}

#[test]
fn a_wall_ahead_is_seen_at_its_distance_in_the_vehicle_frame() {
    let mut world = World::new(40.0, 40.0, 0.05);
    world.fill_box(30.0, 0.0, 31.0, 40.0, Material::Wall, 2.5);
    let blocks = Blocks::new(&world);
    for yaw in [0.0f32, 1.0] {
        // Facing the wall squarely, and turned: the wall is then at x' = 10 / cos(yaw) ... in
        // the vehicle frame, a line; check the distance of the hits to it.
        let pose = Pose2 { x: 20.0, y: 20.0, yaw };
        let points = lidar().scan(&world, &blocks, pose, 1);
        let wall: Vec<_> = points.iter().filter(|p| p[2] > 0.3).collect();
        assert!(wall.len() > 100, "{} wall points", wall.len());
        for p in wall {
            let (wx, _) = pose.to_parent(p[0], p[1]);
            assert!((wx - 30.0).abs() < 0.06, "wall hit at world x {wx}, point {p:?}");
        }
        let ground: Vec<_> = points.iter().filter(|p| p[2].abs() < 0.01).collect();
        assert!(ground.len() > 1000);
        for p in ground {
            let r = (p[0] * p[0] + p[1] * p[1]).sqrt();
            let (wx, _) = pose.to_parent(p[0], p[1]);
            assert!(wx <= 30.05 && r > 2.9, "ground at range {r}, world x {wx}");
        }
    }
}
