//! Scene presets: the city mix and one scene per corner case of the paper (stairs, bollards,
//! grass, underpass, slope). Each corner case is a 40 m x 30 m tile; the single-case scenes
//! put one tile in a walled yard, with barriers that make the drivers meet the corner case.

use super::world::{Material, World};
use crate::grid::distance_transform;
use crate::pose::Pose2;
use crate::topics::CornerCase;
use rand::Rng;

/// World resolution: fine enough that a 0.1 m bollard is a disc of cells.
pub const WORLD_RESOLUTION: f32 = 0.05;

const TILE_W: f32 = 40.0;
const TILE_H: f32 = 30.0;
/// Yard around a single-case tile.
const MARGIN: f32 = 10.0;
const WALL_TOP: f32 = 2.5;

#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Scene {
    City,
    Stairs,
    Bollards,
    Grass,
    Underpass,
    Slope,
}

impl Scene {
    pub const ALL: [Scene; 6] = [Scene::City, Scene::Stairs, Scene::Bollards, Scene::Grass, Scene::Underpass, Scene::Slope];

    pub fn name(self) -> &'static str {
        match self {
            Scene::City => "city",
            Scene::Stairs => "stairs",
            Scene::Bollards => "bollards",
            Scene::Grass => "grass",
            Scene::Underpass => "underpass",
            Scene::Slope => "slope",
        }
    }

    /// Builds the scene's world; `rng` places the clutter (parked cars, planters).
    pub fn build(self, rng: &mut impl Rng) -> World {
        if self == Scene::City {
            return city(rng);
        }
        let mut world = World::new(TILE_W + 2.0 * MARGIN, TILE_H + 2.0 * MARGIN, WORLD_RESOLUTION);
        let (x0, y0) = (MARGIN, MARGIN);
        let (h, split) = (world.height(), x0 + TILE_W / 2.0);
        match self {
            Scene::Stairs => stairs_tile(&mut world, x0, y0),
            Scene::Bollards => {
                bollards_tile(&mut world, x0, y0);
                // The row of bollards reaches the yard walls: the way across is between them.
                world.fill_box(split - 0.1, 0.0, split + 0.1, y0 + 1.0, Material::Wall, WALL_TOP);
                world.fill_box(split - 0.1, y0 + TILE_H - 1.0, split + 0.1, h, Material::Wall, WALL_TOP);
            }
            Scene::Grass => grass_tile(&mut world, x0, y0),
            Scene::Underpass => {
                underpass_tile(&mut world, x0, y0);
                world.fill_box(split - 0.2, 0.0, split + 0.2, y0, Material::Wall, WALL_TOP);
                world.fill_box(split - 0.2, y0 + TILE_H, split + 0.2, h, Material::Wall, WALL_TOP);
            }
            Scene::Slope => {
                slope_tile(&mut world, x0, y0);
                world.fill_box(split - 0.5, 0.0, split + 0.5, y0, Material::Wall, WALL_TOP);
                world.fill_box(split - 0.5, y0 + TILE_H, split + 0.5, h, Material::Wall, WALL_TOP);
            }
            Scene::City => unreachable!(),
        }
        world.perimeter(0.3, WALL_TOP);
        world
    }
}

/// A platform 0.9 m up, reached by a gentle solid ramp; six 0.15 m steps are the shortcut a
/// driver never takes. In the yard before it, a free-standing flight, three steps up to a 1 m
/// top and three down, with no flat landing (a flat landing is stairs no feature shows): the
/// platform's steps lie between levels, so a 15 m demonstration seldom has them as its
/// shortcut (under a flat cost the policy reached them in 7 % of this scene's demonstrations,
/// E43), while the way across the yard runs over the flight.
fn stairs_tile(w: &mut World, x0: f32, y0: f32) {
    let top = 0.9;
    w.fill_box(x0 + 24.0, y0 + 2.0, x0 + 38.0, y0 + 28.0, Material::Pavement, top);
    w.stairs(x0 + 18.0, y0 + 4.0, x0 + 24.0, y0 + 14.0, 0.0, 0.15, 1.0, true);
    w.stairs(x0 + 3.0, y0 + 4.0, x0 + 6.0, y0 + 14.0, 0.0, 0.15, 1.0, true);
    w.stairs(x0 + 6.0, y0 + 4.0, x0 + 8.0, y0 + 14.0, 0.0, 0.15, 1.0, false);
    w.ramp(x0 + 12.0, y0 + 20.0, x0 + 24.0, y0 + 25.0, 0.0, top, Material::Pavement);
    // Railings where the platform and the ramp drop off.
    w.raise_box(x0 + 12.0, y0 + 19.8, x0 + 24.0, y0 + 20.0, Material::Wall, 1.0);
    w.raise_box(x0 + 12.0, y0 + 25.0, x0 + 24.0, y0 + 25.2, Material::Wall, 1.0);
    for (ya, yb) in [(2.0, 4.0), (14.0, 20.0), (25.0, 28.0)] {
        w.raise_box(x0 + 24.0, y0 + ya, x0 + 24.2, y0 + yb, Material::Wall, 1.0);
    }
    w.raise_box(x0 + 24.0, y0 + 2.0, x0 + 38.0, y0 + 2.2, Material::Wall, 1.0);
    w.raise_box(x0 + 24.0, y0 + 27.8, x0 + 38.0, y0 + 28.0, Material::Wall, 1.0);
    w.raise_box(x0 + 37.8, y0 + 2.0, x0 + 38.0, y0 + 28.0, Material::Wall, 1.0);
}

