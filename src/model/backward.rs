//! The MS-FCN's backward pass in plain Rust, for training on the CPU: from dL/dc of every cell
//! to dL/dw of every weight, through the layer outputs [`CpuNet::forward_pass`] kept. Equal to
//! burn autodiff's gradients (to 1e-4, tested) and about ten times faster than burn-flex's
//! (`cargo bench --bench train_step`; decision 7).
//!
//! - the gradient into a convolution's input is itself a 'same' convolution of the output's
//!   gradient (kernel turned, channels swapped: [`Conv::transposed`]), so it runs on the
//!   forward pass's kernel;
//! - the weight gradient dW[co][ci][ky][kx] = sum over pixels of dz[co] x in[ci] shifted by
//!   the tap: per output row, the row's dz is laid out pixel-major (one vector over 16 output
//!   channels per pixel) and 16 taps at a time accumulate broadcast input x that vector in
//!   registers, the same shape as the forward kernel; bands of rows run in parallel and
//!   their sums are added in order;
//! - max pooling sends each gradient to the input that was the maximum, bilinear upsampling
//!   sends it back with the weights it read with.

use super::cpu::{bilinear_taps, Conv, CpuNet, ForwardPass, Maps, Simd, BLOCK};
use super::Activation;
use crate::fastmath::madd;
use multiversion::multiversion;
use rayon::prelude::*;

/// Taps whose weight gradients one pass over a row accumulates in registers.
const GROUP: usize = 16;

/// Rows per band of the weight gradient's parallel sum. Fixed, so that the partial sums and
/// the order they are added in, and so a training run's weights, are the same whatever the
/// thread count and scheduling (a work-stealing fold made two runs of one command part after a
/// few epochs).
const BAND: usize = 32;

/// dL/dweight (`[cout][cin][ky][kx]`, as burn holds the weight) and dL/dbias of one
/// convolution.
#[derive(Debug, Clone, PartialEq)]
pub struct ConvGradient {
    pub weight: Vec<f32>,
    pub bias: Vec<f32>,
}

/// The gradient of a loss with respect to every weight of the network.
#[derive(Debug, Clone, PartialEq)]
pub struct NetGradients {
    pub full_5x5: ConvGradient,
    pub full_3x3: ConvGradient,
    pub coarse_3x3_a: ConvGradient,
    pub coarse_3x3_b: ConvGradient,
    pub mix_1x1: ConvGradient,
    pub out_1x1: ConvGradient,
}

impl ConvGradient {
    fn zeros(conv: &Conv) -> ConvGradient {
        ConvGradient { weight: vec![0.0; conv.cout * conv.cin * conv.k * conv.k], bias: vec![0.0; conv.cout] }
    }
}

impl NetGradients {
    /// Zero gradients shaped like `net`'s weights, to add samples' gradients into.
    pub fn zeros(net: &CpuNet) -> NetGradients {
        NetGradients {
            full_5x5: ConvGradient::zeros(&net.full_5x5),
            full_3x3: ConvGradient::zeros(&net.full_3x3),
            coarse_3x3_a: ConvGradient::zeros(&net.coarse_3x3_a),
            coarse_3x3_b: ConvGradient::zeros(&net.coarse_3x3_b),
            mix_1x1: ConvGradient::zeros(&net.mix_1x1),
            out_1x1: ConvGradient::zeros(&net.out_1x1),
        }
    }

