//! Matrix products for the interpreter: C = α·op(A)·op(B) + β·C on row-major
//! f32 slices with arbitrary strides (so transposes cost nothing), through the
//! `matrixmultiply` crate (BLIS-style packing and SIMD kernels, one thread).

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
}
