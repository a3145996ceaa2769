//! The planner in the loop (docs/design.md section 3, "Plans"): what a planner given the
//! published map does. The map's values are read the way Nav2 reads them (StaticLayer, then
//! NavFn), an 8-connected Dijkstra plans from the vehicle to the demonstration's end, and the
//! plan is judged against the ground truth: does it find a way where the truth has one, does
//! it cross truly lethal cells and how deep, how long is it against the truth's shortest plan,
//! and how far from the way the driver took.

use crate::eval::metrics::modified_hausdorff;
use crate::grid::GridSpec;
use crate::msgs::nav2_msgs::cost::{INSCRIBED_INFLATED_OBSTACLE, LETHAL_OBSTACLE, NO_INFORMATION};
use crate::msgs::nav_msgs::occupancy::LETHAL;
use serde::{Deserialize, Serialize};
use std::cmp::Reverse;
use std::collections::BinaryHeap;

/// NavFn's cost of entering a free cell (`COST_NEUTRAL`): a step on an empty map.
pub const NEUTRAL: u8 = 50;
/// NavFn's scale of a Nav2 cost onto its own (`COST_FACTOR`).
const FACTOR: f64 = 0.8;
/// NavFn's impassable cost (`COST_OBS`).
const OBSTACLE: u8 = 254;
/// NavFn's default goal tolerance (m): where the goal cell cannot be reached, the plan ends at
/// the reachable cell nearest to it within this distance in x and in y.
pub const GOAL_TOLERANCE_M: f32 = 0.5;
/// How deep (m to the nearest truly free cell) a plan must go into the truly lethal region to
/// count as entering an obstacle rather than brushing its inflated rim (the truth inflates
/// obstacles by 0.45 m).
pub const DEEP_M: f32 = 0.5;

/// Nav2's cost of a published OccupancyGrid value as StaticLayer reads it with
/// `trinary_costmap: false`, `lethal_cost_threshold: 100` and `track_unknown_space: true`
/// (`interpretValue`): -1 unknown, 100 and above lethal, the rest scaled by 254 / 100 and
/// truncated. The value is read as the byte it is on the wire, as StaticLayer reads it.
pub fn static_layer_cost(value: i8) -> u8 {
    let byte = value as u8;
    if byte == NO_INFORMATION {
        NO_INFORMATION
    } else if byte >= LETHAL as u8 {
        LETHAL_OBSTACLE
    } else {
        (f64::from(byte) / f64::from(LETHAL) * f64::from(LETHAL_OBSTACLE)) as u8
    }
}

/// NavFn's cost of entering a cell of Nav2 cost `nav2` (`setCostmap`): 50 + 0.8 of it,
/// truncated and kept below the obstacle cost; lethal and inscribed cells impassable (none),
/// unknown ones the costliest passable where `allow_unknown`.
pub fn navfn_cost(nav2: u8, allow_unknown: bool) -> Option<u8> {
    if nav2 < INSCRIBED_INFLATED_OBSTACLE {
        Some(((f64::from(NEUTRAL) + FACTOR * f64::from(nav2)) as u8).min(OBSTACLE - 1))
    } else if nav2 == NO_INFORMATION && allow_unknown {
        Some(OBSTACLE - 1)
    } else {
        None
    }
}

/// Costs of a straight and a diagonal step per unit of cell cost (fixed point, sqrt 2 to
/// three places), so that path costs are integers and ties are exact.
const STRAIGHT: u64 = 1000;
const DIAGONAL: u64 = 1414;

/// A grid as the planner sees it: per cell the cost of entering it, none where impassable.
#[derive(Debug, Clone, PartialEq)]
pub struct PlanningGrid {
    pub rows: usize,
    pub cols: usize,
    pub cost: Vec<Option<u8>>,
}

/// A plan: its cells from the start to where it ends, and what it cost.
#[derive(Debug, Clone, PartialEq)]
pub struct Plan {
    pub cells: Vec<usize>,
    pub cost: u64,
}

impl PlanningGrid {
    /// The published map (row-major OccupancyGrid values) as Nav2 plans on it, unknown cells
    /// passable as Nav2's default `allow_unknown: true` has them.
    pub fn published(values: &[i8], spec: GridSpec) -> PlanningGrid {
        Self::read(values, spec, true)
    }

