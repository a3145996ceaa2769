//! E85's probe: the truth of the unobserved cells within 15 m by how deep they lie in the
//! shadow of the prior's obstacles (`grid::shadowed`, the ranking's shadow). Not built with the
//! crate; to rerun it, copy it to `examples/shadow_probe.rs` and
//! `cargo run --release --example shadow_probe -- BAG_OR_FOLDER...` (simulator bags: it needs
//! `/ground_truth/cost`).
use irl_costmap::learn::dataset::DatasetConfig;
use irl_costmap::grid::{channel, shadowed};
use irl_costmap::prior::PriorConfig;
use std::path::PathBuf;

fn main() {
    let paths: Vec<PathBuf> = std::env::args().skip(1).map(PathBuf::from).collect();
    let (config, prior) = (DatasetConfig::default(), PriorConfig::default());
    let depths = [1.0f32, 2.0, 3.0, 4.0, 6.0, 10.0];
    // Per band (the shallowest depth whose shadow holds the cell; the last: none): cells, truly lethal.
    let mut bands = vec![(0usize, 0usize); depths.len() + 1];
    let (mut observed_cells, mut observed_lethal) = (0usize, 0usize);
    for bag in DatasetConfig::find_bags(&paths).expect("bags") {
        for s in config.load_drive(&bag).expect("a readable bag").samples {
            let (spec, truth) = (s.features.spec, s.truth.expect("a simulator bag with ground truth"));
            let observed: Vec<bool> = s.features.channel(channel::OBSERVED).iter().map(|&o| o > 0.0).collect();
            let obstacle = prior.obstacles(&s.features);
            let inside = (0..spec.cells()).filter(|&k| {
                let (x, y) = spec.center_of(k);
                x.hypot(y) <= 15.0 && truth.data[k] >= 0
            });
            let (seen, unseen): (Vec<usize>, Vec<usize>) = inside.partition(|&k| observed[k]);
            observed_cells += seen.len();
            observed_lethal += seen.iter().filter(|&&k| truth.data[k] == 100).count();
            let shadows: Vec<Vec<bool>> = depths.iter().map(|&d| shadowed(spec, &observed, &obstacle, d, &unseen)).collect();
            for (i, &k) in unseen.iter().enumerate() {
                let band = shadows.iter().position(|m| m[i]).unwrap_or(depths.len());
                bands[band].0 += 1;
                bands[band].1 += (truth.data[k] == 100) as usize;
            }
        }
    }
    let (unobserved, unobserved_lethal) = bands.iter().fold((0, 0), |(c, l), b| (c + b.0, l + b.1));
    let pct = |a: usize, b: usize| 100.0 * a as f64 / b.max(1) as f64;
    println!("observed within 15 m: {observed_cells} cells, {:.1} % truly lethal", pct(observed_lethal, observed_cells));
    println!("unobserved within 15 m: {unobserved} cells, {:.1} % truly lethal", pct(unobserved_lethal, unobserved));
    for (b, &(cells, lethal)) in bands.iter().enumerate() {
        let name = match b {
            0 => format!("shadow 0-{} m", depths[0]),
            b if b < depths.len() => format!("shadow {}-{} m", depths[b - 1], depths[b]),
            _ => format!("no shadow within {} m", depths[depths.len() - 1]),
        };
        println!(
            "{name:>22}: {cells:>8} cells ({:4.1} % of the unobserved), {:5.1} % truly lethal, {:4.1} % of the unobserved lethal",
            pct(cells, unobserved),
            pct(lethal, cells),
            pct(lethal, unobserved_lethal)
        );
    }
}
