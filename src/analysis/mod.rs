//! Analysis of a solution: per-output diagnostics and the detection of the flow's stages.
//! Reads states on a grid; knows nothing of scenes, runs or files.

pub mod diagnostics;
pub mod stages;