    /// The ground truth (100 lethal, 0 free, -1 outside the world) as a perfect map: every free
    /// cell costs the same, so its plan is the shortest way; lethal cells and the world's
    /// outside are impassable.
    pub fn truth(values: &[i8], spec: GridSpec) -> PlanningGrid {
        Self::read(values, spec, false)
    }

    fn read(values: &[i8], spec: GridSpec, allow_unknown: bool) -> PlanningGrid {
        assert_eq!(values.len(), spec.cells(), "a map of the grid's cells");
        let cost = values.iter().map(|&v| navfn_cost(static_layer_cost(v), allow_unknown)).collect();
        PlanningGrid { rows: spec.rows, cols: spec.cols, cost }
    }

    /// The passable 8-connected neighbours of cell `k` with the cost of stepping onto each. A
    /// diagonal step needs both cells beside it passable: no plan squeezes between two
    /// obstacles that touch at a corner.
    pub fn steps(&self, k: usize) -> impl Iterator<Item = (usize, u64)> + '_ {
        let (row, col) = ((k / self.cols) as isize, (k % self.cols) as isize);
        let passable = move |r: isize, c: isize| {
            (r >= 0 && c >= 0 && (r as usize) < self.rows && (c as usize) < self.cols)
                .then(|| r as usize * self.cols + c as usize)
                .filter(|&n| self.cost[n].is_some())
        };
        [(-1, -1), (-1, 0), (-1, 1), (0, -1), (0, 1), (1, -1), (1, 0), (1, 1)].into_iter().filter_map(move |(dr, dc)| {
            let next = passable(row + dr, col + dc)?;
            let diagonal = dr != 0 && dc != 0;
            if diagonal && (passable(row + dr, col).is_none() || passable(row, col + dc).is_none()) {
                return None;
            }
            let cell = u64::from(self.cost[next].expect("passable"));
            Some((next, cell * if diagonal { DIAGONAL } else { STRAIGHT }))
        })
    }

    /// The cheapest plan from `start` to `goal` (cell indices), or, where the goal cannot be
    /// reached, to the reachable cell nearest to it within `tolerance` cells in row and column
    /// (NavFn's goal tolerance); none if no such cell can be reached. The start is left even if
    /// it is impassable itself: the vehicle stands there.
    pub fn plan(&self, start: usize, goal: usize, tolerance: usize) -> Option<Plan> {
        let (goal_row, goal_col) = (goal / self.cols, goal % self.cols);
        let in_goal_square = |k: usize| (k / self.cols).abs_diff(goal_row) <= tolerance && (k % self.cols).abs_diff(goal_col) <= tolerance;
        let goal_square: Vec<usize> = (goal_row.saturating_sub(tolerance)..=(goal_row + tolerance).min(self.rows - 1))
            .flat_map(|r| (goal_col.saturating_sub(tolerance)..=(goal_col + tolerance).min(self.cols - 1)).map(move |c| r * self.cols + c))
            .filter(|&k| self.cost[k].is_some() || k == start)
            .collect();
        let (mut best, mut from) = (vec![u64::MAX; self.cost.len()], vec![usize::MAX; self.cost.len()]);
        let mut settled = vec![false; self.cost.len()];
        let mut heap = BinaryHeap::from([Reverse((0u64, start))]);
        best[start] = 0;
        let mut goal_cells_left = goal_square.len();
        while let Some(Reverse((cost, k))) = heap.pop() {
            if settled[k] {
                continue;
            }
            settled[k] = true;
            if in_goal_square(k) {
                goal_cells_left -= 1;
                if goal_cells_left == 0 {
                    break;
                }
            }
            for (next, step) in self.steps(k) {
                if cost + step < best[next] {
                    best[next] = cost + step;
                    from[next] = k;
                    heap.push(Reverse((cost + step, next)));
                }
            }
        }
        let squared_distance = |k: usize| (k / self.cols).abs_diff(goal_row).pow(2) + (k % self.cols).abs_diff(goal_col).pow(2);
        let end = goal_square.into_iter().filter(|&k| settled[k]).min_by_key(|&k| (squared_distance(k), best[k]))?;
        let mut cells = vec![end];
        while *cells.last().expect("not empty") != start {
            cells.push(from[*cells.last().expect("not empty")]);
        }
        cells.reverse();
        Some(Plan { cells, cost: best[end] })
    }
}

