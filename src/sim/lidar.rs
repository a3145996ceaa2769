//! A spinning multi-beam lidar ray-cast against the 2.5D world, decks and gratings included.

use super::world::{Material, World, DECK_THICKNESS, GRATING_OPEN_FRACTION};
use crate::pose::Pose2;
use crate::tf::Rigid;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// An HDL-32E-like sensor by default: 32 beams from -30.67 deg to +10.67 deg, 10 Hz.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct LidarConfig {
    pub beams: usize,
    pub min_elevation_deg: f32,
    pub max_elevation_deg: f32,
    /// Firings per revolution.
    pub azimuth_steps: usize,
    /// The sensor in the vehicle frame (`base_link`, z up from the ground under the vehicle):
    /// `x y z` (m) and `roll pitch yaw` (rad), as a URDF joint's origin.
    pub mount: [f64; 6],
    pub max_range: f32,
    /// Standard deviation of the range noise (m).
    pub range_noise: f32,
    /// Relative standard deviation of the intensity noise.
    pub intensity_noise: f32,
    /// Probability that a return is lost.
    pub dropout: f32,
}

impl Default for LidarConfig {
    fn default() -> Self {
        LidarConfig {
            beams: 32,
            min_elevation_deg: -30.67,
            max_elevation_deg: 10.67,
            azimuth_steps: 1024,
            mount: [0.0, 0.0, 1.8, 0.0, 0.0, 0.0],
            max_range: 40.0,
            range_noise: 0.02,
            intensity_noise: 0.05,
            dropout: 0.03,
        }
    }
}

/// What a ray hit: where along it, and how bright.
struct Hit {
    t: f32,
    reflectance: f32,
}

impl LidarConfig {
    /// Where the sensor sits on the vehicle.
    pub fn mount(&self) -> Rigid {
        Rigid::from_xyz_rpy(self.mount)
    }

    /// One revolution from `pose`: points `[x, y, z, intensity]` in the vehicle frame (x
    /// forward, z up from the ground under the vehicle). Deterministic for `seed`.
    pub fn scan(&self, world: &World, blocks: &Blocks, pose: Pose2, seed: u64) -> Vec<[f32; 4]> {
        let Some(k) = world.cell(pose.x, pose.y) else { return Vec::new() };
        let ground = world.floor[k];
        // A beam's direction in the sensor frame, turned into the vehicle frame by the mount.
        let mount = self.mount().single();
        let [mx, my, mz] = mount.origin();
        let (ox, oy) = pose.to_parent(mx, my);
        let origin = [ox, oy, ground + mz];
        let (sin_yaw, cos_yaw) = pose.yaw.sin_cos();
        let elevations: Vec<(f32, f32)> = (0..self.beams)
            .map(|b| {
                let t = if self.beams > 1 { b as f32 / (self.beams - 1) as f32 } else { 0.5 };
                let deg = self.min_elevation_deg + t * (self.max_elevation_deg - self.min_elevation_deg);
                deg.to_radians().sin_cos()
            })
            .collect();
        (0..self.azimuth_steps)
            .into_par_iter()
            .flat_map_iter(|a| {
                let mut rng = ChaCha8Rng::seed_from_u64(seed ^ (a as u64).wrapping_mul(0x9e37_79b9_7f4a_7c15));
                let azimuth = a as f32 / self.azimuth_steps as f32 * std::f32::consts::TAU;
                let (sa, ca) = azimuth.sin_cos();
                let mut points = Vec::with_capacity(self.beams);
                for &(se, ce) in &elevations {
                    if rng.random::<f32>() < self.dropout {
                        continue;
                    }
                    // Ray direction in the vehicle frame, then in the world.
                    let [vx, vy, vz] = mount.rotate([ce * ca, ce * sa, se]);
                    let dir = [cos_yaw * vx - sin_yaw * vy, sin_yaw * vx + cos_yaw * vy, vz];
                    let Some(hit) = cast(world, blocks, origin, dir, self.max_range, &mut rng) else { continue };
                    let noise: f32 = rng.sample(StandardNormal);
                    let t = hit.t + self.range_noise * noise;
                    let inoise: f32 = rng.sample(StandardNormal);
                    let intensity = (100.0 * hit.reflectance * (1.0 + self.intensity_noise * inoise)).max(0.0);
                    // Back to the vehicle frame: the same direction, scaled.
                    points.push([mx + vx * t, my + vy * t, mz + vz * t, intensity]);
                }
                points
            })
            .collect()
    }
}

