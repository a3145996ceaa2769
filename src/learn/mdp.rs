//! The MaxEnt MDP on the cost grid (docs/design.md section 3), in plain Rust over f32 slices.
//!
//! States are cells; the 8 actions move to the 8 neighbours (never off the grid). A step from
//! s to s' earns `r = -len * (beta + alpha * c(s'))`, len 1 straight and sqrt(2) diagonal.
//! The demonstration's last cell is the goal: absorbing, V(goal) = 0.
//! - backward: soft value iteration in log space, V(s) = log sum_a exp(r + V(s'_a));
//! - policy: pi(a|s) = exp(r + V(s'_a) - V(s)), every row summing to 1;
//! - NLL of a demonstration: -sum_t log pi(a_t|s_t) = V(start) - R(demo);
//! - forward: expected length-weighted visitations E[mu] from the start, mass absorbed at the
//!   goal; the gradient of the NLL w.r.t. the cost is alpha * (mu_D - E[mu]).
//!
//! The sweeps are Gauss-Seidel across rows (each row sees the rows updated before it in this
//! sweep, alternating top-down and bottom-up) and vectorised along each row, with a
//! polynomial exp/ln; unreached states hold a large negative sentinel instead of -inf so the
//! inner loop has no branches.

use crate::fastmath::{exp_neg, ln_small};
use crate::grid::Window;
use multiversion::multiversion;
use rand::Rng;
use serde::{Deserialize, Serialize};

const SQRT2: f32 = std::f32::consts::SQRT_2;
/// "Minus infinity": values at or below [`UNREACHED`] are states the goal cannot be reached from.
const NEG: f32 = -1e30;
const UNREACHED: f32 = -1e29;
/// Forward-pass mass below which a cell no longer keeps the pass's box open.
const MASS_EPSILON: f32 = 1e-12;

/// The 8 actions as (row step, column step, length).
pub const ACTIONS: [(i32, i32, f32); 8] =
    [(-1, -1, SQRT2), (-1, 0, 1.0), (-1, 1, SQRT2), (0, -1, 1.0), (0, 1, 1.0), (1, -1, SQRT2), (1, 0, 1.0), (1, 1, SQRT2)];

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct MdpConfig {
    /// Weight of the cost in a step's reward.
    pub alpha: f32,
    /// Cost per unit length of any step; must satisfy 4 e^-beta + 4 e^-(sqrt2 beta) < 1.
    pub beta: f32,
    /// Most soft value iteration sweeps.
    pub vi_max_iters: usize,
    /// Sweeps stop when no value changes by more than this.
    pub vi_tolerance: f32,
    /// Forward-pass steps per cell of the demonstration's length.
    pub svf_steps_per_demo_cell: f32,
    /// The forward pass stops when less mass than this is left outside the goal.
    pub svf_tolerance: f32,
    /// Each demonstration's MDP is solved on the cells within this many of its bounding box
    /// (clamped to the grid), not the whole grid; absent: the whole grid. The window must hold
    /// the soft-optimal routes from start to goal, which leave the demonstration's box where
    /// it crosses costly cells; on simulated city, stairs and bollard samples under the prior
    /// and the shipped model, the NLL moved by up to 9e-3 with 16 cells, 2e-5 with 20 and
    /// 5e-10 with 24 (6 m at 0.25 m: `tests/mdp.rs`). docs/design.md section 3.
    pub window_margin_cells: Option<usize>,
}

