//! The MS-FCN's forward pass in plain Rust, for inference (the node, replay, evaluation) and
//! for training on the CPU (`backward.rs` runs the pass back through what it keeps): the same
//! weights and results as the burn network (to 1e-4), several times faster on a CPU than
//! burn-flex's general kernels (`cargo bench --bench forward`).
//!
//! Feature maps are stored row by row — for each row, every channel's row — with a zero margin
//! around each row for the next convolution's padding, so one output row is one contiguous,
//! independent piece of work (rows run in parallel). A convolution is direct: per block of 16
//! output channels and 16 pixels, accumulators stay in registers while every (input channel,
//! tap) adds one broadcast weight times one vector of pixels; bias and activation are fused
//! into the store.

use super::{Activation, MsFcn};
use crate::fastmath::{madd, sigmoid};
use burn::nn::conv::Conv2d;
use multiversion::multiversion;
use rayon::prelude::*;

/// Output channels per register block (one vector) and pixels per block (the accumulators).
pub(super) const BLOCK: usize = 16;

/// The instruction sets the hand-written kernels (here and in `backward.rs`) come in, fastest
/// first: each kernel's dispatch runs the first this CPU has, and each kernel's test checks
/// every one it has against the portable loop.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum Simd {
    /// AVX-512F with FMA: 32 vector registers, 16 lanes.
    #[cfg(target_arch = "x86_64")]
    Avx512,
    /// AVX2 with FMA: 16 registers, 8 lanes.
    #[cfg(target_arch = "x86_64")]
    Avx2,
    /// Plain loops the compiler vectorises (`multiversion`).
    Portable,
}

impl Simd {
    const FASTEST_FIRST: &[Simd] = &[
        #[cfg(target_arch = "x86_64")]
        Simd::Avx512,
        #[cfg(target_arch = "x86_64")]
        Simd::Avx2,
        Simd::Portable,
    ];

    fn supported(self) -> bool {
        match self {
            #[cfg(target_arch = "x86_64")]
            Simd::Avx512 => std::arch::is_x86_feature_detected!("avx512f") && std::arch::is_x86_feature_detected!("fma"),
            #[cfg(target_arch = "x86_64")]
            Simd::Avx2 => std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma"),
            Simd::Portable => true,
        }
    }

    /// Every instruction set this CPU runs, fastest first (the portable loops last).
    pub(super) fn available() -> impl Iterator<Item = Simd> {
        Simd::FASTEST_FIRST.iter().copied().filter(|s| s.supported())
    }

    /// The fastest instruction set this CPU runs (detection is cached by the standard library).
    pub(super) fn best() -> Simd {
        Simd::available().next().unwrap_or(Simd::Portable)
    }
}
const LANES: usize = 16;

/// Feature maps, row-interleaved: row y of channel c starts at `((y + margin) * channels + c)
/// * stride + margin`; everything outside the `rows x cols` interior is zero.
#[derive(Debug)]
pub(super) struct Maps {
    pub(super) channels: usize,
    pub(super) rows: usize,
    pub(super) cols: usize,
    pub(super) margin: usize,
    pub(super) stride: usize,
    pub(super) data: Vec<f32>,
}

/// Buffers of maps that were dropped on this thread, for the next forward pass: fresh
/// multi-megabyte allocations cost page faults that took a quarter of the pass.
const SCRATCH_BYTES: usize = 64 << 20;
thread_local! {
    static SCRATCH: std::cell::RefCell<Vec<Vec<f32>>> = const { std::cell::RefCell::new(Vec::new()) };
}

impl Drop for Maps {
    fn drop(&mut self) {
        let data = std::mem::take(&mut self.data);
        SCRATCH.with_borrow_mut(|pool| {
            let held: usize = pool.iter().map(|b| b.capacity() * 4).sum();
            if held + data.capacity() * 4 <= SCRATCH_BYTES {
                pool.push(data);
            }
        });
    }
}

