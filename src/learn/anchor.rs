//! What keeps MEDIRL's refinement near the model it starts from where the demonstrations are
//! silent (docs/design.md section 3, "What no demonstration decides"). MEDIRL moves a cell's
//! cost only by alpha (mu_D - E[mu]): where neither the drivers nor the policy go, the cost is
//! whatever the shared weights make it, and the prior that pretraining put there is forgotten
//! as the weights move for the cells that are decided. Two terms beside each step's NLL pull
//! back toward the start (the pretrained model in mode `pretrained`):
//! - `weights`, L2-SP (Li, Grandvalet & Davoine 2018): lambda |theta - theta_0|^2 over every
//!   weight, once per step, instead of decaying the weights toward zero;
//! - `cost`: lambda sum over the demonstration window's silent cells (mu_D + E[mu] below
//!   `silent_visits`) of (c - c_0)^2, c_0 the starting model's cost of the cell: the map is
//!   held where no demonstration decides it, and free to move where one does.

use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct AnchorConfig {
    /// lambda of L2-SP; 0: off.
    pub weights: f32,
    /// lambda of the cost anchor; 0: off.
    pub cost: f32,
    /// A cell is silent when its demonstrated plus expected visitation (in steps' lengths, the
    /// units of mu) is below this.
    pub silent_visits: f32,
}

impl Default for AnchorConfig {
    fn default() -> Self {
        AnchorConfig { weights: 0.0, cost: 0.0, silent_visits: 0.01 }
    }
}

impl AnchorConfig {
    /// Whether either term is on (a model MEDIRL starts from must then be kept).
    pub fn is_on(&self) -> bool {
        self.weights > 0.0 || self.cost > 0.0
    }

    /// Whether the settings are usable; else why not.
    pub fn check(&self) -> Result<(), String> {
        if [self.weights, self.cost, self.silent_visits].iter().all(|v| *v >= 0.0 && v.is_finite()) {
            Ok(())
        } else {
            Err(format!(
                "anchor weights ({}), cost ({}) and silent_visits ({}) must be finite numbers, 0 or more",
                self.weights, self.cost, self.silent_visits
            ))
        }
    }

    /// The cost anchor over `cells` (indices into `cost`, `start` and `visits`, which are one
    /// map's): its value, and its gradient added into `grad`.
    pub fn add_cost_term(&self, cost: &[f32], start: &[f32], visits: &[f32], cells: impl Iterator<Item = usize>, grad: &mut [f32]) -> f32 {
        let mut term = 0.0f64;
        for k in cells.filter(|&k| visits[k] < self.silent_visits) {
            let d = cost[k] - start[k];
            grad[k] += 2.0 * self.cost * d;
            term += f64::from(d * d);
        }
        self.cost * term as f32
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_cost_anchor_holds_only_silent_cells_and_its_gradient_matches_finite_differences() {
        let anchor = AnchorConfig { cost: 0.5, ..AnchorConfig::default() };
        let (start, visits) = ([0.2f32, 0.9, 0.4], [0.0f32, 3.0, 0.001]);
        let cost = [0.6f32, 0.1, 0.4];
        let mut grad = vec![0.0; 3];
        let term = anchor.add_cost_term(&cost, &start, &visits, 0..3, &mut grad);
        // Cell 1 is visited: neither in the term nor in its gradient.
        assert!((term - 0.5 * 0.16).abs() < 1e-6, "{term}");
        assert_eq!(grad[1], 0.0);
        for k in [0, 2] {
            let h = 1e-3;
            let mut up = cost;
            up[k] += h;
            let numeric = (anchor.add_cost_term(&up, &start, &visits, 0..3, &mut [0.0; 3]) - term) / h;
            assert!((numeric - grad[k]).abs() < 2e-3, "cell {k}: {numeric} against {}", grad[k]);
        }
    }

    #[test]
    fn negative_or_non_finite_settings_are_refused() {
        assert!(AnchorConfig::default().check().is_ok());
        assert!(AnchorConfig { weights: -1.0, ..Default::default() }.check().is_err());
        assert!(AnchorConfig { cost: f32::NAN, ..Default::default() }.check().is_err());
    }
}
