//! The approximate critic V̂ = V^π + error, with the error's kind and size as parameters.

use crate::normal::box_muller;

/// The shape of a critic's error err(s) = V̂(s) − V^π(s).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ErrorKind {
    /// A fixed random field: err(s) = size · z_s, z_s ~ N(0, 1) drawn once from the seed.
    Noise,
    /// The same offset everywhere: err(s) = size.
    Offset,
    /// A relative error: err(s) = size · V^π(s) (V̂ is V^π scaled by 1 + size).
    Scale,
}

impl ErrorKind {
    /// The labels of the kinds, in the order of [`ErrorKind::from_index`] (for a choice control).
    pub const LABELS: &'static [&'static str] = &["noise", "offset", "scale"];

    /// The kind at position `i` of [`ErrorKind::LABELS`] (out of range → the last one).
    pub fn from_index(i: usize) -> Self {
        match i {
            0 => ErrorKind::Noise,
            1 => ErrorKind::Offset,
            _ => ErrorKind::Scale,
        }
    }

    /// The position of this kind in [`ErrorKind::LABELS`].
    pub fn index(self) -> usize {
        match self {
            ErrorKind::Noise => 0,
            ErrorKind::Offset => 1,
            ErrorKind::Scale => 2,
        }
    }
}

/// The critic-error knob every widget offers: a kind, a size and a seed, read one way.
///
/// "Size" has one meaning everywhere: for the noise kind it is the standard deviation σ of the
/// per-state field and for the offset kind the constant, both in reward units; for the scale
/// kind it counts tenths of V^π ([`CriticKnob::SCALE_UNIT`]), so size 1.5 gives
/// V̂ = 1.15 V^π and one slider range suits all three kinds.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CriticKnob {
    /// The error's shape.
    pub kind: ErrorKind,
    /// Its size: reward units for noise and offset, tenths of V^π for scale.
    pub size: f64,
    /// Seed of the noise field.
    pub seed: u64,
}

impl CriticKnob {
    /// The relative error of one unit of size for the scale kind: a tenth of V^π.
    pub const SCALE_UNIT: f64 = 0.1;

    /// The knob at kind index `kind` (of [`ErrorKind::LABELS`]), `size` and `seed`.
    pub fn new(kind: usize, size: f64, seed: u64) -> Self {
        CriticKnob {
            kind: ErrorKind::from_index(kind),
            size,
            seed,
        }
    }

    /// The critic error this setting describes: the one construction every widget uses.
    pub fn error(&self) -> CriticError {
        let magnitude = match self.kind {
            ErrorKind::Scale => self.size * Self::SCALE_UNIT,
            ErrorKind::Noise | ErrorKind::Offset => self.size,
        };
        CriticError::of_kind(self.kind, magnitude, self.seed)
    }

    /// V̂ per state for the true values `v` (terminal states keep V̂ = 0).
    pub fn apply(&self, v: &[f64], terminal: &[bool]) -> Vec<f64> {
        self.error().apply(v, terminal)
    }

    /// A short description for captions: "critic noise σ = 1.5".
    pub fn describe(&self) -> String {
        let size = self.size;
        match self.kind {
            _ if size == 0.0 => "exact critic".to_string(),
            ErrorKind::Noise => format!("critic noise σ = {size:.1}"),
            ErrorKind::Offset => format!("critic offset {size:+.1}"),
            ErrorKind::Scale => {
                format!("critic scaled by {:.2}", 1.0 + size * Self::SCALE_UNIT)
            }
        }
    }
}

/// How wrong the critic is: noise field, constant offset and relative scale, all combined.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CriticError {
    /// Standard deviation of the per-state noise field, in reward units.
    pub noise: f64,
    /// Constant added to every live state's value, in reward units.
    pub offset: f64,
    /// Relative error: V̂ gets (1 + scale)·V^π.
    pub scale: f64,
    /// Seed of the noise field z_s.
    pub seed: u64,
}

impl CriticError {
    /// The perfect critic (V̂ = V^π).
    pub const NONE: CriticError = CriticError {
        noise: 0.0,
        offset: 0.0,
        scale: 0.0,
        seed: 0,
    };

    /// An error of one `kind` with magnitude `size` (its other two parts zero).
    pub fn of_kind(kind: ErrorKind, size: f64, seed: u64) -> Self {
        let mut e = CriticError {
            seed,
            ..CriticError::NONE
        };
        match kind {
            ErrorKind::Noise => e.noise = size,
            ErrorKind::Offset => e.offset = size,
            ErrorKind::Scale => e.scale = size,
        }
        e
    }

    /// V̂(s) for every state, given the true values and which states are terminal.
    ///
    /// Terminal states keep V̂ = 0: an implementation never bootstraps from them.
    pub fn apply(&self, v: &[f64], terminal: &[bool]) -> Vec<f64> {
        let z = noise_field(v.len(), self.seed);
        v.iter()
            .zip(terminal)
            .zip(z)
            .map(|((v, term), z)| {
                if *term {
                    0.0
                } else {
                    (1.0 + self.scale) * v + self.offset + self.noise * z
                }
            })
            .collect()
    }
}

/// z_s ~ N(0, 1) for `n` states from `seed`; the same seed always gives the same field.
pub fn noise_field(n: usize, seed: u64) -> Vec<f64> {
    let mut rng = crate::rng::seeded(seed ^ 0x00C0_FFEE_C217_1C00);
    (0..n).map(|_| box_muller(&mut rng)).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_knob_reads_size_in_one_unit_per_kind() {
        let v = [10.0, -2.0, 0.0];
        let term = [false, false, true];
        let close = |a: Vec<f64>, b: [f64; 3]| a.iter().zip(b).all(|(x, y)| (x - y).abs() < 1e-12);
        assert!(close(
            CriticKnob::new(2, 1.5, 3).apply(&v, &term),
            [11.5, -2.3, 0.0]
        ));
        assert!(close(
            CriticKnob::new(1, 1.5, 3).apply(&v, &term),
            [11.5, -0.5, 0.0]
        ));
        assert_eq!(
            CriticKnob::new(0, 1.5, 3).error(),
            CriticError::of_kind(ErrorKind::Noise, 1.5, 3)
        );
        assert_eq!(
            CriticKnob::new(2, 1.5, 0).describe(),
            "critic scaled by 1.15"
        );
        assert_eq!(CriticKnob::new(0, 0.0, 0).describe(), "exact critic");
        for i in 0..3 {
            assert_eq!(ErrorKind::from_index(i).index(), i);
        }
    }

    #[test]
    fn each_kind_shapes_the_error_as_documented() {
        let v = [1.0, -2.0, 4.0, 0.0];
        let term = [false, false, false, true];
        let off = CriticError::of_kind(ErrorKind::Offset, 0.5, 1).apply(&v, &term);
        assert_eq!(off, vec![1.5, -1.5, 4.5, 0.0]);
        let sc = CriticError::of_kind(ErrorKind::Scale, -0.5, 1).apply(&v, &term);
        assert_eq!(sc, vec![0.5, -1.0, 2.0, 0.0]);
        let z = noise_field(4, 7);
        let no = CriticError::of_kind(ErrorKind::Noise, 2.0, 7).apply(&v, &term);
        for s in 0..3 {
            assert!((no[s] - v[s] - 2.0 * z[s]).abs() < 1e-15);
        }
        assert_eq!(no[3], 0.0);
        assert_eq!(
            CriticError::NONE.apply(&v, &term),
            vec![1.0, -2.0, 4.0, 0.0]
        );
    }
}
