//! Path planning and following for on-line obstacle avoidance: a cost map from the fused and
//! prior maps, A* replanned every cycle, and pure pursuit along the path.

pub mod astar;
pub mod costmap;
pub mod guard;
pub mod lanes;
pub mod localize;
pub mod movers;
pub mod prior;
pub mod pursuit;

pub use astar::{path_cost, plan};
pub use costmap::CostMap;
pub use guard::Guard;
pub use prior::{Leg, PriorMap};
pub use pursuit::{lookahead_point, rest_of, steer};