    /// Adds `weight` times the gradient of the L2-SP term |theta - theta_0|^2 (`net`'s weights
    /// theta, `start`'s theta_0: 2 (theta - theta_0) each, biases too) and returns `weight`
    /// times the term.
    pub fn add_l2sp(&mut self, net: &CpuNet, start: &CpuNet, weight: f32) -> f32 {
        let layers = [
            (&mut self.full_5x5, &net.full_5x5, &start.full_5x5),
            (&mut self.full_3x3, &net.full_3x3, &start.full_3x3),
            (&mut self.coarse_3x3_a, &net.coarse_3x3_a, &start.coarse_3x3_a),
            (&mut self.coarse_3x3_b, &net.coarse_3x3_b, &start.coarse_3x3_b),
            (&mut self.mix_1x1, &net.mix_1x1, &start.mix_1x1),
            (&mut self.out_1x1, &net.out_1x1, &start.out_1x1),
        ];
        let mut term = 0.0f64;
        for (grad, conv, conv0) in layers {
            let pairs = grad.weight.iter_mut().zip(conv.dense_weights().iter().zip(conv0.dense_weights()));
            let bias = grad.bias.iter_mut().zip(conv.dense_bias().zip(conv0.dense_bias()));
            for (g, (w, w0)) in pairs.map(|(g, (w, w0))| (g, (*w, *w0))).chain(bias) {
                let d = w - w0;
                *g += 2.0 * weight * d;
                term += f64::from(d * d);
            }
        }
        weight * term as f32
    }

    /// Adds `other`'s gradients to these, weight by weight.
    pub fn add(&mut self, other: &NetGradients) {
        let pairs = [
            (&mut self.full_5x5, &other.full_5x5),
            (&mut self.full_3x3, &other.full_3x3),
            (&mut self.coarse_3x3_a, &other.coarse_3x3_a),
            (&mut self.coarse_3x3_b, &other.coarse_3x3_b),
            (&mut self.mix_1x1, &other.mix_1x1),
            (&mut self.out_1x1, &other.out_1x1),
        ];
        for (sum, g) in pairs {
            sum.weight.iter_mut().zip(&g.weight).for_each(|(s, v)| *s += v);
            sum.bias.iter_mut().zip(&g.bias).for_each(|(s, v)| *s += v);
        }
    }
}

impl CpuNet {
    /// Adds to `grads` the gradient of a loss L with respect to every weight, given dL/dc of
    /// every cell (`dcost`, row-major) at the costs of `pass`.
    pub fn backward(&self, pass: &ForwardPass, dcost: &[f32], grads: &mut NetGradients) {
        let (rows, cols) = (pass.full.rows, pass.full.cols);
        assert_eq!(dcost.len(), rows * cols, "one gradient per cell of {rows}x{cols}");
        // The output sigmoid: dc/dz = c (1 - c).
        let mut dz_out = Maps::zeros(1, rows, cols, 0);
        dz_out.interior_rows_mut().for_each(|(y, row)| {
            for (x, d) in row[..cols].iter_mut().enumerate() {
                let c = pass.cost[y * cols + x];
                *d = dcost[y * cols + x] * c * (1.0 - c);
            }
        });
        weight_gradient(&[&pass.mixed], &dz_out, self.out_1x1.k, &mut grads.out_1x1);
        let dmixed = self.out_1x1.transposed().forward(&[&dz_out], None, 0);

        let dz_mix = through_activation(&dmixed, &pass.mixed, self.act, 0);
        weight_gradient(&[&pass.full, &pass.up], &dz_mix, self.mix_1x1.k, &mut grads.mix_1x1);
        // The gradients of the two concatenated inputs: `full` in the first channels, `up`
        // after them; the pooled branch's gradient is added to the first part below.
        let mut dconcat = self.mix_1x1.transposed().forward(&[&dz_mix], None, 0);

        let dcoarse = upsample_backward(&dconcat, pass.full.channels, &pass.coarse);
        let dz_b = through_activation(&dcoarse, &pass.coarse, self.act, self.coarse_3x3_b.k / 2);
        weight_gradient(&[&pass.coarse_a], &dz_b, self.coarse_3x3_b.k, &mut grads.coarse_3x3_b);
        let dcoarse_a = self.coarse_3x3_b.transposed().forward(&[&dz_b], None, 0);
        let dz_a = through_activation(&dcoarse_a, &pass.coarse_a, self.act, self.coarse_3x3_a.k / 2);
        weight_gradient(&[&pass.pooled], &dz_a, self.coarse_3x3_a.k, &mut grads.coarse_3x3_a);
        let dpooled = self.coarse_3x3_a.transposed().forward(&[&dz_a], None, 0);
        add_max_pool_backward(&mut dconcat, &pass.full, &pass.pooled, &dpooled);

        let dz_3x3 = through_activation(&dconcat, &pass.full, self.act, self.full_3x3.k / 2);
        weight_gradient(&[&pass.full_5x5], &dz_3x3, self.full_3x3.k, &mut grads.full_3x3);
        let dfull_5x5 = self.full_3x3.transposed().forward(&[&dz_3x3], None, 0);
        let dz_5x5 = through_activation(&dfull_5x5, &pass.full_5x5, self.act, 0);
        weight_gradient(&[&pass.x], &dz_5x5, self.full_5x5.k, &mut grads.full_5x5);
    }
}

