//! Exact all-pairs shortest paths by blocked Floyd–Warshall, f32, in a dense matrix.
//!
//! The matrix is padded to a multiple of [`TILE`] with isolated nodes (infinite distances, zero
//! diagonal), so every tile kernel runs on full tiles without edge cases. Each round `k` runs the
//! three classic phases: the diagonal tile `(k, k)` is closed by plain Floyd–Warshall; then the
//! tiles of row `k` and column `k` take one min-plus product with it; then every other tile
//! `(i, j)` takes `min(C, A(i, k) ⊗ B(k, j))`. The last two phases run in parallel.
//!
//! The min-plus kernel keeps a block of `C` in registers and broadcasts `A[i][k]` against rows of
//! `B`; its SIMD width (AVX-512F, AVX2, SSE2, or portable) is chosen at run time, so one binary
//! runs on any x86-64 and uses the widest unit it finds.

use crate::graph::CsrGraph;
use crate::{BudgetError, Result};
use rayon::prelude::*;

/// Side of the square tiles of the blocked algorithm, in matrix entries.
///
/// 64 × 64 f32 is 16 KiB: the `B` tile and a packed copy of `A` stay in a 48 KiB L1 while a
/// 4 × 64 block of `C` lives in registers (`docs/performance.md` compares it with 128).
pub const TILE: usize = 64;

/// Dense `n × n` matrix of shortest-path distances, row-major with a padded stride.
///
/// Unreachable pairs hold `f32::INFINITY`. Storage is padded to a multiple of [`TILE`] rows and
/// columns (plus a little slack per row so that rows do not alias in the cache); the padding
/// belongs to isolated nodes and never shows through [`DistanceMatrix::row`] or
/// [`DistanceMatrix::get`].
#[derive(Debug)]
pub struct DistanceMatrix {
    n: usize,
    stride: usize,
    /// Offset of entry `(0, 0)` in `data`, chosen so that rows start on 64-byte boundaries.
    offset: usize,
    data: Vec<f32>,
}

/// Floats per 64-byte cache line: the alignment of every row.
const LINE: usize = 16;

/// Rows of the padded matrix.
fn padded_rows(n: usize) -> usize {
    // Saturates so that absurd sizes fail the budget check instead of overflowing.
    n.div_ceil(TILE).saturating_mul(TILE)
}

/// Row stride of the padded matrix. A power-of-two stride of 2 KiB or more would map the rows
/// of a tile to the same few L1 sets; one extra cache line per row spreads them out.
fn padded_stride(n: usize) -> usize {
    let p = padded_rows(n);
    if p >= 512 && p.is_power_of_two() {
        p.saturating_add(LINE)
    } else {
        p
    }
}

/// Bytes that a [`DistanceMatrix`] of `n` nodes allocates: about `n² × 4`, a little more for the
/// padding to whole tiles. Saturates instead of overflowing.
pub fn matrix_bytes(n: usize) -> u64 {
    if n == 0 {
        return 0;
    }
    let rows = padded_rows(n) as u64;
    let stride = padded_stride(n) as u64;
    rows.saturating_mul(stride)
        .saturating_add(LINE as u64)
        .saturating_mul(4)
}

/// A memory budget for the distance matrix: half of the machine's physical memory (`MemTotal`
/// in `/proc/meminfo`), or 4 GiB where that cannot be read. Half leaves room for the mesh, the
/// rest of the pipeline and the other programs of the user.
pub fn default_memory_budget() -> u64 {
    const FALLBACK: u64 = 4 << 30;
    let Ok(text) = std::fs::read_to_string("/proc/meminfo") else {
        return FALLBACK;
    };
    text.lines()
        .find_map(|line| {
            let rest = line.strip_prefix("MemTotal:")?;
            let kib: u64 = rest.trim().strip_suffix("kB")?.trim().parse().ok()?;
            Some(kib.saturating_mul(1024) / 2)
        })
        .unwrap_or(FALLBACK)
}

/// Checks that a distance matrix of `n` nodes fits `budget_bytes` (and the address space);
/// returns [`BudgetError::MatrixTooLarge`] otherwise. Call before allocating.
pub fn check_budget(n: usize, budget_bytes: u64) -> Result<()> {
    let needed = matrix_bytes(n);
    if needed > budget_bytes || needed > isize::MAX as u64 {
        const GIB: f64 = (1u64 << 30) as f64;
        return Err(BudgetError::MatrixTooLarge {
            nodes: n,
            needed_bytes: needed,
            needed_gib: needed as f64 / GIB,
            budget_bytes,
            budget_gib: budget_bytes as f64 / GIB,
        }
        .into());
    }
    Ok(())
}

