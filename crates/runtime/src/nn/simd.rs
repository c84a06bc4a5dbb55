//! AVX-512 kernels for the two layouts an MLP's forward and backward passes
//! use, read in place (no packing, so a weight changed between calls is
//! always read as it is now):
//!
//! - `nn`: C = α·A·B + β·C with A and B row-major (B's rows contiguous):
//!   each k broadcasts A[i, k] and adds it times the row B[k, j..j+16·NV]
//!   into an MR × 16·NV tile of accumulators (the backward of `x·Wᵀ`,
//!   `dY·W`, and MatMul's forward `x·W`).
//! - `nt`: C = α·A·Bᵀ with A [M, K] and B [N, K] row-major (both contiguous
//!   along k): an MR × NB tile of 16-lane dot-product accumulators, reduced
//!   at the end by a transpose-and-add tree (45 shuffles and adds for 16
//!   sums); the forward of PyTorch's `Linear` (Gemm with transB = 1).
//!
//! Both handle any M, N, K (masked loads and partial tiles on the edges)
//! and sum each output over k in a fixed order, so results do not depend on
//! the caller; they differ from `matrixmultiply`'s in the last bits.

use std::arch::x86_64::*;

pub use super::gemm::Line;

/// Whether the CPU runs these kernels (`is_x86_feature_detected!` caches
/// its answer).
pub fn available() -> bool {
    is_x86_feature_detected!("avx512f")
}

/// How many rows ahead the `nn` kernel prefetches B (on its first row block).
const PF_ROWS: usize = 12;

#[inline(always)]
fn lane_mask(valid: usize) -> __mmask16 {
    if valid >= 16 {
        0xffff
    } else {
        ((1u32 << valid) - 1) as __mmask16
    }
}

/// One MR × (16·NV) tile of C = α·A·B + β·C; `cols` of its columns are valid.
///
/// # Safety
/// AVX-512F; `a` has MR rows of `k` at stride `lda`, `b` has `k` rows of
/// `cols` at stride `ldb`, `c` MR rows of `cols` at stride `ldc`.
#[target_feature(enable = "avx512f")]
#[allow(clippy::too_many_arguments)]
unsafe fn nn_tile<const MR: usize, const NV: usize, const PF: bool>(
    k: usize,
    a: *const f32,
    lda: usize,
    b: *const f32,
    ldb: usize,
    c: *mut f32,
    ldc: usize,
    cols: usize,
    alpha: f32,
    beta: f32,
) {
    let mut acc = [[_mm512_setzero_ps(); NV]; MR];
    let mut mask = [0 as __mmask16; NV];
    for (v, m) in mask.iter_mut().enumerate() {
        *m = lane_mask(cols.saturating_sub(16 * v));
    }
    for p in 0..k {
        // SAFETY: p < k rows of b, lanes past `cols` are masked off.
        unsafe {
            let brow = b.add(p * ldb);
            if PF && p + PF_ROWS < k {
                for v in 0..NV {
                    _mm_prefetch::<_MM_HINT_T0>(brow.add(PF_ROWS * ldb + 16 * v) as *const i8);
                }
            }
            let mut bv = [_mm512_setzero_ps(); NV];
            for v in 0..NV {
                bv[v] = _mm512_maskz_loadu_ps(mask[v], brow.add(16 * v));
            }
            for r in 0..MR {
                let x = _mm512_set1_ps(*a.add(r * lda + p));
                for v in 0..NV {
                    acc[r][v] = _mm512_fmadd_ps(x, bv[v], acc[r][v]);
                }
            }
        }
    }
    let va = _mm512_set1_ps(alpha);
    let vb = _mm512_set1_ps(beta);
    for r in 0..MR {
        for v in 0..NV {
            if mask[v] == 0 {
                continue;
            }
            // SAFETY: row r < MR of c, masked to the valid columns.
            unsafe {
                let p = c.add(r * ldc + 16 * v);
                let mut y = _mm512_mul_ps(acc[r][v], va);
                if beta != 0.0 {
                    y = _mm512_fmadd_ps(vb, _mm512_maskz_loadu_ps(mask[v], p), y);
                }
                _mm512_mask_storeu_ps(p, mask[v], y);
            }
        }
    }
}

macro_rules! rows_dispatch {
    ($rest:expr, $nv:literal, $f:ident, $args:expr, [$($r:literal),*]) => {
        match $rest {
            $($r => {
                let (k, pa, lda, pb, ldb, pc, ldc, cols, alpha, beta) = $args;
                $f::<$r, $nv, false>(k, pa, lda, pb, ldb, pc, ldc, cols, alpha, beta)
            })*
            _ => unreachable!(),
        }
    };
}

