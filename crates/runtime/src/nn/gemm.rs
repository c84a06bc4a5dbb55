//! Matrix products for the interpreter: C = α·op(A)·op(B) + β·C on row-major
//! f32 slices with arbitrary strides (so transposes cost nothing). On a CPU
//! with AVX-512, the two layouts of an MLP's passes (A's rows contiguous, and
//! B's rows or B's columns contiguous) run hint2's own kernels
//! (`simd.rs`: no packing, one thread); every other case, and every other
//! CPU, goes through the `matrixmultiply` crate (BLIS-style packing and SIMD
//! kernels, one thread). The choice depends only on the layout and the CPU,
//! so one machine always computes the same bits.

/// A matrix view: element (i, j) is at `i * rs + j * cs`.
#[derive(Clone, Copy, Debug)]
pub struct View {
    pub rows: usize,
    pub cols: usize,
    pub rs: usize,
    pub cs: usize,
}

impl View {
    /// A dense row-major matrix.
    pub fn rows(rows: usize, cols: usize) -> View {
        View {
            rows,
            cols,
            rs: cols,
            cs: 1,
        }
    }

    /// The transpose, as a view of the same data.
    pub fn t(self) -> View {
        View {
            rows: self.cols,
            cols: self.rows,
            rs: self.cs,
            cs: self.rs,
        }
    }

    fn span(&self) -> usize {
        if self.rows == 0 || self.cols == 0 {
            0
        } else {
            (self.rows - 1) * self.rs + (self.cols - 1) * self.cs + 1
        }
    }
}

/// `c = alpha * a · b + beta * c`, with `c` dense row-major `a.rows × b.cols`.
///
/// Panics if the views do not fit their slices or the inner dimensions differ
/// (callers check shapes first).
pub fn gemm(alpha: f32, a: &[f32], av: View, b: &[f32], bv: View, beta: f32, c: &mut [f32]) {
    assert_eq!(av.cols, bv.rows, "inner dimensions");
    assert!(a.len() >= av.span() && b.len() >= bv.span());
    let (m, k, n) = (av.rows, av.cols, bv.cols);
    assert!(c.len() >= m * n);
    if m == 0 || n == 0 {
        return;
    }
    if k == 0 {
        for x in &mut c[..m * n] {
            *x *= beta;
        }
        return;
    }
    #[cfg(all(target_arch = "x86_64", hint2_avx512))]
    if super::simd::available() && av.cs == 1 && (bv.cs == 1 || bv.rs == 1) {
        // SAFETY: the asserts above bound every index as below; the kernels
        // read a[i*rs + p] and b along its rows or columns, write c[i*n + j].
        unsafe {
            if bv.cs == 1 {
                super::simd::nn(
                    m,
                    n,
                    k,
                    alpha,
                    a.as_ptr(),
                    av.rs,
                    b.as_ptr(),
                    bv.rs,
                    beta,
                    c.as_mut_ptr(),
                    n,
                );
            } else {
                super::simd::nt(
                    m,
                    n,
                    k,
                    alpha,
                    a.as_ptr(),
                    av.rs,
                    b.as_ptr(),
                    bv.cs,
                    beta,
                    c.as_mut_ptr(),
                    n,
                );
            }
        }
        return;
    }
    // SAFETY: the asserts above keep every index the kernel touches inside
    // the slices: a reads i*rs + j*cs < span(av) ≤ a.len(), likewise b, and c
    // writes i*n + j < m*n ≤ c.len().
    unsafe {
        matrixmultiply::sgemm(
            m,
            k,
            n,
            alpha,
            a.as_ptr(),
            av.rs as isize,
            av.cs as isize,
            b.as_ptr(),
            bv.rs as isize,
            bv.cs as isize,
            beta,
            c.as_mut_ptr(),
            n as isize,
            1,
        );
    }
}

/// A constant right operand packed once for the kernels (panels of
/// contiguous rows), so that each product streams it in order: what a frozen
/// graph keeps for each weight ([`super::exec::FrozenGraph`]).
#[derive(Clone, Debug)]
pub struct PackedB {
    pub k: usize,
    pub n: usize,
    data: Vec<Line>,
}

/// Sixteen floats on a 64-byte boundary (one cache line): the unit of
/// packed weights, so that their vector loads never straddle two lines.
#[derive(Clone, Copy, Debug)]
#[repr(C, align(64))]
pub struct Line(pub [f32; 16]);

