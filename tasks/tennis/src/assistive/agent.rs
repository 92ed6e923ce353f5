//! A decoder D(z, s) as a Tennis controller.

use tsl_models::DenseMlp;

/// A decoder that plays Tennis with an nR arm: its input is z followed by the decoder state, the
/// joint angles (n) and the ball's position and velocity (4), i.e. the observation without its
/// last entry, the wall target. Its output is the arm's normalised action (joint speed /
/// the speed limit, clamped to [-1, 1] by the environment).
#[derive(Debug, Clone)]
pub struct DecoderAgent {
    decoder: DenseMlp,
    dof: usize,
    latent: usize,
}

impl DecoderAgent {
    /// Refuses a decoder whose widths do not fit an nR arm with some latent size.
    pub fn new(decoder: DenseMlp, dof: usize) -> Result<Self, String> {
        let state = Self::state_dim(dof);
        if decoder.output_dim() != dof || decoder.input_dim() <= state {
            return Err(format!(
                "the decoder takes {} inputs and gives {}; a {dof}R Tennis arm needs latent + {state} and {dof}",
                decoder.input_dim(),
                decoder.output_dim()
            ));
        }
        let latent = decoder.input_dim() - state;
        Ok(Self { decoder, dof, latent })
    }

    /// The decoder state of an nR arm: joints and ball (position, velocity).
    pub fn state_dim(dof: usize) -> usize {
        dof + 4
    }

    pub fn dof(&self) -> usize {
        self.dof
    }

    pub fn latent_dim(&self) -> usize {
        self.latent
    }

    /// The decoder D(z, joints, ball), inputs in that order.
    pub fn decoder(&self) -> &DenseMlp {
        &self.decoder
    }

    /// Actions `[games, dof]` for observations `obs` (`[games, dof + 5]`) under codes `z`
    /// (`[games, latent]`).
    pub fn act(&self, z: &[f32], obs: &[f32]) -> Vec<f32> {
        let (state, od) = (Self::state_dim(self.dof), self.dof + 5);
        let games = obs.len() / od;
        assert_eq!(z.len(), games * self.latent, "one code per game");
        let width = self.latent + state;
        let mut input = vec![0.0f32; games * width];
        for g in 0..games {
            let row = &mut input[g * width..(g + 1) * width];
            row[..self.latent].copy_from_slice(&z[g * self.latent..(g + 1) * self.latent]);
            row[self.latent..].copy_from_slice(&obs[g * od..g * od + state]);
        }
        self.decoder.forward(&input)
    }
}

/// A seeded random decoder of `input` inputs and `output` outputs, for tests.
#[cfg(test)]
pub(crate) fn test_decoder(seed: u64, input: usize, output: usize) -> tsl_models::DenseMlp {
    use tsl_models::{DenseMlp, DeviceKind, Mlp, MlpShape};
    let device = DeviceKind::Ndarray.device().unwrap();
    device.seed(seed);
    DenseMlp::from_mlp(&Mlp::new(&MlpShape::new(input, &[16], output), &device))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn random_decoder(input: usize, output: usize) -> DenseMlp {
        test_decoder(2, input, output)
    }

    #[test]
    fn the_agent_reads_z_joints_and_ball_but_never_the_target() {
        let agent = DecoderAgent::new(random_decoder(1 + 8, 4), 4).unwrap();
        assert_eq!((agent.dof(), agent.latent_dim()), (4, 1));
        let obs = [0.1f32, -0.2, 0.3, 0.0, 1.0, 0.8, -1.5, 0.4, 0.9];
        let mut other_target = obs;
        other_target[8] = 1.3;
        let mut other_ball = obs;
        other_ball[6] = 1.5;
        let z = [0.5f32];
        let a = agent.act(&z, &obs);
        assert_eq!(a.len(), 4);
        assert_eq!(agent.act(&z, &other_target), a);
        assert_ne!(agent.act(&z, &other_ball), a);
        assert_ne!(agent.act(&[-0.5], &obs), a);
        // Two games at once give each game's own action.
        let both: Vec<f32> = obs.iter().chain(&other_ball).copied().collect();
        let two = agent.act(&[0.5, 0.5], &both);
        assert_eq!(&two[..4], &a[..]);
        assert_eq!(&two[4..], &agent.act(&z, &other_ball)[..]);
    }

    #[test]
    fn a_decoder_of_the_wrong_widths_is_refused() {
        assert!(DecoderAgent::new(random_decoder(9, 3), 4).is_err());
        assert!(DecoderAgent::new(random_decoder(8, 4), 4).is_err());
        assert!(DecoderAgent::new(random_decoder(7 + 2, 5), 5).is_err());
    }
}
