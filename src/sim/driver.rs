//! Drivers: each with its own style, planning routes on the true cost with noise (soft-optimal
//! choices), and following them with a kinematic vehicle at 50 Hz.
//!
//! Demonstrations must decide something (docs/design.md section 4): most goals lie where the
//! straight way crosses an obstacle or a corner case, so the driven path shows what the driver
//! avoids and what it does not; and routes chain without stopping to pivot: before a route
//! ends, the next is planned from a few metres before its end toward a goal ahead.

use super::world::{Material, World};
use crate::grid::distance_transform;
use crate::pose::Pose2;
use crate::topics::CornerCase;
use rand::Rng;
use rand_distr::StandardNormal;
use std::cmp::Reverse;
use std::collections::BinaryHeap;

/// Metres per cell of the planning grid.
pub const PLAN_RESOLUTION: f32 = 0.25;

/// How one driver likes to drive.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DriverStyle {
    /// Cruise speed (m/s).
    pub speed: f32,
    /// Distance beyond the lethal region inside which the driver is uneasy (m).
    pub margin: f32,
    /// Preferred distance to the nearest obstacle: keeps to an edge or to the middle (m).
    pub lane: f32,
    /// Extra cost per metre on the road rather than the pavement.
    pub road_aversion: f32,
    /// How much the driver's route choices vary (log-normal cost noise).
    pub noise: f32,
}

impl DriverStyle {
    pub fn sample(rng: &mut impl Rng) -> DriverStyle {
        DriverStyle {
            speed: rng.random_range(1.0..2.2),
            margin: rng.random_range(0.15..0.8),
            lane: rng.random_range(0.8..3.0),
            road_aversion: rng.random_range(0.0..1.0),
            noise: rng.random_range(0.15..0.5),
        }
    }
}

/// The planning grid: true lethal cells at [`PLAN_RESOLUTION`] and the clearance of the rest.
#[derive(Debug, Clone)]
pub struct PlanningMap {
    pub cols: usize,
    pub rows: usize,
    pub lethal: Vec<bool>,
    /// Distance to the nearest lethal cell (m).
    pub clearance: Vec<f32>,
    pub road: Vec<bool>,
    /// Cells a demonstration says something about: lethal, or a corner case (drivable or not).
    pub telling: Vec<bool>,
    /// Corner-case cells (drivable or not): where the prior is wrong, the drivers must show it.
    pub corner_case: Vec<bool>,
}

impl PlanningMap {
    /// Downsamples the world's true lethal mask: a planning cell is lethal when any world
    /// cell inside it is (and telling when any is lethal or a corner case).
    pub fn new(world: &World, lethal_world: &[bool], corner_cases: &[CornerCase]) -> PlanningMap {
        let ratio = (PLAN_RESOLUTION / world.resolution).round() as usize;
        let (cols, rows) = (world.cols / ratio, world.rows / ratio);
        let mut lethal = vec![false; rows * cols];
        let mut road = vec![false; rows * cols];
        let mut corner_case = vec![false; rows * cols];
        for r in 0..rows * ratio {
            for c in 0..cols * ratio {
                let k = (r / ratio) * cols + c / ratio;
                let w = r * world.cols + c;
                lethal[k] |= lethal_world[w];
                road[k] |= world.material[w] == Material::Road;
                corner_case[k] |= corner_cases[w] != CornerCase::None;
            }
        }
        let telling = lethal.iter().zip(&corner_case).map(|(&l, &c)| l || c).collect();
        let clearance = distance_transform(&lethal, rows, cols).into_iter().map(|d| d * PLAN_RESOLUTION).collect();
        PlanningMap { cols, rows, lethal, clearance, road, telling, corner_case }
    }

    /// Whether the straight segment between two points crosses one of `cells` (sampled every
    /// half cell).
    fn crosses(&self, cells: &[bool], (x0, y0): (f32, f32), (x1, y1): (f32, f32)) -> bool {
        let steps = ((x1 - x0).hypot(y1 - y0) / (0.5 * PLAN_RESOLUTION)).ceil() as usize;
        (0..=steps).any(|i| {
            let t = i as f32 / steps.max(1) as f32;
            self.cell(x0 + t * (x1 - x0), y0 + t * (y1 - y0)).is_some_and(|k| cells[k])
        })
    }