impl Line {
    pub fn floats(lines: &[Line]) -> &[f32] {
        // SAFETY: Line is 16 f32 with no padding (repr(C), size 64).
        unsafe { std::slice::from_raw_parts(lines.as_ptr().cast(), lines.len() * 16) }
    }

    pub fn floats_mut(lines: &mut [Line]) -> &mut [f32] {
        // SAFETY: as above, with unique access.
        unsafe { std::slice::from_raw_parts_mut(lines.as_mut_ptr().cast(), lines.len() * 16) }
    }
}

impl PackedB {
    /// Packs the k × n matrix with element (p, j) at `b[p * rs + j * cs]`;
    /// `None` where the CPU has no packed kernel (then callers use [`gemm`]).
    pub fn new(b: &[f32], k: usize, n: usize, rs: usize, cs: usize) -> Option<PackedB> {
        #[cfg(all(target_arch = "x86_64", hint2_avx512))]
        if super::simd::available() && k > 0 && n > 0 {
            let view = View {
                rows: k,
                cols: n,
                rs,
                cs,
            };
            assert!(b.len() >= view.span(), "the matrix fits its slice");
            return Some(PackedB {
                k,
                n,
                data: super::simd::pack(b, k, n, rs, cs),
            });
        }
        let _ = (b, k, n, rs, cs);
        None
    }

    /// `c = alpha * a · B + beta * x` with `a` dense row-major [m, k], `c`
    /// dense [m, n], and `x` the row `bias` [n] broadcast, or `c` itself.
    pub fn gemm(
        &self,
        alpha: f32,
        a: &[f32],
        m: usize,
        beta: f32,
        c: &mut [f32],
        bias: Option<&[f32]>,
    ) {
        // SAFETY: c is initialized and holds c.len() values.
        unsafe { self.gemm_raw(alpha, a, m, beta, c.as_mut_ptr(), c.len(), bias) }
    }

    /// `alpha * a · B + beta * bias` (the row `bias` [n] broadcast; none:
    /// 0) as a new dense row-major [m, n] buffer, written once.
    pub fn product(
        &self,
        alpha: f32,
        a: &[f32],
        m: usize,
        beta: f32,
        bias: Option<&[f32]>,
    ) -> Vec<f32> {
        let len = m * self.n;
        let mut c: Vec<f32> = Vec::with_capacity(len);
        let beta = if bias.is_some() { beta } else { 0.0 };
        // SAFETY: with a bias or β = 0 the kernel never reads C and writes
        // every one of its m × n elements (each row block, each panel's
        // valid columns), so all `len` values are initialized before
        // set_len; `gemm_raw` checks the sizes.
        unsafe {
            self.gemm_raw(alpha, a, m, beta, c.as_mut_ptr(), len, bias);
            c.set_len(len);
        }
        c
    }