impl Clone for DistanceMatrix {
    /// A copy with its own 64-byte-aligned origin (a plain `Vec` clone could land elsewhere
    /// modulo 64 and leave the copied offset pointing off the cache lines).
    fn clone(&self) -> Self {
        let mut copy = Self::unconnected(self.n);
        let len = self.data.len() - self.offset.max(copy.offset);
        copy.data[copy.offset..copy.offset + len]
            .copy_from_slice(&self.data[self.offset..self.offset + len]);
        copy
    }
}

impl DistanceMatrix {
    /// A matrix of `n` nodes with no paths yet: zero on the diagonal, infinity elsewhere.
    /// Does not check a budget; callers go through [`check_budget`] first.
    pub fn unconnected(n: usize) -> Self {
        if n == 0 {
            return DistanceMatrix {
                n: 0,
                stride: 0,
                offset: 0,
                data: Vec::new(),
            };
        }
        let rows = padded_rows(n);
        let stride = padded_stride(n);
        let mut data = vec![f32::INFINITY; rows * stride + LINE];
        // A Vec<f32> is only 4-byte aligned; shift the origin to the next 64-byte boundary so
        // that the kernels' vector loads never straddle cache lines.
        let misalign = (data.as_ptr() as usize / 4) % LINE;
        let offset = (LINE - misalign) % LINE;
        for i in 0..rows {
            data[offset + i * stride + i] = 0.0;
        }
        DistanceMatrix {
            n,
            stride,
            offset,
            data,
        }
    }

    /// The direct arc lengths of `g` (the shorter one where arcs are parallel), zero on the
    /// diagonal, infinity elsewhere: the input of Floyd–Warshall.
    pub fn from_arcs(g: &CsrGraph) -> Self {
        let mut m = Self::unconnected(g.num_nodes());
        for u in 0..m.n {
            for (v, w) in g.neighbours(u) {
                let e = &mut m.data[m.offset + u * m.stride + v];
                *e = e.min(w);
            }
        }
        m
    }

    /// Number of nodes.
    pub fn n(&self) -> usize {
        self.n
    }

    /// Distance from `i` to `j`; needs `i, j < n`.
    #[inline]
    pub fn get(&self, i: usize, j: usize) -> f32 {
        debug_assert!(i < self.n && j < self.n);
        self.row(i)[j]
    }

    /// Sets the distance from `i` to `j` (one direction only); needs `i, j < n`.
    pub fn set(&mut self, i: usize, j: usize, value: f32) {
        debug_assert!(i < self.n && j < self.n);
        self.row_mut(i)[j] = value;
    }

    /// Distances from `i` to every node; needs `i < n`. Length `n`.
    #[inline]
    pub fn row(&self, i: usize) -> &[f32] {
        let s = self.offset + i * self.stride;
        &self.data[s..s + self.n]
    }

    /// Distances from `i`, writable; length `n`.
    #[inline]
    pub(crate) fn row_mut(&mut self, i: usize) -> &mut [f32] {
        let s = self.offset + i * self.stride;
        &mut self.data[s..s + self.n]
    }

    /// The first `n` rows, each of length `n`, writable and disjoint: for filling rows in
    /// parallel.
    pub(crate) fn rows_mut(&mut self) -> impl IndexedParallelIterator<Item = &mut [f32]> + '_ {
        let n = self.n;
        let stride = self.stride.max(1);
        let end = self.offset + n * stride;
        self.data[self.offset..end]
            .par_chunks_mut(stride)
            .map(move |r| &mut r[..n])
    }

    /// Bytes allocated for the entries.
    pub fn memory_bytes(&self) -> u64 {
        (self.data.capacity() * std::mem::size_of::<f32>()) as u64
    }

    /// Rows of the padded storage (a multiple of [`TILE`]).
    fn padded(&self) -> usize {
        padded_rows(self.n)
    }

    /// The padded storage from entry `(0, 0)` on.
    fn storage_mut(&mut self) -> &mut [f32] {
        let end = self.offset + self.padded() * self.stride;
        &mut self.data[self.offset..end]
    }
}