    pub fn cell(&self, x: f32, y: f32) -> Option<usize> {
        let (c, r) = ((x / PLAN_RESOLUTION).floor(), (y / PLAN_RESOLUTION).floor());
        (c >= 0.0 && r >= 0.0 && (c as usize) < self.cols && (r as usize) < self.rows).then(|| r as usize * self.cols + c as usize)
    }

    pub fn center(&self, k: usize) -> (f32, f32) {
        (((k % self.cols) as f32 + 0.5) * PLAN_RESOLUTION, ((k / self.cols) as f32 + 0.5) * PLAN_RESOLUTION)
    }

    /// The cost per metre of each cell for this driver on this route: the style's terms times a
    /// smooth log-normal noise field (a coarse random grid, bilinearly interpolated).
    fn route_costs(&self, style: &DriverStyle, rng: &mut impl Rng) -> Vec<f32> {
        const NOISE_CELL: usize = 16; // 4 m
        let (nc, nr) = (self.cols / NOISE_CELL + 2, self.rows / NOISE_CELL + 2);
        let coarse: Vec<f32> = (0..nc * nr).map(|_| style.noise * rng.sample::<f32, _>(StandardNormal)).collect();
        (0..self.rows * self.cols)
            .map(|k| {
                let d = self.clearance[k];
                let margin = 4.0 * (1.0 - d / style.margin).max(0.0);
                let rim = if d < RIM_CLEARANCE { RIM_COST } else { 0.0 };
                let lane = 0.3 * ((d - style.lane) / style.lane).powi(2).min(1.0);
                let road = if self.road[k] { style.road_aversion } else { 0.0 };
                let (fx, fy) = ((k % self.cols) as f32 / NOISE_CELL as f32, (k / self.cols) as f32 / NOISE_CELL as f32);
                let (ix, iy) = (fx as usize, fy as usize);
                let (tx, ty) = (fx - ix as f32, fy - iy as f32);
                let at = |x: usize, y: usize| coarse[y * nc + x];
                let noise = (1.0 - ty) * ((1.0 - tx) * at(ix, iy) + tx * at(ix + 1, iy))
                    + ty * ((1.0 - tx) * at(ix, iy + 1) + tx * at(ix + 1, iy + 1));
                (1.0 + margin + rim + lane + road) * noise.exp()
            })
            .collect()
    }

    /// The cheapest 8-connected path from `start` to `goal` under `costs`, as cell indices.
    fn shortest_path(&self, costs: &[f32], start: usize, goal: usize) -> Option<Vec<usize>> {
        let n = self.rows * self.cols;
        let mut dist = vec![f32::INFINITY; n];
        let mut prev = vec![usize::MAX; n];
        let mut heap = BinaryHeap::new();
        dist[start] = 0.0;
        // Non-negative f32 order like their bit patterns.
        heap.push(Reverse((0u32, start)));
        while let Some(Reverse((bits, k))) = heap.pop() {
            let d = f32::from_bits(bits);
            if k == goal {
                break;
            }
            if d > dist[k] {
                continue;
            }
            let (r, c) = ((k / self.cols) as i64, (k % self.cols) as i64);
            for (dr, dc) in NEIGHBOURS {
                let (nr, nc) = (r + dr, c + dc);
                if nr < 0 || nc < 0 || nr >= self.rows as i64 || nc >= self.cols as i64 {
                    continue;
                }
                let j = nr as usize * self.cols + nc as usize;
                if self.lethal[j] {
                    continue;
                }
                let len = if dr != 0 && dc != 0 { std::f32::consts::SQRT_2 } else { 1.0 } * PLAN_RESOLUTION;
                let nd = d + len * 0.5 * (costs[k] + costs[j]);
                if nd < dist[j] {
                    dist[j] = nd;
                    prev[j] = k;
                    heap.push(Reverse((nd.to_bits(), j)));
                }
            }
        }
        if !dist[goal].is_finite() {
            return None;
        }
        let mut path = vec![goal];
        while let Some(&last) = path.last() {
            if last == start {
                break;
            }
            path.push(prev[last]);
        }
        path.reverse();
        Some(path)
    }

    /// A random drivable cell with at least `clearance` metres to anything lethal.
    pub fn random_free_cell(&self, rng: &mut impl Rng, clearance: f32) -> usize {
        loop {
            let k = rng.random_range(0..self.rows * self.cols);
            if self.clearance[k] >= clearance {
                return k;
            }
        }
    }
}

