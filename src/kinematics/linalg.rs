//! Small dense linear algebra for the 5-row task Jacobian, written out for its fixed size:
//! an L D Lᵀ factorisation of the 5×5 J Jᵀ (nalgebra's generic Cholesky showed up as a quarter
//! of the closed loop's time) and an orthonormal basis of J's null space by Householder QR of Jᵀ.

// Index loops read like the textbook algorithms they implement.
#![allow(clippy::needless_range_loop)]

use nalgebra::{DVector, Matrix5, Matrix5xX, Vector5};

/// L D Lᵀ = A for a symmetric positive definite 5×5 A (L unit lower triangular, D diagonal):
/// the Cholesky factorisation without its square roots. It runs two or three times per path
/// point, and its cost is latency (each column waits for the previous one): one division per
/// column instead of a square root and a division, and solves that multiply by stored
/// reciprocals instead of dividing ten times in a chain.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ldlt5 {
    /// Strict lower triangle of L, row-major; the diagonal (1) and upper part are zero.
    l: [[f64; 5]; 5],
    /// D.
    d: [f64; 5],
    /// 1 / D.
    inv_d: [f64; 5],
}

impl Ldlt5 {
    /// Factorises `a` (only its lower triangle is read). `None` unless every pivot is positive
    /// and finite — exactly when the Cholesky factorisation exists.
    #[inline]
    pub fn new(a: &Matrix5<f64>) -> Option<Self> {
        let (d, inv_d, u) = Self::pivots(a)?;
        let l = [
            [0.0; 5],
            [u[0] * inv_d[0], 0.0, 0.0, 0.0, 0.0],
            [u[1] * inv_d[0], u[4] * inv_d[1], 0.0, 0.0, 0.0],
            [u[2] * inv_d[0], u[5] * inv_d[1], u[7] * inv_d[2], 0.0, 0.0],
            [u[3] * inv_d[0], u[6] * inv_d[1], u[8] * inv_d[2], u[9] * inv_d[3], 0.0],
        ];
        Some(Self { l, d, inv_d })
    }

    /// An empty factor (all zeros) to be filled by [`Self::refactor`].
    pub fn zeros() -> Self {
        Self { l: [[0.0; 5]; 5], d: [0.0; 5], inv_d: [0.0; 5] }
    }

    /// [`Self::new`] in place, for a factor that is not moved afterwards: true when `a` has one
    /// (and `self` is then its factor, equal to what [`Self::new`] returns), false otherwise
    /// (`self` is then unspecified). Writes only the strict lower triangle of L: the rest is
    /// zero in every factor.
    #[inline]
    pub fn refactor(&mut self, a: &Matrix5<f64>) -> bool {
        let Some((d, inv_d, u)) = Self::pivots(a) else { return false };
        let l = &mut self.l;
        l[1][0] = u[0] * inv_d[0];
        l[2][0] = u[1] * inv_d[0];
        l[3][0] = u[2] * inv_d[0];
        l[4][0] = u[3] * inv_d[0];
        l[2][1] = u[4] * inv_d[1];
        l[3][1] = u[5] * inv_d[1];
        l[4][1] = u[6] * inv_d[1];
        l[3][2] = u[7] * inv_d[2];
        l[4][2] = u[8] * inv_d[2];
        l[4][3] = u[9] * inv_d[3];
        self.d = d;
        self.inv_d = inv_d;
        true
    }

    /// sqrt(det A) of a positive definite `a` by its pivots alone, 0 when `a` has no factor:
    /// `Self::new(a).map_or(0.0, |f| f.sqrt_det())` to the bit, without forming L.
    #[inline]
    pub fn sqrt_det_of(a: &Matrix5<f64>) -> f64 {
        Self::pivots(a).map_or(0.0, |(d, _, _)| d.iter().product::<f64>().sqrt())
    }

