//! The Circle run's TOML configuration (`task = "circle"`), declared as every planar task's
//! ([`tsl_planar_task::planar_config!`]): its region is the `[circle]` table, its `[expert]` the
//! IK walk between the circles. How configs are read and checked is in `tsl_pipeline::settings`;
//! what the stages read of them, in [`tsl_planar_task::PlanarSettings`].

use crate::env::{CircleExpert, CircleTask};

tsl_planar_task::planar_config!(circle: CircleTask, expert: CircleExpert);
