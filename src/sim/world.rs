//! The 2.5D world: per cell a top-surface height, an optional overhead deck (underpasses) and
//! a material, at a few centimetres' resolution so thin bollards stay thin.

use crate::grid::distance_transform;
use crate::pose::Pose2;

/// What a cell is made of: its lidar reflectance and whether a vehicle may drive on it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Material {
    Road,
    Pavement,
    /// A kerb around lawns and planters: low (below the prior's threshold) but not drivable.
    Curb,
    /// Flat, not drivable; only its (high, near-infrared) reflectance tells it from pavement.
    Grass,
    Wall,
    Building,
    Car,
    /// Thin posts, lethal with only a careful driver's clearance.
    Bollard,
    /// Each step lower than the prior's height threshold, not drivable.
    Stairs,
    /// A drivable steel-grating ramp: the lidar sees both the deck and the ground through it,
    /// so its cells have a height range above the prior's threshold.
    GratedRamp,
}

impl Material {
    /// Near-infrared reflectance in [0, 1] (the lidar's intensity is 100 x this).
    pub fn reflectance(self) -> f32 {
        match self {
            Material::Road => 0.12,
            Material::Pavement => 0.35,
            Material::Curb => 0.45,
            Material::Grass => 0.70,
            Material::Wall => 0.50,
            Material::Building => 0.40,
            Material::Car => 0.80,
            Material::Bollard => 0.60,
            Material::Stairs => 0.38,
            Material::GratedRamp => 0.55,
        }
    }

    /// The world's semantics: may the vehicle drive here?
    pub fn drivable(self) -> bool {
        matches!(self, Material::Road | Material::Pavement | Material::GratedRamp)
    }
}

/// Thickness of an overhead deck: rays passing above `ceiling + DECK_THICKNESS` miss it.
pub const DECK_THICKNESS: f32 = 0.6;

/// Fraction of a grated ramp's area that lets a ray through to the ground below.
pub const GRATING_OPEN_FRACTION: f32 = 0.5;

#[derive(Debug, Clone)]
pub struct World {
    /// Metres per cell.
    pub resolution: f32,
    /// Cells along x.
    pub cols: usize,
    /// Cells along y.
    pub rows: usize,
    /// Height of the top surface (ground, kerb, wall top, step, ramp deck).
    pub floor: Vec<f32>,
    /// Underside of an overhead deck; `INFINITY` where the sky is open.
    pub ceiling: Vec<f32>,
    pub material: Vec<Material>,
    /// The highest surface, so rays climbing past it stop early.
    pub max_height: f32,
}

impl World {
    /// A flat pavement world of `width` x `height` metres.
    pub fn new(width: f32, height: f32, resolution: f32) -> World {
        let cols = (width / resolution).round() as usize;
        let rows = (height / resolution).round() as usize;
        let n = rows * cols;
        World {
            resolution,
            cols,
            rows,
            floor: vec![0.0; n],
            ceiling: vec![f32::INFINITY; n],
            material: vec![Material::Pavement; n],
            max_height: 0.0,
        }
    }

    pub fn width(&self) -> f32 {
        self.cols as f32 * self.resolution
    }

    pub fn height(&self) -> f32 {
        self.rows as f32 * self.resolution
    }

    /// The index of the cell containing (x, y), if inside the world.
    #[inline]
    pub fn cell(&self, x: f32, y: f32) -> Option<usize> {
        // Truncation is the floor inside [0, cols) (see GridSpec::cell_of).
        let c = x / self.resolution;
        let r = y / self.resolution;
        if !(c >= 0.0 && r >= 0.0) || c >= self.cols as f32 || r >= self.rows as f32 {
            return None;
        }
        Some(r as usize * self.cols + c as usize)
    }

    /// Applies `paint(x, y, cell)` to every cell whose centre is inside the axis-aligned box.
    fn paint_box(&mut self, x0: f32, y0: f32, x1: f32, y1: f32, mut paint: impl FnMut(&mut World, f32, f32, usize)) {
        let res = self.resolution;
        let c0 = ((x0.min(x1) / res).round().max(0.0) as usize).min(self.cols);
        let c1 = ((x0.max(x1) / res).round().max(0.0) as usize).min(self.cols);
        let r0 = ((y0.min(y1) / res).round().max(0.0) as usize).min(self.rows);
        let r1 = ((y0.max(y1) / res).round().max(0.0) as usize).min(self.rows);
        for r in r0..r1 {
            for c in c0..c1 {
                let (x, y) = ((c as f32 + 0.5) * res, (r as f32 + 0.5) * res);
                paint(self, x, y, r * self.cols + c);
            }
        }
    }

