//! Analysis of a solution: per-output diagnostics, the detection of the flow's stages, the
//! record of a run's ill-posed region, and Richardson extrapolation over grids. Reads states on a grid; knows nothing of scenes, runs
//! or files.

pub mod diagnostics;
pub mod illposed;
pub mod richardson;
pub mod stages;