    /// The pivots D, their reciprocals and the unscaled columns u_ik = L_ik D_k below the
    /// diagonal (column by column: u10 u20 u30 u40, u21 u31 u41, u32 u42, u43).
    #[inline(always)]
    fn pivots(a: &Matrix5<f64>) -> Option<([f64; 5], [f64; 5], [f64; 10])> {
        // Written out: the loop form with its triangular bounds was not unrolled and spent more
        // instructions on counting than on arithmetic. With u_ik = L_ik D_k (the unscaled
        // column), L_ik D_k L_jk = (u_ik u_jk)/D_k: the products are ready early, so each column
        // waits on the previous one for a multiply, a subtraction and its own division only.
        // Positive and finite (NaN fails both comparisons).
        let pivot = |d: f64| if d > 0.0 && d < f64::INFINITY { Some(1.0 / d) } else { None };
        let e = |r: usize, c: usize| a[(r, c)];

        let d0 = e(0, 0);
        let i0 = pivot(d0)?;
        let (u10, u20, u30, u40) = (e(1, 0), e(2, 0), e(3, 0), e(4, 0));

        let d1 = e(1, 1) - (u10 * u10) * i0;
        let i1 = pivot(d1)?;
        let u21 = e(2, 1) - (u20 * u10) * i0;
        let u31 = e(3, 1) - (u30 * u10) * i0;
        let u41 = e(4, 1) - (u40 * u10) * i0;

        let d2 = e(2, 2) - (u20 * u20) * i0 - (u21 * u21) * i1;
        let i2 = pivot(d2)?;
        let u32 = e(3, 2) - (u30 * u20) * i0 - (u31 * u21) * i1;
        let u42 = e(4, 2) - (u40 * u20) * i0 - (u41 * u21) * i1;

        let d3 = e(3, 3) - (u30 * u30) * i0 - (u31 * u31) * i1 - (u32 * u32) * i2;
        let i3 = pivot(d3)?;
        let u43 = e(4, 3) - (u40 * u30) * i0 - (u41 * u31) * i1 - (u42 * u32) * i2;

        let d4 = e(4, 4) - (u40 * u40) * i0 - (u41 * u41) * i1 - (u42 * u42) * i2 - (u43 * u43) * i3;
        let i4 = pivot(d4)?;
        Some(([d0, d1, d2, d3, d4], [i0, i1, i2, i3, i4], [u10, u20, u30, u40, u21, u31, u41, u32, u42, u43]))
    }

    /// sqrt(det A) = sqrt(Π D_i) — the manipulability when A = J Jᵀ.
    #[inline]
    pub fn sqrt_det(&self) -> f64 {
        self.d.iter().product::<f64>().sqrt()
    }

    /// A⁻¹ b.
    #[inline]
    pub fn solve(&self, b: &Vector5<f64>) -> Vector5<f64> {
        let (l, inv) = (&self.l, &self.inv_d);
        // L y = b, then Lᵀ x = D⁻¹ y, written out like the factorisation.
        let y0 = b[0];
        let y1 = b[1] - l[1][0] * y0;
        let y2 = b[2] - l[2][0] * y0 - l[2][1] * y1;
        let y3 = b[3] - l[3][0] * y0 - l[3][1] * y1 - l[3][2] * y2;
        let y4 = b[4] - l[4][0] * y0 - l[4][1] * y1 - l[4][2] * y2 - l[4][3] * y3;
        let x4 = y4 * inv[4];
        let x3 = y3 * inv[3] - l[4][3] * x4;
        let x2 = y2 * inv[2] - l[3][2] * x3 - l[4][2] * x4;
        let x1 = y1 * inv[1] - l[2][1] * x2 - l[3][1] * x3 - l[4][1] * x4;
        let x0 = y0 * inv[0] - l[1][0] * x1 - l[2][0] * x2 - l[3][0] * x3 - l[4][0] * x4;
        Vector5::new(x0, x1, x2, x3, x4)
    }

    /// A⁻¹ B for every column of B, into `out` (resized to B's shape).
    pub fn solve_columns_into(&self, b: &Matrix5xX<f64>, out: &mut Matrix5xX<f64>) {
        if out.ncols() != b.ncols() {
            *out = Matrix5xX::zeros(b.ncols());
        }
        for (from, to) in b.as_slice().chunks_exact(5).zip(out.as_mut_slice().chunks_exact_mut(5)) {
            let x = self.solve(&Vector5::new(from[0], from[1], from[2], from[3], from[4]));
            to.copy_from_slice(x.as_slice());
        }
    }

    /// A⁻¹ B for every column of B.
    pub fn solve_columns(&self, b: &Matrix5xX<f64>) -> Matrix5xX<f64> {
        let mut out = Matrix5xX::zeros(b.ncols());
        self.solve_columns_into(b, &mut out);
        out
    }
}