impl Default for MdpConfig {
    fn default() -> Self {
        MdpConfig {
            alpha: 10.0,
            beta: 2.0,
            vi_max_iters: 1000,
            vi_tolerance: 1e-4,
            svf_steps_per_demo_cell: 4.0,
            svf_tolerance: 1e-4,
            window_margin_cells: Some(24),
        }
    }
}

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MdpError {
    #[error("beta = {beta} makes the soft values diverge: need 4 e^-beta + 4 e^-(sqrt2 beta) < 1 (beta > 1.78), got {sum:.3}")]
    Divergent { beta: f32, sum: f32 },
    #[error("alpha = {0} must be finite and >= 0")]
    Alpha(f32),
    #[error("cost map has {len} values, expected {rows} x {cols}")]
    Size { len: usize, rows: usize, cols: usize },
    #[error("cost map has a non-finite value at cell {0}")]
    NonFinite(usize),
    #[error("demonstration has {0} cells: it needs a start and a different goal")]
    ShortDemo(usize),
    #[error("demonstration steps from cell {from} to {to}, which are not neighbours")]
    NotAdjacent { from: usize, to: usize },
    #[error("demonstration passes its goal (cell {0}) before its end; the goal is absorbing")]
    GoalRevisited(usize),
}

impl MdpConfig {
    /// The cells of a `rows x cols` grid a demonstration's MDP is solved on: its bounding box
    /// grown by `window_margin_cells`, or the whole grid.
    pub fn window(&self, demo: &[usize], rows: usize, cols: usize) -> Window {
        self.window_margin_cells.map_or(Window::whole(rows, cols), |margin| Window::around(demo, rows, cols, margin))
    }

    /// Checks the convergence bound and alpha.
    pub fn validate(&self) -> Result<(), MdpError> {
        let sum = 4.0 * (-self.beta).exp() + 4.0 * (-SQRT2 * self.beta).exp();
        if !(sum < 1.0) {
            return Err(MdpError::Divergent { beta: self.beta, sum });
        }
        if !(self.alpha.is_finite() && self.alpha >= 0.0) {
            return Err(MdpError::Alpha(self.alpha));
        }
        Ok(())
    }
}

/// New soft values of one row from the padded rows above (`up_*`), at (`mid_s`) and below
/// (`down_*`) it: `*_s` hold V(n) - q(n), `*_d` hold V(n) - sqrt2 q(n), so a cell's 8 terms
/// sit at columns c, c+1, c+2 of those rows, in [`ACTIONS`] order. `out` first holds the
/// running max, `sum` the sum of exponentials: one pass per term along the row, so the
/// compiler vectorises across cells.
#[multiversion(targets("x86_64+avx512f+avx512vl+fma", "x86_64+avx2+fma"))]
fn value_row(out: &mut [f32], sum: &mut [f32], up_s: &[f32], up_d: &[f32], mid_s: &[f32], down_s: &[f32], down_d: &[f32]) {
    let n = out.len();
    let sum = &mut sum[..n];
    let inputs: [&[f32]; 8] =
        [&up_d[..n], &up_s[1..n + 1], &up_d[2..n + 2], &mid_s[..n], &mid_s[2..n + 2], &down_d[..n], &down_s[1..n + 1], &down_d[2..n + 2]];
    out.fill(NEG);
    for input in inputs {
        for (m, &x) in out.iter_mut().zip(input) {
            *m = m.max(x);
        }
    }
    let fma = multiversion::target::target_cfg_f!(target_feature = "fma");
    sum.fill(0.0);
    for input in inputs {
        for ((acc, &m), &x) in sum.iter_mut().zip(out.iter()).zip(input) {
            *acc += exp_neg(x - m, fma);
        }
    }
    for (o, &acc) in out.iter_mut().zip(sum.iter()) {
        *o += ln_small(acc);
    }
}

/// A row's terms for entering its cells: V - q straight, V - sqrt2 q diagonal.
#[multiversion(targets("x86_64+avx512f+avx512vl+fma", "x86_64+avx2+fma"))]
fn entry_terms(ws: &mut [f32], wd: &mut [f32], v: &[f32], q: &[f32]) {
    for (((s, d), &v), &q) in ws.iter_mut().zip(wd.iter_mut()).zip(v).zip(q) {
        *s = v - q;
        *d = v - SQRT2 * q;
    }
}