/// dL/dz = dL/dy x act'(z) for the layer output `y = act(z)`, from dL/dy in the first
/// `y.channels` channels of `grad`; into new maps with `margin` (for the next convolution).
fn through_activation(grad: &Maps, y: &Maps, act: Activation, margin: usize) -> Maps {
    let mut out = Maps::zeros(y.channels, y.rows, y.cols, margin);
    let (stride, cols) = (out.stride, out.cols);
    out.interior_rows_mut().for_each(|(r, row)| {
        for c in 0..y.channels {
            let g = &grad.row(r as isize, c)[grad.margin..grad.margin + cols];
            let v = &y.row(r as isize, c)[y.margin..y.margin + cols];
            let o = &mut row[c * stride + margin..c * stride + margin + cols];
            match act {
                Activation::Sigmoid => o.iter_mut().zip(g.iter().zip(v)).for_each(|(o, (g, v))| *o = g * v * (1.0 - v)),
                Activation::Relu => o.iter_mut().zip(g.iter().zip(v)).for_each(|(o, (g, v))| *o = if *v > 0.0 { *g } else { 0.0 }),
            }
        }
    });
    out
}

/// The transpose of bilinear upsampling: the gradient of the coarse maps (shaped like
/// `coarse`) from that of the upsampled ones, in the channels of `grad` from `first` on.
fn upsample_backward(grad: &Maps, first: usize, coarse: &Maps) -> Maps {
    let (rows, cols) = (grad.rows, grad.cols);
    let (ys, xs) = (bilinear_taps(coarse.rows, rows), bilinear_taps(coarse.cols, cols));
    // For each coarse row, the fine rows that read it and with what weight.
    let mut readers: Vec<Vec<(usize, f32)>> = vec![Vec::new(); coarse.rows];
    for (y, &(y0, y1, wy)) in ys.iter().enumerate() {
        readers[y0].push((y, 1.0 - wy));
        readers[y1].push((y, wy));
    }
    let mut out = Maps::zeros(coarse.channels, coarse.rows, coarse.cols, 0);
    let stride = out.stride;
    out.interior_rows_mut().for_each(|(r, row)| {
        for c in 0..coarse.channels {
            let dst = &mut row[c * stride..c * stride + coarse.cols];
            for &(y, wy) in &readers[r] {
                let g = &grad.row(y as isize, first + c)[grad.margin..grad.margin + cols];
                for (&(x0, x1, wx), &g) in xs.iter().zip(g) {
                    dst[x0] += g * wy * (1.0 - wx);
                    dst[x1] += g * wy * wx;
                }
            }
        }
    });
    out
}

