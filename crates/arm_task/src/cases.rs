//! The cases both evaluations of an arm task share: a teacher and a student that start on one
//! effector, and the codes both decode. Fig. 10's fixed z draws one code per case; the steering
//! evaluation draws a sequence a hand moves. The same seed gives the same cases for every
//! student, so students are compared on identical ones.

use tsl_models::DenseMlp;
use tsl_rng::Rng;
use tsl_transfer::{HandConfig, TransferError};

use crate::transfer::ArmTransfer;

/// Coinciding starts and the size of the code both decoders take.
#[derive(Debug, Clone, PartialEq)]
pub struct Cases {
    pub teacher_starts: Vec<f64>,
    pub student_starts: Vec<f64>,
    /// Starts whose student IK missed the teacher's effector (they start apart).
    pub unreachable: usize,
    pub latent: usize,
}

/// Checks the student's widths against the pair and the teacher's code, then draws `samples`
/// coinciding starts from `seed`; returns them with the random stream, which goes on to draw the
/// codes.
pub fn coinciding_cases(
    pair: &impl ArmTransfer,
    teacher: &DenseMlp,
    student: &DenseMlp,
    samples: usize,
    seed: u64,
) -> Result<(Cases, Rng), TransferError> {
    let ns = pair.student_state_dim();
    let latent = teacher.input_dim().saturating_sub(pair.teacher_dof());
    if student.input_dim() != latent + ns || student.output_dim() != ns {
        return Err(TransferError::Config(format!(
            "the student decoder takes {} inputs and gives {}; arm `{}` needs {} and {}",
            student.input_dim(),
            student.output_dim(),
            pair.student_name(),
            latent + ns,
            ns
        )));
    }
    let mut rng = Rng::seed_from(seed);
    let (teacher_starts, student_starts, unreachable) = pair.coinciding_starts(samples, &mut rng)?;
    Ok((Cases { teacher_starts, student_starts, unreachable, latent }, rng))
}

/// Fig. 10's cases: coinciding starts, and one code z ~ N(0, I) per case (row-major).
pub fn fixed_z_cases(
    pair: &impl ArmTransfer,
    teacher: &DenseMlp,
    student: &DenseMlp,
    samples: usize,
    seed: u64,
) -> Result<(Cases, Vec<f32>), TransferError> {
    let (cases, mut rng) = coinciding_cases(pair, teacher, student, samples, seed)?;
    let codes = rng.normals_f32(samples * cases.latent);
    Ok((cases, codes))
}

/// The steering evaluation's cases: coinciding starts, and per step the codes of every case as
/// `hand` moves them over `steps` steps.
pub fn steered_cases(
    pair: &impl ArmTransfer,
    teacher: &DenseMlp,
    student: &DenseMlp,
    hand: &HandConfig,
    (samples, steps): (usize, usize),
    seed: u64,
) -> Result<(Cases, Vec<Vec<f32>>), TransferError> {
    let (cases, mut rng) = coinciding_cases(pair, teacher, student, samples, seed)?;
    let codes = hand.codes(samples, steps, cases.latent, pair.dt(), &mut rng);
    Ok((cases, codes))
}

/// Case `b`'s joints at every step of `path` (each step row-major over the cases, `n` joints).
pub fn case_path(path: &[Vec<f64>], b: usize, n: usize) -> Vec<Vec<f64>> {
    path.iter().map(|s| s[b * n..(b + 1) * n].to_vec()).collect()
}