/// Writes a row's new values over the old ones; returns the largest change (infinite where a
/// state was first reached) and how many states are still unreached.
#[multiversion(targets("x86_64+avx512f+avx512vl+fma", "x86_64+avx2+fma"))]
fn commit_row(v: &mut [f32], new: &[f32]) -> (f32, u32) {
    let (mut delta, mut unreached) = (0.0f32, 0u32);
    for (old, &new) in v.iter_mut().zip(new) {
        let change = if *old > UNREACHED {
            (new - *old).abs()
        } else if new > UNREACHED {
            f32::INFINITY
        } else {
            0.0
        };
        delta = delta.max(change);
        unreached += (new <= UNREACHED) as u32;
        *old = new;
    }
    (delta, unreached)
}

/// The MDP of one cost map: step rewards precomputed per cell entered.
#[derive(Debug, Clone)]
pub struct GridMdp {
    pub rows: usize,
    pub cols: usize,
    pub config: MdpConfig,
    /// beta + alpha * c(s'), the cost per unit length of entering each (unpadded) cell.
    step_cost: Vec<f32>,
}

/// Soft values of every state for one goal.
#[derive(Debug, Clone)]
pub struct SoftValues {
    /// V(s), row-major; `f32::NEG_INFINITY` where the goal is unreachable.
    pub values: Vec<f32>,
    pub goal: usize,
    pub sweeps: usize,
    pub converged: bool,
}

impl GridMdp {
    pub fn new(cost: &[f32], rows: usize, cols: usize, config: MdpConfig) -> Result<GridMdp, MdpError> {
        config.validate()?;
        if cost.len() != rows * cols {
            return Err(MdpError::Size { len: cost.len(), rows, cols });
        }
        if let Some(k) = cost.iter().position(|c| !c.is_finite()) {
            return Err(MdpError::NonFinite(k));
        }
        let step_cost = cost.iter().map(|c| config.beta + config.alpha * c).collect();
        Ok(GridMdp { rows, cols, config, step_cost })
    }

    fn padded(&self, r: usize, c: usize) -> usize {
        (r + 1) * (self.cols + 2) + c + 1
    }

    /// The reward of stepping from cell `from` to its neighbour `to`.
    pub fn reward(&self, from: usize, to: usize) -> f32 {
        let diagonal = from / self.cols != to / self.cols && from % self.cols != to % self.cols;
        -(if diagonal { SQRT2 } else { 1.0 }) * self.step_cost[to]
    }

    /// R(path): the summed rewards of its steps.
    pub fn path_reward(&self, path: &[usize]) -> f32 {
        path.windows(2).map(|w| self.reward(w[0], w[1])).sum()
    }

    /// Soft value iteration toward `goal`.
    pub fn soft_values(&self, goal: usize) -> SoftValues {
        let (rows, cols) = (self.rows, self.cols);
        let width = cols + 2;
        let mut v = vec![NEG; (rows + 2) * width];
        let (mut ws, mut wd) = (vec![NEG; v.len()], vec![NEG; v.len()]);
        let goal_p = self.padded(goal / cols, goal % cols);
        v[goal_p] = 0.0;
        let refresh = |r: usize, v: &[f32], ws: &mut [f32], wd: &mut [f32]| {
            let cells = (r + 1) * width + 1..(r + 1) * width + 1 + cols;
            entry_terms(&mut ws[cells.clone()], &mut wd[cells.clone()], &v[cells], &self.step_cost[r * cols..(r + 1) * cols]);
        };
        for r in 0..rows {
            refresh(r, &v, &mut ws, &mut wd);
        }
        let (mut row, mut scratch) = (vec![0.0f32; cols], vec![0.0f32; cols]);
        let (mut sweeps, mut converged) = (0, false);
        while sweeps < self.config.vi_max_iters && !converged {
            let down = sweeps % 2 == 0;
            sweeps += 1;
            let mut max_delta = 0.0f32;
            let mut all_reached = true;
            for i in 0..rows {
                let r = if down { i } else { rows - 1 - i };
                let at = |rr: usize| rr * width..(rr + 1) * width;
                value_row(&mut row, &mut scratch, &ws[at(r)], &wd[at(r)], &ws[at(r + 1)], &ws[at(r + 2)], &wd[at(r + 2)]);
                if r == goal / cols {
                    row[goal % cols] = 0.0;
                }
                let (delta, unreached) = commit_row(&mut v[(r + 1) * width + 1..(r + 1) * width + 1 + cols], &row);
                max_delta = max_delta.max(delta);
                all_reached &= unreached == 0;
                refresh(r, &v, &mut ws, &mut wd);
            }
            converged = all_reached && max_delta < self.config.vi_tolerance;
        }
        let values = (0..rows * cols)
            .map(|k| {
                let x = v[self.padded(k / cols, k % cols)];
                if x <= UNREACHED {
                    f32::NEG_INFINITY
                } else {
                    x
                }
            })
            .collect();
        SoftValues { values, goal, sweeps, converged }
    }