/// Adds the gradient through 2x2 max pooling to the first `full.channels` channels of `dst`
/// (shaped like `full`): each pooled cell's gradient goes to the first of its four inputs
/// that holds the maximum.
fn add_max_pool_backward(dst: &mut Maps, full: &Maps, pooled: &Maps, dpooled: &Maps) {
    let (stride, m) = (dst.stride, dst.margin);
    dst.interior_rows_mut().for_each(|(y, row)| {
        let py = y / 2;
        if py >= pooled.rows {
            return; // the odd last row is dropped by the pooling
        }
        for c in 0..full.channels {
            let (a, b) = (full.row(2 * py as isize, c), full.row(2 * py as isize + 1, c));
            let (p, dp) = (&pooled.row(py as isize, c)[pooled.margin..], &dpooled.row(py as isize, c)[dpooled.margin..]);
            let fm = full.margin;
            for px in 0..pooled.cols {
                let candidates = [(0, 2 * px, a), (0, 2 * px + 1, a), (1, 2 * px, b), (1, 2 * px + 1, b)];
                let (dy, x, _) = candidates.into_iter().find(|&(_, x, r)| r[fm + x] == p[px]).expect("the maximum is one of its inputs");
                if 2 * py + dy == y {
                    row[c * stride + m + x] += dp[px];
                }
            }
        }
    });
}

/// Adds dL/dw and dL/db of a 'same' convolution with `k`x`k` kernels to `grad`, from its
/// inputs (concatenated along channels, margins at least k/2) and dL/dz of its outputs.
fn weight_gradient(inputs: &[&Maps], dz: &Maps, k: usize, grad: &mut ConvGradient) {
    let cin: usize = inputs.iter().map(|m| m.channels).sum();
    let (cout, rows, cols, pad, kk) = (dz.channels, dz.rows, dz.cols, k / 2, k * k);
    let blocks = cout.div_ceil(BLOCK);
    let taps = cin * kk;
    debug_assert_eq!(grad.weight.len(), cout * taps);
    type Sums = (Vec<[f32; BLOCK]>, Vec<[f32; BLOCK]>);
    let zero = || -> Sums { (vec![[0.0f32; BLOCK]; blocks * taps], vec![[0.0f32; BLOCK]; blocks]) };
    let add_row = |(mut w, mut b): Sums, y: usize| -> Sums {
        // Per tap (input channel, ky, kx), the input row it reads, from column 0 on.
        let sources: Vec<&[f32]> = inputs
            .iter()
            .flat_map(|m| (0..m.channels).map(move |c| (m, c)))
            .flat_map(|(m, c)| (0..k).map(move |ky| (m, m.row(y as isize + ky as isize - pad as isize, c))))
            .flat_map(|(m, row)| (0..k).map(move |kx| &row[m.margin - pad + kx..m.margin - pad + kx + cols]))
            .collect();
        let mut dz_t = vec![[0.0f32; BLOCK]; cols];
        for block in 0..blocks {
            for j in 0..BLOCK {
                let co = block * BLOCK + j;
                if co < cout {
                    let row = &dz.row(y as isize, co)[dz.margin..dz.margin + cols];
                    dz_t.iter_mut().zip(row).for_each(|(px, &v)| px[j] = v);
                } else {
                    dz_t.iter_mut().for_each(|px| px[j] = 0.0);
                }
            }
            for (g, chunk) in sources.chunks(GROUP).enumerate() {
                let at = block * taps + g * GROUP;
                weight_gradient_row(&dz_t, chunk, &mut w[at..at + chunk.len()]);
            }
            for px in &dz_t {
                b[block].iter_mut().zip(px).for_each(|(b, v)| *b += v);
            }
        }
        (w, b)
    };
    let bands: Vec<Sums> =
        (0..rows.div_ceil(BAND)).into_par_iter().map(|band| (band * BAND..rows.min((band + 1) * BAND)).fold(zero(), add_row)).collect();
    let (w, b) = bands
        .into_iter()
        .reduce(|(mut w, mut b), (w2, b2)| {
            w.iter_mut().flatten().zip(w2.iter().flatten()).for_each(|(a, v)| *a += v);
            b.iter_mut().flatten().zip(b2.iter().flatten()).for_each(|(a, v)| *a += v);
            (w, b)
        })
        .unwrap_or_else(zero);
    for co in 0..cout {
        let (block, j) = (co / BLOCK, co % BLOCK);
        grad.bias[co] += b[block][j];
        for t in 0..taps {
            grad.weight[co * taps + t] += w[block * taps + t][j];
        }
    }
}