    fn set(&mut self, k: usize, material: Material, floor: f32) {
        self.material[k] = material;
        self.floor[k] = floor;
        self.max_height = self.max_height.max(floor);
    }

    /// An axis-aligned block of `material` whose top is at `top`.
    pub fn fill_box(&mut self, x0: f32, y0: f32, x1: f32, y1: f32, material: Material, top: f32) {
        self.paint_box(x0, y0, x1, y1, |w, _, _, k| w.set(k, material, top));
    }

    /// A block raised `height` above the surface already there (railings on a deck).
    pub fn raise_box(&mut self, x0: f32, y0: f32, x1: f32, y1: f32, material: Material, height: f32) {
        self.paint_box(x0, y0, x1, y1, |w, _, _, k| {
            let top = w.floor[k] + height;
            w.set(k, material, top)
        });
    }

    /// A box of `length` x `width` centred at `centre`, its length along the centre's yaw
    /// (parked cars).
    pub fn fill_rotated_box(&mut self, centre: Pose2, length: f32, width: f32, material: Material, top: f32) {
        let Pose2 { x: cx, y: cy, yaw } = centre;
        let reach = 0.5 * (length * length + width * width).sqrt();
        let (s, c) = yaw.sin_cos();
        self.paint_box(cx - reach, cy - reach, cx + reach, cy + reach, |w, x, y, k| {
            let (dx, dy) = (x - cx, y - cy);
            let (u, v) = (c * dx + s * dy, -s * dx + c * dy);
            if u.abs() <= length / 2.0 && v.abs() <= width / 2.0 {
                w.set(k, material, top);
            }
        });
    }

    /// A disc of `radius` at (cx, cy) (bollards).
    pub fn fill_disc(&mut self, cx: f32, cy: f32, radius: f32, material: Material, top: f32) {
        self.paint_box(cx - radius, cy - radius, cx + radius, cy + radius, |w, x, y, k| {
            if (x - cx).powi(2) + (y - cy).powi(2) <= radius * radius {
                w.set(k, material, top);
            }
        });
    }

    /// Stairs climbing toward +x (`toward_plus_x`) or -x from `base`: steps of `rise` over
    /// `run` metres each.
    #[allow(clippy::too_many_arguments)] // a box's corners, as in every painting call here
    pub fn stairs(&mut self, x0: f32, y0: f32, x1: f32, y1: f32, base: f32, rise: f32, run: f32, toward_plus_x: bool) {
        self.paint_box(x0, y0, x1, y1, |w, x, _, k| {
            let along = if toward_plus_x { x - x0 } else { x1 - x };
            let step = (along / run).floor() + 1.0;
            w.set(k, Material::Stairs, base + rise * step);
        });
    }

    /// A ramp from height `from` at x0 to `to` at x1, of `material` (solid or grated).
    #[allow(clippy::too_many_arguments)] // a box's corners, as in every painting call here
    pub fn ramp(&mut self, x0: f32, y0: f32, x1: f32, y1: f32, from: f32, to: f32, material: Material) {
        self.paint_box(x0, y0, x1, y1, |w, x, _, k| {
            let t = ((x - x0) / (x1 - x0)).clamp(0.0, 1.0);
            w.set(k, material, from + t * (to - from));
        });
    }

    /// An overhead deck whose underside is at `underside` (an underpass roof).
    pub fn deck(&mut self, x0: f32, y0: f32, x1: f32, y1: f32, underside: f32) {
        self.paint_box(x0, y0, x1, y1, |w, _, _, k| w.ceiling[k] = underside);
        self.max_height = self.max_height.max(underside + DECK_THICKNESS);
    }

    /// Walls of `thickness` around the world's edge.
    pub fn perimeter(&mut self, thickness: f32, top: f32) {
        let (w, h) = (self.width(), self.height());
        self.fill_box(0.0, 0.0, w, thickness, Material::Wall, top);
        self.fill_box(0.0, h - thickness, w, h, Material::Wall, top);
        self.fill_box(0.0, 0.0, thickness, h, Material::Wall, top);
        self.fill_box(w - thickness, 0.0, w, h, Material::Wall, top);
    }

    /// The true lethal mask: every non-drivable cell, inflated by the vehicle's half width plus
    /// a careful driver's `clearance`, so a drivable cell is one the vehicle's centre may pass.
    pub fn lethal_mask(&self, inflation: f32) -> Vec<bool> {
        let blocked: Vec<bool> = self.material.iter().map(|m| !m.drivable()).collect();
        let dist = distance_transform(&blocked, self.rows, self.cols);
        let cells = inflation / self.resolution;
        dist.iter().map(|&d| d <= cells).collect()
    }
}
