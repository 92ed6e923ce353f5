//! The start pairs every task builds for the TSL: both agents' decoder states, the codes, and
//! the frozen teacher's path from each pair.

use crate::TransferError;

/// Start pairs with their codes and the teacher's path, row-major:
/// teacher `[size, teacher_state_dim]`, student `[size, student_state_dim]` (decoder states),
/// codes `[size, code_steps * latent_dim]`, teacher_path `[size, (horizon + 1) * path_width]` (what the
/// task's loss compares the student with at steps 0..=horizon; the teacher is frozen, so its path
/// is a constant of the pair and training never runs it).
#[derive(Debug, Clone, PartialEq)]
pub struct StartPool {
    pub teacher: Vec<f32>,
    pub student: Vec<f32>,
    pub codes: Vec<f32>,
    pub teacher_path: Vec<f32>,
    pub teacher_state_dim: usize,
    pub student_state_dim: usize,
    pub latent_dim: usize,
    /// 1: one code per pair, held for the whole horizon (the paper); `horizon`: a code per step
    /// (a pair recorded while z was being steered).
    pub code_steps: usize,
    pub horizon: usize,
    pub path_width: usize,
    /// Pairs whose student could not reach the teacher's task-space start within the task's
    /// tolerance. They are kept: they start apart, and Eq. 9 weighs them down by exp(-alpha d_0).
    pub unreachable: usize,
}

impl StartPool {
    pub fn len(&self) -> usize {
        self.teacher.len() / self.teacher_state_dim
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Appends `other`'s pairs (built for the same widths and horizon).
    pub fn append(&mut self, other: StartPool) -> Result<(), TransferError> {
        let shape = |p: &StartPool| {
            (p.teacher_state_dim, p.student_state_dim, p.latent_dim, p.code_steps, p.horizon, p.path_width)
        };
        if shape(self) != shape(&other) {
            return Err(TransferError::Config(format!(
                "cannot join start pools of shapes {:?} and {:?}",
                shape(self),
                shape(&other)
            )));
        }
        self.teacher.extend(other.teacher);
        self.student.extend(other.student);
        self.codes.extend(other.codes);
        self.teacher_path.extend(other.teacher_path);
        self.unreachable += other.unreachable;
        Ok(())
    }
}
