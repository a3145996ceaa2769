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

/// Training's progress on stderr: a bar per epoch with its running loss, then a line with the
/// epoch's loss, validation NLL, time and rate.
#[derive(Default)]
pub struct EpochBars {
    bar: Option<ProgressBar>,
    losses: (f32, usize),
}

impl crate::learn::train::Progress for EpochBars {
    fn start_epoch(&mut self, phase: &str, epoch: usize, samples: usize) {
        self.bar = Some(samples_bar(samples as u64, &format!("{phase} epoch {epoch}")));
        self.losses = (0.0, 0);
    }

    fn batch(&mut self, loss: f32, samples: usize) {
        self.losses = (self.losses.0 + loss, self.losses.1 + 1);
        if let Some(bar) = &self.bar {
            bar.set_message(format!("loss {:.4}", self.losses.0 / self.losses.1 as f32));
            bar.inc(samples as u64);
        }
    }

    fn validate(&mut self, samples: usize) {
        if let Some(bar) = &self.bar {
            bar.set_message(format!("validating on {samples} samples"));
        }
    }

    fn end_epoch(&mut self, r: &crate::learn::train::EpochReport) {
        if let Some(bar) = self.bar.take() {
            bar.finish_and_clear();
        }
        let loss = match r.phase.as_str() {
            "pretrain" => "mse to prior",
            "supervised" => "mse to truth",
            _ => "train NLL",
        };
        eprintln!(
            "{:>8} epoch {:>3}: {loss} {:.4}, val NLL {:.3}{} ({:.1} s, {:.1} samples/s)",
            r.phase,
            r.epoch,
            r.train_loss,
            r.val_nll,
            if r.best { "  * best" } else { "" },
            r.seconds,
            r.samples_per_second
        );
    }
}