impl Maps {
    pub(super) fn zeros(channels: usize, rows: usize, cols: usize, margin: usize) -> Maps {
        // Room for a whole vector past the last column, plus the margins.
        let stride = cols.div_ceil(LANES) * LANES + 2 * margin + LANES;
        let len = (rows + 2 * margin) * channels * stride;
        let mut data = SCRATCH.with_borrow_mut(|pool| {
            let fit = pool.iter().position(|b| b.capacity() >= len);
            fit.map(|i| pool.swap_remove(i)).unwrap_or_default()
        });
        data.clear();
        data.resize(len, 0.0);
        Maps { channels, rows, cols, margin, stride, data }
    }

    pub(super) fn row_len(&self) -> usize {
        self.channels * self.stride
    }

    /// Row `y` of channel `c`, margins included (`y` may reach into the margin rows).
    pub(super) fn row(&self, y: isize, c: usize) -> &[f32] {
        let start = ((y + self.margin as isize) as usize * self.channels + c) * self.stride;
        &self.data[start..start + self.stride]
    }

    /// The interior rows as mutable pieces, one per row.
    pub(super) fn interior_rows_mut(&mut self) -> impl IndexedParallelIterator<Item = (usize, &mut [f32])> {
        let (len, m) = (self.row_len(), self.margin);
        self.data[m * len..(m + self.rows) * len].par_chunks_mut(len).enumerate()
    }

    pub(super) fn get(&self, y: usize, c: usize, x: usize) -> f32 {
        self.row(y as isize, c)[self.margin + x]
    }
}

/// A 'same'-padded convolution with its weights laid out for the kernel:
/// `weights[((block * cin + ci) * k + ky) * k + kx][co % 16]`, zero for missing channels.
#[derive(Debug, Clone)]
pub(super) struct Conv {
    pub(super) cin: usize,
    pub(super) cout: usize,
    pub(super) k: usize,
    /// The weights as burn holds them, `[cout][cin][ky][kx]`.
    dense: Vec<f32>,
    weights: Vec<[f32; BLOCK]>,
    bias: Vec<[f32; BLOCK]>,
}

impl Conv {
    fn from_burn(conv: &Conv2d) -> Conv {
        let [cout, cin, k, k2] = conv.weight.val().dims();
        assert!(k == k2 && k % 2 == 1, "square, odd kernels");
        let w = conv.weight.val().into_data().try_to_vec::<f32>().expect("f32 weights");
        let b = conv.bias.as_ref().map_or(vec![0.0; cout], |b| b.val().into_data().try_to_vec::<f32>().expect("f32 bias"));
        Conv::from_dense(cout, cin, k, w, &b)
    }

    /// The weights as burn holds them, `[cout][cin][ky][kx]`.
    pub(super) fn dense_weights(&self) -> &[f32] {
        &self.dense
    }

