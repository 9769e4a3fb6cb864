//! Small dense linear algebra for the 5-row task Jacobian, written out for its fixed size:
//! a Cholesky factorisation of the 5×5 J Jᵀ (nalgebra's generic one showed up as a quarter of
//! the closed loop's time) and an orthonormal basis of J's null space by Householder QR of Jᵀ.

// Index loops read like the textbook algorithms they implement.
#![allow(clippy::needless_range_loop)]

use nalgebra::{DVector, Matrix5, Matrix5xX, Vector5};

/// L Lᵀ = A for a symmetric positive definite 5×5 A.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cholesky5 {
    /// Lower triangle, row-major; the upper part is unused.
    l: [[f64; 5]; 5],
}

impl Cholesky5 {
    /// Factorises `a` (only its lower triangle is read). `None` unless every pivot is positive.
    #[inline]
    pub fn new(a: &Matrix5<f64>) -> Option<Self> {
        let mut l = [[0.0; 5]; 5];
        for j in 0..5 {
            let mut d = a[(j, j)];
            for k in 0..j {
                d -= l[j][k] * l[j][k];
            }
            if d <= 0.0 || !d.is_finite() {
                return None;
            }
            let d = d.sqrt();
            l[j][j] = d;
            let inv = 1.0 / d;
            for i in j + 1..5 {
                let mut s = a[(i, j)];
                for k in 0..j {
                    s -= l[i][k] * l[j][k];
                }
                l[i][j] = s * inv;
            }
        }
        Some(Self { l })
    }

    /// sqrt(det A) = Π L_ii — the manipulability when A = J Jᵀ.
    #[inline]
    pub fn sqrt_det(&self) -> f64 {
        (0..5).map(|i| self.l[i][i]).product()
    }

    /// A⁻¹ b.
    #[inline]
    pub fn solve(&self, b: &Vector5<f64>) -> Vector5<f64> {
        let l = &self.l;
        let mut y = [0.0; 5];
        for i in 0..5 {
            let mut s = b[i];
            for (k, yk) in y.iter().enumerate().take(i) {
                s -= l[i][k] * yk;
            }
            y[i] = s / l[i][i];
        }
        let mut x = Vector5::zeros();
        for i in (0..5).rev() {
            let mut s = y[i];
            for k in i + 1..5 {
                s -= l[k][i] * x[k];
            }
            x[i] = s / l[i][i];
        }
        x
    }

    /// A⁻¹ B for every column of B.
    pub fn solve_columns(&self, b: &Matrix5xX<f64>) -> Matrix5xX<f64> {
        let mut out = Matrix5xX::zeros(b.ncols());
        for c in 0..b.ncols() {
            let x = self.solve(&b.fixed_view::<5, 1>(0, c).into_owned());
            out.set_column(c, &x);
        }
        out
    }
}

/// J Jᵀ for a 5-row J, exploiting symmetry (on the column-major storage: five contiguous
/// entries per joint).
#[inline]
pub fn gram5(j: &Matrix5xX<f64>) -> Matrix5<f64> {
    let mut acc = [0.0; 15];
    for col in j.as_slice().chunks_exact(5) {
        let c: &[f64; 5] = col.try_into().expect("chunks of 5");
        let mut k = 0;
        for r in 0..5 {
            for m in 0..=r {
                acc[k] += c[r] * c[m];
                k += 1;
            }
        }
    }
    let mut a = Matrix5::zeros();
    let mut k = 0;
    for r in 0..5 {
        for m in 0..=r {
            a[(r, m)] = acc[k];
            a[(m, r)] = acc[k];
            k += 1;
        }
    }
    a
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

const MAX: usize = super::dh::MAX_JOINTS;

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
        let ch = Cholesky5::new(&a).unwrap();
        let b = Vector5::new(1.0, -2.0, 3.0, 0.5, -0.25);
        assert!((a * ch.solve(&b) - b).amax() < 1e-10);
        let det = a.determinant();
        assert!((ch.sqrt_det() - det.sqrt()).abs() < 1e-9 * det.sqrt());
        assert!(Cholesky5::new(&Matrix5::zeros()).is_none());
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
}
