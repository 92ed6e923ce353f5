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

/// A case kept for drawing: both decoders' joints at every step, and its code.
#[derive(Debug, Clone, PartialEq)]
pub struct CaseExample {
    pub teacher: Vec<Vec<f64>>,
    pub student: Vec<Vec<f64>>,
    pub code: Vec<f32>,
}

/// What an evaluation measures: a teacher and a student decoder on one transfer pair's arms,
/// with the seed its cases are drawn from.
pub struct Trial<'a, T> {
    pub pair: &'a T,
    pub teacher: &'a DenseMlp,
    pub student: &'a DenseMlp,
    pub seed: u64,
}

impl<T: ArmTransfer> Trial<'_, T> {
    /// Checks the student's widths against the pair and the teacher's code, then draws `samples`
    /// coinciding starts from the seed; returns them with the random stream, which goes on to
    /// draw the codes.
    pub fn coinciding_cases(&self, samples: usize) -> Result<(Cases, Rng), TransferError> {
        let (pair, student) = (self.pair, self.student);
        let ns = pair.student_state_dim();
        let latent = self.teacher.input_dim().saturating_sub(pair.teacher_dof());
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
        let mut rng = Rng::seed_from(self.seed);
        let (teacher_starts, student_starts, unreachable) = pair.coinciding_starts(samples, &mut rng)?;
        Ok((Cases { teacher_starts, student_starts, unreachable, latent }, rng))
    }

    /// Fig. 10's cases: coinciding starts, and one code z ~ N(0, I) per case (row-major).
    pub fn fixed_z_cases(&self, samples: usize) -> Result<(Cases, Vec<f32>), TransferError> {
        let (cases, mut rng) = self.coinciding_cases(samples)?;
        let codes = rng.normals_f32(samples * cases.latent);
        Ok((cases, codes))
    }

    /// The steering evaluation's cases: coinciding starts, and per step the codes of every case
    /// as `hand` moves them over `steps` steps.
    pub fn steered_cases(
        &self,
        hand: &HandConfig,
        (samples, steps): (usize, usize),
    ) -> Result<(Cases, Vec<Vec<f32>>), TransferError> {
        let (cases, mut rng) = self.coinciding_cases(samples)?;
        let codes = hand.codes(samples, steps, cases.latent, self.pair.dt(), &mut rng);
        Ok((cases, codes))
    }

    /// The first `keep` cases of the teacher's and the student's paths (`[steps + 1]` blocks,
    /// row-major over the cases) under their fixed codes `codes`.
    pub fn examples(
        &self,
        (teacher, student): (&[Vec<f64>], &[Vec<f64>]),
        codes: &[f32],
        keep: usize,
    ) -> Vec<CaseExample> {
        let (nt, ns) = (self.pair.teacher_dof(), self.pair.student_state_dim());
        let latent = self.teacher.input_dim() - nt;
        let samples = teacher.first().map_or(0, |block| block.len() / nt);
        (0..keep.min(samples))
            .map(|b| CaseExample {
                teacher: case_path(teacher, b, nt),
                student: case_path(student, b, ns),
                code: codes[b * latent..(b + 1) * latent].to_vec(),
            })
            .collect()
    }
}

/// Case `b`'s joints at every step of `path` (each step row-major over the cases, `n` joints).
fn case_path(path: &[Vec<f64>], b: usize, n: usize) -> Vec<Vec<f64>> {
    path.iter().map(|s| s[b * n..(b + 1) * n].to_vec()).collect()
}
