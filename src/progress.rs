//! Progress bars for long work (bag scans, simulation, training), drawn on stderr and hidden
//! when stderr is not a terminal.

use indicatif::{ProgressBar, ProgressStyle};

/// A bar toward `total` drawn with `template`, `what` in its `{prefix}`.
fn bar(total: u64, template: &str, what: &str) -> ProgressBar {
    let bar = ProgressBar::new(total);
    bar.set_style(ProgressStyle::with_template(template).expect("valid template").progress_chars("=> "));
    bar.set_prefix(what.to_string());
    bar
}

/// A bar that counts bytes, e.g. of a bag being read.
pub fn bytes_bar(what: &str) -> ProgressBar {
    bar(0, "{prefix} [{bar:40}] {bytes}/{total_bytes} ({bytes_per_sec}, {eta})", what)
}

/// A bar that counts items (frames, samples, epochs) toward `total`.
pub fn count_bar(total: u64, what: &str) -> ProgressBar {
    bar(total, "{prefix} [{bar:40}] {pos}/{len} ({per_sec}, {eta})", what)
}

/// A bar over the samples of a training epoch: rate and time left, and a message (the loss).
pub fn samples_bar(total: u64, what: &str) -> ProgressBar {
    bar(total, "{prefix} [{bar:30}] {pos}/{len} samples ({per_sec}, {eta} left) {msg}", what)
}
