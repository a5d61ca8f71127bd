//! `y = M z` for the steppers' fixed matrices, allocation-free, in blocks of
//! rows that skip the columns that are zero in the block.
//!
//! Why not nalgebra's `gemv`: it walks the matrix column by column through
//! `y` and takes ~0.7 us for 48 x 48 here, a third of a whole closed-loop
//! step; holding a block of `y` in registers across all columns is 3-4x
//! faster. Skipping zero columns per block makes the block-diagonal
//! controller (four 6 x 6 axes), in blocks of 6 rows, cost a quarter of its
//! dense product without special-casing it.
//!
//! Every `y_i` is summed in ascending column order from `+0`, with separate
//! multiplies and adds (Rust never contracts them into FMAs), so the AVX
//! path and the portable path give the same bits on every x86-64 and every
//! other target; skipped entries are exact zeros, whose products would only
//! have added `±0`.

use nalgebra::DMatrix;

/// An f64 buffer at a fixed offset into its own page-aligned allocation.
///
/// Why: the plant's fused matrix (48 x 88, 34 KB) does not fit beside the
/// rest in the 32 KB L1 of the machine this was measured on, so which cache
/// sets its lines and the state vectors share decides how much of the
/// product waits on L2. With plain heap vectors that depended on the host
/// process's heap layout: the same FMU bytes ran the closed loop at 57 to
/// 70 simulated s per wall s depending only on the length of the FMU's path
/// string the master had allocated before. Page-aligned with fixed offsets,
/// the layout is the same in every host.
pub(crate) struct PageBuf {
    base: std::ptr::NonNull<u8>,
    layout: std::alloc::Layout,
    /// Offset of element 0 from `base` [bytes], a multiple of 64.
    offset: usize,
    len: usize,
}

const PAGE: usize = 4096;

impl PageBuf {
    /// `len` zeros starting `offset` bytes into a fresh page.
    pub(crate) fn zeros(len: usize, offset: usize) -> PageBuf {
        assert!(
            offset.is_multiple_of(64),
            "PageBuf: offset must keep cache-line alignment"
        );
        let bytes = (offset + 8 * len).max(8);
        let layout = std::alloc::Layout::from_size_align(bytes, PAGE).expect("PageBuf: layout");
        // SAFETY: `layout` has a non-zero size.
        let raw = unsafe { std::alloc::alloc_zeroed(layout) };
        let Some(base) = std::ptr::NonNull::new(raw) else {
            std::alloc::handle_alloc_error(layout)
        };
        PageBuf {
            base,
            layout,
            offset,
            len,
        }
    }

    pub(crate) fn from_slice(v: &[f64], offset: usize) -> PageBuf {
        let mut b = PageBuf::zeros(v.len(), offset);
        b.copy_from_slice(v);
        b
    }

    /// As `Vec::resize(len, 0.0)` (reallocates when growing).
    pub(crate) fn resize(&mut self, len: usize) {
        if len <= self.len {
            self.len = len;
        } else {
            let mut b = PageBuf::zeros(len, self.offset);
            b[..self.len].copy_from_slice(self);
            *self = b;
        }
    }
}

impl Drop for PageBuf {
    fn drop(&mut self) {
        // SAFETY: allocated in `zeros` with exactly this layout.
        unsafe { std::alloc::dealloc(self.base.as_ptr(), self.layout) }
    }
}

impl Clone for PageBuf {
    fn clone(&self) -> PageBuf {
        PageBuf::from_slice(self, self.offset)
    }
}

impl std::fmt::Debug for PageBuf {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_list().entries(self.iter()).finish()
    }
}

impl PartialEq for PageBuf {
    fn eq(&self, other: &PageBuf) -> bool {
        **self == **other
    }
}

// SAFETY: a uniquely owned heap buffer of f64, like `Vec<f64>`.
unsafe impl Send for PageBuf {}
// SAFETY: shared access only reads, like `Vec<f64>`.
unsafe impl Sync for PageBuf {}

impl std::ops::Deref for PageBuf {
    type Target = [f64];
    fn deref(&self) -> &[f64] {
        // SAFETY: `offset + 8 len` bytes were allocated (zeroed, so
        // initialised); `offset` is a multiple of 64, so f64-aligned.
        unsafe {
            std::slice::from_raw_parts(self.base.as_ptr().add(self.offset).cast::<f64>(), self.len)
        }
    }
}

impl std::ops::DerefMut for PageBuf {
    fn deref_mut(&mut self) -> &mut [f64] {
        // SAFETY: as in `deref`, borrowed mutably through `self`.
        unsafe {
            std::slice::from_raw_parts_mut(
                self.base.as_ptr().add(self.offset).cast::<f64>(),
                self.len,
            )
        }
    }
}