/// J Jᵀ for a 5-row J, exploiting symmetry (on the column-major storage: five contiguous
/// entries per joint), with the fifteen sums in named accumulators the compiler keeps in
/// registers (an indexed array of them was not).
#[inline]
pub fn gram5(j: &Matrix5xX<f64>) -> Matrix5<f64> {
    let (mut s00, mut s10, mut s20, mut s30, mut s40) = (0.0, 0.0, 0.0, 0.0, 0.0);
    let (mut s11, mut s21, mut s31, mut s41) = (0.0, 0.0, 0.0, 0.0);
    let (mut s22, mut s32, mut s42) = (0.0, 0.0, 0.0);
    let (mut s33, mut s43, mut s44) = (0.0, 0.0, 0.0);
    for col in j.as_slice().chunks_exact(5) {
        let [c0, c1, c2, c3, c4]: [f64; 5] = col.try_into().expect("chunks of 5");
        s00 += c0 * c0;
        s10 += c1 * c0;
        s20 += c2 * c0;
        s30 += c3 * c0;
        s40 += c4 * c0;
        s11 += c1 * c1;
        s21 += c2 * c1;
        s31 += c3 * c1;
        s41 += c4 * c1;
        s22 += c2 * c2;
        s32 += c3 * c2;
        s42 += c4 * c2;
        s33 += c3 * c3;
        s43 += c4 * c3;
        s44 += c4 * c4;
    }
    Matrix5::new(
        s00, s10, s20, s30, s40, //
        s10, s11, s21, s31, s41, //
        s20, s21, s22, s32, s42, //
        s30, s31, s32, s33, s43, //
        s40, s41, s42, s43, s44,
    )
}

/// An orthonormal basis N (n × (n−5)) of the null space of a 5 × n J of full row rank, by
/// Householder QR of Jᵀ: the last n−5 columns of Q.
///
/// Projecting with N Nᵀ g instead of g − J⁺J g avoids subtracting two vectors of the size of g:
/// when g lies almost entirely in J's row space (the seed's manipulability gradient, |g| ≈ 2e6,
/// projected part ≈ 0), the subtraction leaves a rounding residue of several eps·|g|.
///
/// Stack storage for up to [`MAX_JOINTS`](super::dh::MAX_JOINTS) columns: it runs per point.
#[derive(Clone, Debug, PartialEq)]
pub struct NullSpace {
    n: usize,
    /// Householder vectors v_k (zero above row k), scaled so that H_k = I − v vᵀ.
    reflectors: [[f64; MAX]; 5],
}

const MAX: usize = super::robot::MAX_JOINTS;

impl NullSpace {
    /// The factorisation for `j` (at most `MAX_JOINTS` columns); its null space is empty when
    /// there are 5 columns or fewer.
    pub fn new(j: &Matrix5xX<f64>) -> Self {
        let n = j.ncols();
        assert!(n <= MAX, "at most {MAX} joints");
        let mut reflectors = [[0.0; MAX]; 5];
        if n > 5 {
            // a = Jᵀ (n × 5), reduced column by column.
            let mut a = [[0.0; 5]; MAX];
            for (r, row) in a.iter_mut().enumerate().take(n) {
                for (c, v) in row.iter_mut().enumerate() {
                    *v = j[(c, r)];
                }
            }
            for (k, v) in reflectors.iter_mut().enumerate() {
                let norm = (k..n).map(|r| a[r][k] * a[r][k]).sum::<f64>().sqrt();
                for r in k..n {
                    v[r] = a[r][k];
                }
                v[k] -= if a[k][k] > 0.0 { -norm } else { norm };
                let vnorm2: f64 = v[k..n].iter().map(|x| x * x).sum();
                if vnorm2 > 0.0 {
                    // Scale so that H = I − v vᵀ.
                    let s = (2.0 / vnorm2).sqrt();
                    v[k..n].iter_mut().for_each(|x| *x *= s);
                    for c in k..5 {
                        let dot: f64 = (k..n).map(|r| v[r] * a[r][c]).sum();
                        for r in k..n {
                            a[r][c] -= dot * v[r];
                        }
                    }
                }
            }
        }
        Self { n, reflectors }
    }

    /// N Nᵀ g, with N's columns Q e_j = H_1 ⋯ H_5 e_j for j = 5..n.
    pub fn project(&self, g: &DVector<f64>) -> DVector<f64> {
        let n = self.n;
        let mut out = DVector::zeros(n);
        for col in 5..n {
            let mut x = [0.0; MAX];
            x[col] = 1.0;
            for v in self.reflectors.iter().rev() {
                let dot: f64 = v[..n].iter().zip(&x[..n]).map(|(a, b)| a * b).sum();
                for (xi, vi) in x[..n].iter_mut().zip(&v[..n]) {
                    *xi -= dot * vi;
                }
            }
            let along: f64 = x[..n].iter().zip(g.iter()).map(|(a, b)| a * b).sum();
            for (o, xi) in out.iter_mut().zip(&x[..n]) {
                *o += along * xi;
            }
        }
        out
    }

    /// The dimension of the null space.
    pub fn dim(&self) -> usize {
        self.n.saturating_sub(5)
    }