/// Cells this near the lethal region (m: the planning cells beside it, diagonals too) cost every
/// driver [`RIM_COST`] more per metre, whatever its margin: a route along them put the
/// vehicle's centre within a few centimetres of the true lethal rim, and corner cutting onto it
/// (5 % of the city's 15 m windows, E36). A gap between bollards is such cells only, and stays
/// open.
const RIM_CLEARANCE: f32 = 0.4;
const RIM_COST: f32 = 4.0;

const NEIGHBOURS: [(i64, i64); 8] = [(-1, -1), (-1, 0), (-1, 1), (0, -1), (0, 1), (1, -1), (1, 0), (1, 1)];

/// Where a chained route starts: the directions the current route arrives in (rad), over its
/// last half metre and over [`APPROACH`].
#[derive(Debug, Clone, Copy)]
struct Junction {
    heading: f32,
    approach: f32,
}

/// One driver in one world: routes, a pure-pursuit controller and a unicycle model.
pub struct Drive<'a> {
    map: &'a PlanningMap,
    style: DriverStyle,
    pub pose: Pose2,
    /// Forward speed (m/s) and yaw rate (rad/s) of the last step.
    pub speed: f32,
    pub yaw_rate: f32,
    route: Vec<(f32, f32)>,
    next_waypoint: usize,
    /// Steps to wait before planning again after no route was found.
    replan_in: u32,
    /// No route ahead could be chained onto this one: the next is planned at its end.
    dead_end: bool,
}

/// Share of the goals whose straight way must cross an obstacle or a corner case...
const TELLING_GOALS: f64 = 0.8;
/// ...of which, where the world has any, a corner case: an obstacle's detour says little about
/// stairs; drawn at random, the way to a goal ran across the stairs' corner scene's steps in
/// 7 % of its demonstrations (E43).
const CORNER_CASE_GOALS: f64 = 0.5;
/// Goals of a chained route lie within this angle of the heading at the junction (rad)...
const AHEAD: f32 = 1.0;
/// ...or, where nothing is reachable there (a road into the world's edge), within this one: a
/// sharp turn, still driven without a stop.
const AHEAD_WIDE: f32 = 1.9;
/// A chained route must also leave within the cone of the direction the route arrives at the
/// junction from over this many metres: a turn just before the junction adds to the next
/// route's first (city seed 41: a 45-degree turn, then a 105-degree one leaving through a
/// bollard gap, cut into the next post).
const APPROACH: f32 = 2.0;
/// The next route is planned when this much of the current one is left (m)...
const CHAIN_AT: f32 = 8.0;
/// ...starting this far before its end, so that the junction is driven without a stop (m).
const JUNCTION_BEFORE_END: f32 = 4.0;

/// Route waypoints (0.25 m apart) searched ahead for the closest one: 5 m.
const WAYPOINT_SEARCH: usize = 20;

/// Lateral acceleration the drivers allow in curves (m/s^2).
const MAX_LATERAL_ACCEL: f32 = 0.8;
const MAX_ACCEL: f32 = 1.0;
const MAX_YAW_RATE: f32 = 1.2;
/// Pure pursuit's target may cut the route by this share of its clearance ([`Drive::pursuit_target`])...
const CUT_SHARE: f32 = 0.5;
/// ...but lies at least this far ahead (m): nearer, the steering would swing at every waypoint.
const MIN_LOOKAHEAD: f32 = 0.75;
/// A route's last waypoints, and sharp turns, are driven at this speed (m/s).
const CREEP_SPEED: f32 = 0.3;
const END_WAYPOINTS: usize = 3;
/// The route's curvature at a waypoint is its turn between the waypoints this many before and
/// after it (1 m: longer than the planning grid's 45-degree steps).
const CURVE_SPAN: usize = 4;

