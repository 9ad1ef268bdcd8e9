//! The small fixed-size solves of the IK's steps, written out by hand for
//! their sizes (cheaper than nalgebra's generic decompositions here).

use nalgebra::{Matrix3, SMatrix, Vector3, Vector6};

use super::task::GoalError;
use super::yielding::{yielding_target, YieldTerms};
use crate::arm::ArmQ;

/// The compliant step with the wrist's location before the hand's
/// orientation (task priority, Nakamura, Hanafusa & Yoshikawa 1987;
/// Siciliano & Slotine 1991): with J₁, e₁ the position rows and J₂, e₂ the
/// (weighted) orientation rows,
///
/// ```text
/// dq₁ = J₁ᵀ(J₁J₁ᵀ + μI)⁻¹·e₁,   J̃₂ = J₂·(I − J₁⁺J₁) = J₂ − J₂J₁ᵀ(J₁J₁ᵀ + μI)⁻¹J₁,
/// dq  = dq₁ + J̃₂ᵀ(J̃₂J̃₂ᵀ + μI)⁻¹·(e₂ − J₂·dq₁).
/// ```
///
/// It is still JᵀF of equation (1): dq = J₁ᵀF₁ + J₂ᵀF₂ with
/// F₂ = (J̃₂J̃₂ᵀ + μI)⁻¹(e₂ − J₂dq₁) and F₁ = (J₁J₁ᵀ + μI)⁻¹(e₁ − J₁J₂ᵀF₂).
/// When both tasks can be met it converges to the same posture as the
/// stacked step; when the orientation cannot, the wrist still reaches its
/// place and the hand turns as near as it can within the position's null
/// space — a fixed point of the iteration, so tracking from it stays there
/// instead of trading position for orientation anew every frame.
///
/// With `yielding` the orientation's target is weighted down near the joint
/// limits ([`yielding_target`]).
pub(super) fn prioritised_step<const N: usize>(
    j: &SMatrix<f64, 6, N>,
    mu: f64,
    e: &Vector6<f64>,
    yielding: Option<&YieldTerms<N>>,
) -> Option<ArmQ<N>> {
    let j1 = j.fixed_rows::<3>(0).into_owned();
    let j2 = j.fixed_rows::<3>(3).into_owned();
    let m1 = symmetric_inverse(&(j1 * j1.transpose()), mu)?;
    let dq1 = j1.transpose() * (m1 * Vector3::new(e[0], e[1], e[2]));
    if j2.iter().all(|v| *v == 0.0) {
        return Some(dq1);
    }
    let e2 = Vector3::new(e[3], e[4], e[5]) - j2 * dq1;
    let j2n = j2 - (j2 * j1.transpose() * m1) * j1;
    let m2 = symmetric_inverse(&(j2n * j2n.transpose()), mu)?;
    let target = match yielding {
        Some(terms) => yielding_target(&j2n, &m2, &e2, terms)?,
        None => e2,
    };
    let dq = dq1 + j2n.transpose() * (m2 * target);
    dq.iter().all(|v| v.is_finite()).then_some(dq)
}

/// (A + μI)⁻¹ for a symmetric positive semi-definite 3×3 A and μ > 0, by
/// cofactors; None when it is not positive definite.
pub(super) fn symmetric_inverse(a: &Matrix3<f64>, mu: f64) -> Option<Matrix3<f64>> {
    let (a00, a01, a02) = (a[(0, 0)] + mu, a[(0, 1)], a[(0, 2)]);
    let (a11, a12, a22) = (a[(1, 1)] + mu, a[(1, 2)], a[(2, 2)] + mu);
    let c00 = a11 * a22 - a12 * a12;
    let c01 = a02 * a12 - a01 * a22;
    let c02 = a01 * a12 - a02 * a11;
    let det = a00 * c00 + a01 * c01 + a02 * c02;
    if !(det > 0.0 && det.is_finite()) {
        return None;
    }
    let c11 = a00 * a22 - a02 * a02;
    let c12 = a01 * a02 - a00 * a12;
    let c22 = a00 * a11 - a01 * a01;
    let inv = 1.0 / det;
    Some(Matrix3::new(
        c00 * inv,
        c01 * inv,
        c02 * inv,
        c01 * inv,
        c11 * inv,
        c12 * inv,
        c02 * inv,
        c12 * inv,
        c22 * inv,
    ))
}