/// All-pairs shortest paths of `g` by blocked Floyd–Warshall, after checking that the matrix
/// fits `budget_bytes`. Needs non-negative, finite arc weights.
pub fn floyd_warshall(g: &CsrGraph, budget_bytes: u64) -> Result<DistanceMatrix> {
    check_budget(g.num_nodes(), budget_bytes)?;
    let mut m = DistanceMatrix::from_arcs(g);
    floyd_warshall_dense(&mut m);
    Ok(m)
}

/// Closes `matrix` in place under shortest paths (blocked Floyd–Warshall with the widest kernel
/// the CPU supports). Needs non-negative entries and a zero diagonal.
pub fn floyd_warshall_dense(matrix: &mut DistanceMatrix) {
    floyd_warshall_with(matrix, Kernel::best());
}

/// Plain triple-loop Floyd–Warshall: the reference of the tests and the baseline of the
/// benchmark. Same input requirements as [`floyd_warshall`]; no budget check.
pub fn floyd_warshall_naive(g: &CsrGraph) -> DistanceMatrix {
    let mut m = DistanceMatrix::from_arcs(g);
    let n = m.n;
    let mut row_k = vec![0f32; n];
    for k in 0..n {
        // Row k does not change in round k (d[k][k] = 0), so a copy of it lets every other row
        // be borrowed mutably.
        row_k.copy_from_slice(m.row(k));
        for i in 0..n {
            let row_i = m.row_mut(i);
            let dik = row_i[k];
            for (dij, &dkj) in row_i.iter_mut().zip(&row_k) {
                *dij = dij.min(dik + dkj);
            }
        }
    }
    m
}

/// Blocked Floyd–Warshall with a chosen kernel (the tests pin each kernel).
fn floyd_warshall_with(m: &mut DistanceMatrix, kernel: Kernel) {
    if m.n == 0 {
        return;
    }
    let p = m.padded();
    let stride = m.stride;
    let tiles = p / TILE;
    let band = TILE * stride;
    let data = m.storage_mut();
    let mut diag = vec![0f32; TILE * TILE];
    let mut old_row_tile = vec![0f32; TILE * TILE];
    for k in 0..tiles {
        let (above, rest) = data.split_at_mut(k * band);
        let (row_k, below) = rest.split_at_mut(band);

        // Phase 1: the diagonal tile, closed by plain Floyd–Warshall (n·TILE² work in all).
        close_tile(&mut row_k[k * TILE..], stride);
        pack(&row_k[k * TILE..], stride, &mut diag);
        let diag = &diag[..];

        // Phase 2: the tiles of row k (one band, done on one thread) beside those of column k
        // (one per other band, in parallel). Both use the closed diagonal tile, so one
        // min-plus product with the old tile is the complete update.
        rayon::join(
            || {
                let old = &mut old_row_tile[..];
                for j in (0..tiles).filter(|&j| j != k) {
                    let c = &mut row_k[j * TILE..];
                    pack(c, stride, old);
                    kernel.update(c, stride, diag, TILE, old, TILE);
                }
            },
            || {
                above
                    .par_chunks_mut(band)
                    .chain(below.par_chunks_mut(band))
                    .for_each_init(
                        || vec![0f32; TILE * TILE],
                        |old, band_i| {
                            let c = &mut band_i[k * TILE..];
                            pack(c, stride, old);
                            kernel.update(c, stride, old, TILE, diag, TILE);
                        },
                    );
            },
        );

        // Phase 3: every other tile, one band per task. Band k is only read; tile (i, k) is
        // copied out of its band so the band's other tiles can be written.
        let row_k = &*row_k;
        above
            .par_chunks_mut(band)
            .chain(below.par_chunks_mut(band))
            .for_each_init(
                || vec![0f32; TILE * TILE],
                |a, band_i| {
                    pack(&band_i[k * TILE..], stride, a);
                    for j in (0..tiles).filter(|&j| j != k) {
                        kernel.update(
                            &mut band_i[j * TILE..],
                            stride,
                            a,
                            TILE,
                            &row_k[j * TILE..],
                            stride,
                        );
                    }
                },
            );
    }
}

/// Copies the tile whose top-left entry is `src[0]` into a contiguous `TILE × TILE` buffer.
fn pack(src: &[f32], stride: usize, dst: &mut [f32]) {
    for (r, out) in dst.chunks_exact_mut(TILE).enumerate() {
        out.copy_from_slice(&src[r * stride..r * stride + TILE]);
    }
}

