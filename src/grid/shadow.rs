//! What lies right behind an obstacle, seen from the vehicle: the lidar's shadow. An unobserved
//! cell a short way behind an observed obstacle is almost always the obstacle's own far side or
//! the building behind its wall (E71: on held-out city drives 89-93 % of the unobserved cells
//! within 1 m behind one are truly lethal, against 18-24 % of all unobserved cells).

use super::GridSpec;

/// Whether each of `cells` is unobserved and its first observed cell toward the vehicle (the
/// grid centre), within `depth` metres along the line of sight, is marked in `obstacle`. A free
/// observed cell on the way ends the shadow: the lidar saw past the obstacle there.
pub fn shadowed(spec: GridSpec, observed: &[bool], obstacle: &[bool], depth: f32, cells: &[usize]) -> Vec<bool> {
    assert!(observed.len() == spec.cells() && obstacle.len() == spec.cells(), "masks must be rows x cols");
    if depth <= 0.0 {
        return vec![false; cells.len()];
    }
    // Half-cell steps along the line of sight: no cell is skipped over.
    let step = spec.resolution / 2.0;
    let in_shadow = |k: usize| {
        if observed[k] {
            return false;
        }
        let (x, y) = spec.center_of(k);
        let r = super::range(x, y);
        let mut d = step;
        while d <= depth && d < r {
            let f = 1.0 - d / r;
            if let Some((row, col)) = spec.cell_of(x * f, y * f) {
                let c = row * spec.cols + col;
                if observed[c] {
                    return obstacle[c];
                }
            }
            d += step;
        }
        false
    };
    cells.iter().map(|&k| in_shadow(k)).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 41 x 41 grid of 0.25 m (the vehicle in cell (20, 20)), everything observed up to a wall
    /// across columns 28-29 (2-2.5 m ahead) from row 16 to 24, nothing observed beyond column 29.
    fn scene() -> (GridSpec, Vec<bool>, Vec<bool>) {
        let spec = GridSpec { rows: 41, cols: 41, resolution: 0.25 };
        let wall = |k: usize| (28..30).contains(&(k % 41)) && (16..25).contains(&(k / 41));
        let observed = (0..spec.cells()).map(|k| k % 41 < 30).collect();
        let obstacle = (0..spec.cells()).map(wall).collect();
        (spec, observed, obstacle)
    }

    fn all(spec: GridSpec) -> Vec<usize> {
        (0..spec.cells()).collect()
    }

    #[test]
    fn the_shadow_is_the_unobserved_cells_just_behind_an_observed_obstacle() {
        let (spec, observed, obstacle) = scene();
        let shadow = shadowed(spec, &observed, &obstacle, 1.0, &all(spec));
        let at = |row: usize, col: usize| shadow[row * 41 + col];
        assert!(at(20, 30) && at(20, 33), "right behind the wall, up to 1 m");
        assert!(!at(20, 35), "more than 1 m behind it");
        assert!(!at(20, 27) && !at(20, 29), "in front of the wall, and the wall itself (observed)");
        assert!(!at(5, 31) && !at(35, 31), "beside the wall: the lidar's line of sight passed it");
        assert!(shadowed(spec, &observed, &obstacle, 0.0, &all(spec)).iter().all(|&s| !s), "depth 0: no shadow");
        assert_eq!(shadowed(spec, &observed, &obstacle, 1.0, &[20 * 41 + 33, 20 * 41 + 35]), [true, false], "some cells only");
    }

    #[test]
    fn a_free_observed_cell_on_the_line_of_sight_ends_the_shadow() {
        let (spec, mut observed, obstacle) = scene();
        // The cells behind the wall on row 20 observed and free at column 30: the lidar saw past it.
        observed[20 * 41 + 30] = true;
        let shadow = shadowed(spec, &observed, &obstacle, 1.0, &all(spec));
        assert!(!shadow[20 * 41 + 31] && !shadow[20 * 41 + 32], "behind a seen free cell");
        assert!(shadow[18 * 41 + 31], "the rest of the wall still casts its shadow");
    }
}
