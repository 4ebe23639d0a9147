//! Multi-sensor fusion into occupancy grids and the quality of the maps it builds (SPEC §2):
//! plain functions over [`grid::Grid`]s.

pub mod grid;
pub mod scan;

pub use grid::Grid;
pub use scan::{IrReading, Scan, SensorModels, SonarReading};