#[derive(Debug, Clone, PartialEq)]
struct RowBlock<const BLOCK: usize> {
    row0: usize,
    /// Rows of this block (the last block may be short).
    len: usize,
    /// Columns with a non-zero entry in these rows, ascending.
    cols: Vec<usize>,
    /// Where their entries start in [`BlockedMatrix::data`].
    start: usize,
}

/// `BLOCK` rows are summed at once. Each column adds a dependent multiply
/// and add to every accumulator, so with few accumulators the loop waits on
/// the add latency: 24 rows (6 AVX registers) reach the FP throughput of
/// the 2-core Zen 1 this was measured on (48 x 88: 590 ns at 24, 770 at 8).
/// Matrices with a few rows (the outputs) take 8.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct BlockedMatrix<const BLOCK: usize> {
    nrows: usize,
    ncols: usize,
    blocks: Vec<RowBlock<BLOCK>>,
    /// Every block's columns, each zero-padded to [`Self::STRIDE`] entries
    /// (a whole number of 32-byte AVX loads), from a page boundary.
    data: PageBuf,
}

/// The step matrices (24 rows and more).
pub(crate) type StepMatrix = BlockedMatrix<24>;
/// The output matrices (4 or 16 rows).
pub(crate) type OutputMatrix = BlockedMatrix<8>;
/// The controller's step, one block per axis: its `[Phi | Gamma]` is block
/// diagonal (Eq. (6)-(8), four 6-state axes, one input each), so each
/// 6-row block reads its own 7 columns, a quarter of the dense product.
pub(crate) type AxisStepMatrix = BlockedMatrix<6>;
/// The controller's outputs: one row per axis, each reading its 6 states.
pub(crate) type AxisOutputMatrix = BlockedMatrix<1>;

impl<const BLOCK: usize> BlockedMatrix<BLOCK> {
    const STRIDE: usize = BLOCK.div_ceil(4) * 4;

    pub(crate) fn new(m: &DMatrix<f64>) -> Self {
        let (nrows, ncols) = m.shape();
        let mut flat = Vec::new();
        let blocks = (0..nrows)
            .step_by(BLOCK)
            .map(|row0| {
                let len = BLOCK.min(nrows - row0);
                let cols: Vec<usize> = (0..ncols)
                    .filter(|&j| (row0..row0 + len).any(|i| m[(i, j)] != 0.0))
                    .collect();
                let start = flat.len();
                for &j in &cols {
                    flat.extend((0..Self::STRIDE).map(|i| {
                        if i < len {
                            m[(row0 + i, j)]
                        } else {
                            0.0
                        }
                    }));
                }
                RowBlock {
                    row0,
                    len,
                    cols,
                    start,
                }
            })
            .collect();
        BlockedMatrix {
            nrows,
            ncols,
            blocks,
            data: PageBuf::from_slice(&flat, 0),
        }
    }

    pub(crate) fn ncols(&self) -> usize {
        self.ncols
    }

