//! The comfort cost of a posture (Cruse et al. 1990).

use crate::arm::{ArmModel, ArmQ};

/// The comfort cost C(q) = Σ a_i·|δq_i / s_i|^n (Cruse et al. 1990), δq_i the
/// deviation from rest and s_i the distance from rest to the limit on that
/// side, so every term is 1 at a limit: a U-shaped cost per DOF.
#[derive(Debug, Clone, PartialEq)]
pub struct Comfort<const N: usize> {
    pub weights: [f64; N],
    pub exponent: f64,
    /// Gain γ of the flow dq/dt = −γ·(I − J⁺J)·∇C, per second.
    pub rate: f64,
}

impl<const N: usize> Comfort<N> {
    /// The cost of a posture.
    pub fn cost(&self, model: &ArmModel<N>, q: &ArmQ<N>) -> f64 {
        (0..N)
            .map(|k| self.weights[k] * power(normalised(model, q, k).abs(), self.exponent))
            .sum()
    }

    /// ∇C.
    pub fn gradient(&self, model: &ArmModel<N>, q: &ArmQ<N>) -> ArmQ<N> {
        ArmQ::<N>::from_fn(|k, _| {
            let x = normalised(model, q, k);
            let s = side_span(model, q, k);
            self.weights[k] * self.exponent * power(x.abs(), self.exponent - 1.0) * x.signum() / s
        })
    }
}

/// xⁿ for x ≥ 0, by repeated multiplication when n is a small whole number
/// (the common case, several times cheaper than `powf`).
pub(super) fn power(x: f64, n: f64) -> f64 {
    if n == n.trunc() && (0.0..=16.0).contains(&n) {
        x.powi(n as i32)
    } else {
        x.powf(n)
    }
}

pub(super) fn side_span<const N: usize>(model: &ArmModel<N>, q: &ArmQ<N>, k: usize) -> f64 {
    let s = if q[k] >= model.rest[k] {
        model.upper[k] - model.rest[k]
    } else {
        model.rest[k] - model.lower[k]
    };
    s.max(1e-3)
}

pub(super) fn normalised<const N: usize>(model: &ArmModel<N>, q: &ArmQ<N>, k: usize) -> f64 {
    (q[k] - model.rest[k]) / side_span(model, q, k)
}
