//! Multi-sensor fusion into occupancy grids and the quality of the maps it builds (SPEC §2):
//! plain functions over [`grid::Grid`]s.

pub mod bayes;
pub mod elfes;
pub mod grid;
pub mod himm;
pub mod infrared;
pub mod integrate;
pub mod method;
pub mod quality;
pub mod scan;
pub mod sonar;

pub use bayes::LogOddsMap;
pub use elfes::{ElfesMap, ElfesModel};
pub use grid::Grid;
pub use himm::Himm;
pub use integrate::{UtIr, ut_ir_map};
pub use method::{MapBuilder, Method, bench_scan};
pub use quality::{
    HeldOut, Region, average_curves, best_threshold, binary_map, brier, cell_weights, default_thresholds,
    ground_truth, ground_truth_at, held_out, index_curve, leave_one_out, match_index, roc_auc, ssd_grid,
    ssd_surface,
};
pub use scan::{IrReading, Scan, SensorModels, SonarReading};
pub use sonar::{Zone, radial_profile, sonar_map};
