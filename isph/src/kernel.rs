//! SPH smoothing kernels in two dimensions.
//!
//! Both kernels have compact support of radius `2h`, so the neighbour search, the wall thickness
//! and the free-surface threshold do not depend on the choice.

use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// The smoothing kernel a scene uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum KernelKind {
    /// Cubic B-spline (Monaghan & Lattanzio 1985), the paper's Eq. (10).
    #[default]
    CubicSpline,
    /// Wendland C2 (Wendland 1995; Dehnen & Aly 2012), free of the pairing instability.
    WendlandC2,
}

/// A kernel bound to a smoothing length `h` [m].
#[derive(Debug, Clone, Copy)]
pub struct Kernel {
    pub kind: KernelKind,
    /// Smoothing length [m].
    pub h: f64,
    norm: f64,
    /// norm / h^2, the factor of dW/dr / r.
    norm_f: f64,
}

impl Kernel {
    pub fn new(kind: KernelKind, h: f64) -> Self {
        let norm = match kind {
            // Eq. (10): 10 / (7 pi h^2)
            KernelKind::CubicSpline => 10.0 / (7.0 * PI * h * h),
            // Wendland C2 in 2-D with support 2h: 7 / (4 pi h^2)
            KernelKind::WendlandC2 => 7.0 / (4.0 * PI * h * h),
        };
        Self {
            kind,
            h,
            norm,
            norm_f: norm / (h * h),
        }
    }

    /// Support radius [m]: W(r) = 0 for r >= 2h.
    #[inline]
    pub fn support(&self) -> f64 {
        2.0 * self.h
    }

    /// W(r, h) [1/m^2].
    #[inline]
    pub fn w(&self, r: f64) -> f64 {
        self.w_and_dw_over_r(r).0
    }

    /// dW/dr [1/m^3]; never positive.
    #[inline]
    pub fn dw(&self, r: f64) -> f64 {
        let q = r / self.h;
        let n = self.norm / self.h;
        match self.kind {
            KernelKind::CubicSpline => {
                if q < 1.0 {
                    n * (-3.0 * q + 2.25 * q * q)
                } else if q < 2.0 {
                    let t = 2.0 - q;
                    -n * 0.75 * t * t
                } else {
                    0.0
                }
            }
            KernelKind::WendlandC2 => {
                if q < 2.0 {
                    let t = 1.0 - 0.5 * q;
                    -n * 5.0 * q * t * t * t
                } else {
                    0.0
                }
            }
        }
    }

    /// (dW/dr) / r [1/m^4], so that grad_i W_ij = f * (r_i - r_j) (Eq. 20). Finite at r = 0.
    #[inline]
    pub fn dw_over_r(&self, r: f64) -> f64 {
        self.w_and_dw_over_r(r).1
    }

    /// (W(r), (dW/dr)/r) in one evaluation: the neighbour lists' pair data, and the one place
    /// both formulas are written (`w` and `dw_over_r` take their half of it).
    #[inline]
    pub fn w_and_dw_over_r(&self, r: f64) -> (f64, f64) {
        let q = r / self.h;
        let (n, nf) = (self.norm, self.norm_f);
        match self.kind {
            KernelKind::CubicSpline => {
                if q < 1.0 {
                    (n * (1.0 - 1.5 * q * q + 0.75 * q * q * q), nf * (-3.0 + 2.25 * q))
                } else if q < 2.0 {
                    let t = 2.0 - q;
                    (n * 0.25 * t * t * t, -nf * 0.75 * t * t / q)
                } else {
                    (0.0, 0.0)
                }
            }
            KernelKind::WendlandC2 => {
                if q < 2.0 {
                    let t = 1.0 - 0.5 * q;
                    (n * t * t * t * t * (2.0 * q + 1.0), -nf * 5.0 * t * t * t)
                } else {
                    (0.0, 0.0)
                }
            }
        }
    }
}

/// Kernel sum of a full square lattice of spacing dx (including the particle itself) [1/m^2]:
/// times the particle mass, the density a particle deep inside the fluid sees.
pub fn lattice_kernel_sum(kernel: &Kernel, dx: f64) -> f64 {
    let n = (kernel.support() / dx).ceil() as i64 + 1;
    let mut s = 0.0;
    for j in -n..=n {
        for i in -n..=n {
            s += kernel.w(((i * i + j * j) as f64).sqrt() * dx);
        }
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    /// Integrate W over the plane on a fine polar grid: both kernels must be normalised.
    fn integral(k: &Kernel) -> f64 {
        let n = 20_000;
        let dr = k.support() / n as f64;
        (0..n)
            .map(|i| {
                let r = (i as f64 + 0.5) * dr;
                2.0 * PI * r * k.w(r) * dr
            })
            .sum()
    }

    #[test]
    fn kernels_are_normalised_and_smooth() {
        for kind in [KernelKind::CubicSpline, KernelKind::WendlandC2] {
            let k = Kernel::new(kind, 0.013);
            // midpoint rule with 2e4 intervals: error far below 1e-6
            assert_relative_eq!(integral(&k), 1.0, epsilon = 1e-6);
            assert_eq!(k.w(k.support()), 0.0);
            // derivative against a central difference
            for q in [0.1, 0.5, 0.99, 1.01, 1.5, 1.9] {
                let r = q * k.h;
                let e = 1e-7 * k.h;
                let fd = (k.w(r + e) - k.w(r - e)) / (2.0 * e);
                assert_relative_eq!(k.dw(r), fd, max_relative = 1e-5);
                assert_relative_eq!(k.dw_over_r(r), k.dw(r) / r, max_relative = 1e-12);
            }
        }
    }
}