/// Plain Floyd–Warshall inside one tile (top-left entry `t[0]`).
fn close_tile(t: &mut [f32], stride: usize) {
    let mut row_k = [0f32; TILE];
    for k in 0..TILE {
        // Row k and column k are fixed in round k because d[k][k] = 0.
        row_k.copy_from_slice(&t[k * stride..k * stride + TILE]);
        for i in 0..TILE {
            let row_i = &mut t[i * stride..i * stride + TILE];
            let dik = row_i[k];
            for (dij, &dkj) in row_i.iter_mut().zip(&row_k) {
                *dij = dij.min(dik + dkj);
            }
        }
    }
}

/// A min-plus tile kernel `C = min(C, A ⊗ B)` over `TILE × TILE` tiles. The SIMD variants can
/// only be constructed where the CPU supports them, which is what makes calling them sound.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Kernel {
    /// Portable loops, left to the compiler's auto-vectoriser.
    Portable,
    /// 4 × 8 block of C in xmm registers.
    #[cfg(target_arch = "x86_64")]
    Sse2,
    /// 4 × 16 block of C in ymm registers.
    #[cfg(target_arch = "x86_64")]
    Avx2,
    /// 4 × 64 block of C in zmm registers.
    #[cfg(target_arch = "x86_64")]
    Avx512,
}

impl Kernel {
    /// The widest kernel the running CPU supports.
    fn best() -> Kernel {
        Self::supported()
            .last()
            .copied()
            .unwrap_or(Kernel::Portable)
    }

    /// Every kernel the running CPU supports, narrowest first.
    fn supported() -> Vec<Kernel> {
        #[allow(unused_mut)]
        let mut v = vec![Kernel::Portable];
        #[cfg(target_arch = "x86_64")]
        {
            if is_x86_feature_detected!("sse2") {
                v.push(Kernel::Sse2);
            }
            if is_x86_feature_detected!("avx2") {
                v.push(Kernel::Avx2);
            }
            if is_x86_feature_detected!("avx512f") {
                v.push(Kernel::Avx512);
            }
        }
        v
    }

    /// `C = min(C, A ⊗ B)` for the tiles whose top-left entries are `c[0]`, `a[0]`, `b[0]`,
    /// with the given row strides. `C` must not overlap `A` or `B` (the borrows guarantee it).
    #[inline]
    fn update(self, c: &mut [f32], cs: usize, a: &[f32], as_: usize, b: &[f32], bs: usize) {
        // One check per tile (not per entry) that every row the kernels touch is in bounds;
        // the raw-pointer kernels rely on it.
        let span = |s: usize| (TILE - 1) * s + TILE;
        assert!(c.len() >= span(cs) && a.len() >= span(as_) && b.len() >= span(bs));
        assert!(cs >= TILE && as_ >= TILE && bs >= TILE);
        let (cp, ap, bp) = (c.as_mut_ptr(), a.as_ptr(), b.as_ptr());
        match self {
            Kernel::Portable => tile_portable(c, cs, a, as_, b, bs),
            // SAFETY (all three): the variant exists only if `supported()` detected its CPU
            // feature, and the asserts above keep every access inside the borrowed slices.
            #[cfg(target_arch = "x86_64")]
            Kernel::Sse2 => unsafe { x86::tile_sse2(cp, cs, ap, as_, bp, bs) },
            #[cfg(target_arch = "x86_64")]
            Kernel::Avx2 => unsafe { x86::tile_avx2(cp, cs, ap, as_, bp, bs) },
            #[cfg(target_arch = "x86_64")]
            Kernel::Avx512 => unsafe { x86::tile_avx512(cp, cs, ap, as_, bp, bs) },
        }
        #[cfg(not(target_arch = "x86_64"))]
        let _ = (cp, ap, bp);
    }
}

/// Portable kernel: i-k-j order so the inner loop is a contiguous, vectorisable `min(c, a + b)`.
fn tile_portable(c: &mut [f32], cs: usize, a: &[f32], as_: usize, b: &[f32], bs: usize) {
    for i in 0..TILE {
        let c_row = &mut c[i * cs..i * cs + TILE];
        for k in 0..TILE {
            let aik = a[i * as_ + k];
            let b_row = &b[k * bs..k * bs + TILE];
            for (cij, &bkj) in c_row.iter_mut().zip(b_row) {
                *cij = cij.min(aik + bkj);
            }
        }
    }
}

