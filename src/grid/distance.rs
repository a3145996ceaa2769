//! Exact Euclidean distance transform (Felzenszwalb & Huttenlocher 2012): for every cell, the
//! distance in cells to the nearest marked cell. Used to inflate obstacles (the manual prior,
//! the simulator's ground truth) and to score clearance.

/// Distances (in cells) from each cell of a `rows` x `cols` row-major grid to the nearest cell
/// where `marked` is true; `f32::INFINITY` everywhere when nothing is marked.
pub fn distance_transform(marked: &[bool], rows: usize, cols: usize) -> Vec<f32> {
    assert_eq!(marked.len(), rows * cols, "mask must be rows x cols");
    const FAR: f32 = 1e20;
    let mut sq: Vec<f32> = marked.iter().map(|&m| if m { 0.0 } else { FAR }).collect();
    let mut line = Vec::new();
    let mut out = Vec::new();
    let mut scratch = Scratch::default();
    // Columns, then rows: the squared distance separates.
    for c in 0..cols {
        line.clear();
        line.extend((0..rows).map(|r| sq[r * cols + c]));
        transform_1d(&line, &mut out, &mut scratch);
        for r in 0..rows {
            sq[r * cols + c] = out[r];
        }
    }
    for r in 0..rows {
        line.clear();
        line.extend_from_slice(&sq[r * cols..(r + 1) * cols]);
        transform_1d(&line, &mut out, &mut scratch);
        sq[r * cols..(r + 1) * cols].copy_from_slice(&out);
    }
    sq.into_iter().map(|d| if d >= FAR * 0.5 { f32::INFINITY } else { d.sqrt() }).collect()
}

#[derive(Default)]
struct Scratch {
    v: Vec<usize>,
    z: Vec<f32>,
}

/// The lower envelope of the parabolas (q - i)^2 + f(i).
fn transform_1d(f: &[f32], out: &mut Vec<f32>, s: &mut Scratch) {
    let n = f.len();
    out.clear();
    out.resize(n, 0.0);
    s.v.clear();
    s.z.clear();
    s.v.push(0);
    s.z.push(f32::NEG_INFINITY);
    s.z.push(f32::INFINITY);
    let mut k = 0usize;
    for q in 1..n {
        loop {
            let p = s.v[k];
            let inter = ((f[q] + (q * q) as f32) - (f[p] + (p * p) as f32)) / (2.0 * (q as f32 - p as f32));
            if inter <= s.z[k] && k > 0 {
                k -= 1;
                s.v.pop();
                s.z.pop();
                continue;
            }
            if inter <= s.z[k] {
                // k == 0: the new parabola replaces the first one.
                s.v[0] = q;
                break;
            }
            k += 1;
            s.v.push(q);
            s.z[k] = inter;
            s.z.push(f32::INFINITY);
            break;
        }
    }
    let mut k = 0;
    for (q, out) in out.iter_mut().enumerate().take(n) {
        while s.z[k + 1] < q as f32 {
            k += 1;
        }
        let p = s.v[k];
        let d = q as f32 - p as f32;
        *out = d * d + f[p];
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn matches_brute_force() {
        let (rows, cols) = (13, 17);
        let marked: Vec<bool> = (0..rows * cols).map(|k| (k * 7919) % 23 == 0).collect();
        let fast = distance_transform(&marked, rows, cols);
        for r in 0..rows {
            for c in 0..cols {
                let brute = (0..rows * cols)
                    .filter(|&k| marked[k])
                    .map(|k| (((k / cols) as f32 - r as f32).powi(2) + ((k % cols) as f32 - c as f32).powi(2)).sqrt())
                    .fold(f32::INFINITY, f32::min);
                assert!((fast[r * cols + c] - brute).abs() < 1e-4, "({r},{c}): {} vs {brute}", fast[r * cols + c]);
            }
        }
    }

    #[test]
    fn nothing_marked_is_infinitely_far() {
        assert!(distance_transform(&[false; 6], 2, 3).iter().all(|d| d.is_infinite()));
    }
}
