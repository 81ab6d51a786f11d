//! What the experiments measure, from their traces and their demonstrations: one file per
//! experiment. Nothing here runs a simulation; everything here ends up in `summary.json`.

pub(crate) mod swim;
pub(crate) mod tapping;