    /// The basis vectors (for tests and inspection).
    pub fn basis(&self) -> Vec<DVector<f64>> {
        (5..self.n)
            .map(|col| {
                let mut e = DVector::zeros(self.n);
                e[col] = 1.0;
                // Q e_col, by projecting a unit vector would mix columns: apply the reflectors.
                let mut x = e;
                for v in self.reflectors.iter().rev() {
                    let dot: f64 = v[..self.n].iter().zip(x.iter()).map(|(a, b)| a * b).sum();
                    for (xi, vi) in x.iter_mut().zip(&v[..self.n]) {
                        *xi -= dot * vi;
                    }
                }
                x
            })
            .collect()
    }
}

/// N Nᵀ g for the null space of `j` (see [`NullSpace`]), with the common sizes (6–8 joints)
/// on fixed-size arrays the compiler can unroll; it runs once per path point.
pub fn project_null(j: &Matrix5xX<f64>, g: &DVector<f64>) -> DVector<f64> {
    match j.ncols() {
        6 => project_fixed::<6>(j, g),
        7 => project_fixed::<7>(j, g),
        8 => project_fixed::<8>(j, g),
        _ => NullSpace::new(j).project(g),
    }
}

fn project_fixed<const N: usize>(j: &Matrix5xX<f64>, g: &DVector<f64>) -> DVector<f64> {
    // Columns of Jᵀ (N × 5) as arrays: a[c][r] = J[c][r].
    let mut a = [[0.0; N]; 5];
    for (r, col) in j.as_slice().chunks_exact(5).enumerate() {
        for c in 0..5 {
            a[c][r] = col[c];
        }
    }
    let mut v = [[0.0; N]; 5];
    for k in 0..5 {
        let norm = (k..N).map(|r| a[k][r] * a[k][r]).sum::<f64>().sqrt();
        for r in k..N {
            v[k][r] = a[k][r];
        }
        v[k][k] -= if a[k][k] > 0.0 { -norm } else { norm };
        let vnorm2: f64 = (k..N).map(|r| v[k][r] * v[k][r]).sum();
        if vnorm2 > 0.0 {
            let s = (2.0 / vnorm2).sqrt();
            for r in k..N {
                v[k][r] *= s;
            }
            for c in k..5 {
                let dot: f64 = (k..N).map(|r| v[k][r] * a[c][r]).sum();
                for r in k..N {
                    a[c][r] -= dot * v[k][r];
                }
            }
        }
    }
    let mut out = DVector::zeros(N);
    for col in 5..N {
        let mut x = [0.0; N];
        x[col] = 1.0;
        for vk in v.iter().rev() {
            let dot: f64 = (0..N).map(|r| vk[r] * x[r]).sum();
            for r in 0..N {
                x[r] -= dot * vk[r];
            }
        }
        let along: f64 = (0..N).map(|r| x[r] * g[r]).sum();
        for r in 0..N {
            out[r] += along * x[r];
        }
    }
    out
}