/// Where a path meets the truly lethal region: how many of its cells are truly lethal, and how
/// deep the deepest of them lies (m to the nearest truly free cell; 0 without any).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Contact {
    pub cells: u32,
    pub depth_m: f32,
}

impl Contact {
    /// The contact of `cells` with the truth (`lethal` per cell, `depth_m` per cell).
    pub fn of(cells: &[usize], lethal: &[bool], depth_m: &[f32]) -> Contact {
        let lethal_cells = cells.iter().filter(|&&k| lethal[k]);
        Contact { cells: lethal_cells.clone().count() as u32, depth_m: lethal_cells.map(|&k| depth_m[k]).fold(0.0, f32::max) }
    }

    pub fn touches(&self) -> bool {
        self.cells > 0
    }

    /// Whether it goes deeper than [`DEEP_M`]: into an obstacle, not its rim.
    pub fn deep(&self) -> bool {
        self.depth_m > DEEP_M
    }
}

/// One demonstration's plan on the published map, judged against the truth (the fields that
/// need the truth are none without it).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct DemoPlan {
    /// Whether the planner found a way on the published map.
    pub found: bool,
    /// Whether the truth has a way from the vehicle to the goal.
    pub truth_found: Option<bool>,
    /// The plan's contact with the truly lethal region (a plan found, with truth).
    pub contact: Option<Contact>,
    /// The demonstration's own: the drivers brush the obstacles' inflated rims too.
    pub driven: Option<Contact>,
    /// The plan's length over the truth's shortest plan's (both found).
    pub length_ratio: Option<f32>,
    /// The modified Hausdorff distance (m) between the plan and the demonstration.
    pub mhd_m: Option<f32>,
}

/// The ground truth a plan is judged against: the truth's map, its lethal cells and their depth.
pub struct PlanTruth<'a> {
    pub values: &'a [i8],
    pub lethal: &'a [bool],
    pub depth_m: &'a [f32],
}

/// The plan on `grid` from the demonstration's first cell to its last, within
/// [`GOAL_TOLERANCE_M`] of it.
pub fn plan_demo(grid: &PlanningGrid, spec: GridSpec, demo: &[usize]) -> Option<Plan> {
    grid.plan(demo[0], *demo.last().expect("demonstrations have cells"), tolerance_cells(spec))
}

fn tolerance_cells(spec: GridSpec) -> usize {
    (GOAL_TOLERANCE_M / spec.resolution).round() as usize
}

/// The length (m) of a cell path.
fn length_m(cells: &[usize], spec: GridSpec) -> f32 {
    cells
        .windows(2)
        .map(|w| if w[0].abs_diff(w[1]) == 1 || w[0].abs_diff(w[1]) == spec.cols { 1.0 } else { std::f32::consts::SQRT_2 })
        .sum::<f32>()
        * spec.resolution
}

/// The plan of one demonstration on `published`, judged against `truth` where there is one.
pub fn judge(published: &[i8], spec: GridSpec, demo: &[usize], truth: Option<&PlanTruth>) -> (DemoPlan, Option<Plan>) {
    let plan = plan_demo(&PlanningGrid::published(published, spec), spec, demo);
    let points = |cells: &[usize]| cells.iter().map(|&k| spec.center_of(k)).collect::<Vec<_>>();
    let truth_plan = truth.map(|t| plan_demo(&PlanningGrid::truth(t.values, spec), spec, demo));
    let length_ratio = match (&plan, &truth_plan) {
        (Some(p), Some(Some(t))) if t.cells.len() > 1 => Some(length_m(&p.cells, spec) / length_m(&t.cells, spec)),
        _ => None,
    };
    let judged = DemoPlan {
        found: plan.is_some(),
        truth_found: truth_plan.as_ref().map(Option::is_some),
        contact: plan.as_ref().zip(truth).map(|(p, t)| Contact::of(&p.cells, t.lethal, t.depth_m)),
        driven: truth.map(|t| Contact::of(demo, t.lethal, t.depth_m)),
        length_ratio,
        mhd_m: plan.as_ref().map(|p| modified_hausdorff(&points(&p.cells), &points(demo))),
    };
    (judged, plan)
}

