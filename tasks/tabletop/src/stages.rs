//! The stages of a tabletop run: IK expert -> teacher VAE -> each student's transfer (and its
//! direct VAE, for the comparison) -> evaluation. Each reads what the stage before it wrote in
//! the run folder and writes its own files and a record of what it measured; `tsl run` runs them
//! in turn as every arm task's ([`tsl_arm_task::run_stages`]).

mod eval;
mod teacher;
mod transfer;

pub use eval::eval;
pub use teacher::{direct_vae, gen_expert, train_teacher};
pub use transfer::{load_teacher, tabletop_transfer, transfer};

pub use crate::records::{Context, DecoderEval, ExpertRecord, Run, StudentEval, TransferRecord, VaeRecord};

pub(crate) use tsl_pipeline::seconds;