    /// The terms of state `s`'s softmax, in [`ACTIONS`] order: r(s, a) + V(s') per action,
    /// `f32::NEG_INFINITY` for a step off the grid or toward a cell the goal is unreachable from.
    fn terms(&self, values: &SoftValues, s: usize) -> [f32; 8] {
        let (r, c) = ((s / self.cols) as i32, (s % self.cols) as i32);
        std::array::from_fn(|a| {
            let (dr, dc, len) = ACTIONS[a];
            let (nr, nc) = (r + dr, c + dc);
            if nr < 0 || nc < 0 || nr >= self.rows as i32 || nc >= self.cols as i32 {
                return f32::NEG_INFINITY;
            }
            let n = nr as usize * self.cols + nc as usize;
            -len * self.step_cost[n] + values.values[n]
        })
    }

    /// The MaxEnt policy of these values: pi(a|s) by the softmax of each state's terms.
    pub fn policy(&self, values: &SoftValues) -> Policy {
        let (rows, cols) = (self.rows, self.cols);
        let mut probs: [Vec<f32>; 8] = std::array::from_fn(|_| vec![0.0; rows * cols]);
        #[allow(clippy::needless_range_loop)] // s is a state: its row, column and eight planes
        for s in 0..rows * cols {
            if s == values.goal {
                continue; // absorbing
            }
            let Some((_, e, sum)) = shifted_exp(&self.terms(values, s)) else {
                continue; // the goal is unreachable from here
            };
            for a in 0..8 {
                probs[a][s] = e[a] / sum;
            }
        }
        Policy { rows, cols, goal: values.goal, probs }
    }

    /// -sum_t log pi(a_t|s_t) over the steps of `path` under the policy of `values`. Each
    /// log pi is its term minus the state's log-normaliser, not ln of the f32 probability: a
    /// step the policy all but rules out (ln pi below about -103, as when a large alpha prices
    /// a demonstrated step) has probability 0 in f32, and its NLL must stay finite.
    pub fn nll(&self, values: &SoftValues, path: &[usize]) -> Result<f32, MdpError> {
        if path[..path.len().saturating_sub(1)].contains(&values.goal) {
            return Err(MdpError::GoalRevisited(values.goal));
        }
        let mut nll = 0.0f64;
        for w in path.windows(2) {
            let a = action(self.cols, w[0], w[1]).ok_or(MdpError::NotAdjacent { from: w[0], to: w[1] })?;
            let t = self.terms(values, w[0]);
            // Where the goal is unreachable from this step the NLL is infinite; the rest of
            // the path is still checked, so that a later jump is reported, not hidden.
            match shifted_exp(&t) {
                Some((m, _, sum)) => nll -= (t[a] - m - sum.ln()) as f64,
                None => nll = f64::INFINITY,
            }
        }
        Ok(nll as f32)
    }
}