    /// The biases, one per output channel.
    pub(super) fn dense_bias(&self) -> impl Iterator<Item = f32> + '_ {
        self.bias.iter().flatten().copied().take(self.cout)
    }

    /// The convolution that carries gradients back from this one's output to its input: for
    /// a 'same' convolution with an odd kernel, the one with input and output channels swapped
    /// and the kernel turned by 180 degrees, without bias.
    pub(super) fn transposed(&self) -> Conv {
        let (k, kk) = (self.k, self.k * self.k);
        let mut w = vec![0.0; self.dense.len()];
        for co in 0..self.cout {
            for ci in 0..self.cin {
                for t in 0..kk {
                    w[(ci * self.cout + co) * kk + (kk - 1 - t)] = self.dense[(co * self.cin + ci) * kk + t];
                }
            }
        }
        Conv::from_dense(self.cin, self.cout, k, w, &vec![0.0; self.cin])
    }

    fn from_dense(cout: usize, cin: usize, k: usize, w: Vec<f32>, b: &[f32]) -> Conv {
        let blocks = cout.div_ceil(BLOCK);
        let mut weights = vec![[0.0; BLOCK]; blocks * cin * k * k];
        let mut bias = vec![[0.0; BLOCK]; blocks];
        for co in 0..cout {
            bias[co / BLOCK][co % BLOCK] = b[co];
            for ci in 0..cin {
                for t in 0..k * k {
                    weights[((co / BLOCK) * cin + ci) * k * k + t][co % BLOCK] = w[(co * cin + ci) * k * k + t];
                }
            }
        }
        Conv { cin, cout, k, dense: w, weights, bias }
    }

    /// `act(conv(inputs) + bias)` into new maps with `margin` (no activation with `None`: the
    /// backward pass's convolutions of gradients); `inputs` are concatenated along channels,
    /// each with a margin of at least k/2.
    pub(super) fn forward(&self, inputs: &[&Maps], act: Option<Activation>, margin: usize) -> Maps {
        let (rows, cols) = (inputs[0].rows, inputs[0].cols);
        debug_assert_eq!(inputs.iter().map(|m| m.channels).sum::<usize>(), self.cin);
        let pad = self.k / 2;
        let mut out = Maps::zeros(self.cout, rows, cols, margin);
        let (out_stride, out_margin) = (out.stride, out.margin);
        out.interior_rows_mut().for_each(|(y, out_row)| {
            // The input rows this output row reads, one per (input channel, kernel row), each
            // starting where the kernel's leftmost tap reads at column 0.
            let taps: Vec<&[f32]> = inputs
                .iter()
                .flat_map(|m| (0..m.channels).map(move |c| (m, c)))
                .flat_map(|(m, c)| (0..self.k).map(move |ky| &m.row(y as isize + ky as isize - pad as isize, c)[m.margin - pad..]))
                .collect();
            for block in 0..self.cout.div_ceil(BLOCK) {
                let weights = &self.weights[block * self.cin * self.k * self.k..(block + 1) * self.cin * self.k * self.k];
                let channels = (self.cout - block * BLOCK).min(BLOCK);
                let outs: Vec<usize> = (0..channels).map(|j| (block * BLOCK + j) * out_stride + out_margin).collect();
                conv_row(&taps, weights, &self.bias[block], self.k, cols, act, out_row, &outs);
            }
        });
        out
    }
}

/// One output row of one block of output channels, on the fastest kernel this CPU has.
#[allow(clippy::too_many_arguments)]
fn conv_row(
    taps: &[&[f32]],
    weights: &[[f32; BLOCK]],
    bias: &[f32; BLOCK],
    k: usize,
    cols: usize,
    act: Option<Activation>,
    out: &mut [f32],
    outs: &[usize],
) {
    // Every tap row must hold a whole vector past the last column the kernel reads.
    let needed = cols.div_ceil(LANES) * LANES + k - 1;
    assert!(taps.iter().all(|r| r.len() >= needed) && weights.len() == taps.len() * k && outs.iter().all(|&o| o + cols <= out.len()));
    match Simd::best() {
        // SAFETY: the CPU has the kernel's instructions, and the lengths it reads were checked.
        #[cfg(target_arch = "x86_64")]
        Simd::Avx512 => unsafe { conv_row_avx512(taps, weights, bias, k, cols, act, out, outs) },
        #[cfg(target_arch = "x86_64")]
        Simd::Avx2 => unsafe { conv_row_avx2(taps, weights, bias, k, cols, act, out, outs) },
        Simd::Portable => conv_row_portable(taps, weights, bias, k, cols, act, out, outs),
    }
}

