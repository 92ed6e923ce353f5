//! The stages of a planar run, in the paper's order: IK expert -> teacher VAE -> each student's
//! transfer (and, for Sect. 6.3's comparison, its direct VAE) -> evaluation. Each reads what the
//! stage before it wrote in the run folder and writes its own files and a record of what it
//! measured; `tsl run` runs them in turn as every arm task's ([`tsl_arm_task::run_stages`]).

mod eval;
mod teacher;
pub(crate) mod transfer;

pub use eval::eval;
pub use teacher::{direct_vae, gen_expert, train_teacher};
pub use transfer::transfer;

pub use crate::records::{Context, ExpertRecord, StudentEval, TransferRecord, VaeRecord};

pub(crate) use tsl_pipeline::seconds;
