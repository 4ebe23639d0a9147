//! Multi-sensor fusion into occupancy grids and the quality of the maps it builds (SPEC §2):
//! plain functions over [`grid::Grid`]s.

pub mod grid;
pub mod quality;
pub mod scan;

pub use grid::Grid;
pub use quality::{
    HeldOut, Region, average_curves, best_threshold, binary_map, brier, cell_weights, default_thresholds,
    ground_truth, ground_truth_at, held_out, index_curve, leave_one_out, match_index, roc_auc, ssd_grid,
    ssd_surface,
};
pub use scan::{IrReading, Scan, SensorModels, SonarReading};