/// Cells per side of a [`Blocks`] block.
const BLOCK: usize = 16;

/// A coarse summary of the world (per 16 x 16 cells: the highest floor, the lowest deck
/// underside, the highest deck top) that lets a ray skip blocks it cannot hit anything in.
#[derive(Debug, Clone)]
pub struct Blocks {
    cols: usize,
    rows: usize,
    max_floor: Vec<f32>,
    min_ceiling: Vec<f32>,
    max_deck_top: Vec<f32>,
}

impl Blocks {
    pub fn new(world: &World) -> Blocks {
        let (cols, rows) = (world.cols.div_ceil(BLOCK), world.rows.div_ceil(BLOCK));
        let mut blocks = Blocks {
            cols,
            rows,
            max_floor: vec![f32::NEG_INFINITY; cols * rows],
            min_ceiling: vec![f32::INFINITY; cols * rows],
            max_deck_top: vec![f32::NEG_INFINITY; cols * rows],
        };
        for r in 0..world.rows {
            for c in 0..world.cols {
                let (k, b) = (r * world.cols + c, (r / BLOCK) * cols + c / BLOCK);
                blocks.max_floor[b] = blocks.max_floor[b].max(world.floor[k]);
                let ceiling = world.ceiling[k];
                if ceiling.is_finite() {
                    blocks.min_ceiling[b] = blocks.min_ceiling[b].min(ceiling);
                    blocks.max_deck_top[b] = blocks.max_deck_top[b].max(ceiling + DECK_THICKNESS);
                }
            }
        }
        blocks
    }
}

/// A 2D DDA over square cells of `size` metres: yields each cell the ray's ground track
/// crosses, with the ray parameters where it enters and leaves.
struct Dda {
    cell: (i64, i64),
    step: (i64, i64),
    t_max: (f32, f32),
    t_delta: (f32, f32),
    t_enter: f32,
}

impl Dda {
    /// Starts in the cell that contains the ray at parameter `t`, clamped to the cell range
    /// `lo..=hi` (so rounding at a block's edge never starts outside it).
    fn new(o: [f32; 3], d: [f32; 3], size: f32, t: f32, lo: (i64, i64), hi: (i64, i64)) -> Dda {
        let at = |i: usize| ((o[i] + d[i] * t) / size).floor() as i64;
        let cell = (at(0).clamp(lo.0, hi.0), at(1).clamp(lo.1, hi.1));
        let step = (if d[0] >= 0.0 { 1 } else { -1 }, if d[1] >= 0.0 { 1 } else { -1 });
        let axis = |c: i64, s: i64, i: usize| {
            if d[i] == 0.0 {
                return (f32::INFINITY, f32::INFINITY);
            }
            let boundary = (c + (s > 0) as i64) as f32 * size;
            ((boundary - o[i]) / d[i], size / d[i].abs())
        };
        let ((tx, dx), (ty, dy)) = (axis(cell.0, step.0, 0), axis(cell.1, step.1, 1));
        Dda { cell, step, t_max: (tx, ty), t_delta: (dx, dy), t_enter: t }
    }

    fn t_exit(&self) -> f32 {
        self.t_max.0.min(self.t_max.1)
    }