/// A model's plans over its demonstrations, as shares.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PlanSummary {
    pub demos: usize,
    /// Demonstrations whose truth has a way to the goal.
    pub truth_ways: usize,
    /// Of those, the share where the published map has none.
    pub no_way: Option<f32>,
    /// Plans found with ground truth: the share that touch the truly lethal region, and that go
    /// deeper than [`DEEP_M`] into it.
    pub plans_judged: usize,
    pub touching: Option<f32>,
    pub deep: Option<f32>,
    /// The mean truly lethal cells of a plan that touches.
    pub lethal_cells_when_touching: Option<f32>,
    /// The drivers' own shares over the demonstrations with ground truth.
    pub driven_touching: Option<f32>,
    pub driven_deep: Option<f32>,
    pub mean_length_ratio: Option<f32>,
    pub mean_mhd_m: Option<f32>,
}

/// The share of `items` for which `yes` holds; none without items.
fn share<T>(items: &[T], yes: impl Fn(&T) -> bool) -> Option<f32> {
    (!items.is_empty()).then(|| items.iter().filter(|i| yes(i)).count() as f32 / items.len() as f32)
}

fn mean(values: &[f32]) -> Option<f32> {
    (!values.is_empty()).then(|| values.iter().sum::<f32>() / values.len() as f32)
}

impl PlanSummary {
    pub fn of(plans: &[DemoPlan]) -> PlanSummary {
        let truth_ways: Vec<&DemoPlan> = plans.iter().filter(|p| p.truth_found == Some(true)).collect();
        let contacts: Vec<Contact> = plans.iter().filter_map(|p| p.contact).collect();
        let driven: Vec<Contact> = plans.iter().filter_map(|p| p.driven).collect();
        let touching: Vec<f32> = contacts.iter().filter(|c| c.touches()).map(|c| c.cells as f32).collect();
        PlanSummary {
            demos: plans.len(),
            truth_ways: truth_ways.len(),
            no_way: share(&truth_ways, |p| !p.found),
            plans_judged: contacts.len(),
            touching: share(&contacts, Contact::touches),
            deep: share(&contacts, Contact::deep),
            lethal_cells_when_touching: mean(&touching),
            driven_touching: share(&driven, Contact::touches),
            driven_deep: share(&driven, Contact::deep),
            mean_length_ratio: mean(&plans.iter().filter_map(|p| p.length_ratio).collect::<Vec<_>>()),
            mean_mhd_m: mean(&plans.iter().filter_map(|p| p.mhd_m).collect::<Vec<_>>()),
        }
    }
}

impl PlanSummary {
    /// The shares in words, as `costmap_train eval` prints them.
    pub fn describe(&self) -> String {
        let percent = |v: Option<f32>| v.map_or("n/a".into(), |v| format!("{:.1} %", 100.0 * v));
        let number = |v: Option<f32>| v.map_or("n/a".into(), |v| format!("{v:.2}"));
        format!(
            "{} find no way where the truth has one ({} demos), {} touch a truly lethal cell and {} go deeper than {DEEP_M} m (the drivers {} and {}), length {} of the truth's shortest, MHD to the demonstration {} m",
            percent(self.no_way),
            self.truth_ways,
            percent(self.touching),
            percent(self.deep),
            percent(self.driven_touching),
            percent(self.driven_deep),
            number(self.mean_length_ratio),
            number(self.mean_mhd_m),
        )
    }
}