/// A row of 0.2 m bollards 1.6 m apart (1.4 m gaps: passable for the vehicle, nearly closed
/// for a prior that inflates by 0.6 m), and a 3 x 3 cluster.
fn bollards_tile(w: &mut World, x0: f32, y0: f32) {
    let mut y = 1.0;
    while y < TILE_H {
        w.fill_disc(x0 + TILE_W / 2.0, y0 + y, 0.1, Material::Bollard, 1.0);
        y += 1.6;
    }
    for i in 0..3 {
        for j in 0..3 {
            w.fill_disc(x0 + 30.0 + 2.2 * i as f32, y0 + 6.0 + 2.2 * j as f32, 0.1, Material::Bollard, 1.0);
        }
    }
}

/// A lawn and two small patches, flush with the pavement.
fn grass_tile(w: &mut World, x0: f32, y0: f32) {
    w.fill_box(x0 + 8.0, y0 + 6.0, x0 + 32.0, y0 + 24.0, Material::Grass, 0.0);
    w.fill_box(x0 + 2.0, y0 + 26.0, x0 + 7.0, y0 + 29.0, Material::Grass, 0.0);
    w.fill_box(x0 + 34.0, y0 + 1.0, x0 + 39.0, y0 + 5.0, Material::Grass, 0.0);
}

/// Two buildings joined by a bridge whose underside is 2.6 m up: the 8 m passage beneath.
fn underpass_tile(w: &mut World, x0: f32, y0: f32) {
    w.fill_box(x0 + 14.0, y0, x0 + 26.0, y0 + 11.0, Material::Building, 6.0);
    w.fill_box(x0 + 14.0, y0 + 19.0, x0 + 26.0, y0 + TILE_H, Material::Building, 6.0);
    w.deck(x0 + 14.0, y0 + 11.0, x0 + 26.0, y0 + 19.0, 2.6);
}

/// A bridge over a wall: grated ramps up to 1 m (10 %), a platform, and down again.
fn slope_tile(w: &mut World, x0: f32, y0: f32) {
    let (ya, yb) = (y0 + 12.0, y0 + 17.0);
    w.fill_box(x0 + 19.5, y0, x0 + 20.5, y0 + TILE_H, Material::Wall, WALL_TOP);
    w.ramp(x0 + 8.0, ya, x0 + 18.0, yb, 0.0, 1.0, Material::GratedRamp);
    w.fill_box(x0 + 18.0, ya, x0 + 22.0, yb, Material::Pavement, 1.0);
    w.ramp(x0 + 22.0, ya, x0 + 32.0, yb, 1.0, 0.0, Material::GratedRamp);
    w.raise_box(x0 + 8.0, ya - 0.2, x0 + 32.0, ya, Material::Wall, 1.0);
    w.raise_box(x0 + 8.0, yb, x0 + 32.0, yb + 0.2, Material::Wall, 1.0);
}

/// 100 m x 100 m: a crossroads of roads lined with parked cars, a corner case in each
/// quadrant, lawns with kerbs and buildings between them.
fn city(rng: &mut impl Rng) -> World {
    let mut w = World::new(100.0, 100.0, WORLD_RESOLUTION);
    w.fill_box(0.0, 45.0, 100.0, 55.0, Material::Road, 0.0);
    w.fill_box(45.0, 0.0, 55.0, 100.0, Material::Road, 0.0);
    stairs_tile(&mut w, 2.0, 2.0);
    bollards_tile(&mut w, 57.0, 2.0);
    slope_tile(&mut w, 2.0, 62.0);
    underpass_tile(&mut w, 57.0, 62.0);
    // Kerbed lawns between the tiles and the road.
    for (x, y) in [(4.0, 35.0), (60.0, 35.0), (4.0, 57.0), (60.0, 57.0)] {
        w.fill_box(x, y, x + 30.0, y + 5.0, Material::Curb, 0.12);
        w.fill_box(x + 0.15, y + 0.15, x + 29.85, y + 4.85, Material::Grass, 0.12);
    }
    // Parked cars along both roads, away from the crossing.
    for side in [43.6f32, 56.4] {
        let mut along = 3.0f32;
        while along < 96.0 {
            if (along - 50.0).abs() > 9.0 && rng.random::<f32>() < 0.6 {
                w.fill_rotated_box(Pose2 { x: along, y: side, yaw: 0.0 }, 4.2, 1.8, Material::Car, 1.5);
                w.fill_rotated_box(Pose2 { x: side, y: along, yaw: std::f32::consts::FRAC_PI_2 }, 4.2, 1.8, Material::Car, 1.5);
            }
            along += 5.5 + rng.random::<f32>() * 2.0;
        }
    }
    w.fill_box(36.0, 4.0, 42.0, 30.0, Material::Building, 8.0);
    w.fill_box(92.0, 70.0, 98.0, 96.0, Material::Building, 8.0);
    w.perimeter(0.3, WALL_TOP);
    w
}

/// The corner-case class of every world cell; `lethal` is the true lethal mask (the drivable
/// classes only take cells it leaves free).
pub fn corner_cases(world: &World, lethal: &[bool]) -> Vec<CornerCase> {
    let bollard: Vec<bool> = world.material.iter().map(|m| *m == Material::Bollard).collect();
    let dist = distance_transform(&bollard, world.rows, world.cols);
    let near = 0.7 / world.resolution;
    (0..world.material.len())
        .map(|k| match world.material[k] {
            Material::Stairs => CornerCase::Stairs,
            Material::Grass => CornerCase::Grass,
            Material::Bollard => CornerCase::BollardCore,
            _ if lethal[k] => CornerCase::None,
            Material::GratedRamp => CornerCase::Slope,
            m if m.drivable() && dist[k] <= near => CornerCase::BollardSurroundings,
            m if m.drivable() && world.ceiling[k].is_finite() => CornerCase::UnderpassFloor,
            _ => CornerCase::None,
        })
        .collect()
}