/// A softmax's parts, kept apart so that log pi stays finite where pi underflows: the largest
/// term m, e^(t - m) per term and their sum; `None` if every term is `f32::NEG_INFINITY`.
fn shifted_exp(t: &[f32; 8]) -> Option<(f32, [f32; 8], f32)> {
    let m = t.iter().fold(f32::NEG_INFINITY, |a, &b| a.max(b));
    if m == f32::NEG_INFINITY {
        return None;
    }
    let e = t.map(|x| (x - m).exp());
    Some((m, e, e.iter().sum()))
}

/// The action index that moves `from` to its neighbour `to` in a grid `cols` wide.
fn action(cols: usize, from: usize, to: usize) -> Option<usize> {
    let dr = (to / cols) as i32 - (from / cols) as i32;
    let dc = (to % cols) as i32 - (from % cols) as i32;
    ACTIONS.iter().position(|&(r, c, _)| (r, c) == (dr, dc))
}

/// pi(a|s) for every state, as 8 planes in [`ACTIONS`] order; zero rows at the goal.
#[derive(Debug, Clone)]
pub struct Policy {
    pub rows: usize,
    pub cols: usize,
    pub goal: usize,
    pub probs: [Vec<f32>; 8],
}

/// What the forward pass computed.
#[derive(Debug, Clone)]
pub struct Visitation {
    /// E[mu](s'): expected length-weighted entries into each state.
    pub expected: Vec<f32>,
    /// Mass absorbed at the goal, and left outside it, after each step.
    pub absorbed: Vec<f32>,
    pub left: Vec<f32>,
}

impl Policy {
    /// The action index that moves `from` to its neighbour `to`.
    pub fn action(&self, from: usize, to: usize) -> Option<usize> {
        action(self.cols, from, to)
    }

    /// The forward pass from `start` for at most `steps` steps (or until less than `tolerance`
    /// mass is left), absorbing at the goal.
    pub fn visitation(&self, start: usize, steps: usize, tolerance: f32) -> Visitation {
        let (rows, cols) = (self.rows, self.cols);
        let mut d = vec![0.0f32; rows * cols];
        let mut next = vec![0.0f32; rows * cols];
        let mut expected = vec![0.0f32; rows * cols];
        d[start] = 1.0;
        let (mut absorbed, mut absorbed_log, mut left_log) = (0.0f32, Vec::new(), Vec::new());
        // The box holding all mass grows by one cell a step.
        let (mut r0, mut r1, mut c0, mut c1) = (start / cols, start / cols, start % cols, start % cols);
        for _ in 0..steps {
            let (nr0, nr1, nc0, nc1) = (r0.saturating_sub(1), (r1 + 1).min(rows - 1), c0.saturating_sub(1), (c1 + 1).min(cols - 1));
            for r in nr0..=nr1 {
                next[r * cols + nc0..=r * cols + nc1].fill(0.0);
            }
            for (a, &(dr, dc, len)) in ACTIONS.iter().enumerate() {
                let pa = &self.probs[a];
                for r in r0..=r1 {
                    let tr = r as i32 + dr;
                    if tr < 0 || tr >= rows as i32 {
                        continue;
                    }
                    let (lo, hi) = ((c0 as i32).max(-dc) as usize, (c1 as i32).min(cols as i32 - 1 - dc) as usize);
                    if lo > hi {
                        continue;
                    }
                    let src = r * cols;
                    let dst = (tr as usize * cols) as i32 + dc;
                    scatter_row(
                        &mut next,
                        &mut expected,
                        &d[src + lo..=src + hi],
                        &pa[src + lo..=src + hi],
                        (dst + lo as i32) as usize,
                        len,
                    );
                }
            }
            absorbed += next[self.goal];
            next[self.goal] = 0.0;
            std::mem::swap(&mut d, &mut next);
            (r0, r1, c0, c1) = (nr0, nr1, nc0, nc1);
            let left: f32 = (r0..=r1).map(|r| d[r * cols + c0..=r * cols + c1].iter().sum::<f32>()).sum();
            absorbed_log.push(absorbed);
            left_log.push(left);
            // Shrink the box to the cells still holding mass (the rest is below float noise).
            let holds = |r: usize| d[r * cols + c0..=r * cols + c1].iter().any(|&m| m > MASS_EPSILON);
            let (Some(top), Some(bottom)) = ((r0..=r1).find(|&r| holds(r)), (r0..=r1).rev().find(|&r| holds(r))) else { break };
            let holds_col = |c: usize| (top..=bottom).any(|r| d[r * cols + c] > MASS_EPSILON);
            let (left_c, right_c) =
                ((c0..=c1).find(|&c| holds_col(c)).unwrap_or(c0), (c0..=c1).rev().find(|&c| holds_col(c)).unwrap_or(c1));
            // Mass outside the new box is dropped from the state (it is < 1e-12 a cell).
            for r in r0..=r1 {
                let row = &mut d[r * cols..(r + 1) * cols];
                if r < top || r > bottom {
                    row[c0..=c1].fill(0.0);
                } else {
                    row[c0..left_c].fill(0.0);
                    row[right_c + 1..=c1].fill(0.0);
                }
            }
            (r0, r1, c0, c1) = (top, bottom, left_c, right_c);
            if left < tolerance {
                break;
            }
        }
        Visitation { expected, absorbed: absorbed_log, left: left_log }
    }