#[cfg(target_arch = "x86_64")]
mod x86 {
    //! Register-blocked min-plus kernels. Each holds `ROWS` rows × `VECS` vectors of `C` in
    //! registers for the whole k loop, so the k loop costs one load per vector of `B`, one
    //! broadcast per row of `A`, and one add and one min per vector of `C`.
    //!
    //! Safety contract of every kernel: the CPU has the enabled feature, and for each of the
    //! three tiles every row `r < TILE` holds `TILE` readable (for `c`, writable) floats at
    //! `ptr + r * stride`; `c` does not overlap `a` or `b`.

    // The loop indices are register-block coordinates used in address arithmetic; iterators
    // over `acc` would hide which row and column each pointer names.
    #![allow(clippy::needless_range_loop)]

    use super::TILE;
    use std::arch::x86_64::*;

    /// Rows of C per register block; TILE is a multiple of it.
    const ROWS: usize = 4;

    /// Asks for the rows of `C` that the block after rows `i..i + ROWS` will load: the next
    /// rows of this tile, or after the last block the first rows of the tile to the right (the
    /// next one the blocked loop visits). A tile's rows are a stride apart, which the hardware
    /// prefetchers do not follow, and without this every block starts with a stall on memory.
    #[inline(always)]
    fn prefetch_next_block(c: *mut f32, cs: usize, i: usize) {
        let next = if i + ROWS < TILE {
            c.wrapping_add((i + ROWS) * cs)
        } else {
            c.wrapping_add(TILE)
        };
        for r in 0..ROWS {
            for line in 0..TILE / 16 {
                // A prefetch never faults and reads nothing into the program, so a pointer past
                // the matrix (after its last tile) is harmless; `wrapping_add` keeps the
                // arithmetic defined.
                let p = next.wrapping_add(r * cs + line * 16) as *const i8;
                // SAFETY: prefetching has no memory-safety preconditions; SSE is part of
                // x86-64.
                unsafe { _mm_prefetch::<_MM_HINT_T0>(p) };
            }
        }
    }

    /// 4 rows × 4 zmm (64 floats) of C: 16 accumulators + 4 B vectors of the 32 zmm registers.
    #[target_feature(enable = "avx512f")]
    pub(super) unsafe fn tile_avx512(
        c: *mut f32,
        cs: usize,
        a: *const f32,
        as_: usize,
        b: *const f32,
        bs: usize,
    ) {
        const W: usize = 16;
        const VECS: usize = 4;
        for j in (0..TILE).step_by(W * VECS) {
            for i in (0..TILE).step_by(ROWS) {
                // SAFETY: every offset below is `row * stride + col` with row, col < TILE, in
                // bounds by the contract.
                unsafe {
                    prefetch_next_block(c, cs, i);
                    let mut acc = [[_mm512_setzero_ps(); VECS]; ROWS];
                    for r in 0..ROWS {
                        for v in 0..VECS {
                            acc[r][v] = _mm512_loadu_ps(c.add((i + r) * cs + j + v * W));
                        }
                    }
                    for k in 0..TILE {
                        let bp = b.add(k * bs + j);
                        let bv = [
                            _mm512_loadu_ps(bp),
                            _mm512_loadu_ps(bp.add(W)),
                            _mm512_loadu_ps(bp.add(2 * W)),
                            _mm512_loadu_ps(bp.add(3 * W)),
                        ];
                        for r in 0..ROWS {
                            let aik = _mm512_set1_ps(*a.add((i + r) * as_ + k));
                            for v in 0..VECS {
                                acc[r][v] = _mm512_min_ps(acc[r][v], _mm512_add_ps(aik, bv[v]));
                            }
                        }
                    }
                    for r in 0..ROWS {
                        for v in 0..VECS {
                            _mm512_storeu_ps(c.add((i + r) * cs + j + v * W), acc[r][v]);
                        }
                    }
                }
            }
        }
    }