/// acc[t] += sum over pixels x of dz_t[x] * sources[t][x], for up to [`GROUP`] taps, on the
/// fastest kernel this CPU has.
fn weight_gradient_row(dz_t: &[[f32; BLOCK]], sources: &[&[f32]], acc: &mut [[f32; BLOCK]]) {
    assert!(sources.len() <= GROUP && acc.len() == sources.len() && sources.iter().all(|s| s.len() >= dz_t.len()));
    match Simd::best() {
        // SAFETY: the CPU has the kernel's instructions, and every source holds a value per pixel.
        #[cfg(target_arch = "x86_64")]
        Simd::Avx512 => unsafe { weight_gradient_row_avx512(dz_t, sources, acc) },
        #[cfg(target_arch = "x86_64")]
        Simd::Avx2 => unsafe { weight_gradient_row_avx2(dz_t, sources, acc) },
        Simd::Portable => weight_gradient_row_portable(dz_t, sources, acc),
    }
}

/// The AVX-512 kernel: [`GROUP`] accumulators (one per tap, a vector over 16 output channels)
/// take broadcast input x the pixel's gradient vector; a short group repeats its last tap and
/// drops those sums.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f,fma")]
unsafe fn weight_gradient_row_avx512(dz_t: &[[f32; BLOCK]], sources: &[&[f32]], acc: &mut [[f32; BLOCK]]) {
    use std::arch::x86_64::*;
    let n = sources.len();
    let ptrs: [*const f32; GROUP] = std::array::from_fn(|g| sources[g.min(n - 1)].as_ptr());
    let mut a = [_mm512_setzero_ps(); GROUP];
    for (x, d) in dz_t.iter().enumerate() {
        let d = _mm512_loadu_ps(d.as_ptr());
        for (a, p) in a.iter_mut().zip(&ptrs) {
            *a = _mm512_fmadd_ps(_mm512_set1_ps(*p.add(x)), d, *a);
        }
    }
    for (out, a) in acc.iter_mut().zip(&a) {
        _mm512_storeu_ps(out.as_mut_ptr(), _mm512_add_ps(_mm512_loadu_ps(out.as_ptr()), *a));
    }
}

/// The AVX2 kernel: the AVX-512 one's with 16 registers of 8 lanes, so 6 taps a pass over the
/// row (12 accumulators: each tap's 16 channels in two vectors); the same sums in the same
/// order, so training repeats bit for bit on either.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn weight_gradient_row_avx2(dz_t: &[[f32; BLOCK]], sources: &[&[f32]], acc: &mut [[f32; BLOCK]]) {
    use std::arch::x86_64::*;
    const TAPS: usize = 6;
    for (sources, acc) in sources.chunks(TAPS).zip(acc.chunks_mut(TAPS)) {
        let n = sources.len();
        let ptrs: [*const f32; TAPS] = std::array::from_fn(|g| sources[g.min(n - 1)].as_ptr());
        let mut a = [[_mm256_setzero_ps(); 2]; TAPS];
        for (x, d) in dz_t.iter().enumerate() {
            let (d0, d1) = (_mm256_loadu_ps(d.as_ptr()), _mm256_loadu_ps(d.as_ptr().add(8)));
            for ([a0, a1], p) in a.iter_mut().zip(&ptrs) {
                let v = _mm256_set1_ps(*p.add(x));
                *a0 = _mm256_fmadd_ps(v, d0, *a0);
                *a1 = _mm256_fmadd_ps(v, d1, *a1);
            }
        }
        for (out, [a0, a1]) in acc.iter_mut().zip(&a) {
            let o = out.as_mut_ptr();
            _mm256_storeu_ps(o, _mm256_add_ps(_mm256_loadu_ps(o), *a0));
            _mm256_storeu_ps(o.add(8), _mm256_add_ps(_mm256_loadu_ps(o.add(8)), *a1));
        }
    }
}

