//! Judging cost maps on held-out drives (docs/design.md section 3, "Metrics"): the metrics of
//! one model ([`metrics`]), the comparison of several with paired intervals and the pooling of
//! seeds ([`report`]), the plans a planner makes on the published maps ([`plan`]), the maps a
//! running node or `replay` published, read back from their bag ([`published`]), and the
//! pictures they draw ([`viz`]); the learning curve over training-set sizes ([`curve`]); what
//! their plots share ([`plot`]).

pub mod curve;
pub mod metrics;
pub mod plan;
pub mod plot;
pub mod published;
pub mod report;
pub mod viz;