/// C [m, n] = α·A [m, k]·B [k, n] + β·C, all row-major with the given row strides.
///
/// # Safety
/// AVX-512F, and the slices behind the pointers hold the matrices.
#[target_feature(enable = "avx512f")]
#[allow(clippy::too_many_arguments)]
pub unsafe fn nn(
    m: usize,
    n: usize,
    k: usize,
    alpha: f32,
    a: *const f32,
    lda: usize,
    b: *const f32,
    ldb: usize,
    beta: f32,
    c: *mut f32,
    ldc: usize,
) {
    // SAFETY: forwarded.
    unsafe {
        if m >= 8 {
            nn_blocks::<8, 2>(m, n, k, alpha, a, lda, b, ldb, beta, c, ldc);
        } else {
            nn_blocks::<4, 4>(m, n, k, alpha, a, lda, b, ldb, beta, c, ldc);
        }
    }
}

#[target_feature(enable = "avx512f")]
#[allow(clippy::too_many_arguments)]
unsafe fn nn_blocks<const MR: usize, const NV: usize>(
    m: usize,
    n: usize,
    k: usize,
    alpha: f32,
    a: *const f32,
    lda: usize,
    b: *const f32,
    ldb: usize,
    beta: f32,
    c: *mut f32,
    ldc: usize,
) {
    let nr = 16 * NV;
    let mut j = 0;
    while j < n {
        let cols = nr.min(n - j);
        let mut i = 0;
        // SAFETY: every tile lies inside the m × n output and reads inside A and B.
        unsafe {
            let pb = b.add(j);
            while i + MR <= m {
                let (pa, pc) = (a.add(i * lda), c.add(i * ldc + j));
                // The first row block brings B's panel in: it prefetches.
                if i == 0 {
                    nn_tile::<MR, NV, true>(k, pa, lda, pb, ldb, pc, ldc, cols, alpha, beta);
                } else {
                    nn_tile::<MR, NV, false>(k, pa, lda, pb, ldb, pc, ldc, cols, alpha, beta);
                }
                i += MR;
            }
            let rest = m - i;
            if rest > 0 {
                let (pa, pc) = (a.add(i * lda), c.add(i * ldc + j));
                let args = (k, pa, lda, pb, ldb, pc, ldc, cols, alpha, beta);
                if NV == 2 {
                    rows_dispatch!(rest, 2, nn_tile, args, [1, 2, 3, 4, 5, 6, 7]);
                } else {
                    rows_dispatch!(rest, 4, nn_tile, args, [1, 2, 3]);
                }
            }
        }
        j += nr;
    }
}

/// Sums each of 16 vectors: lane 4q + l of the result is the sum of `x[4l + q]`.
#[target_feature(enable = "avx512f")]
fn reduce16(x: &[__m512; 16]) -> __m512 {
    // Each level adds two shuffles of a pair: 128-bit blocks (low/high
    // halves, then even/odd blocks), then lanes inside the blocks.
    macro_rules! pair {
        ($shuf:ident, $i1:literal, $i2:literal, $a:expr, $b:expr) => {
            _mm512_add_ps($shuf::<$i1>($a, $b), $shuf::<$i2>($a, $b))
        };
    }
    let mut s = [_mm512_setzero_ps(); 8];
    for i in 0..8 {
        s[i] = pair!(_mm512_shuffle_f32x4, 0x44, 0xEE, x[2 * i], x[2 * i + 1]);
    }
    let mut u = [_mm512_setzero_ps(); 4];
    for j in 0..4 {
        u[j] = pair!(_mm512_shuffle_f32x4, 0x88, 0xDD, s[2 * j], s[2 * j + 1]);
    }
    let w0 = pair!(_mm512_shuffle_ps, 0x44, 0xEE, u[0], u[1]);
    let w1 = pair!(_mm512_shuffle_ps, 0x44, 0xEE, u[2], u[3]);
    pair!(_mm512_shuffle_ps, 0x88, 0xDD, w0, w1)
}