    /// [`PackedB::gemm`] into `c_len` floats at `c`.
    ///
    /// # Safety
    /// `c` is valid for `c_len` writes, and for reads where the kernel reads
    /// C (β ≠ 0 without a bias).
    #[allow(clippy::too_many_arguments)]
    unsafe fn gemm_raw(
        &self,
        alpha: f32,
        a: &[f32],
        m: usize,
        beta: f32,
        c: *mut f32,
        c_len: usize,
        bias: Option<&[f32]>,
    ) {
        let (k, n) = (self.k, self.n);
        assert!(a.len() >= m * k && c_len >= m * n);
        assert!(bias.is_none_or(|b| b.len() >= n));
        if m == 0 {
            return;
        }
        #[cfg(all(target_arch = "x86_64", hint2_avx512))]
        // SAFETY: the asserts bound every index: a[i*k + p], c[i*n + j],
        // bias[j] for i < m, p < k, j < n; the panels were packed for k × n.
        unsafe {
            super::simd::packed(
                m,
                n,
                k,
                alpha,
                a.as_ptr(),
                k,
                &self.data,
                beta,
                c,
                n,
                bias.map_or(std::ptr::null(), |b| b.as_ptr()),
            );
        }
        #[cfg(not(all(target_arch = "x86_64", hint2_avx512)))]
        {
            let _ = (alpha, a, beta, c, bias);
            unreachable!("packed only where the kernels exist");
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn products_with_transposed_views() {
        // a = [[1,2,3],[4,5,6]], b = [[1,0],[0,1],[1,1]]
        let a = [1.0, 2.0, 3.0, 4.0, 5.0, 6.0];
        let b = [1.0, 0.0, 0.0, 1.0, 1.0, 1.0];
        let mut c = [0.0; 4];
        gemm(1.0, &a, View::rows(2, 3), &b, View::rows(3, 2), 0.0, &mut c);
        assert_eq!(c, [4.0, 5.0, 10.0, 11.0]);
        // aᵀ·a (3×3) through a transposed view.
        let mut d = [0.0; 9];
        gemm(
            1.0,
            &a,
            View::rows(2, 3).t(),
            &a,
            View::rows(2, 3),
            0.0,
            &mut d,
        );
        assert_eq!(d, [17.0, 22.0, 27.0, 22.0, 29.0, 36.0, 27.0, 36.0, 45.0]);
    }

    /// The naive triple loop.
    fn reference(
        a: &[f32],
        av: View,
        b: &[f32],
        bv: View,
        alpha: f32,
        beta: f32,
        c: &[f32],
    ) -> Vec<f32> {
        let (m, k, n) = (av.rows, av.cols, bv.cols);
        let mut out = vec![0.0; m * n];
        for i in 0..m {
            for j in 0..n {
                let mut s = 0f64;
                for p in 0..k {
                    s += f64::from(a[i * av.rs + p * av.cs]) * f64::from(b[p * bv.rs + j * bv.cs]);
                }
                out[i * n + j] =
                    (f64::from(alpha) * s + f64::from(beta) * f64::from(c[i * n + j])) as f32;
            }
        }
        out
    }

    fn close(what: &str, x: &[f32], y: &[f32]) {
        for (i, (a, b)) in x.iter().zip(y).enumerate() {
            assert!(
                (a - b).abs() <= 1e-4 * (1.0 + b.abs()),
                "{what}[{i}]: {a} vs {b}"
            );
        }
    }

    /// Every layout and edge size (partial tiles and panels, k not a multiple
    /// of 16) against the naive product, plain and packed.
    #[test]
    fn kernels_match_the_naive_product() {
        let mut seed = 1u64;
        let mut next = |n: usize| -> Vec<f32> {
            (0..n)
                .map(|_| {
                    seed = seed
                        .wrapping_mul(6364136223846793005)
                        .wrapping_add(1442695040888963407);
                    ((seed >> 40) as f32 / (1u64 << 24) as f32) - 0.5
                })
                .collect()
        };
        for &(m, n, k) in &[
            (1, 1, 1),
            (1, 23, 30),
            (3, 47, 17),
            (7, 49, 33),
            (8, 48, 16),
            (9, 97, 65),
            (32, 100, 70),
            (13, 5, 200),
        ] {
            let a = next(m * k);
            let c0 = next(m * n);
            let b = next(k * n);
            for (trans_b, alpha, beta) in [
                (false, 1.0, 0.0),
                (true, 0.5, 1.0),
                (true, 1.0, 0.0),
                (false, 2.0, -1.0),
            ] {
                let av = View::rows(m, k);
                let bv = if trans_b {
                    View::rows(n, k).t()
                } else {
                    View::rows(k, n)
                };
                let want = reference(&a, av, &b, bv, alpha, beta, &c0);
                let mut c = c0.clone();
                gemm(alpha, &a, av, &b, bv, beta, &mut c);
                close(&format!("gemm {m}x{n}x{k} tb={trans_b}"), &c, &want);
                if let Some(p) = PackedB::new(&b, k, n, bv.rs, bv.cs) {
                    let mut c = c0.clone();
                    p.gemm(alpha, &a, m, beta, &mut c, None);
                    close(&format!("packed {m}x{n}x{k} tb={trans_b}"), &c, &want);
                    // A bias row in place of C.
                    let bias = next(n);
                    let rows: Vec<f32> = (0..m).flat_map(|_| bias.iter().copied()).collect();
                    let want = reference(&a, av, &b, bv, alpha, beta, &rows);
                    let mut c = vec![f32::NAN; m * n];
                    p.gemm(alpha, &a, m, beta, &mut c, Some(&bias));
                    close(&format!("packed+bias {m}x{n}x{k}"), &c, &want);
                    let c = p.product(alpha, &a, m, beta, Some(&bias));
                    close(&format!("product+bias {m}x{n}x{k}"), &c, &want);
                    let zero = vec![0.0; m * n];
                    let want = reference(&a, av, &b, bv, alpha, 0.0, &zero);
                    close(
                        &format!("product {m}x{n}x{k}"),
                        &p.product(alpha, &a, m, beta, None),
                        &want,
                    );
                }
            }
        }
    }
}
