//! The IK targets: wrist frames near the current pose and random
//! reachable ones, from one seeded generator.

use std::time::Instant;

use gestus_motor::{ArmBase, ArmIk, ArmQ};
use nalgebra::{Matrix3, Vector3};

/// One timed pass of `f`: its result and the seconds it took.
pub fn timed<T>(f: impl FnOnce() -> T) -> (T, f64) {
    let t0 = Instant::now();
    let r = f();
    (r, t0.elapsed().as_secs_f64())
}

/// Deterministic pseudo-random numbers in [0, 1).
pub struct Lcg(pub u64);
impl Lcg {
    pub fn next_f64(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// One IK problem: a start posture and a reachable wrist frame.
#[derive(Clone, Copy)]
pub struct Problem<const N: usize> {
    pub start: ArmQ<N>,
    pub position: Vector3<f64>,
    pub rotation: Matrix3<f64>,
}

pub(crate) fn random_q<const N: usize>(ik: &ArmIk<N>, rng: &mut Lcg) -> ArmQ<N> {
    let arm = &ik.model;
    let mut q =
        ArmQ::<N>::from_fn(|k, _| arm.lower[k] + rng.next_f64() * (arm.upper[k] - arm.lower[k]));
    ik.constrain(&mut q);
    q
}

/// Targets near the current pose: from a random posture, the frame after
/// every DOF moved by up to ±0.05 rad (a wrist step of a few centimetres,
/// several frames of a fast stroke at 60 fps). Postures obey `ik`'s
/// constraints (limits, and the shoulder rhythm where it has one).
pub fn near_problems<const N: usize>(ik: &ArmIk<N>, base: &ArmBase, n: usize) -> Vec<Problem<N>> {
    let mut rng = Lcg(0x5eed_0001);
    (0..n)
        .map(|_| {
            let start = random_q(ik, &mut rng);
            let mut goal = start;
            for k in 0..N {
                goal[k] += (rng.next_f64() - 0.5) * 0.1;
            }
            ik.constrain(&mut goal);
            let s = ik.model.forward(base, &goal);
            Problem {
                start,
                position: s.wrist,
                rotation: s.rotation,
            }
        })
        .collect()
}

/// Random reachable targets (the frame of a random posture within the
/// limits), solved from the rest posture.
pub fn far_problems<const N: usize>(ik: &ArmIk<N>, base: &ArmBase, n: usize) -> Vec<Problem<N>> {
    let mut rng = Lcg(0x5eed_0002);
    (0..n)
        .map(|_| {
            let s = ik.model.forward(base, &random_q(ik, &mut rng));
            Problem {
                start: ik.model.rest_q(),
                position: s.wrist,
                rotation: s.rotation,
            }
        })
        .collect()
}