/// One MR × NB tile (MR, NB ≤ 4) of C = α·A·Bᵀ + β·C: rows of A and rows of
/// B, both `k` long, dotted.
///
/// # Safety
/// AVX-512F; `a` has MR rows of `k` at stride `lda`, `b` NB rows of `k` at
/// stride `ldb`, `c` MR rows of NB at stride `ldc`.
#[target_feature(enable = "avx512f")]
#[allow(clippy::too_many_arguments)]
unsafe fn nt_tile<const MR: usize, const NB: usize>(
    k: usize,
    a: *const f32,
    lda: usize,
    b: *const f32,
    ldb: usize,
    c: *mut f32,
    ldc: usize,
    alpha: f32,
    beta: f32,
) {
    let mut acc = [[_mm512_setzero_ps(); NB]; MR];
    let mut p = 0;
    // SAFETY: full 16-lane chunks below k, then one masked chunk.
    unsafe {
        while p + 16 <= k {
            let mut av = [_mm512_setzero_ps(); MR];
            for r in 0..MR {
                av[r] = _mm512_loadu_ps(a.add(r * lda + p));
            }
            for q in 0..NB {
                let bv = _mm512_loadu_ps(b.add(q * ldb + p));
                for r in 0..MR {
                    acc[r][q] = _mm512_fmadd_ps(av[r], bv, acc[r][q]);
                }
            }
            p += 16;
        }
        if p < k {
            let mk = lane_mask(k - p);
            let mut av = [_mm512_setzero_ps(); MR];
            for r in 0..MR {
                av[r] = _mm512_maskz_loadu_ps(mk, a.add(r * lda + p));
            }
            for q in 0..NB {
                let bv = _mm512_maskz_loadu_ps(mk, b.add(q * ldb + p));
                for r in 0..MR {
                    acc[r][q] = _mm512_fmadd_ps(av[r], bv, acc[r][q]);
                }
            }
        }
    }
    // x[4n + m] = acc[m][n]; then lane 4m + n of the reduction is C[m, n].
    let mut x = [_mm512_setzero_ps(); 16];
    for r in 0..MR {
        for q in 0..NB {
            x[4 * q + r] = acc[r][q];
        }
    }
    let mut sums = [0f32; 16];
    // SAFETY: 16 floats.
    unsafe { _mm512_storeu_ps(sums.as_mut_ptr(), reduce16(&x)) };
    for r in 0..MR {
        for q in 0..NB {
            // SAFETY: row r < MR, column q < NB of c.
            unsafe {
                let o = c.add(r * ldc + q);
                let y = alpha * sums[4 * r + q];
                *o = if beta == 0.0 { y } else { y + beta * *o };
            }
        }
    }
}

/// C [m, n] = α·A [m, k]·Bᵀ + β·C with B [n, k]; all row-major with the given row strides.
///
/// # Safety
/// AVX-512F, and the slices behind the pointers hold the matrices.
#[target_feature(enable = "avx512f")]
#[allow(clippy::too_many_arguments)]
pub unsafe fn nt(
    m: usize,
    n: usize,
    k: usize,
    alpha: f32,
    a: *const f32,
    lda: usize,
    b: *const f32,
    ldb: usize,
    beta: f32,
    c: *mut f32,
    ldc: usize,
) {
    let mut j = 0;
    // Column blocks of 4 rows of B (outer: they stay in L1 while A streams).
    while j < n {
        let nb = 4.min(n - j);
        let mut i = 0;
        while i < m {
            let mr = 4.min(m - i);
            // SAFETY: the tile lies inside the output and reads inside A and B.
            unsafe {
                let (pa, pb, pc) = (a.add(i * lda), b.add(j * ldb), c.add(i * ldc + j));
                macro_rules! go {
                    ($($mr:literal, $nb:literal);*) => {
                        match (mr, nb) {
                            $(($mr, $nb) => nt_tile::<$mr, $nb>(k, pa, lda, pb, ldb, pc, ldc, alpha, beta),)*
                            _ => unreachable!(),
                        }
                    };
                }
                go!(4, 4; 4, 3; 4, 2; 4, 1; 3, 4; 3, 3; 3, 2; 3, 1; 2, 4; 2, 3; 2, 2; 2, 1; 1, 4; 1, 3; 1, 2; 1, 1);
            }
            i += 4;
        }
        j += 4;
    }
}

/// Columns per packed panel (three 16-lane vectors).
pub const PANEL: usize = 48;

/// Rows ahead the packed kernel prefetches its panel.
const PF_PANEL: usize = 8;

