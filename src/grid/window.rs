//! A rectangle of a row-major grid: where a demonstration's MDP is solved and where the network
//! runs for it in training.

/// Rows `row0..row0 + rows` and columns `col0..col0 + cols` of a `grid_rows x grid_cols` grid.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Window {
    pub row0: usize,
    pub col0: usize,
    pub rows: usize,
    pub cols: usize,
    pub grid_rows: usize,
    pub grid_cols: usize,
}

impl Window {
    pub fn whole(rows: usize, cols: usize) -> Window {
        Window { row0: 0, col0: 0, rows, cols, grid_rows: rows, grid_cols: cols }
    }

    /// The bounding box of the cells `path` grown by `margin` cells, clamped to the grid.
    pub fn around(path: &[usize], rows: usize, cols: usize, margin: usize) -> Window {
        let (r, c) = (path.iter().map(|k| k / cols), path.iter().map(|k| k % cols));
        let (r0, r1) = (r.clone().min().unwrap_or(0), r.max().unwrap_or(0));
        let (c0, c1) = (c.clone().min().unwrap_or(0), c.max().unwrap_or(0));
        let (row0, col0) = (r0.saturating_sub(margin), c0.saturating_sub(margin));
        let (row1, col1) = ((r1 + margin).min(rows - 1), (c1 + margin).min(cols - 1));
        Window { row0, col0, rows: row1 - row0 + 1, cols: col1 - col0 + 1, grid_rows: rows, grid_cols: cols }
    }

    /// This window grown by `margin` cells, clamped to the grid, with even corners and even
    /// sizes (or reaching the grid's end): 2x2 pooling then sees the pairs of cells it sees on
    /// the whole grid.
    pub fn grown_even(&self, margin: usize) -> Window {
        let span = |start: usize, len: usize, total: usize| {
            let lo = start.saturating_sub(margin) & !1;
            let mut hi = (start + len + margin).min(total);
            if (hi - lo) % 2 == 1 {
                hi = (hi + 1).min(total);
            }
            (lo, hi - lo)
        };
        let (row0, rows) = span(self.row0, self.rows, self.grid_rows);
        let (col0, cols) = span(self.col0, self.cols, self.grid_cols);
        Window { row0, col0, rows, cols, grid_rows: self.grid_rows, grid_cols: self.grid_cols }
    }

    /// Whether a grid cell lies inside the window.
    pub fn contains(&self, cell: usize) -> bool {
        let (r, c) = (cell / self.grid_cols, cell % self.grid_cols);
        (self.row0..self.row0 + self.rows).contains(&r) && (self.col0..self.col0 + self.cols).contains(&c)
    }

    /// The window's cell of a grid cell inside it.
    pub fn local(&self, cell: usize) -> usize {
        (cell / self.grid_cols - self.row0) * self.cols + cell % self.grid_cols - self.col0
    }

    /// The grid cell of a window cell.
    pub fn global(&self, local: usize) -> usize {
        (local / self.cols + self.row0) * self.grid_cols + local % self.cols + self.col0
    }

    /// The window's part of a row-major grid of values.
    pub fn crop(&self, grid: &[f32]) -> Vec<f32> {
        self.values(grid).copied().collect()
    }

    /// The window's values of a row-major grid, row by row, without a copy.
    pub fn values<'a>(&self, grid: &'a [f32]) -> impl Iterator<Item = &'a f32> + 'a {
        let (row0, col0, cols, grid_cols) = (self.row0, self.col0, self.cols, self.grid_cols);
        (0..self.rows).flat_map(move |r| &grid[(row0 + r) * grid_cols + col0..][..cols])
    }

    /// Window values into `grid` (the rest of which is left as it is).
    pub fn paste(&self, local: &[f32], grid: &mut [f32]) {
        for (r, row) in local.chunks(self.cols).enumerate() {
            grid[(self.row0 + r) * self.grid_cols + self.col0..][..self.cols].copy_from_slice(row);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn windows_map_cells_both_ways_and_stay_on_the_grid() {
        let w = Window::around(&[5 * 20 + 3, 7 * 20 + 9], 12, 20, 4);
        assert_eq!((w.row0, w.col0, w.rows, w.cols), (1, 0, 11, 14), "clamped at the left edge and the bottom");
        for local in 0..w.rows * w.cols {
            assert!(w.contains(w.global(local)));
            assert_eq!(w.local(w.global(local)), local);
        }
        let grid: Vec<f32> = (0..240).map(|k| k as f32).collect();
        let mut back = vec![-1.0; 240];
        w.paste(&w.crop(&grid), &mut back);
        assert!((0..240).all(|k| if w.contains(k) { back[k] == grid[k] } else { back[k] == -1.0 }));
        let g = w.grown_even(3);
        assert_eq!((g.row0 % 2, g.col0 % 2, g.rows % 2, g.cols % 2), (0, 0, 0, 0));
        assert!(g.row0 <= w.row0 && g.row0 + g.rows >= (w.row0 + w.rows + 3).min(12));
    }
}