    /// A path sampled from the policy from `start` until the goal or `max_steps` steps.
    pub fn sample(&self, start: usize, max_steps: usize, rng: &mut impl Rng) -> Vec<usize> {
        let mut path = vec![start];
        let mut s = start;
        while s != self.goal && path.len() <= max_steps {
            let u: f32 = rng.random();
            let mut acc = 0.0;
            let mut chosen = None;
            for (a, &(dr, dc, _)) in ACTIONS.iter().enumerate() {
                let p = self.probs[a][s];
                if p > 0.0 {
                    chosen = Some((dr, dc));
                    acc += p;
                    if u < acc {
                        break;
                    }
                }
            }
            let Some((dr, dc)) = chosen else { break };
            s = ((s / self.cols) as i32 + dr) as usize * self.cols + ((s % self.cols) as i32 + dc) as usize;
            path.push(s);
        }
        path
    }
}

/// next[dst + i] += d[i] * p[i]; expected[dst + i] += len * d[i] * p[i].
#[multiversion(targets("x86_64+avx512f+avx512vl+fma", "x86_64+avx2+fma"))]
fn scatter_row(next: &mut [f32], expected: &mut [f32], d: &[f32], p: &[f32], dst: usize, len: f32) {
    let n = d.len();
    let (next, expected) = (&mut next[dst..dst + n], &mut expected[dst..dst + n]);
    for i in 0..n {
        let m = d[i] * p[i];
        next[i] += m;
        expected[i] += len * m;
    }
}

/// mu_D: the summed step lengths entering each cell along a demonstration.
pub fn demo_visitation(path: &[usize], rows: usize, cols: usize) -> Vec<f32> {
    let mut mu = vec![0.0f32; rows * cols];
    for w in path.windows(2) {
        let diagonal = w[0] / cols != w[1] / cols && w[0] % cols != w[1] % cols;
        mu[w[1]] += if diagonal { SQRT2 } else { 1.0 };
    }
    mu
}

/// One demonstration's MDP on its window of a cost map (the demonstration's bounding box grown
/// by `config.window_margin_cells`), with the demonstration in window cells.
#[derive(Debug, Clone)]
pub struct DemoMdp {
    pub window: Window,
    pub mdp: GridMdp,
    pub demo: Vec<usize>,
}

impl DemoMdp {
    /// `demo` is a cell path in the `rows x cols` grid of `cost`.
    pub fn new(cost: &[f32], rows: usize, cols: usize, demo: &[usize], config: MdpConfig) -> Result<DemoMdp, MdpError> {
        DemoMdp::within(cost, &Window::whole(rows, cols), demo, config)
    }