/// (I − J⁺J) g for a 5 × 6 J of full row rank — a one-dimensional null space — from
/// G = (J Jᵀ)⁻¹ J, which the solvers already have (the manipulability gradient is made of it),
/// into `out`.
///
/// The projector P = I − Jᵀ G has trace 1, so its largest diagonal entry P_mm = 1 − j_m·g_m is
/// at least 1/6, and its column m, n = e_m − Jᵀ g_m, spans the null space; then
/// P g = n (n·g)/(n·n). Like the Householder basis (and unlike g − J⁺J g) this never subtracts
/// vectors of the size of g: when J's column m is zero to rounding (the seed arm's q6), n is e_m
/// plus components of the size of that rounding, and n·g is as small as the true projection.
pub fn project_null_1d(j: &Matrix5xX<f64>, g_cols: &Matrix5xX<f64>, g: &DVector<f64>, out: &mut DVector<f64>) {
    const N: usize = 6;
    assert!(j.ncols() == N && g_cols.ncols() == N && g.len() == N, "a 5 × 6 task Jacobian");
    let (js, gs) = (j.as_slice(), g_cols.as_slice());
    let dot5 = |a: &[f64], b: &[f64]| a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3] + a[4] * b[4];
    let col = |s: &[f64], c: usize| -> [f64; 5] { s[5 * c..5 * c + 5].try_into().expect("5 rows") };
    let mut m = 0;
    let mut best = f64::NEG_INFINITY;
    for c in 0..N {
        let p = 1.0 - dot5(&col(js, c), &col(gs, c));
        if p > best {
            best = p;
            m = c;
        }
    }
    let gm = col(gs, m);
    let mut n = [0.0; N];
    for (r, v) in n.iter_mut().enumerate() {
        *v = -dot5(&col(js, r), &gm);
    }
    n[m] = best;
    let nn: f64 = n.iter().map(|v| v * v).sum();
    let ng: f64 = n.iter().zip(g.iter()).map(|(a, b)| a * b).sum();
    if out.len() != N {
        *out = DVector::zeros(N);
    }
    let scale = if nn > 0.0 { ng / nn } else { 0.0 };
    for (o, v) in out.iter_mut().zip(&n) {
        *o = scale * v;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample(n: usize) -> Matrix5xX<f64> {
        // Well conditioned: a dominant diagonal plus a deterministic perturbation.
        Matrix5xX::from_fn(n, |r, c| if r == c { 3.0 } else { 0.0 } + 0.5 * ((r * 7 + c * 3) as f64 * 0.37).sin())
    }

    #[test]
    fn cholesky_solves_and_gives_the_determinant() {
        let j = sample(7);
        let a = gram5(&j);
        assert!((a - &j * j.transpose()).amax() < 1e-12);
        let ch = Ldlt5::new(&a).unwrap();
        let b = Vector5::new(1.0, -2.0, 3.0, 0.5, -0.25);
        assert!((a * ch.solve(&b) - b).amax() < 1e-10);
        let det = a.determinant();
        assert!((ch.sqrt_det() - det.sqrt()).abs() < 1e-9 * det.sqrt());
        assert!(Ldlt5::new(&Matrix5::zeros()).is_none());
        // In place and by pivots alone: the same numbers to the bit.
        let mut f = Ldlt5::zeros();
        assert!(f.refactor(&a) && f == ch);
        assert_eq!(Ldlt5::sqrt_det_of(&a).to_bits(), ch.sqrt_det().to_bits());
        assert!(!f.refactor(&Matrix5::zeros()));
        assert_eq!(Ldlt5::sqrt_det_of(&Matrix5::zeros()), 0.0);
    }

    #[test]
    fn null_space_is_orthonormal_and_annihilated() {
        for n in [6, 7, 9] {
            let j = sample(n);
            let ns = NullSpace::new(&j);
            assert_eq!(ns.dim(), n - 5);
            let basis = ns.basis();
            for (i, b) in basis.iter().enumerate() {
                assert!((&j * b).amax() < 1e-12);
                for (k, c) in basis.iter().enumerate() {
                    let want = if i == k { 1.0 } else { 0.0 };
                    assert!((b.dot(c) - want).abs() < 1e-14);
                }
            }
            let g = DVector::from_fn(n, |i, _| (i as f64 + 1.0).ln());
            let p = ns.project(&g);
            assert!((project_null(&j, &g) - &p).amax() < 1e-14, "fixed-size path agrees");
            assert!((&j * &p).amax() < 1e-12);
            assert!((ns.project(&p) - &p).amax() < 1e-14);
        }
    }

    #[test]
    fn one_dimensional_projection_agrees_with_householder() {
        // xorshift64*: uniform numbers in (−1, 1) without a dependency.
        let mut state = 0x9E37_79B9_7F4A_7C15u64;
        let mut uniform = move || {
            state ^= state >> 12;
            state ^= state << 25;
            state ^= state >> 27;
            (state.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 / (1u64 << 52) as f64 - 1.0
        };
        for seed in 0..200 {
            // Linear rows in mm (hundreds), angular rows of order one, like the task Jacobian.
            let j = Matrix5xX::from_fn(6, |r, _| uniform() * if r < 3 { 300.0 } else { 1.0 });
            let g = DVector::from_fn(6, |_, _| uniform() * 1e5);
            let ch = Ldlt5::new(&gram5(&j)).unwrap();
            let mut out = DVector::zeros(6);
            project_null_1d(&j, &ch.solve_columns(&j), &g, &mut out);
            let want = NullSpace::new(&j).project(&g);
            assert!((&out - &want).amax() <= 1e-11 * g.amax(), "case {seed}: {out} vs {want}");
            assert!((&j * &out).amax() <= 1e-9 * g.amax() * j.amax());
        }
        // A zero last column: the null space is e6 and only g6 survives, to rounding of g6's size.
        let mut j = sample(6);
        j.column_mut(5).fill(0.0);
        let g = DVector::from_vec(vec![2e6, -1e6, 3e6, 5e5, -2e6, 1e-9]);
        let mut out = DVector::zeros(6);
        project_null_1d(&j, &Ldlt5::new(&gram5(&j)).unwrap().solve_columns(&j), &g, &mut out);
        assert_eq!(out.as_slice(), &[0.0, 0.0, 0.0, 0.0, 0.0, 1e-9]);
    }
}
