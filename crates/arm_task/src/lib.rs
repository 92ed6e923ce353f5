//! The skeleton of an arm task: what Circle and Tabletop share, written once. Both are "an arm
//! whose effector moves over a region, steered by z"; they differ in the arm (planar or
//! spatial), the region and the distance between two effectors, which each task gives through
//! a trait here.
//!
//! - [`live`]: the live scene's frame ([`ArmLive`]), generic over the task ([`LiveArmTask`]):
//!   agents, the teacher's ghost, starts, switches and traces, and `tsl play`'s `LiveScene`
//!   for every arm task.
//! - [`expert_walk`]: the IK experts' walk over an annular sector, and their dataset.
//! - [`settings`]: what the stages read of a task's config and of its arms.
//! - [`vae`]: the teacher's and the direct VAEs (Eq. 1-4), trained and recorded, and the
//!   student's checkpoint.
//! - [`pairs`]: the teacher's side of the start pairs, held or steered ([`TeacherPairs`]).
//! - [`transfer`]: the TSL's phases for any arm ([`ArmTransfer`]) and their record.
//! - [`cases`]: the evaluations' cases, a teacher and a student on one effector and the codes
//!   both decode.
//! - [`evaluation`]: `tsl eval`'s measurements of each student and its baselines, over a
//!   task's two measurements ([`Measures`]).
//! - [`scene`]: the live scene of a run, its agents loaded and checked.
//! - [`task_run`]: the stages every arm task has ([`ArmStages`]), in order, behind the CLI's
//!   interface ([`ArmTaskRun`]).
//! - [`records`]: the VAE's record and the frame of `summary.json`; [`report`]: the frame of
//!   `report.html`.
//!
//! Depends on `assist` (the live scene's contract), `models` (the decoders and VAEs), `envs`
//! (datasets), `transfer` (its errors, the hand), `pipeline` (the run's context), `report` (the
//! page), `artifacts` and `rng`.

pub mod cases;
pub mod evaluation;
pub mod expert_walk;
pub mod live;
pub mod pairs;
pub mod records;
pub mod report;
pub mod scene;
pub mod settings;
pub mod task_run;
pub mod transfer;
pub mod vae;

pub use cases::{Cases, Trial};
pub use evaluation::{DecoderEval, Measures, StudentEval};
pub use live::{ArmAgent, ArmLive, ArmState, LiveArmTask, TRACE_LEN};
pub use pairs::{TeacherPairs, TeacherPart};
pub use records::{Summary, Timings, VaeRecord};
pub use settings::{ArmBody, ArmEffector, ArmSettings, SteeringTraining};
pub use task_run::{ArmStages, ArmTaskRun, run_stages};
pub use transfer::{ArmTransfer, Trained, TransferRecord};