    fn advance(&mut self) {
        self.t_enter = self.t_exit();
        if self.t_max.0 < self.t_max.1 {
            self.t_max.0 += self.t_delta.0;
            self.cell.0 += self.step.0;
        } else {
            self.t_max.1 += self.t_delta.1;
            self.cell.1 += self.step.1;
        }
    }
}

/// Marches a ray over the world's blocks, and through the cells of each block it could hit
/// something in, until it meets a surface, a wall face or a deck, or leaves range.
fn cast(world: &World, blocks: &Blocks, o: [f32; 3], d: [f32; 3], max_range: f32, rng: &mut impl Rng) -> Option<Hit> {
    let size = world.resolution * BLOCK as f32;
    let mut coarse = Dda::new(o, d, size, 0.0, (i64::MIN, i64::MIN), (i64::MAX, i64::MAX));
    loop {
        let (bx, by) = coarse.cell;
        if bx < 0 || by < 0 || bx >= blocks.cols as i64 || by >= blocks.rows as i64 {
            return None;
        }
        let b = by as usize * blocks.cols + bx as usize;
        let (t0, t1) = (coarse.t_enter, coarse.t_exit().min(max_range));
        let (za, zb) = (o[2] + d[2] * t0, o[2] + d[2] * t1);
        let (z_lo, z_hi) = (za.min(zb), za.max(zb));
        let clear = z_lo > blocks.max_floor[b] && (z_hi < blocks.min_ceiling[b] || z_lo > blocks.max_deck_top[b]);
        if !clear {
            let lo = (bx * BLOCK as i64, by * BLOCK as i64);
            let hi = (lo.0 + BLOCK as i64 - 1, lo.1 + BLOCK as i64 - 1);
            if let Some(hit) = cast_in_block(world, o, d, Dda::new(o, d, world.resolution, t0, lo, hi), t1, rng) {
                return Some(hit);
            }
        }
        if t1 >= max_range || (d[2] > 0.0 && zb > world.max_height) {
            return None;
        }
        coarse.advance();
    }
}

/// The fine march through one block's cells, up to the ray parameter `t_end`.
fn cast_in_block(world: &World, o: [f32; 3], d: [f32; 3], mut fine: Dda, t_end: f32, rng: &mut impl Rng) -> Option<Hit> {
    while fine.t_enter < t_end {
        let (cx, cy) = fine.cell;
        if cx < 0 || cy < 0 || cx >= world.cols as i64 || cy >= world.rows as i64 {
            return None;
        }
        let k = cy as usize * world.cols + cx as usize;
        let t_enter = fine.t_enter;
        let t_exit = fine.t_exit().min(t_end);
        let z_in = o[2] + d[2] * t_enter;
        let z_out = o[2] + d[2] * t_exit;
        let floor = world.floor[k];
        let material = world.material[k];
        // A face of a taller cell, met on entry.
        if t_enter > 0.0 && z_in <= floor {
            return Some(Hit { t: t_enter, reflectance: material.reflectance() });
        }
        let ceiling = world.ceiling[k];
        if ceiling.is_finite() {
            let top = ceiling + DECK_THICKNESS;
            let deck = Material::Building.reflectance();
            if t_enter > 0.0 && z_in >= ceiling && z_in <= top {
                return Some(Hit { t: t_enter, reflectance: deck });
            }
            if z_in < ceiling && z_out >= ceiling {
                return Some(Hit { t: (ceiling - o[2]) / d[2], reflectance: deck });
            }
            if z_in > top && z_out <= top {
                return Some(Hit { t: (top - o[2]) / d[2], reflectance: deck });
            }
        }
        if z_out <= floor {
            if material == Material::GratedRamp && rng.random::<f32>() < GRATING_OPEN_FRACTION {
                // Through the grating to the ground beneath the deck (ramps stand on z = 0).
                return Some(Hit { t: -o[2] / d[2], reflectance: Material::Road.reflectance() });
            }
            return Some(Hit { t: (floor - o[2]) / d[2], reflectance: material.reflectance() });
        }
        fine.advance();
    }
    None
}