    /// `y = M z`.
    pub(crate) fn mul(&self, z: &[f64], y: &mut [f64]) {
        assert!(
            z.len() == self.ncols && y.len() == self.nrows,
            "BlockedMatrix::mul: shapes"
        );
        #[cfg(target_arch = "x86_64")]
        {
            if std::arch::is_x86_feature_detected!("avx") {
                // SAFETY: the CPU has AVX (checked just above).
                unsafe { self.mul_avx(z, y) };
                return;
            }
        }
        self.mul_portable(z, y);
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx")]
    unsafe fn mul_avx(&self, z: &[f64], y: &mut [f64]) {
        self.mul_portable(z, y);
    }

    #[inline(always)]
    fn mul_portable(&self, z: &[f64], y: &mut [f64]) {
        for b in &self.blocks {
            let mut acc = [0.0f64; BLOCK];
            let data = &self.data[b.start..b.start + b.cols.len() * Self::STRIDE];
            for (col, &j) in data.chunks_exact(Self::STRIDE).zip(&b.cols) {
                let zj = z[j];
                for i in 0..BLOCK {
                    acc[i] += col[i] * zj;
                }
            }
            // A full block is a fixed-size copy (moves, not a `memcpy` call:
            // that call was a sixth of the controller's product).
            if b.len == BLOCK {
                y[b.row0..b.row0 + BLOCK].copy_from_slice(&acc);
            } else {
                y[b.row0..b.row0 + b.len].copy_from_slice(&acc[..b.len]);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The textbook sum, in the same order.
    fn reference(m: &DMatrix<f64>, z: &[f64]) -> Vec<f64> {
        (0..m.nrows())
            .map(|i| (0..m.ncols()).fold(0.0, |acc, j| acc + m[(i, j)] * z[j]))
            .collect()
    }

    fn pseudo_random(n: usize, seed: u64) -> Vec<f64> {
        let mut x = seed;
        (0..n)
            .map(|_| {
                x ^= x << 13;
                x ^= x >> 7;
                x ^= x << 17;
                (x >> 11) as f64 / (1u64 << 53) as f64 - 0.5
            })
            .collect()
    }

    #[test]
    fn equals_the_ordered_scalar_sum_bit_for_bit() {
        for (rows, cols) in [
            (48, 82),
            (24, 28),
            (4, 48),
            (16, 48),
            (1, 1),
            (9, 3),
            (0, 5),
        ] {
            let v = pseudo_random(rows * cols, (rows * 131 + cols) as u64 + 1);
            // Zero out a block-diagonal-ish pattern to exercise the column skipping.
            let m = DMatrix::from_fn(rows, cols, |i, j| {
                if (i / 6 + j / 7) % 3 == 1 {
                    0.0
                } else {
                    v[i + rows * j] * 10f64.powi((j % 9) as i32 - 4)
                }
            });
            let z = pseudo_random(cols, 7);
            let want = reference(&m, &z);
            let k = BlockedMatrix::<8>::new(&m);
            let k24 = BlockedMatrix::<24>::new(&m);
            let mut y24 = vec![f64::NAN; rows];
            k24.mul(&z, &mut y24);
            let (k6, k1) = (BlockedMatrix::<6>::new(&m), BlockedMatrix::<1>::new(&m));
            let (mut y6, mut y1) = (vec![f64::NAN; rows], vec![f64::NAN; rows]);
            k6.mul(&z, &mut y6);
            k1.mul(&z, &mut y1);
            let mut y = vec![f64::NAN; rows];
            k.mul(&z, &mut y);
            let mut y_portable = vec![f64::NAN; rows];
            k.mul_portable(&z, &mut y_portable);
            for i in 0..rows {
                assert_eq!(y[i].to_bits(), want[i].to_bits(), "{rows}x{cols} row {i}");
                assert_eq!(
                    y_portable[i].to_bits(),
                    want[i].to_bits(),
                    "{rows}x{cols} row {i} (portable)"
                );
                assert_eq!(
                    y24[i].to_bits(),
                    want[i].to_bits(),
                    "{rows}x{cols} row {i} (24-row blocks)"
                );
                assert_eq!(
                    y6[i].to_bits(),
                    want[i].to_bits(),
                    "{rows}x{cols} row {i} (6-row blocks)"
                );
                assert_eq!(
                    y1[i].to_bits(),
                    want[i].to_bits(),
                    "{rows}x{cols} row {i} (rows)"
                );
            }
        }
    }

    #[test]
    fn skips_the_zero_columns_of_each_block() {
        let mut m = DMatrix::zeros(24, 28);
        for ax in 0..4 {
            for i in 0..6 {
                for j in 0..6 {
                    m[(6 * ax + i, 6 * ax + j)] = 1.0;
                }
                m[(6 * ax + i, 24 + ax)] = 1.0;
            }
        }
        let k = BlockedMatrix::<8>::new(&m);
        assert_eq!(work(&k), 3 * 14, "rows 0-7 see axes 0 and 1, and so on");
        assert_eq!(
            work(&BlockedMatrix::<6>::new(&m)),
            4 * 7,
            "one block per axis"
        );
    }

    fn work<const B: usize>(k: &BlockedMatrix<B>) -> usize {
        k.blocks.iter().map(|b| b.cols.len()).sum()
    }

    /// The controller's exact step is block diagonal to the last bit (the
    /// per-axis kernels rely on it for their speed, not their result).
    #[test]
    fn the_controller_step_reads_its_own_axis_only() {
        let sys = crate::RotorAmbSystem::without_loop_check(&crate::RotorSpec::default()).unwrap();
        let ctrl = sys.controller();
        for h in [1e-5, 1e-4, 1e-3] {
            let s = crate::discrete::ControllerStep::new(&ctrl, h).unwrap();
            let fused = DMatrix::from_columns(
                &s.phi
                    .column_iter()
                    .chain(s.gamma.column_iter())
                    .collect::<Vec<_>>(),
            );
            assert_eq!(work(&AxisStepMatrix::new(&fused)), 4 * 7, "h = {h}");
        }
        assert!(work(&AxisOutputMatrix::new(&ctrl.c)) <= 4 * 6);
    }
}