/// The AVX-512 kernel: per 16 pixels, 16 accumulators (one per pixel, each a vector over the
/// block's 16 channels) take broadcast pixel x weight vector for every tap, then bias and
/// activation; 16 registers of accumulators, one weight load per tap.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f,fma")]
#[allow(clippy::too_many_arguments)]
unsafe fn conv_row_avx512(
    taps: &[&[f32]],
    weights: &[[f32; BLOCK]],
    bias: &[f32; BLOCK],
    k: usize,
    cols: usize,
    act: Option<Activation>,
    out: &mut [f32],
    outs: &[usize],
) {
    use std::arch::x86_64::*;
    for x0 in (0..cols).step_by(LANES) {
        let b = _mm512_loadu_ps(bias.as_ptr());
        let mut acc = [b; LANES];
        for (t, row) in taps.iter().enumerate() {
            let row = row.as_ptr().add(x0);
            for kx in 0..k {
                let w = _mm512_loadu_ps(weights.get_unchecked(t * k + kx).as_ptr());
                let p = row.add(kx);
                for (l, a) in acc.iter_mut().enumerate() {
                    *a = _mm512_fmadd_ps(_mm512_set1_ps(*p.add(l)), w, *a);
                }
            }
        }
        let mut tile = [[0.0f32; BLOCK]; LANES];
        for (t, a) in tile.iter_mut().zip(&acc) {
            _mm512_storeu_ps(t.as_mut_ptr(), *a);
        }
        store(&mut tile, act, x0, cols, out, outs, true);
    }
}

/// The AVX2 kernel (most AMD and many Intel CPUs): the AVX-512 one's with 16 registers of 8
/// lanes, so per 4 pixels (4 divides the 16 the rows are padded to): 8 accumulators (each
/// pixel's 16 channels in two vectors), two weight loads and four broadcasts per tap.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
#[allow(clippy::too_many_arguments)]
unsafe fn conv_row_avx2(
    taps: &[&[f32]],
    weights: &[[f32; BLOCK]],
    bias: &[f32; BLOCK],
    k: usize,
    cols: usize,
    act: Option<Activation>,
    out: &mut [f32],
    outs: &[usize],
) {
    use std::arch::x86_64::*;
    const PIXELS: usize = 4;
    let b = [_mm256_loadu_ps(bias.as_ptr()), _mm256_loadu_ps(bias.as_ptr().add(8))];
    for x0 in (0..cols).step_by(PIXELS) {
        let mut acc = [b; PIXELS];
        for (t, row) in taps.iter().enumerate() {
            let row = row.as_ptr().add(x0);
            for kx in 0..k {
                let w = weights.get_unchecked(t * k + kx).as_ptr();
                let (w0, w1) = (_mm256_loadu_ps(w), _mm256_loadu_ps(w.add(8)));
                let p = row.add(kx);
                for (l, [a0, a1]) in acc.iter_mut().enumerate() {
                    let v = _mm256_set1_ps(*p.add(l));
                    *a0 = _mm256_fmadd_ps(v, w0, *a0);
                    *a1 = _mm256_fmadd_ps(v, w1, *a1);
                }
            }
        }
        let mut tile = [[0.0f32; BLOCK]; PIXELS];
        for (t, [a0, a1]) in tile.iter_mut().zip(&acc) {
            _mm256_storeu_ps(t.as_mut_ptr(), *a0);
            _mm256_storeu_ps(t.as_mut_ptr().add(8), *a1);
        }
        store(&mut tile, act, x0, cols, out, outs, true);
    }
}

/// The same computation in portable Rust, for CPUs without AVX2 (autovectorised).
#[multiversion(targets("x86_64+avx2+fma"))]
#[allow(clippy::too_many_arguments)]
fn conv_row_portable(
    taps: &[&[f32]],
    weights: &[[f32; BLOCK]],
    bias: &[f32; BLOCK],
    k: usize,
    cols: usize,
    act: Option<Activation>,
    out: &mut [f32],
    outs: &[usize],
) {
    let fma = multiversion::target::target_cfg_f!(target_feature = "fma");
    for x0 in (0..cols).step_by(LANES) {
        let mut acc = [*bias; LANES];
        for (t, row) in taps.iter().enumerate() {
            for kx in 0..k {
                let w = &weights[t * k + kx];
                for (a, &p) in acc.iter_mut().zip(&row[x0 + kx..x0 + kx + LANES]) {
                    for (a, &w) in a.iter_mut().zip(w) {
                        *a = madd(p, w, *a, fma);
                    }
                }
            }
        }
        store(&mut acc, act, x0, cols, out, outs, fma);
    }
}

