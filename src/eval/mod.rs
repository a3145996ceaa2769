//! Judging cost maps on held-out drives (docs/design.md section 3, "Metrics"): the metrics of
//! one model ([`metrics`]), the comparison of several with paired intervals and the pooling of
//! seeds ([`report`]), and the pictures both draw ([`viz`]).

pub mod metrics;
pub mod report;
pub mod viz;