/// The per-demonstration numbers two models' plans both have, paired: what a paired interval
/// on a plan metric resamples. `of` gives a demonstration's number (none where it has none).
pub fn paired(a: &[DemoPlan], b: &[DemoPlan], of: impl Fn(&DemoPlan) -> Option<f32>) -> (Vec<f32>, Vec<f32>) {
    a.iter().zip(b).filter_map(|(a, b)| of(a).zip(of(b))).unzip()
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    fn spec(rows: usize, cols: usize) -> GridSpec {
        GridSpec { rows, cols, resolution: 0.25 }
    }

    #[test]
    fn published_values_are_read_as_nav2_reads_them() {
        // StaticLayer: 100 -> 254, 49 -> 124 (254 * 0.49 = 124.46), 0 -> 0, -1 -> 255.
        assert_eq!([100, 49, 0, -1, 98].map(static_layer_cost), [254, 124, 0, 255, 248]);
        // NavFn: 50 + 0.8 v truncated, lethal impassable, unknown 253 only where allowed.
        assert_eq!(navfn_cost(0, true), Some(50));
        assert_eq!(navfn_cost(124, true), Some(149)); // 50 + 99.2
        assert_eq!(navfn_cost(252, true), Some(251));
        assert_eq!(navfn_cost(253, true), None, "inscribed: impassable");
        assert_eq!(navfn_cost(254, true), None);
        assert_eq!((navfn_cost(255, true), navfn_cost(255, false)), (Some(253), None));
    }

    #[test]
    fn a_plan_goes_around_a_wall_through_its_gap_and_not_between_diagonal_obstacles() {
        // 9 x 9 cells; a wall across column 4 with a gap at row 7; start (4, 0), goal (4, 8).
        let s = spec(9, 9);
        let mut values = vec![0i8; s.cells()];
        for row in 0..9 {
            if row != 7 {
                values[row * 9 + 4] = LETHAL;
            }
        }
        let grid = PlanningGrid::published(&values, s);
        let plan = grid.plan(4 * 9, 4 * 9 + 8, 0).expect("the gap is a way");
        assert!(plan.cells.contains(&(7 * 9 + 4)), "through the gap");
        assert!(plan.cells.iter().all(|&k| values[k] != LETHAL));
        assert_eq!((plan.cells[0], *plan.cells.last().unwrap()), (36, 44));
        // Two walls that touch at a corner only, (4, 4) and (5, 5): the one way across would be
        // the diagonal step (5, 4) -> (4, 5) between them.
        let mut values = vec![0i8; s.cells()];
        (0..5).for_each(|row| values[row * 9 + 4] = LETHAL);
        (5..9).for_each(|row| values[row * 9 + 5] = LETHAL);
        assert_eq!(PlanningGrid::published(&values, s).plan(36, 44, 0), None, "no squeezing between corners");
        values[8 * 9 + 5] = 0;
        let below = PlanningGrid::published(&values, s).plan(36, 44, 0).expect("open at the bottom");
        assert!(below.cells.contains(&(8 * 9 + 5)));
    }

    #[test]
    fn a_blocked_goal_is_replaced_by_the_nearest_reachable_cell_within_the_tolerance() {
        let s = spec(10, 10);
        let mut values = vec![0i8; s.cells()];
        let goal = 5 * 10 + 8;
        values[goal] = LETHAL;
        let grid = PlanningGrid::published(&values, s);
        assert_eq!(grid.plan(5 * 10, goal, 0), None, "no tolerance: the goal itself or nothing");
        let plan = grid.plan(5 * 10, goal, 2).expect("a neighbour of the goal");
        let end = *plan.cells.last().unwrap();
        assert_eq!(end, 5 * 10 + 7, "the nearest reachable cell, on the start's side");
    }

    #[test]
    fn graded_costs_make_the_plan_detour_and_unknown_cells_are_passable_but_costly() {
        // A band of cost 98 across the direct way, free around its end: the plan walks around.
        let s = spec(7, 20);
        let mut values = vec![0i8; s.cells()];
        for row in 0..6 {
            values[row * 20 + 10] = 98;
        }
        let plan = PlanningGrid::published(&values, s).plan(3 * 20, 3 * 20 + 19, 0).unwrap();
        assert!(plan.cells.contains(&(6 * 20 + 10)), "around the costly band: {:?}", plan.cells);
        // An unknown band across the whole map: passable to the published map's planner (each
        // unknown cell costs 253 to enter against 50 free), impassable on the truth.
        let mut values = vec![0i8; s.cells()];
        (0..7).for_each(|row| values[row * 20 + 10] = -1);
        let across = PlanningGrid::published(&values, s).plan(3 * 20, 3 * 20 + 19, 0).expect("unknown is passable");
        assert_eq!(across.cost, 18 * 50 * STRAIGHT + 253 * STRAIGHT, "straight across, one unknown cell");
        assert_eq!(PlanningGrid::truth(&values, s).plan(3 * 20, 3 * 20 + 19, 0), None);
    }

    #[test]
    fn the_plans_cost_is_dijkstras_of_the_pathfinding_crate_on_random_maps() {
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        for _ in 0..60 {
            let s = spec(rng.random_range(5..40), rng.random_range(5..40));
            let values: Vec<i8> = (0..s.cells())
                .map(|_| match rng.random_range(0..10) {
                    0..=1 => LETHAL,
                    2 => -1,
                    _ => rng.random_range(0..=98),
                })
                .collect();
            let grid = PlanningGrid::published(&values, s);
            let (start, goal) = (rng.random_range(0..s.cells()), rng.random_range(0..s.cells()));
            let ours = grid.plan(start, goal, 0);
            let theirs = pathfinding::prelude::dijkstra(&start, |&k| grid.steps(k).collect::<Vec<_>>(), |&k| k == goal);
            assert_eq!(ours.as_ref().map(|p| p.cost), theirs.as_ref().map(|(_, cost)| *cost), "{s:?} {start} -> {goal}");
            if let Some(plan) = ours {
                // A real path: consecutive cells are neighbours, and its steps sum to its cost.
                let steps: u64 = plan.cells.windows(2).map(|w| grid.steps(w[0]).find(|(n, _)| *n == w[1]).expect("a step").1).sum();
                assert_eq!(steps, plan.cost);
            }
        }
    }

    #[test]
    fn a_plan_is_judged_by_its_contact_with_the_truth_and_against_the_truths_shortest_way() {
        // 12 x 12 cells of 0.25 m; the truth has an obstacle of 5 x 5 cells in the middle of the
        // straight way; the published map misses it (all free). The plan runs straight through.
        let s = spec(12, 12);
        let mut truth = vec![0i8; s.cells()];
        for row in 4..9 {
            for col in 4..9 {
                truth[row * 12 + col] = LETHAL;
            }
        }
        let lethal: Vec<bool> = truth.iter().map(|&v| v == LETHAL).collect();
        let free: Vec<bool> = lethal.iter().map(|l| !l).collect();
        let depth_m: Vec<f32> = crate::grid::distance_transform(&free, 12, 12).iter().map(|d| d * s.resolution).collect();
        let t = PlanTruth { values: &truth, lethal: &lethal, depth_m: &depth_m };
        let demo: Vec<usize> = (0..12).map(|col| 6 * 12 + col).collect();
        let (judged, plan) = judge(&vec![0; s.cells()], s, &demo, Some(&t));
        assert_eq!(plan.unwrap().cells, demo, "straight on a free map");
        let contact = judged.contact.unwrap();
        assert_eq!(contact.cells, 5);
        assert_eq!(contact.depth_m, 0.75, "the middle of 5 cells is 3 from the free ones");
        assert!(contact.touches() && contact.deep());
        // Two cells of 0.25 m into the lethal region (0.5 m) is still the truth's 0.45 m rim.
        assert!(!Contact { cells: 2, depth_m: 0.5 }.deep());
        assert_eq!(judged.driven, Some(contact), "the driver took the same line");
        assert!(judged.length_ratio.unwrap() < 1.0, "shorter than the truth's way around");
        assert_eq!(judged.mhd_m, Some(0.0));
        // A published map with the obstacle: the plan goes around, as long as the truth's.
        let (around, _) = judge(&truth, s, &demo, Some(&t));
        assert_eq!(around.contact, Some(Contact { cells: 0, depth_m: 0.0 }));
        assert_eq!(around.length_ratio, Some(1.0));
        assert!(around.mhd_m.unwrap() > 0.0);
        let summary = PlanSummary::of(&[judged, around]);
        assert_eq!((summary.touching, summary.deep, summary.no_way), (Some(0.5), Some(0.5), Some(0.0)));
        assert_eq!((summary.driven_touching, summary.lethal_cells_when_touching), (Some(1.0), Some(5.0)));
    }
}