/// Activation (over the whole tile: one vectorised loop), then the valid pixels of a tile
/// `[pixel][channel]` into each channel's row.
#[inline(always)]
fn store<const PIXELS: usize>(
    tile: &mut [[f32; BLOCK]; PIXELS],
    act: Option<Activation>,
    x0: usize,
    cols: usize,
    out: &mut [f32],
    outs: &[usize],
    fma: bool,
) {
    let values = tile.as_flattened_mut();
    match act {
        Some(Activation::Sigmoid) => values.iter_mut().for_each(|v| *v = sigmoid(*v, fma)),
        Some(Activation::Relu) => values.iter_mut().for_each(|v| *v = v.max(0.0)),
        None => {}
    }
    for (l, px) in tile[..(cols - x0).min(PIXELS)].iter().enumerate() {
        for (&v, &o) in px.iter().zip(outs) {
            out[o + x0 + l] = v;
        }
    }
}

/// 2x2 max pooling with stride 2 (odd edges dropped, as burn's and PyTorch's).
pub(super) fn max_pool(input: &Maps, margin: usize) -> Maps {
    let mut out = Maps::zeros(input.channels, input.rows / 2, input.cols / 2, margin);
    let (stride, m, cols) = (out.stride, out.margin, out.cols);
    out.interior_rows_mut().for_each(|(y, row)| {
        for c in 0..input.channels {
            let (a, b) = (input.row(2 * y as isize, c), input.row(2 * y as isize + 1, c));
            let im = input.margin;
            for x in 0..cols {
                row[c * stride + m + x] = a[im + 2 * x].max(a[im + 2 * x + 1]).max(b[im + 2 * x]).max(b[im + 2 * x + 1]);
            }
        }
    });
    out
}

/// For each of `n_out` positions resized from `n_in`, the two source positions and the weight
/// of the second (bilinear, align_corners = false, as burn-flex and PyTorch sample: source =
/// (out + 0.5) * in / out - 0.5, clamped at 0).
pub(super) fn bilinear_taps(n_in: usize, n_out: usize) -> Vec<(usize, usize, f32)> {
    let ratio = n_in as f64 / n_out as f64;
    (0..n_out)
        .map(|o| {
            let src = (o as f64 + 0.5) * ratio - 0.5;
            let low = src.floor().max(0.0) as usize;
            (low, (low + 1).min(n_in - 1), (src - low as f64).max(0.0) as f32)
        })
        .collect()
}

/// Bilinear resizing of `input` to `rows x cols` (see [`bilinear_taps`]).
fn upsample(input: &Maps, rows: usize, cols: usize) -> Maps {
    let (ys, xs) = (bilinear_taps(input.rows, rows), bilinear_taps(input.cols, cols));
    let mut out = Maps::zeros(input.channels, rows, cols, 0);
    let stride = out.stride;
    out.interior_rows_mut().for_each(|(y, row)| {
        let (y0, y1, wy) = ys[y];
        for c in 0..input.channels {
            let (a, b) = (&input.row(y0 as isize, c)[input.margin..], &input.row(y1 as isize, c)[input.margin..]);
            for (x, &(x0, x1, wx)) in xs.iter().enumerate() {
                row[c * stride + x] = a[x0] * (1.0 - wx) * (1.0 - wy) + a[x1] * wx * (1.0 - wy) + b[x0] * (1.0 - wx) * wy + b[x1] * wx * wy;
            }
        }
    });
    out
}

/// The network's weights, laid out for the plain-Rust passes.
#[derive(Debug, Clone)]
pub struct CpuNet {
    pub(super) full_5x5: Conv,
    pub(super) full_3x3: Conv,
    pub(super) coarse_3x3_a: Conv,
    pub(super) coarse_3x3_b: Conv,
    pub(super) mix_1x1: Conv,
    pub(super) out_1x1: Conv,
    pub(super) act: Activation,
}

/// Every layer's output of one forward pass, kept for the backward pass (`backward.rs`).
#[derive(Debug)]
pub struct ForwardPass {
    pub(super) x: Maps,
    pub(super) full_5x5: Maps,
    pub(super) full: Maps,
    pub(super) pooled: Maps,
    pub(super) coarse_a: Maps,
    pub(super) coarse: Maps,
    pub(super) up: Maps,
    pub(super) mixed: Maps,
    /// The costs, row-major.
    pub cost: Vec<f32>,
}