/// One MR × 48 tile of C = α·A·B + β·(C or a bias row) with B a packed
/// panel (`k` rows of 48 contiguous floats, zero past the matrix).
///
/// # Safety
/// AVX-512F; `a` has MR rows of `k` at stride `lda`, `panel` holds `k · 48`
/// floats, `c` MR rows of `cols` at stride `ldc`, `bias` (if not null)
/// `cols` floats.
#[target_feature(enable = "avx512f")]
#[allow(clippy::too_many_arguments)]
unsafe fn packed_tile<const MR: usize, const PF: bool>(
    k: usize,
    a: *const f32,
    lda: usize,
    panel: *const f32,
    c: *mut f32,
    ldc: usize,
    cols: usize,
    alpha: f32,
    beta: f32,
    bias: *const f32,
) {
    const NV: usize = PANEL / 16;
    let mut acc = [[_mm512_setzero_ps(); NV]; MR];
    for p in 0..k {
        // SAFETY: p < k rows of the panel; A's rows hold k values.
        unsafe {
            let brow = panel.add(p * PANEL);
            if PF {
                // Past the panel's end the address is not read: prefetches never fault.
                for v in 0..NV {
                    _mm_prefetch::<_MM_HINT_T0>(
                        brow.wrapping_add(PF_PANEL * PANEL + 16 * v) as *const i8
                    );
                }
            }
            let b0 = _mm512_loadu_ps(brow);
            let b1 = _mm512_loadu_ps(brow.add(16));
            let b2 = _mm512_loadu_ps(brow.add(32));
            for r in 0..MR {
                let x = _mm512_set1_ps(*a.add(r * lda + p));
                acc[r][0] = _mm512_fmadd_ps(x, b0, acc[r][0]);
                acc[r][1] = _mm512_fmadd_ps(x, b1, acc[r][1]);
                acc[r][2] = _mm512_fmadd_ps(x, b2, acc[r][2]);
            }
        }
    }
    let va = _mm512_set1_ps(alpha);
    let vb = _mm512_set1_ps(beta);
    for v in 0..NV {
        let mask = lane_mask(cols.saturating_sub(16 * v));
        if mask == 0 {
            continue;
        }
        // SAFETY: masked to the valid columns of bias and c.
        unsafe {
            let add = if bias.is_null() || beta == 0.0 {
                None
            } else {
                Some(_mm512_mul_ps(
                    vb,
                    _mm512_maskz_loadu_ps(mask, bias.add(16 * v)),
                ))
            };
            for r in 0..MR {
                let p = c.add(r * ldc + 16 * v);
                let mut y = _mm512_mul_ps(acc[r][v], va);
                match add {
                    Some(b) => y = _mm512_add_ps(y, b),
                    None if beta != 0.0 && bias.is_null() => {
                        y = _mm512_fmadd_ps(vb, _mm512_maskz_loadu_ps(mask, p), y)
                    }
                    None => {}
                }
                _mm512_mask_storeu_ps(p, mask, y);
            }
        }
    }
}

/// C [m, n] = α·A [m, k]·B + β·X with B packed by [`pack`] and X either C
/// itself (`bias` null) or the row `bias` [n] broadcast over the rows.
///
/// # Safety
/// AVX-512F; `a` holds m rows of k at stride `lda`, `packed` is `pack` of a
/// k × n matrix, `c` holds m rows of n at stride `ldc`, `bias` is null or n floats.
#[target_feature(enable = "avx512f")]
#[allow(clippy::too_many_arguments)]
pub unsafe fn packed(
    m: usize,
    n: usize,
    k: usize,
    alpha: f32,
    a: *const f32,
    lda: usize,
    packed: &[Line],
    beta: f32,
    c: *mut f32,
    ldc: usize,
    bias: *const f32,
) {
    const MR: usize = 8;
    let panels = n.div_ceil(PANEL);
    assert!(packed.len() * 16 >= panels * k * PANEL);
    let packed: &[f32] = Line::floats(packed);
    for jp in 0..panels {
        let j = jp * PANEL;
        let cols = PANEL.min(n - j);
        let panel = packed[jp * k * PANEL..].as_ptr();
        // SAFETY: tiles inside the output; the panel holds k rows.
        unsafe {
            let bias = if bias.is_null() { bias } else { bias.add(j) };
            let mut i = 0;
            while i + MR <= m {
                let (pa, pc) = (a.add(i * lda), c.add(i * ldc + j));
                if i == 0 {
                    packed_tile::<MR, true>(k, pa, lda, panel, pc, ldc, cols, alpha, beta, bias);
                } else {
                    packed_tile::<MR, false>(k, pa, lda, panel, pc, ldc, cols, alpha, beta, bias);
                }
                i += MR;
            }
            let (pa, pc) = (a.add(i * lda), c.add(i * ldc + j));
            macro_rules! rest {
                ($($r:literal),*) => {
                    match m - i {
                        0 => {}
                        $($r => packed_tile::<$r, true>(k, pa, lda, panel, pc, ldc, cols, alpha, beta, bias),)*
                        _ => unreachable!(),
                    }
                };
            }
            rest!(1, 2, 3, 4, 5, 6, 7);
        }
    }
}

/// Packs a k × n matrix (element (p, j) at `b[p * rs + j * cs]`) into
/// panels of [`PANEL`] columns, each `k` rows of contiguous floats, zero
/// past column n; every row starts a cache line (whole-line vector loads).
pub fn pack(b: &[f32], k: usize, n: usize, rs: usize, cs: usize) -> Vec<Line> {
    let panels = n.div_ceil(PANEL);
    let mut lines = vec![Line([0.0; 16]); panels * k * PANEL / 16];
    let out = Line::floats_mut(&mut lines);
    for jp in 0..panels {
        let base = jp * k * PANEL;
        for p in 0..k {
            for jj in 0..PANEL.min(n - jp * PANEL) {
                out[base + p * PANEL + jj] = b[p * rs + (jp * PANEL + jj) * cs];
            }
        }
    }
    lines
}