    /// 4 rows × 2 ymm (16 floats) of C: 8 accumulators + 2 B vectors + 1 broadcast of the 16
    /// ymm registers.
    #[target_feature(enable = "avx2")]
    pub(super) unsafe fn tile_avx2(
        c: *mut f32,
        cs: usize,
        a: *const f32,
        as_: usize,
        b: *const f32,
        bs: usize,
    ) {
        const W: usize = 8;
        const VECS: usize = 2;
        for j in (0..TILE).step_by(W * VECS) {
            for i in (0..TILE).step_by(ROWS) {
                // SAFETY: as in `tile_avx512`.
                unsafe {
                    if j == 0 {
                        prefetch_next_block(c, cs, i);
                    }
                    let mut acc = [[_mm256_setzero_ps(); VECS]; ROWS];
                    for r in 0..ROWS {
                        for v in 0..VECS {
                            acc[r][v] = _mm256_loadu_ps(c.add((i + r) * cs + j + v * W));
                        }
                    }
                    for k in 0..TILE {
                        let bp = b.add(k * bs + j);
                        let bv = [_mm256_loadu_ps(bp), _mm256_loadu_ps(bp.add(W))];
                        for r in 0..ROWS {
                            let aik = _mm256_set1_ps(*a.add((i + r) * as_ + k));
                            for v in 0..VECS {
                                acc[r][v] = _mm256_min_ps(acc[r][v], _mm256_add_ps(aik, bv[v]));
                            }
                        }
                    }
                    for r in 0..ROWS {
                        for v in 0..VECS {
                            _mm256_storeu_ps(c.add((i + r) * cs + j + v * W), acc[r][v]);
                        }
                    }
                }
            }
        }
    }