impl<'a> Drive<'a> {
    /// Starts at a random free spot, facing its first route.
    pub fn new(map: &'a PlanningMap, style: DriverStyle, rng: &mut impl Rng) -> Drive<'a> {
        let start = map.random_free_cell(rng, 1.0);
        let (x, y) = map.center(start);
        let mut drive = Drive {
            map,
            style,
            pose: Pose2 { x, y, yaw: 0.0 },
            speed: 0.0,
            yaw_rate: 0.0,
            route: Vec::new(),
            next_waypoint: 0,
            replan_in: 0,
            dead_end: false,
        };
        drive.route = drive.route_from((x, y), None, 0.0, rng).unwrap_or_default();
        if let Some(&(tx, ty)) = drive.route.get(4.min(drive.route.len().saturating_sub(1))) {
            drive.pose.yaw = (ty - y).atan2(tx - x);
        }
        drive
    }

    /// A route from `from` to a random goal 15-60 m away; from a junction, within `cone` of
    /// its heading (and leaving within `cone` of its heading and its approach); most goals are
    /// telling ([`TELLING_GOALS`]). `None` if none is found reachable.
    fn route_from(&self, from: (f32, f32), junction: Option<Junction>, cone: f32, rng: &mut impl Rng) -> Option<Vec<(f32, f32)>> {
        let start = self.map.cell(from.0, from.1)?;
        let crossing = match rng.random::<f64>() {
            u if u < CORNER_CASE_GOALS && self.map.corner_case.contains(&true) => Some(&self.map.corner_case),
            u if u < TELLING_GOALS => Some(&self.map.telling),
            _ => None,
        };
        for attempt in 0..200 {
            let goal = self.map.random_free_cell(rng, self.style.margin.max(0.5));
            let (gx, gy) = self.map.center(goal);
            let dist = (gx - from.0).hypot(gy - from.1);
            let ahead = junction.is_none_or(|j| wrap_angle((gy - from.1).atan2(gx - from.0) - j.heading).abs() <= cone);
            // Past the first hundred tries, any goal ahead will do.
            if !(15.0..=60.0).contains(&dist)
                || !ahead
                || (attempt < 100 && crossing.is_some_and(|cells| !self.map.crosses(cells, from, (gx, gy))))
            {
                continue;
            }
            let costs = self.map.route_costs(&self.style, rng);
            let Some(path) = self.map.shortest_path(&costs, start, goal) else { continue };
            let route: Vec<(f32, f32)> = path.into_iter().map(|k| self.map.center(k)).collect();
            // A goal ahead may still be reached by turning back first: not a chained route. Its
            // first metre is checked as well as its first 3 m: a hairpin back past the junction
            // stays within 3 m of it (seed 24: the vehicle cut the hairpin, into a wall).
            let turns_back = junction.is_some_and(|j| {
                [1.0, 3.0].iter().any(|&reach| {
                    let leaves = route.iter().find(|(x, y)| (x - from.0).hypot(y - from.1) >= reach);
                    leaves.is_some_and(|(x, y)| {
                        let direction = (y - from.1).atan2(x - from.0);
                        [j.heading, j.approach].iter().any(|h| wrap_angle(direction - h).abs() > cone)
                    })
                })
            });
            if !turns_back {
                return Some(route);
            }
        }
        None
    }

    /// Metres of route left from the next waypoint to the end.
    fn route_left(&self) -> f32 {
        self.route[self.next_waypoint.min(self.route.len())..].windows(2).map(|w| (w[1].0 - w[0].0).hypot(w[1].1 - w[0].1)).sum()
    }

    /// The waypoint `metres` along the route before waypoint `from`, or `earliest` if that
    /// comes first.
    fn waypoint_before(&self, from: usize, metres: f32, earliest: usize) -> usize {
        let (mut i, mut back) = (from, 0.0);
        while i > earliest && back < metres {
            let (a, b) = (self.route[i - 1], self.route[i]);
            back += (b.0 - a.0).hypot(b.1 - a.1);
            i -= 1;
        }
        i
    }

    /// Chains the next route onto this one: from a waypoint [`JUNCTION_BEFORE_END`] before the
    /// end, toward a goal ahead of the heading there ([`AHEAD`], else [`AHEAD_WIDE`]), leaving
    /// within that cone of its [`APPROACH`] too. Leaves the route as it is if none is found (the
    /// driver then stops at its end and plans from there).
    fn chain(&mut self, rng: &mut impl Rng) -> bool {
        let junction = self.waypoint_before(self.route.len() - 1, JUNCTION_BEFORE_END, self.next_waypoint + 1);
        let at = self.route[junction];
        let direction_from = |(x, y): (f32, f32)| (at.1 - y).atan2(at.0 - x);
        let j = Junction {
            heading: direction_from(self.route[junction.saturating_sub(2)]),
            approach: direction_from(self.route[self.waypoint_before(junction, APPROACH, 0)]),
        };
        match self.route_from(at, Some(j), AHEAD, rng).or_else(|| self.route_from(at, Some(j), AHEAD_WIDE, rng)) {
            Some(next) => {
                self.route.truncate(junction);
                self.route.extend(next);
                true
            }
            None => false,
        }
    }

    /// The fastest speed from which the route ahead can still be followed: the speed each
    /// curve within braking distance allows (by lateral acceleration and yaw rate), and the
    /// creep speed at the route's last waypoints, plus what braking gains on the way there.
    /// Without the curves a driver reached a sharp junction too fast, cut it and left the road
    /// (seed 41: the world); braking only on the last waypoints, a driver ran 0.3 m past a goal
    /// beside a railing, onto the lethal region (stairs scene, seed 13). Chained routes never
    /// come near their end.
    fn speed_limit_ahead(&self) -> f32 {
        let horizon = self.speed.max(self.style.speed).powi(2) / (2.0 * MAX_ACCEL) + 1.0;
        let route = &self.route[self.next_waypoint.saturating_sub(CURVE_SPAN)..];
        let (mut limit, mut along) = (f32::INFINITY, 0.0f32);
        for w in route.windows(2 * CURVE_SPAN + 1) {
            let (a, b, c) = (w[0], w[CURVE_SPAN], w[2 * CURVE_SPAN]);
            let (ab, bc) = ((b.0 - a.0).hypot(b.1 - a.1), (c.0 - b.0).hypot(c.1 - b.1));
            let turn = wrap_angle((c.1 - b.1).atan2(c.0 - b.0) - (b.1 - a.1).atan2(b.0 - a.0)).abs();
            let curvature = turn / (0.5 * (ab + bc)).max(1e-3);
            let allowed = (MAX_LATERAL_ACCEL / curvature.max(1e-3)).sqrt().min(MAX_YAW_RATE / curvature.max(1e-3));
            limit = limit.min((allowed * allowed + 2.0 * MAX_ACCEL * along).sqrt());
            along += (w[CURVE_SPAN + 1].0 - b.0).hypot(w[CURVE_SPAN + 1].1 - b.1);
            if along > horizon {
                break;
            }
        }
        let to_creep = (self.route_left() - END_WAYPOINTS as f32 * PLAN_RESOLUTION).max(0.0);
        limit.min((CREEP_SPEED.powi(2) + 2.0 * MAX_ACCEL * to_creep).sqrt())
    }

    /// The route point pure pursuit steers to from `p`: the first one `lookahead` away, or the
    /// last before it to whose straight way the route stays within [`CUT_SHARE`] of its
    /// clearance: pure pursuit cuts a turn about as far as the chord to its target, and with a
    /// fixed lookahead it clipped the post beside a bollard gap (bollards seed 45: 2 m at
    /// 1.8 m/s, turning past a gap 0.75 m wide).
    fn pursuit_target(&self, p: Pose2, lookahead: f32) -> (f32, f32) {
        let ahead = &self.route[self.next_waypoint..];
        let mut target = ahead[0];
        for (i, &w) in ahead.iter().enumerate() {
            let (dx, dy) = (w.0 - p.x, w.1 - p.y);
            let chord = dx.hypot(dy);
            let strays = ahead[..i].iter().any(|&(x, y)| {
                let off = (dx * (y - p.y) - dy * (x - p.x)).abs() / chord.max(1e-3);
                self.map.cell(x, y).is_some_and(|k| off > CUT_SHARE * self.map.clearance[k])
            });
            if strays && chord >= MIN_LOOKAHEAD {
                break;
            }
            target = w;
            if chord >= lookahead {
                break;
            }
        }
        target
    }

    /// Advances `dt` seconds along the route, chaining the next one on before it ends.
    pub fn step(&mut self, dt: f32, rng: &mut impl Rng) {
        if self.route.is_empty() || self.next_waypoint + 1 >= self.route.len() {
            if self.replan_in > 0 {
                self.replan_in -= 1;
            } else {
                self.route = self.route_from((self.pose.x, self.pose.y), None, 0.0, rng).unwrap_or_default();
                self.next_waypoint = 0;
                self.dead_end = false;
                // Stuck (nothing reachable from here): stand, and try again in a second.
                self.replan_in = if self.route.is_empty() { 50 } else { 0 };
            }
        } else if !self.dead_end && self.route_left() < CHAIN_AT {
            self.dead_end = !self.chain(rng);
        }
        let p = self.pose;
        if self.route.is_empty() {
            self.speed = 0.0;
            self.yaw_rate = 0.0;
            return;
        }
        // Move on to the route's closest waypoint among the next few (a waypoint missed by a
        // hair is passed, not circled back to), then look ahead.
        let ahead = (self.next_waypoint..self.route.len().min(self.next_waypoint + WAYPOINT_SEARCH)).min_by(|&a, &b| {
            let d = |i: usize| (self.route[i].0 - p.x).hypot(self.route[i].1 - p.y);
            d(a).total_cmp(&d(b))
        });
        self.next_waypoint = ahead.unwrap_or(self.next_waypoint);
        let lookahead = (0.8 * self.speed + 0.6).max(1.0);
        let target = self.pursuit_target(p, lookahead);
        // Pure pursuit's arc through the target: of the chord's length, which the target may
        // have shortened.
        let reach = (target.0 - p.x).hypot(target.1 - p.y).clamp(MIN_LOOKAHEAD, lookahead);
        let alpha = wrap_angle((target.1 - p.y).atan2(target.0 - p.x) - p.yaw);
        // A target behind (a new route that starts back the way the driver came) is turned
        // to on the spot: pure pursuit's sin(alpha) would drive straight on (seed 41: into the
        // world's edge wall).
        let behind = alpha.abs() > std::f32::consts::FRAC_PI_2;
        let curvature = if behind { alpha.signum() * 2.0 / reach } else { 2.0 * alpha.sin() / reach };
        let corner_speed = (MAX_LATERAL_ACCEL / curvature.abs().max(1e-3)).sqrt();
        let near_end = self.next_waypoint + END_WAYPOINTS >= self.route.len();
        let target_speed = if behind {
            0.0
        } else if alpha.abs() > 1.2 || near_end {
            CREEP_SPEED
        } else {
            self.style.speed.min(corner_speed).min(self.speed_limit_ahead())
        };
        self.speed += (target_speed - self.speed).clamp(-MAX_ACCEL * dt, MAX_ACCEL * dt);
        self.yaw_rate = (self.speed.max(0.3) * curvature).clamp(-MAX_YAW_RATE, MAX_YAW_RATE);
        self.pose.yaw = wrap_angle(p.yaw + self.yaw_rate * dt);
        self.pose.x += self.speed * self.pose.yaw.cos() * dt;
        self.pose.y += self.speed * self.pose.yaw.sin() * dt;
    }
}

pub fn wrap_angle(a: f32) -> f32 {
    let two_pi = std::f32::consts::TAU;
    (a + std::f32::consts::PI).rem_euclid(two_pi) - std::f32::consts::PI
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::WORLD_RESOLUTION;
    use rand::SeedableRng;

    #[test]
    fn half_the_routes_head_across_a_corner_case() {
        // An open 60 x 60 m yard with a 4 x 4 m lawn in its middle and 50 m walls near its west
        // and east sides: the way to most goals crosses a wall, and to few the lawn.
        let world = World::new(60.0, 60.0, WORLD_RESOLUTION);
        let place = |k: usize| ((k % world.cols) as f32 * world.resolution, (k / world.cols) as f32 * world.resolution);
        let lawn = |(x, y): (f32, f32)| (28.0..32.0).contains(&x) && (28.0..32.0).contains(&y);
        let wall = |(x, y): (f32, f32)| ((10.0..10.5).contains(&x) || (49.5..50.0).contains(&x)) && (5.0..55.0).contains(&y);
        let n = world.rows * world.cols;
        let corner_cases: Vec<CornerCase> = (0..n).map(|k| if lawn(place(k)) { CornerCase::Grass } else { CornerCase::None }).collect();
        let lethal: Vec<bool> = (0..n).map(|k| wall(place(k))).collect();
        let map = PlanningMap::new(&world, &lethal, &corner_cases);
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        let routes = 200;
        let across = (0..routes)
            .filter(|_| {
                let drive = Drive::new(&map, DriverStyle::sample(&mut rng), &mut rng);
                let (start, goal) = (drive.route[0], *drive.route.last().unwrap());
                map.crosses(&map.corner_case, start, goal)
            })
            .count();
        assert!(across as f64 >= CORNER_CASE_GOALS * 0.9 * routes as f64, "{across} of {routes} routes head across the lawn");
    }
}
