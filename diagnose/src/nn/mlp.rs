//! Multi-layer perceptron of Fig. 5: sigmoid hidden layers, linear output,
//! one output. Parameters are one flat vector, layer by layer: the weight
//! matrix (row-major, `out x in`) then the biases.

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Mlp {
    /// Layer widths, inputs first, output (1) last: `[n_in, 10, 10, 1]`.
    pub sizes: Vec<usize>,
    pub weights: Vec<f64>,
}

fn sigmoid(z: f64) -> f64 {
    1.0 / (1.0 + (-z).exp())
}

pub fn n_params(sizes: &[usize]) -> usize {
    sizes.windows(2).map(|w| w[1] * (w[0] + 1)).sum()
}

impl Mlp {
    /// Glorot-uniform weights `U(-a, a)`, `a = sqrt(6 / (in + out))`, zero
    /// biases, from `seed`: the sigmoids start near their linear range, so
    /// early stopping keeps the map smooth (the healthy samples lie on one
    /// curve in input space and the networks must extrapolate off it).
    pub fn init(sizes: &[usize], seed: u64) -> Mlp {
        assert!(
            sizes.len() >= 2 && *sizes.last().unwrap() == 1,
            "one output"
        );
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut w = Vec::with_capacity(n_params(sizes));
        for l in sizes.windows(2) {
            let a = (6.0 / (l[0] + l[1]) as f64).sqrt();
            for _ in 0..l[0] * l[1] {
                w.push(rng.random_range(-a..a));
            }
            w.extend(std::iter::repeat_n(0.0, l[1]));
        }
        Mlp {
            sizes: sizes.to_vec(),
            weights: w,
        }
    }

    pub fn n_inputs(&self) -> usize {
        self.sizes[0]
    }

    pub fn forward(&self, x: &[f64]) -> f64 {
        self.run(&self.weights, x, None)
    }

    /// Output and its gradient with respect to the parameters (`grad.len() == weights.len()`).
    pub fn forward_grad(&self, w: &[f64], x: &[f64], grad: &mut [f64]) -> f64 {
        self.run(w, x, Some(grad))
    }

    pub fn forward_with(&self, w: &[f64], x: &[f64]) -> f64 {
        self.run(w, x, None)
    }

    fn run(&self, w: &[f64], x: &[f64], grad: Option<&mut [f64]>) -> f64 {
        let nl = self.sizes.len() - 1;
        // Activations of every layer (input included), one buffer: layer l
        // at `start[l]..start[l] + sizes[l]` (two allocations per call, not one per layer).
        let mut acts = Vec::with_capacity(self.sizes.iter().sum());
        acts.extend_from_slice(&x[..self.sizes[0]]);
        let mut off = 0;
        let mut start = 0;
        for l in 0..nl {
            let (ni, no) = (self.sizes[l], self.sizes[l + 1]);
            let (wm, b) = (
                &w[off..off + ni * no],
                &w[off + ni * no..off + ni * no + no],
            );
            for j in 0..no {
                let input = &acts[start..start + ni];
                let z = b[j]
                    + wm[j * ni..(j + 1) * ni]
                        .iter()
                        .zip(input)
                        .map(|(a, b)| a * b)
                        .sum::<f64>();
                acts.push(if l + 1 < nl { sigmoid(z) } else { z });
            }
            start += ni;
            off += ni * no + no;
        }
        let y = acts[start];
        if let Some(g) = grad {
            // delta = d y / d z of the current layer, output layer first.
            let width = self.sizes.iter().copied().max().unwrap_or(1);
            let mut delta = Vec::with_capacity(2 * width);
            delta.push(1.0);
            let mut next = Vec::with_capacity(width);
            for l in (0..nl).rev() {
                let (ni, no) = (self.sizes[l], self.sizes[l + 1]);
                off -= ni * no + no;
                start -= ni;
                let input = &acts[start..start + ni];
                for j in 0..no {
                    for i in 0..ni {
                        g[off + j * ni + i] = delta[j] * input[i];
                    }
                    g[off + ni * no + j] = delta[j];
                }
                if l > 0 {
                    let wm = &w[off..off + ni * no];
                    next.clear();
                    next.extend((0..ni).map(|i| {
                        let s: f64 = (0..no).map(|j| wm[j * ni + i] * delta[j]).sum();
                        let a = input[i];
                        s * a * (1.0 - a)
                    }));
                    std::mem::swap(&mut delta, &mut next);
                }
            }
        }
        y
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gradient_matches_finite_differences() {
        let net = Mlp::init(&[3, 10, 10, 1], 7);
        let x = [0.3, -1.2, 0.8];
        let mut g = vec![0.0; net.weights.len()];
        net.forward_grad(&net.weights, &x, &mut g);
        for k in (0..net.weights.len()).step_by(7) {
            let mut w = net.weights.clone();
            let h = 1e-6;
            w[k] += h;
            let up = net.forward_with(&w, &x);
            w[k] -= 2.0 * h;
            let down = net.forward_with(&w, &x);
            let fd = (up - down) / (2.0 * h);
            assert!(
                (fd - g[k]).abs() < 1e-7 * (1.0 + fd.abs()),
                "param {k}: {fd} vs {}",
                g[k]
            );
        }
        assert_eq!(n_params(&[5, 10, 10, 1]), 181);
    }
}