    /// 4 rows × 2 xmm (8 floats) of C: 8 accumulators + 2 B vectors + 1 broadcast.
    #[target_feature(enable = "sse2")]
    pub(super) unsafe fn tile_sse2(
        c: *mut f32,
        cs: usize,
        a: *const f32,
        as_: usize,
        b: *const f32,
        bs: usize,
    ) {
        const W: usize = 4;
        const VECS: usize = 2;
        for j in (0..TILE).step_by(W * VECS) {
            for i in (0..TILE).step_by(ROWS) {
                // SAFETY: as in `tile_avx512`.
                unsafe {
                    let mut acc = [[_mm_setzero_ps(); VECS]; ROWS];
                    for r in 0..ROWS {
                        for v in 0..VECS {
                            acc[r][v] = _mm_loadu_ps(c.add((i + r) * cs + j + v * W));
                        }
                    }
                    for k in 0..TILE {
                        let bp = b.add(k * bs + j);
                        let bv = [_mm_loadu_ps(bp), _mm_loadu_ps(bp.add(W))];
                        for r in 0..ROWS {
                            let aik = _mm_set1_ps(*a.add((i + r) * as_ + k));
                            for v in 0..VECS {
                                acc[r][v] = _mm_min_ps(acc[r][v], _mm_add_ps(aik, bv[v]));
                            }
                        }
                    }
                    for r in 0..ROWS {
                        for v in 0..VECS {
                            _mm_storeu_ps(c.add((i + r) * cs + j + v * W), acc[r][v]);
                        }
                    }
                }
            }
        }
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::Error;
    use proptest::prelude::*;

    /// xorshift64*, so test graphs are reproducible without a dependency.
    pub(crate) struct Rng(pub u64);
    impl Rng {
        pub(crate) fn unit(&mut self) -> f32 {
            self.0 ^= self.0 >> 12;
            self.0 ^= self.0 << 25;
            self.0 ^= self.0 >> 27;
            (self.0.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 40) as f32 / (1u64 << 24) as f32
        }
        pub(crate) fn below(&mut self, n: usize) -> usize {
            ((self.unit() as f64 * n as f64) as usize).min(n - 1)
        }
        /// Integer weights in 1..=9 make every path sum exact in f32, so methods that add in
        /// different orders must agree bit for bit.
        pub(crate) fn int_weight(&mut self) -> f32 {
            1.0 + self.below(9) as f32
        }
    }

    /// Graphs of many shapes with `n` nodes: path, grid-like, sparse, dense, complete, and two
    /// disconnected halves.
    pub(crate) fn shapes(n: usize, seed: u64, integer: bool) -> Vec<(&'static str, CsrGraph)> {
        let mut rng = Rng(seed | 1);
        let mut w = move || {
            if integer {
                rng.int_weight()
            } else {
                0.1 + rng.unit()
            }
        };
        let mut out = Vec::new();
        let path: Vec<_> = (1..n).map(|i| ((i - 1) as u32, i as u32, w())).collect();
        out.push(("path", CsrGraph::from_undirected_edges(n, &path)));
        let side = (n as f64).sqrt().ceil().max(1.0) as usize;
        let mut grid = Vec::new();
        for i in 0..n {
            if (i + 1) % side != 0 && i + 1 < n {
                grid.push((i as u32, (i + 1) as u32, w()));
            }
            if i + side < n {
                grid.push((i as u32, (i + side) as u32, w()));
            }
        }
        out.push(("grid", CsrGraph::from_undirected_edges(n, &grid)));
        let mut pick = Rng(seed.wrapping_mul(31) | 1);
        for (name, per_node) in [("sparse", 1usize), ("dense", 12)] {
            let edges: Vec<_> = (0..n * per_node)
                .map(|_| (pick.below(n) as u32, pick.below(n) as u32, w()))
                .collect();
            out.push((name, CsrGraph::from_undirected_edges(n, &edges)));
        }
        let mut complete = Vec::new();
        for i in 0..n.min(130) {
            for j in 0..i {
                complete.push((i as u32, j as u32, w()));
            }
        }
        out.push(("complete", CsrGraph::from_undirected_edges(n, &complete)));
        let half = n / 2;
        let split: Vec<_> = path
            .iter()
            .copied()
            .filter(|&(_, v, _)| v as usize != half)
            .collect();
        out.push(("disconnected", CsrGraph::from_undirected_edges(n, &split)));
        out
    }

    pub(crate) fn assert_close(a: &DistanceMatrix, b: &DistanceMatrix, exact: bool, what: &str) {
        assert_eq!(a.n(), b.n(), "{what}");
        for i in 0..a.n() {
            for (j, (&x, &y)) in a.row(i).iter().zip(b.row(i)).enumerate() {
                let ok = if exact || x.is_infinite() || y.is_infinite() {
                    x == y
                } else {
                    (x - y).abs() <= 1e-5 * x.abs().max(y.abs())
                };
                assert!(ok, "{what}: d({i},{j}) = {x} vs {y}");
            }
        }
    }

    const SIZES: [usize; 9] = [0, 1, 2, 7, 63, 64, 65, 130, 257];

    #[test]
    fn blocked_equals_naive_on_many_shapes() {
        for &n in &SIZES {
            for integer in [true, false] {
                for (name, g) in shapes(n, n as u64 + 5, integer) {
                    let blocked = floyd_warshall(&g, u64::MAX).unwrap();
                    let naive = floyd_warshall_naive(&g);
                    assert_close(&blocked, &naive, integer, &format!("{name} n={n}"));
                }
            }
        }
    }

    #[test]
    fn every_supported_kernel_gives_the_same_matrix() {
        for (name, g) in shapes(130, 3, true) {
            let reference = floyd_warshall_naive(&g);
            for kernel in Kernel::supported() {
                let mut m = DistanceMatrix::from_arcs(&g);
                floyd_warshall_with(&mut m, kernel);
                assert_close(&m, &reference, true, &format!("{name} {kernel:?}"));
            }
        }
    }

    /// Each SIMD kernel against the portable one on random tiles with infinities. Min-plus with
    /// one addition per candidate is exact in any order, so the results must match bit for bit.
    #[test]
    fn simd_kernels_match_the_portable_kernel() {
        let mut rng = Rng(99);
        let stride = TILE + LINE;
        let tile = |rng: &mut Rng| -> Vec<f32> {
            (0..TILE * stride)
                .map(|_| {
                    if rng.unit() < 0.2 {
                        f32::INFINITY
                    } else {
                        rng.unit() * 10.0
                    }
                })
                .collect()
        };
        for _ in 0..4 {
            let a = tile(&mut rng);
            let b = tile(&mut rng);
            let c0 = tile(&mut rng);
            let mut expected = c0.clone();
            tile_portable(&mut expected, stride, &a, stride, &b, TILE + LINE);
            for kernel in Kernel::supported() {
                let mut c = c0.clone();
                kernel.update(&mut c, stride, &a, stride, &b, stride);
                for i in 0..TILE {
                    let r = i * stride..i * stride + TILE;
                    assert_eq!(c[r.clone()], expected[r.clone()], "{kernel:?} row {i}");
                    // Entries beyond the tile's width belong to other tiles: untouched.
                    assert_eq!(c[r.end..(i + 1) * stride], c0[r.end..(i + 1) * stride]);
                }
            }
        }
    }

    #[test]
    fn unreachable_stays_infinite_and_diagonal_zero() {
        let g = CsrGraph::from_undirected_edges(5, &[(0, 1, 1.0), (3, 4, 2.0)]);
        let m = floyd_warshall(&g, u64::MAX).unwrap();
        assert_eq!(m.get(0, 1), 1.0);
        assert_eq!(m.get(4, 3), 2.0);
        assert_eq!(m.get(0, 3), f32::INFINITY);
        assert_eq!(m.get(2, 0), f32::INFINITY);
        assert_eq!(m.get(2, 2), 0.0);
        assert_eq!(m.row(1).len(), 5);
    }

    #[test]
    fn parallel_arcs_keep_the_shorter() {
        let g = CsrGraph::from_undirected_edges(3, &[(0, 1, 5.0), (1, 0, 2.0), (1, 2, 1.0)]);
        let m = floyd_warshall(&g, u64::MAX).unwrap();
        assert_eq!(m.row(0), &[0.0, 2.0, 3.0]);
    }

    #[test]
    fn rows_start_on_cache_lines_and_strides_avoid_aliasing() {
        for n in [1, 65, 1000, 1024] {
            let m = DistanceMatrix::unconnected(n);
            assert_eq!(m.row(0).as_ptr() as usize % 64, 0, "n={n}");
            assert_eq!(m.row(n - 1).as_ptr() as usize % 64, 0, "n={n}");
            assert!(m.memory_bytes() >= matrix_bytes(n) - 64);
        }
        let mut m = DistanceMatrix::unconnected(70);
        m.set(3, 69, 2.5);
        let copy = m.clone();
        assert_eq!(copy.row(3).as_ptr() as usize % 64, 0);
        assert_eq!(copy.get(3, 69), 2.5);
        assert_eq!(copy.get(69, 69), 0.0);
        assert_eq!(copy.get(69, 3), f32::INFINITY);
        assert_eq!(padded_stride(1024), 1024 + LINE);
        assert_eq!(padded_stride(1000), 1024 + LINE);
        assert_eq!(padded_stride(960), 960);
    }

    #[test]
    fn budget_is_checked_before_allocating() {
        let n = 100_000;
        match check_budget(n, 1 << 30) {
            Err(Error::Budget(BudgetError::MatrixTooLarge {
                nodes,
                needed_bytes,
                budget_bytes,
                ..
            })) => {
                assert_eq!(nodes, n);
                assert!(needed_bytes >= 4 * (n as u64) * (n as u64));
                assert_eq!(budget_bytes, 1 << 30);
            }
            other => panic!("expected MatrixTooLarge, got {other:?}"),
        }
        let g = CsrGraph::from_undirected_edges(n, &[]);
        assert!(matches!(
            floyd_warshall(&g, 1 << 20),
            Err(Error::Budget(BudgetError::MatrixTooLarge { .. }))
        ));
        assert!(check_budget(64, matrix_bytes(64)).is_ok());
        assert!(check_budget(64, matrix_bytes(64) - 1).is_err());
        assert!(check_budget(usize::MAX, u64::MAX).is_err());
        assert!(default_memory_budget() > 0);
    }

    fn arbitrary_graph() -> impl Strategy<Value = CsrGraph> {
        (0usize..90).prop_flat_map(|n| {
            let edge = (0..n.max(1) as u32, 0..n.max(1) as u32, 0.0f32..10.0);
            proptest::collection::vec(edge, 0..4 * n + 1).prop_map(move |e| {
                let e: Vec<_> = if n == 0 { Vec::new() } else { e };
                CsrGraph::from_undirected_edges(n, &e)
            })
        })
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(48))]

        #[test]
        fn blocked_matches_naive(g in arbitrary_graph()) {
            let blocked = floyd_warshall(&g, u64::MAX).unwrap();
            assert_close(&blocked, &floyd_warshall_naive(&g), false, "proptest");
        }

        /// Distances of an undirected graph are symmetric, and obey the triangle inequality up
        /// to rounding and every arc's length.
        #[test]
        fn symmetric_and_bounded_by_arcs(g in arbitrary_graph()) {
            let m = floyd_warshall(&g, u64::MAX).unwrap();
            for u in 0..m.n() {
                prop_assert_eq!(m.get(u, u), 0.0);
                for v in 0..m.n() {
                    prop_assert_eq!(m.get(u, v), m.get(v, u));
                }
                for (v, w) in g.neighbours(u) {
                    prop_assert!(m.get(u, v) <= w);
                    for x in (0..m.n()).step_by(7) {
                        prop_assert!(m.get(x, v) <= (m.get(x, u) + w) * (1.0 + 1e-5));
                    }
                }
            }
        }
    }
}
