//! The offline half that learns a cost map from recorded drives (docs/design.md section 3):
//! samples from bags, the demonstrations in them, the MaxEnt MDP, the prior's ranking hinge,
//! training (prior regression, then MEDIRL) and the calibration of what the node publishes.
//!
//! Data flows one way here too: bags -> [`dataset`] (features + [`demo`]) -> [`train`] (the
//! network through [`mdp`] and [`ranking`]) -> [`calibrate`] -> the model file.

pub mod anchor;
pub mod calibrate;
pub mod dataset;
pub mod demo;
pub mod mdp;
pub mod ranking;
pub mod train;