    /// `cost` holds the costs of `part` of a grid only (row-major over `part`, which holds the
    /// demonstration's window), `demo` is a cell path of the grid; the MDP's window, its
    /// demonstration and the gradient of [`DemoMdp::loss`] are then in `part`'s cells.
    pub fn within(cost: &[f32], part: &Window, demo: &[usize], config: MdpConfig) -> Result<DemoMdp, MdpError> {
        if cost.len() != part.rows * part.cols {
            return Err(MdpError::Size { len: cost.len(), rows: part.rows, cols: part.cols });
        }
        let demo: Vec<usize> = demo.iter().map(|&k| part.local(k)).collect();
        let window = config.window(&demo, part.rows, part.cols);
        let mdp = GridMdp::new(&window.crop(cost), window.rows, window.cols, config)?;
        Ok(DemoMdp { window, mdp, demo: demo.iter().map(|&k| window.local(k)).collect() })
    }

    /// The demonstration's NLL ([`GridMdp::demo_nll`]).
    pub fn nll(&self) -> Result<f32, MdpError> {
        self.mdp.demo_nll(&self.demo)
    }

    /// NLL and gradient ([`GridMdp::demo_loss`]), the gradient over the whole grid: zero
    /// outside the window.
    pub fn loss(&self) -> Result<DemoLoss, MdpError> {
        let local = self.mdp.demo_loss(&self.demo)?;
        let paste = |local: &[f32]| {
            let mut grid = vec![0.0; self.window.grid_rows * self.window.grid_cols];
            self.window.paste(local, &mut grid);
            grid
        };
        Ok(DemoLoss { grad: paste(&local.grad), visits: paste(&local.visits), ..local })
    }
}

/// NLL and its gradient w.r.t. the cost map for one demonstration.
#[derive(Debug, Clone)]
pub struct DemoLoss {
    /// -sum_t log pi(a_t|s_t).
    pub nll: f32,
    /// dNLL/dc(s) = alpha * (mu_D - E[mu]).
    pub grad: Vec<f32>,
    /// mu_D + E[mu]: how much the demonstration and the policy visit each cell; a cell with
    /// none is one that this demonstration does not decide.
    pub visits: Vec<f32>,
    pub sweeps: usize,
    pub converged: bool,
}

impl GridMdp {
    /// The NLL of one demonstration (a cell path) under this cost: values toward its last
    /// cell, the policy, and -sum_t log pi(a_t|s_t); no forward pass.
    pub fn demo_nll(&self, path: &[usize]) -> Result<f32, MdpError> {
        if path.len() < 2 || path[0] == path[path.len() - 1] {
            return Err(MdpError::ShortDemo(path.len()));
        }
        self.nll(&self.soft_values(*path.last().expect("checked")), path)
    }

    /// The whole inner loop for one demonstration (a cell path): values toward its last cell,
    /// the policy, its NLL, the forward pass from its first cell and the gradient.
    pub fn demo_loss(&self, path: &[usize]) -> Result<DemoLoss, MdpError> {
        if path.len() < 2 || path[0] == path[path.len() - 1] {
            return Err(MdpError::ShortDemo(path.len()));
        }
        let values = self.soft_values(*path.last().expect("checked"));
        let nll = self.nll(&values, path)?;
        let policy = self.policy(&values);
        let steps = (self.config.svf_steps_per_demo_cell * path.len() as f32).ceil() as usize;
        let visits = policy.visitation(path[0], steps, self.config.svf_tolerance);
        let mu_d = demo_visitation(path, self.rows, self.cols);
        let grad = mu_d.iter().zip(&visits.expected).map(|(d, e)| self.config.alpha * (d - e)).collect();
        let visits = mu_d.iter().zip(&visits.expected).map(|(d, e)| d + e).collect();
        Ok(DemoLoss { nll, grad, visits, sweeps: values.sweeps, converged: values.converged })
    }
}