impl CpuNet {
    pub fn new(net: &MsFcn) -> CpuNet {
        CpuNet {
            full_5x5: Conv::from_burn(&net.full_5x5),
            full_3x3: Conv::from_burn(&net.full_3x3),
            coarse_3x3_a: Conv::from_burn(&net.coarse_3x3_a),
            coarse_3x3_b: Conv::from_burn(&net.coarse_3x3_b),
            mix_1x1: Conv::from_burn(&net.mix_1x1),
            out_1x1: Conv::from_burn(&net.out_1x1),
            act: net.activation,
        }
    }

    /// Normalised features, channel-major `[channels][rows * cols]` -> costs `[rows * cols]`,
    /// as [`MsFcn::forward`] computes them; `base`, a logit per cell added to the network's
    /// before the output sigmoid (a residual model's prior, [`super::ResidualPrior`]).
    pub fn forward(&self, input: &[f32], base: Option<&[f32]>, rows: usize, cols: usize) -> Vec<f32> {
        self.forward_pass(input, base, rows, cols).cost
    }

    /// The forward pass, keeping every layer's output for [`CpuNet::backward`] (which needs
    /// nothing of `base`: dc/dz is c (1 - c) whatever was added to z).
    pub fn forward_pass(&self, input: &[f32], base: Option<&[f32]>, rows: usize, cols: usize) -> ForwardPass {
        let channels = self.full_5x5.cin;
        assert_eq!(input.len(), channels * rows * cols, "input of {channels} channels of {rows}x{cols}");
        assert!(base.is_none_or(|b| b.len() == rows * cols), "one base logit per cell of {rows}x{cols}");
        let mut x = Maps::zeros(channels, rows, cols, self.full_5x5.k / 2);
        let (stride, m) = (x.stride, x.margin);
        x.interior_rows_mut().for_each(|(y, row)| {
            for c in 0..channels {
                row[c * stride + m..c * stride + m + cols].copy_from_slice(&input[(c * rows + y) * cols..(c * rows + y + 1) * cols]);
            }
        });
        let full_5x5 = self.full_5x5.forward(&[&x], Some(self.act), self.full_3x3.k / 2);
        let full = self.full_3x3.forward(&[&full_5x5], Some(self.act), 0);
        let pooled = max_pool(&full, self.coarse_3x3_a.k / 2);
        let coarse_a = self.coarse_3x3_a.forward(&[&pooled], Some(self.act), self.coarse_3x3_b.k / 2);
        let coarse = self.coarse_3x3_b.forward(&[&coarse_a], Some(self.act), 0);
        let up = upsample(&coarse, rows, cols);
        let mixed = self.mix_1x1.forward(&[&full, &up], Some(self.act), 0);
        // Without a base the sigmoid runs in the convolution's vectorised store; with one, after
        // the base is added.
        let out = self.out_1x1.forward(&[&mixed], base.is_none().then_some(Activation::Sigmoid), 0);
        let cost = (0..rows * cols)
            .map(|k| {
                let v = out.get(k / cols, 0, k % cols);
                base.map_or(v, |base| sigmoid(v + base[k], false))
            })
            .collect();
        ForwardPass { x, full_5x5, full, pooled, coarse_a, coarse, up, mixed, cost }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::MsFcnConfig;
    use burn::tensor::{Distribution, Tensor};

    /// The plain-Rust pass against burn's on random weights and inputs, at sizes that are not
    /// multiples of the vector width, the pooling or each other.
    #[test]
    fn the_forward_pass_equals_burns() {
        let device = crate::device();
        for (activation, rows, cols) in [(Activation::Sigmoid, 37, 53), (Activation::Relu, 64, 17), (Activation::Sigmoid, 200, 200)] {
            let net = MsFcnConfig { activation, ..Default::default() }.init(&device);
            let x = Tensor::<4>::random([1, crate::grid::CHANNELS.len(), rows, cols], Distribution::Normal(0.0, 1.5), &device);
            let input = x.clone().into_data().try_to_vec::<f32>().unwrap();
            let expected = net.forward(x).into_data().try_to_vec::<f32>().unwrap();
            let ours = CpuNet::new(&net).forward(&input, None, rows, cols);
            let worst = ours.iter().zip(&expected).map(|(a, b)| (a - b).abs()).fold(0.0, f32::max);
            assert!(worst < 1e-5, "{activation:?} {rows}x{cols}: differs by {worst}");
        }
    }

    /// Each kernel this CPU has against the portable one.
    #[test]
    fn every_kernel_computes_the_same_row() {
        let (k, cols, cin) = (3usize, 37usize, 5usize);
        let len = cols.div_ceil(LANES) * LANES + k - 1;
        let rows: Vec<Vec<f32>> = (0..cin * k).map(|t| (0..len).map(|x| ((t * 31 + x * 7) % 13) as f32 / 6.5 - 1.0).collect()).collect();
        let taps: Vec<&[f32]> = rows.iter().map(|r| r.as_slice()).collect();
        let weights: Vec<[f32; BLOCK]> =
            (0..cin * k * k).map(|i| std::array::from_fn(|co| ((i * 17 + co * 5) % 11) as f32 / 11.0 - 0.5)).collect();
        let bias: [f32; BLOCK] = std::array::from_fn(|co| co as f32 * 0.01);
        let outs: Vec<usize> = (0..BLOCK).map(|co| co * cols).collect();
        type Kernel = unsafe fn(&[&[f32]], &[[f32; BLOCK]], &[f32; BLOCK], usize, usize, Option<Activation>, &mut [f32], &[usize]);
        let kernels = std::iter::once(("dispatched".to_string(), conv_row as Kernel)).chain(Simd::available().map(|simd| {
            let kernel: Kernel = match simd {
                #[cfg(target_arch = "x86_64")]
                Simd::Avx512 => conv_row_avx512,
                #[cfg(target_arch = "x86_64")]
                Simd::Avx2 => conv_row_avx2,
                Simd::Portable => conv_row_portable,
            };
            (format!("{simd:?}"), kernel)
        }));
        let kernels: Vec<(String, Kernel)> = kernels.collect();
        for act in [Some(Activation::Sigmoid), Some(Activation::Relu), None] {
            let mut want = vec![0.0; BLOCK * cols];
            conv_row_portable(&taps, &weights, &bias, k, cols, act, &mut want, &outs);
            for (name, kernel) in &kernels {
                let mut got = vec![0.0; BLOCK * cols];
                // SAFETY: only the kernels this CPU has, on rows as long as `conv_row` requires.
                unsafe { kernel(&taps, &weights, &bias, k, cols, act, &mut got, &outs) };
                let worst = got.iter().zip(&want).map(|(x, y)| (x - y).abs()).fold(0.0, f32::max);
                assert!(worst < 1e-6, "{name} {act:?}: {worst}");
            }
        }
    }

    #[test]
    fn pooling_and_upsampling_follow_pytorch() {
        let mut m = Maps::zeros(1, 3, 5, 1);
        for y in 0..3 {
            for x in 0..5 {
                let i = ((y + 1) * m.channels) * m.stride + 1 + x;
                m.data[i] = (y * 5 + x) as f32;
            }
        }
        let p = max_pool(&m, 0);
        assert_eq!((p.rows, p.cols, p.get(0, 0, 0), p.get(0, 0, 1)), (1, 2, 6.0, 8.0), "the odd row and column are dropped");
        // 1x2 -> 2x4, align_corners false: x sources -0.25 (clamped), 0.25, 0.75, 1.25 (clamped).
        let up = upsample(&p, 2, 4);
        let row: Vec<f32> = (0..4).map(|x| up.get(1, 0, x)).collect();
        assert_eq!(row, [6.0, 6.5, 7.5, 8.0]);
    }
}