/// The same sums in portable Rust, for CPUs without AVX2 (autovectorised).
#[multiversion(targets("x86_64+avx2+fma"))]
fn weight_gradient_row_portable(dz_t: &[[f32; BLOCK]], sources: &[&[f32]], acc: &mut [[f32; BLOCK]]) {
    let fma = multiversion::target::target_cfg_f!(target_feature = "fma");
    for (out, src) in acc.iter_mut().zip(sources) {
        let mut a = [0.0f32; BLOCK];
        for (d, &s) in dz_t.iter().zip(*src) {
            for (a, &d) in a.iter_mut().zip(d) {
                *a = madd(s, d, *a, fma);
            }
        }
        out.iter_mut().zip(&a).for_each(|(o, a)| *o += a);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::{Activation, MsFcnConfig};
    use burn::optim::GradientsParams;
    use burn::tensor::activation::sigmoid;
    use burn::tensor::{Distribution, Tensor};

    fn worst_relative(ours: &[f32], theirs: &[f32]) -> f32 {
        let scale = theirs.iter().fold(0.0f32, |m, v| m.max(v.abs())).max(1e-12);
        ours.iter().zip(theirs).map(|(a, b)| (a - b).abs()).fold(0.0, f32::max) / scale
    }

    /// Every weight's gradient of loss = sum(c * g) against burn autodiff's, on random
    /// weights, inputs and g, at sizes that are not multiples of the vector width or of 2.
    #[test]
    fn the_backward_pass_equals_burn_autodiff() {
        let device = crate::device().autodiff();
        // The last case adds a base logit a cell (a residual model's prior), which the backward
        // pass never reads.
        for (seed, activation, rows, cols, with_base) in [
            (1, Activation::Sigmoid, 37, 53, false),
            (2, Activation::Relu, 30, 17, false),
            (3, Activation::Sigmoid, 200, 200, false),
            (8, Activation::Sigmoid, 41, 29, true),
        ] {
            device.seed(seed);
            let net = MsFcnConfig { activation, ..Default::default() }.init(&device);
            let x = Tensor::<4>::random([1, crate::grid::CHANNELS.len(), rows, cols], Distribution::Normal(0.0, 1.5), &device);
            let g = Tensor::<4>::random([1, 1, rows, cols], Distribution::Normal(0.0, 1.0), &device);
            let base = Tensor::<4>::random([1, 1, rows, cols], Distribution::Normal(0.0, 2.0), &device);
            let cost = if with_base { sigmoid(net.logits(x.clone()) + base.clone()) } else { net.forward(x.clone()) };
            let burn_grads = GradientsParams::from_grads((cost.clone() * g.clone()).sum().backward(), &net);

            let cpu = CpuNet::new(&net);
            let base = with_base.then(|| base.into_data().try_to_vec::<f32>().unwrap());
            let pass = cpu.forward_pass(&x.into_data().try_to_vec::<f32>().unwrap(), base.as_deref(), rows, cols);
            let burn_cost = cost.into_data().try_to_vec::<f32>().unwrap();
            let cost_diff = pass.cost.iter().zip(&burn_cost).map(|(a, b)| (a - b).abs()).fold(0.0, f32::max);
            assert!(cost_diff < 1e-5, "{activation:?} {rows}x{cols}: costs off by {cost_diff}");
            let mut ours = NetGradients::zeros(&cpu);
            cpu.backward(&pass, &g.into_data().try_to_vec::<f32>().unwrap(), &mut ours);
            for (name, conv, grad) in net.convolutions_with(&ours) {
                let weight = burn_grads.get::<4>(conv.weight.id).unwrap().into_data().try_to_vec::<f32>().unwrap();
                let bias = burn_grads.get::<1>(conv.bias.as_ref().unwrap().id).unwrap().into_data().try_to_vec::<f32>().unwrap();
                let (dw, db) = (worst_relative(&grad.weight, &weight), worst_relative(&grad.bias, &bias));
                assert!(dw < 1e-4 && db < 1e-4, "{activation:?} {rows}x{cols} {name}: weight off by {dw:e}, bias by {db:e} (relative)");
            }
        }
    }

    /// Training runs the network on the input window (grown by RECEPTIVE_RADIUS): its costs inside the
    /// window and its weight gradients for a loss that reads only the window's costs equal
    /// the whole grid's (both activations; windows at the grid's corner and inside it).
    #[test]
    fn a_window_grown_by_the_receptive_radius_trains_as_the_whole_grid() {
        use crate::grid::Window;
        let (rows, cols) = (120, 96);
        let device = crate::device();
        for (seed, activation, path) in
            [(5, Activation::Sigmoid, [50 * cols + 40, 70 * cols + 61]), (6, Activation::Relu, [3 * cols + 2, 20 * cols + 9])]
        {
            device.seed(seed);
            let cpu = CpuNet::new(&MsFcnConfig { activation, ..Default::default() }.init(&device));
            let input: Vec<f32> =
                Tensor::<4>::random([1, crate::grid::CHANNELS.len(), rows, cols], Distribution::Normal(0.0, 1.5), &device)
                    .into_data()
                    .try_to_vec()
                    .unwrap();
            let inner = Window::around(&path, rows, cols, 6);
            let dcost: Vec<f32> = (0..rows * cols).map(|k| if inner.contains(k) { ((k * 7919) % 13) as f32 - 6.0 } else { 0.0 }).collect();
            let full = cpu.forward_pass(&input, None, rows, cols);
            let mut expected = NetGradients::zeros(&cpu);
            cpu.backward(&full, &dcost, &mut expected);

            let window = crate::model::input_window(&inner);
            assert!(window.rows * window.cols < rows * cols / 2, "{window:?}");
            let cropped: Vec<f32> = input.chunks(rows * cols).flat_map(|c| window.crop(c)).collect();
            let pass = cpu.forward_pass(&cropped, None, window.rows, window.cols);
            let cost_diff = (0..rows * cols)
                .filter(|&k| inner.contains(k))
                .map(|k| (pass.cost[window.local(k)] - full.cost[k]).abs())
                .fold(0.0, f32::max);
            assert!(cost_diff < 1e-6, "{activation:?}: costs inside the window differ by {cost_diff}");
            let mut ours = NetGradients::zeros(&cpu);
            cpu.backward(&pass, &window.crop(&dcost), &mut ours);
            let layers =
                |g: &NetGradients| [&g.full_5x5, &g.full_3x3, &g.coarse_3x3_a, &g.coarse_3x3_b, &g.mix_1x1, &g.out_1x1].map(|l| l.clone());
            for (a, b) in layers(&ours).iter().zip(layers(&expected)) {
                let (dw, db) = (worst_relative(&a.weight, &b.weight), worst_relative(&a.bias, &b.bias));
                assert!(dw < 1e-4 && db < 1e-4, "{activation:?}: weight gradients off by {dw:e}, bias by {db:e}");
            }
        }
    }

    /// The gradients are the same to the bit whatever the thread count, so that one training
    /// command repeats its run exactly.
    #[test]
    fn gradients_do_not_depend_on_the_thread_count() {
        let device = crate::device();
        device.seed(7);
        let cpu = CpuNet::new(&MsFcnConfig::default().init(&device));
        let (rows, cols) = (90, 70);
        let input: Vec<f32> = Tensor::<4>::random([1, crate::grid::CHANNELS.len(), rows, cols], Distribution::Normal(0.0, 1.5), &device)
            .into_data()
            .try_to_vec()
            .unwrap();
        let dcost: Vec<f32> = (0..rows * cols).map(|k| ((k * 7919) % 13) as f32 - 6.0).collect();
        let pass = cpu.forward_pass(&input, None, rows, cols);
        let on_threads = |n| {
            rayon::ThreadPoolBuilder::new().num_threads(n).build().unwrap().install(|| {
                let mut grads = NetGradients::zeros(&cpu);
                cpu.backward(&pass, &dcost, &mut grads);
                grads
            })
        };
        let one = on_threads(1);
        for n in [2, 3, 8] {
            assert!(on_threads(n) == one, "the gradients on {n} threads differ from one thread's");
        }
    }

    /// Gradients add up: two backward passes into one accumulator are twice one.
    #[test]
    fn gradients_accumulate() {
        let device = crate::device();
        device.seed(4);
        let cpu = CpuNet::new(&MsFcnConfig::default().init(&device));
        let input: Vec<f32> = (0..crate::grid::CHANNELS.len() * 20 * 24).map(|i| ((i * 37) % 17) as f32 / 8.0 - 1.0).collect();
        let dcost: Vec<f32> = (0..20 * 24).map(|i| ((i * 13) % 7) as f32 - 3.0).collect();
        let pass = cpu.forward_pass(&input, None, 20, 24);
        let (mut once, mut twice) = (NetGradients::zeros(&cpu), NetGradients::zeros(&cpu));
        cpu.backward(&pass, &dcost, &mut once);
        cpu.backward(&pass, &dcost, &mut twice);
        cpu.backward(&pass, &dcost, &mut twice);
        assert!(once.full_5x5.weight.iter().any(|&v| v != 0.0));
        for (a, b) in once.full_5x5.weight.iter().zip(&twice.full_5x5.weight) {
            assert!((2.0 * a - b).abs() <= 1e-5 * b.abs().max(1.0));
        }
    }

    /// Each kernel this CPU has (AVX-512, AVX2) against the portable one, with a short group.
    #[test]
    fn every_weight_gradient_kernel_agrees() {
        let cols = 37;
        let dz_t: Vec<[f32; BLOCK]> = (0..cols).map(|x| std::array::from_fn(|j| ((x * 7 + j * 3) % 11) as f32 / 5.5 - 1.0)).collect();
        let rows: Vec<Vec<f32>> = (0..11).map(|t| (0..cols + 4).map(|x| ((t * 31 + x * 7) % 13) as f32 / 6.5 - 1.0).collect()).collect();
        let sources: Vec<&[f32]> = rows.iter().map(|r| r.as_slice()).collect();
        let mut want = vec![[1.0f32; BLOCK]; 11];
        weight_gradient_row_portable(&dz_t, &sources, &mut want);
        let expected: f32 = 1.0 + (0..cols).map(|x| dz_t[x][5] * rows[3][x]).sum::<f32>();
        assert!((want[3][5] - expected).abs() < 1e-4, "{} vs {expected}", want[3][5]);
        type Kernel = unsafe fn(&[[f32; BLOCK]], &[&[f32]], &mut [[f32; BLOCK]]);
        let kernels = std::iter::once(("dispatched".to_string(), weight_gradient_row as Kernel)).chain(Simd::available().map(|simd| {
            let kernel: Kernel = match simd {
                #[cfg(target_arch = "x86_64")]
                Simd::Avx512 => weight_gradient_row_avx512,
                #[cfg(target_arch = "x86_64")]
                Simd::Avx2 => weight_gradient_row_avx2,
                Simd::Portable => weight_gradient_row_portable,
            };
            (format!("{simd:?}"), kernel)
        }));
        for (name, kernel) in kernels {
            let mut got = vec![[1.0f32; BLOCK]; 11];
            // SAFETY: only the kernels this CPU has, on sources as long as the gradient row.
            unsafe { kernel(&dz_t, &sources, &mut got) };
            let worst = got.iter().flatten().zip(want.iter().flatten()).map(|(x, y)| (x - y).abs()).fold(0.0, f32::max);
            assert!(worst < 1e-4, "{name}: {worst}");
        }
    }
}
