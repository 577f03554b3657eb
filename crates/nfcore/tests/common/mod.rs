//! Shared fixtures: small designs built the way a user would build them.
#![allow(dead_code)]

use nalgebra::allocator::Allocator;
use nalgebra::{DefaultAllocator, Dim, Dyn, Matrix2, Matrix3, OMatrix, OVector, U1, Vector3};
use nfcore::{Bounds, Design, Gains, GridRuleBase, Membership, Parameters, Projection, Settings, Shape, Supervisor};

/// Five TYPE III (b = 2) labels with centres `{−2w, −w, 0, w, 2w}` and spread `w`.
pub fn labels(w: f64) -> [Membership<f64>; 5] {
    [-2.0, -1.0, 0.0, 1.0, 2.0].map(|k| Membership::lr(k * w, w, w, Shape::TypeIII { b: 2.0 }).unwrap())
}

/// A Lyapunov matrix for the companion matrix of `s² + α2 s + α1`: AᵀP + PA = −Q.
pub fn lyapunov_p(alpha: [f64; 2], q: f64) -> Matrix2<f64> {
    // Unknowns (p11, p12, p22) of the symmetric P.
    let (a1, a2) = (alpha[0], alpha[1]);
    let m = Matrix3::new(0.0, -2.0 * a1, 0.0, 1.0, -a2, -a1, 0.0, 2.0, -2.0 * a2);
    let x = m.lu().solve(&Vector3::new(-q, 0.0, -q)).unwrap();
    Matrix2::new(x[0], x[1], x[1], x[2])
}

pub fn settings(deadzone: f64, projection: Projection, symmetric: bool, delta: f64) -> Settings<f64> {
    Settings {
        bounds: Bounds {
            centres: 15.0,
            spreads: 6.0,
            credits: 2.0,
            boundary_layer: 0.05,
        },
        deadzone,
        supervisor: Supervisor::SymmetricPositiveDefinite { delta },
        projection,
        symmetric,
        adapt_spreads: true,
    }
}

pub type DynDesign = Design<f64, Dyn, Dyn, Dyn, Dyn, Dyn>;

/// A runtime-size design for `n` subsystems of order 2 sharing one rule base over `inputs`.
pub fn dyn_design(n: usize, inputs: &[usize], alpha: [f64; 2], settings: Settings<f64>) -> DynDesign {
    let set = labels(0.5);
    let sets: Vec<&[Membership<f64>]> = inputs.iter().map(|_| &set[..3]).collect();
    let rb = GridRuleBase::new(inputs, &sets).unwrap();
    let p = lyapunov_p(alpha, 10.0);
    let dn = Dyn(n);
    Design::new(
        OVector::from_element_generic(dn, U1, rb),
        Shape::TypeIII { b: 2.0 },
        OMatrix::from_fn_generic(Dyn(2), dn, |k, _| alpha[k]),
        OVector::from_element_generic(dn, U1, OMatrix::from_column_slice_generic(Dyn(2), Dyn(2), p.as_slice())),
        Gains {
            centres: OVector::from_element_generic(dn, U1, 50.0),
            spreads: OVector::from_element_generic(dn, U1, 10.0),
            credits: OMatrix::from_fn_generic(dn, dn, |i, j| if i == j { 1.0 } else { 0.5 }),
        },
        settings,
    )
    .unwrap()
}

/// Parameters with θc from `centres`, θa = `spread`, ω_ii = `diagonal` and ω_ij = `coupling` (i ≠ j).
pub fn uniform_parameters<N: Dim + nalgebra::DimMul<N>, M: Dim>(
    n: usize,
    m: usize,
    centres: impl Fn(usize, usize) -> f64,
    spread: f64,
    diagonal: f64,
    coupling: f64,
) -> Parameters<f64, N, M>
where
    DefaultAllocator: Allocator<M, N> + Allocator<M, nalgebra::DimProd<N, N>>,
{
    let theta_c: Vec<f64> = (0..n)
        .flat_map(|i| (0..m).map(move |j| (i, j)))
        .map(|(i, j)| centres(i, j))
        .collect();
    let theta_a = vec![spread; n * m];
    let omega: Vec<f64> = (0..n * n)
        .flat_map(|c| (0..m).map(move |_| if c / n == c % n { diagonal } else { coupling }))
        .collect();
    Parameters::from_slices(n, m, &theta_c, &theta_a, &omega).unwrap()
}

/// A small deterministic generator (xorshift) for reproducible random inputs.
pub struct Rng(pub u64);

impl Rng {
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        lo + (hi - lo) * ((self.0 >> 11) as f64 / (1u64 << 53) as f64)
    }
}
