//! The networks A1..A4: a small MLP ([`mlp`]), trained by
//! Levenberg-Marquardt ([`lm`]) on z-scored data ([`Normalizer`]).

pub mod lm;
pub mod mlp;

use serde::{Deserialize, Serialize};

pub use lm::{Data, Fit, LmOptions};
pub use mlp::Mlp;

/// z-score `(x - mean) / std` of one quantity.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Normalizer {
    pub mean: f64,
    pub std: f64,
}

impl Normalizer {
    /// From samples; a constant quantity gets `std = 1` (it carries no information).
    pub fn fit(values: impl IntoIterator<Item = f64>) -> Normalizer {
        let v: Vec<f64> = values.into_iter().collect();
        let n = v.len().max(1) as f64;
        let mean = v.iter().sum::<f64>() / n;
        let var = v.iter().map(|x| (x - mean) * (x - mean)).sum::<f64>() / n;
        let std = var.sqrt();
        Normalizer {
            mean,
            std: if std > 0.0 && std.is_finite() {
                std
            } else {
                1.0
            },
        }
    }

    pub fn apply(&self, x: f64) -> f64 {
        (x - self.mean) / self.std
    }

    pub fn invert(&self, z: f64) -> f64 {
        z * self.std + self.mean
    }
}
