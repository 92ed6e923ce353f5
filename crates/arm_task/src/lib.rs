//! The skeleton of an arm task: what Circle and Tabletop share, written once. Both are "an arm
//! whose effector moves over a region, steered by z"; they differ in the arm (planar or
//! spatial), the region and the distance between two effectors, which each task gives through
//! a trait here.
//!
//! - [`live`]: the live scene's frame ([`ArmLive`]), generic over the task ([`LiveArmTask`]):
//!   agents, the teacher's ghost, starts, switches and traces, and `tsl play`'s [`LiveScene`]
//!   (tsl_assist) for every arm task.
//!
//! - [`cases`]: the evaluations' cases, a teacher and a student on one effector and the codes
//!   both decode.
//! - [`transfer`]: the TSL's phases for any arm ([`ArmTransfer`]) and their record.
//! - [`vae`]: the teacher's and the direct VAEs (Eq. 1-4), trained and recorded; [`records`]:
//!   those records and the frame of `summary.json`; [`report`]: the frame of `report.html`.
//!
//! Depends on `assist` (the live scene's contract), `models` (the decoders and VAEs), `envs`
//! (datasets), `transfer` (its errors, the hand), `pipeline` (the run's context), `report` (the page) and `rng`.

pub mod cases;
pub mod live;
pub mod records;
pub mod report;
pub mod transfer;
pub mod vae;

pub use cases::Cases;
pub use live::{ArmAgent, ArmLive, ArmState, LiveArmTask, TRACE_LEN};
pub use records::{Summary, Timings, VaeRecord};
pub use transfer::{ArmTransfer, SteeringPhase, Trained, TransferRecord};
pub use vae::{ArmBody, VaeSettings};