/// A damped least-squares step on the wrist position alone.
pub(super) fn position_step<const N: usize>(
    j: &SMatrix<f64, 6, N>,
    err: &GoalError,
    mu: f64,
) -> Option<ArmQ<N>> {
    let j1 = j.fixed_rows::<3>(0).into_owned();
    let e1 = Vector3::new(err.e[0], err.e[1], err.e[2]);
    let m1 = symmetric_inverse(&(j1 * j1.transpose()), mu)?;
    let dq = j1.transpose() * (m1 * e1);
    dq.iter().all(|v| v.is_finite()).then_some(dq)
}

/// Solve (J·Jᵀ + μ·I)·x = b, the 6×6 symmetric positive definite system of
/// the damped step, by a Cholesky factorisation written out for the fixed
/// size on a flat array (cheaper than the generic one here). None if it is
/// not positive definite.
pub(super) fn damped_solve<const N: usize>(
    j: &SMatrix<f64, 6, N>,
    mu: f64,
    b: &Vector6<f64>,
) -> Option<Vector6<f64>> {
    // Lower triangle of J·Jᵀ + μI, row-major a[6r + c] for c ≤ r, as the sum
    // of the columns' outer products on the column-major storage.
    let mut a = [0.0f64; 36];
    for col in j.as_slice().chunks_exact(6) {
        for r in 0..6 {
            let x = col[r];
            for c in 0..=r {
                a[6 * r + c] += x * col[c];
            }
        }
    }
    for r in 0..6 {
        a[7 * r] += mu;
    }
    // In place: a becomes L with L·Lᵀ = A (Cholesky–Banachiewicz).
    for r in 0..6 {
        for c in 0..=r {
            let mut sum = a[6 * r + c];
            for k in 0..c {
                sum -= a[6 * r + k] * a[6 * c + k];
            }
            if r == c {
                if sum.is_nan() || sum <= 0.0 {
                    return None;
                }
                a[6 * r + r] = sum.sqrt();
            } else {
                a[6 * r + c] = sum / a[6 * c + c];
            }
        }
    }
    // L·y = b, then Lᵀ·x = y.
    let mut x = [0.0f64; 6];
    for r in 0..6 {
        let mut sum = b[r];
        for k in 0..r {
            sum -= a[6 * r + k] * x[k];
        }
        x[r] = sum / a[7 * r];
    }
    for r in (0..6).rev() {
        let mut sum = x[r];
        for k in r + 1..6 {
            sum -= a[6 * k + r] * x[k];
        }
        x[r] = sum / a[7 * r];
    }
    let x = Vector6::from_column_slice(&x);
    x.iter().all(|v| v.is_finite()).then_some(x)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn damped_solve_solves_the_damped_system() {
        let j = SMatrix::<f64, 6, 7>::from_fn(|r, c| ((r * 7 + c) as f64 * 0.37).sin());
        let b = Vector6::new(0.1, -0.2, 0.3, 0.05, 0.0, -0.4);
        let x = damped_solve(&j, 1e-3, &b).unwrap();
        let residual = (j * j.transpose()) * x + x * 1e-3 - b;
        assert!(residual.norm() < 1e-12, "{residual}");
        // Rank-deficient without damping: no solution is claimed.
        let zero = SMatrix::<f64, 6, 7>::zeros();
        assert!(damped_solve(&zero, 0.0, &b).is_none());
    }
}
