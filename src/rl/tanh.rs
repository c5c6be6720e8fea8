//! tanh over a slice with libm's exact bits: four lanes at a time with AVX2 where the CPU has it.
//!
//! The hidden layers' tanh (libm's, through its `expm1`) was the largest single cost of the
//! cart-pole sweep's value fits. This is libm's algorithm (FreeBSD's `s_tanh.c` and
//! `s_expm1.c`, as the `libm` crate has them) with every operation the same IEEE operation in
//! the same order, run on four lanes at once: each lane takes every branch and keeps the one
//! its scalar twin would have taken. No fused multiply-adds, so the bits are libm's; a test
//! compares them over millions of arguments and every branch's edges.

/// `z[i] = libm::tanh(z[i])` for every element, bit for bit (a NaN stays a NaN).
pub fn tanh_in_place(z: &mut [f64]) {
    #[cfg(target_arch = "x86_64")]
    if std::is_x86_feature_detected!("avx2") {
        // SAFETY: this processor has AVX2, the one feature the lanes are compiled for.
        unsafe { avx2::tanh_in_place(z) };
        return;
    }
    #[cfg(all(target_arch = "wasm32", target_feature = "simd128"))]
    return simd128::tanh_in_place(z);
    #[allow(unreachable_code)]
    z.iter_mut().for_each(|v| *v = libm::tanh(*v));
}

/// A few f64 lanes and the operations libm's tanh is made of. Comparisons return masks (every
/// bit of a lane set or clear); the `bits_` and `int_` operations treat a lane's 64 bits as an
/// integer.
trait Lanes: Copy {
    /// Lanes in one value.
    const N: usize;
    /// The first `N` numbers of `x`.
    fn load(x: &[f64]) -> Self;
    /// Into the first `N` places of `x`.
    fn store(self, x: &mut [f64]);
    fn splat(x: f64) -> Self;
    fn splat_bits(b: u64) -> Self;
    fn add(self, o: Self) -> Self;
    fn sub(self, o: Self) -> Self;
    fn mul(self, o: Self) -> Self;
    fn div(self, o: Self) -> Self;
    fn lt(self, o: Self) -> Self;
    fn gt(self, o: Self) -> Self;
    fn eq(self, o: Self) -> Self;
    /// NaN lanes.
    fn unordered(self) -> Self;
    /// Rounded toward zero.
    fn trunc(self) -> Self;
    fn and(self, o: Self) -> Self;
    fn or(self, o: Self) -> Self;
    fn xor(self, o: Self) -> Self;
    /// `!self & o`.
    fn and_not(self, o: Self) -> Self;
    /// `yes` where `mask` is set, else `no`.
    fn pick(mask: Self, yes: Self, no: Self) -> Self;
    /// Signed 64-bit integer `self > o`.
    fn bits_gt(self, o: Self) -> Self;
    fn int_add(self, o: Self) -> Self;
    fn int_sub(self, o: Self) -> Self;
    /// Shifted left by 52 bits, into the exponent field.
    fn shl52(self) -> Self;
}

// libm's constants, by their bits (as its source gives them).
const LN2_HI: f64 = f64::from_bits(0x3fe6_2e42_fee0_0000);
const LN2_LO: f64 = f64::from_bits(0x3dea_39ef_3579_3c76);
const INVLN2: f64 = f64::from_bits(0x3ff7_1547_652b_82fe);
const Q1: f64 = f64::from_bits(0xbfa1_1111_1111_10f4);
const Q2: f64 = f64::from_bits(0x3f5a_01a0_19fe_5585);
const Q3: f64 = f64::from_bits(0xbf14_ce19_9eaa_dbb7);
const Q4: f64 = f64::from_bits(0x3ed0_cfca_86e6_5239);
const Q5: f64 = f64::from_bits(0xbe8a_fdb7_6e09_c32d);

/// The lanes whose bit pattern (of a number ≥ 0) has a high word above `w`, as a mask.
#[inline(always)]
fn high_word_above<L: Lanes>(bits: L, w: u32) -> L {
    bits.bits_gt(L::splat_bits((u64::from(w) << 32) | 0xffff_ffff))
}

/// libm's `expm1` for the arguments tanh gives it: finite, from −0.52 to 40 (other lanes
/// come out as garbage, which tanh does not keep).
#[inline(always)]
fn expm1<L: Lanes>(x: L) -> L {
    let (zero, one, half) = (L::splat(0.0), L::splat(1.0), L::splat(0.5));
    let abs = x.and(L::splat_bits(0x7fff_ffff_ffff_ffff));
    let negative = x.lt(zero);
    // |x| > ln2/2: reduce; below 1.5 ln2 by ±ln2 (k = ±1), else by the nearest k·ln2.
    let reduce = high_word_above(abs, 0x3fd6_2e42);
    let near = high_word_above(abs, 0x3ff0_a2b1).and_not(reduce);
    let (ln2_hi, ln2_lo) = (L::splat(LN2_HI), L::splat(LN2_LO));
    let k_near = L::pick(negative, L::splat(-1.0), one);
    let hi_near = L::pick(negative, x.add(ln2_hi), x.sub(ln2_hi));
    let lo_near = L::pick(negative, L::splat(-LN2_LO), ln2_lo);
    let shift = L::pick(negative, L::splat(-0.5), half);
    let k_far = L::splat(INVLN2).mul(x).add(shift).trunc();
    let hi_far = x.sub(k_far.mul(ln2_hi));
    let lo_far = k_far.mul(ln2_lo);
    let hi = L::pick(near, hi_near, hi_far);
    let lo = L::pick(near, lo_near, lo_far);
    let reduced = hi.sub(lo);
    let k = L::pick(reduce, L::pick(near, k_near, k_far), zero);
    let c = L::pick(reduce, hi.sub(reduced).sub(lo), zero);
    let xr = L::pick(reduce, reduced, x);
    // The primary range.
    let hfx = half.mul(xr);
    let hxs = xr.mul(hfx);
    let mut p = hxs.mul(L::splat(Q5));
    for q in [Q4, Q3, Q2, Q1] {
        p = hxs.mul(L::splat(q).add(p));
    }
    let r1 = one.add(p);
    let t = L::splat(3.0).sub(r1.mul(hfx));
    let e = hxs.mul(r1.sub(t).div(L::splat(6.0).sub(xr.mul(t))));
    let y0 = xr.sub(xr.mul(e).sub(hxs));
    let e = xr.mul(e.sub(c)).sub(c).sub(hxs);
    let y_m1 = half.mul(xr.sub(e)).sub(half);
    let y_p1 = L::pick(
        xr.lt(L::splat(-0.25)),
        L::splat(-2.0).mul(e.sub(xr.add(half))),
        one.add(L::splat(2.0).mul(xr.sub(e))),
    );
    // 2^k and 2^-k from k's integer value (exact below 2^51: k plus 1.5·2^52 keeps k in its
    // low bits).
    let magic = L::splat(6_755_399_441_055_744.0);
    let ki = k.add(magic).int_sub(magic);
    let bias = L::splat_bits(0x3ff);
    let twopk = bias.int_add(ki).shl52();
    let uf = bias.int_sub(ki).shl52();
    let y_out = xr.sub(e).add(one).mul(twopk).sub(one);
    let y_small = xr.sub(e).add(one.sub(uf)).mul(twopk);
    let y_large = xr.sub(e.add(uf)).add(one).mul(twopk);
    let outside = k.lt(zero).or(k.gt(L::splat(56.0)));
    let mut y = L::pick(k.lt(L::splat(20.0)), y_small, y_large);
    y = L::pick(outside, y_out, y);
    y = L::pick(k.eq(one), y_p1, y);
    y = L::pick(k.eq(L::splat(-1.0)), y_m1, y);
    y = L::pick(k.eq(zero), y0, y);
    // |x| < 2^-54 (never reduced) is its own expm1.
    let tiny = L::splat_bits(0x3c90_0000_0000_0000).bits_gt(abs);
    L::pick(tiny, x, y)
}

/// libm's tanh, lane by lane.
#[inline(always)]
fn tanh<L: Lanes>(v: L) -> L {
    let sign = v.and(L::splat_bits(1 << 63));
    let a = v.xor(sign);
    let (one, two) = (L::splat(1.0), L::splat(2.0));
    let huge = high_word_above(a, 0x4034_0000); // |x| > 20, or NaN
    let far = high_word_above(a, 0x3fe1_93ea); // |x| > ln(3)/2
    let mid = high_word_above(a, 0x3fd0_58ae); // |x| > ln(5/3)/2
    let normal = high_word_above(a, 0x000f_ffff); // |x| ≥ 2^-1022
    let t = expm1(L::pick(mid, two.mul(a), L::splat(-2.0).mul(a)));
    // One division for the three quotients 2/(t+2), t/(t+2) and −t/(t+2): the dividers are
    // the slowest part, and each lane needs one of them.
    let minus_t = t.xor(L::splat(-0.0));
    let q = L::pick(far, two, L::pick(mid, t, minus_t)).div(t.add(two));
    // Past 20, libm returns 1 − 0/|x|: 1, or for a NaN that NaN made quiet (as a + a does).
    let r_huge = L::pick(a.unordered(), a.add(a), one);
    let mut r = L::pick(normal, q, a);
    r = L::pick(far, one.sub(q), r);
    r = L::pick(huge, r_huge, r);
    r.xor(sign)
}

/// libm's tanh over `z`, `L::N` numbers at a time (the rest one by one).
#[inline(always)]
fn in_lanes<L: Lanes>(z: &mut [f64]) {
    let mut chunks = z.chunks_exact_mut(L::N);
    for c in &mut chunks {
        tanh(L::load(c)).store(c);
    }
    for v in chunks.into_remainder() {
        *v = libm::tanh(*v);
    }
}

#[cfg(target_arch = "x86_64")]
mod avx2 {
    use super::Lanes;
    use std::arch::x86_64::*;

    /// Four lanes in an AVX2 register. Each operation is one intrinsic; they are inlined into
    /// [`tanh_in_place`], which is compiled for AVX2 (so calling them there is sound).
    #[derive(Clone, Copy)]
    struct Avx2(__m256d);

    macro_rules! op {
        ($name:ident, $f:ident) => {
            #[inline(always)]
            fn $name(self, o: Self) -> Self {
                // SAFETY: only reached from code compiled for AVX2 (see the type).
                Avx2(unsafe { $f(self.0, o.0) })
            }
        };
    }
    macro_rules! int_op {
        ($name:ident, $f:ident) => {
            #[inline(always)]
            fn $name(self, o: Self) -> Self {
                // SAFETY: as above.
                Avx2(unsafe {
                    _mm256_castsi256_pd($f(_mm256_castpd_si256(self.0), _mm256_castpd_si256(o.0)))
                })
            }
        };
    }

    impl Lanes for Avx2 {
        const N: usize = 4;
        #[inline(always)]
        fn load(x: &[f64]) -> Self {
            assert!(x.len() >= 4);
            // SAFETY: four f64s are there (checked), read unaligned; AVX2 as above.
            Avx2(unsafe { _mm256_loadu_pd(x.as_ptr()) })
        }
        #[inline(always)]
        fn store(self, x: &mut [f64]) {
            assert!(x.len() >= 4);
            // SAFETY: four f64s are there (checked), written unaligned; AVX2 as above.
            unsafe { _mm256_storeu_pd(x.as_mut_ptr(), self.0) }
        }
        #[inline(always)]
        fn splat(x: f64) -> Self {
            // SAFETY: as above.
            Avx2(unsafe { _mm256_set1_pd(x) })
        }
        #[inline(always)]
        fn splat_bits(b: u64) -> Self {
            // SAFETY: as above.
            Avx2(unsafe { _mm256_castsi256_pd(_mm256_set1_epi64x(b as i64)) })
        }
        op!(add, _mm256_add_pd);
        op!(sub, _mm256_sub_pd);
        op!(mul, _mm256_mul_pd);
        op!(div, _mm256_div_pd);
        op!(and, _mm256_and_pd);
        op!(or, _mm256_or_pd);
        op!(xor, _mm256_xor_pd);
        op!(and_not, _mm256_andnot_pd);
        int_op!(bits_gt, _mm256_cmpgt_epi64);
        int_op!(int_add, _mm256_add_epi64);
        int_op!(int_sub, _mm256_sub_epi64);
        #[inline(always)]
        fn lt(self, o: Self) -> Self {
            // SAFETY: as above.
            Avx2(unsafe { _mm256_cmp_pd(self.0, o.0, _CMP_LT_OQ) })
        }
        #[inline(always)]
        fn gt(self, o: Self) -> Self {
            // SAFETY: as above.
            Avx2(unsafe { _mm256_cmp_pd(self.0, o.0, _CMP_GT_OQ) })
        }
        #[inline(always)]
        fn eq(self, o: Self) -> Self {
            // SAFETY: as above.
            Avx2(unsafe { _mm256_cmp_pd(self.0, o.0, _CMP_EQ_OQ) })
        }
        #[inline(always)]
        fn unordered(self) -> Self {
            // SAFETY: as above.
            Avx2(unsafe { _mm256_cmp_pd(self.0, self.0, _CMP_UNORD_Q) })
        }
        #[inline(always)]
        fn trunc(self) -> Self {
            // SAFETY: as above.
            Avx2(unsafe { _mm256_round_pd(self.0, _MM_FROUND_TO_ZERO | _MM_FROUND_NO_EXC) })
        }
        #[inline(always)]
        fn pick(mask: Self, yes: Self, no: Self) -> Self {
            // SAFETY: as above.
            Avx2(unsafe { _mm256_blendv_pd(no.0, yes.0, mask.0) })
        }
        #[inline(always)]
        fn shl52(self) -> Self {
            // SAFETY: as above.
            Avx2(unsafe { _mm256_castsi256_pd(_mm256_slli_epi64(_mm256_castpd_si256(self.0), 52)) })
        }
    }

    #[target_feature(enable = "avx2")]
    pub(super) fn tanh_in_place(z: &mut [f64]) {
        super::in_lanes::<Avx2>(z);
    }
}

#[cfg(all(target_arch = "wasm32", target_feature = "simd128"))]
mod simd128 {
    use super::Lanes;
    use std::arch::wasm32::*;

    /// Two lanes in a wasm SIMD register (the module is built with simd128 throughout).
    #[derive(Clone, Copy)]
    struct Simd128(v128);

    macro_rules! op {
        ($name:ident, $f:ident) => {
            #[inline(always)]
            fn $name(self, o: Self) -> Self {
                Simd128($f(self.0, o.0))
            }
        };
    }

    impl Lanes for Simd128 {
        const N: usize = 2;
        #[inline(always)]
        fn load(x: &[f64]) -> Self {
            Simd128(f64x2(x[0], x[1]))
        }
        #[inline(always)]
        fn store(self, x: &mut [f64]) {
            x[0] = f64x2_extract_lane::<0>(self.0);
            x[1] = f64x2_extract_lane::<1>(self.0);
        }
        #[inline(always)]
        fn splat(x: f64) -> Self {
            Simd128(f64x2_splat(x))
        }
        #[inline(always)]
        fn splat_bits(b: u64) -> Self {
            Simd128(u64x2_splat(b))
        }
        op!(add, f64x2_add);
        op!(sub, f64x2_sub);
        op!(mul, f64x2_mul);
        op!(div, f64x2_div);
        op!(lt, f64x2_lt);
        op!(gt, f64x2_gt);
        op!(eq, f64x2_eq);
        op!(and, v128_and);
        op!(or, v128_or);
        op!(xor, v128_xor);
        op!(bits_gt, i64x2_gt);
        op!(int_add, i64x2_add);
        op!(int_sub, i64x2_sub);
        #[inline(always)]
        fn and_not(self, o: Self) -> Self {
            Simd128(v128_andnot(o.0, self.0))
        }
        #[inline(always)]
        fn unordered(self) -> Self {
            Simd128(v128_not(f64x2_eq(self.0, self.0)))
        }
        #[inline(always)]
        fn trunc(self) -> Self {
            Simd128(f64x2_trunc(self.0))
        }
        #[inline(always)]
        fn pick(mask: Self, yes: Self, no: Self) -> Self {
            Simd128(v128_bitselect(yes.0, no.0, mask.0))
        }
        #[inline(always)]
        fn shl52(self) -> Self {
            Simd128(i64x2_shl(self.0, 52))
        }
    }

    pub(super) fn tanh_in_place(z: &mut [f64]) {
        super::in_lanes::<Simd128>(z);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::seeded;
    use rand::RngExt;

    fn same_as_libm(xs: &[f64]) {
        let mut got = xs.to_vec();
        tanh_in_place(&mut got);
        for (x, g) in xs.iter().zip(&got) {
            let want = libm::tanh(*x);
            assert!(
                g.to_bits() == want.to_bits(),
                "tanh({x:e}) = {g:e}, libm {want:e}"
            );
        }
    }

    #[test]
    fn every_branch_and_its_edges_match_libm_bit_for_bit() {
        let mut xs = vec![
            0.0,
            -0.0,
            f64::MIN_POSITIVE,
            f64::MIN_POSITIVE / 2.0,
            5e-324,
            1e-300,
            1e-17,
            1.3e-8,
            20.0,
            20.000001,
            40.0,
            1e300,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
            f64::MAX,
        ];
        // Each threshold of tanh and of expm1 (at half and at minus half of it), with the
        // numbers just around it.
        for w in [0x3fe1_93eau64, 0x3fd0_58ae, 0x4034_0000, 0x0010_0000] {
            for lo in [0u64, 1, 0xffff_ffff, 0x8000_0000] {
                let x = f64::from_bits((w << 32) | lo);
                xs.extend([x, x.next_up(), x.next_down()]);
            }
        }
        for e in [0x3fd6_2e42u64, 0x3ff0_a2b2, 0x3c90_0000, 0x4043_687a] {
            let x = f64::from_bits(e << 32) / 2.0;
            xs.extend([x, x.next_up(), x.next_down()]);
        }
        // k from 2 to 58, and the switches at k = 20 and 56, through x = k·ln2/2.
        for k in 0..60 {
            let x = f64::from(k) * std::f64::consts::LN_2 / 2.0;
            xs.extend([x, x.next_up(), x.next_down(), x + 0.17, x - 0.17]);
        }
        let neg: Vec<f64> = xs.iter().map(|x| -x).collect();
        xs.extend(neg);
        // Every position in a chunk of four, and the remainder.
        for shift in 0..4 {
            same_as_libm(&xs[shift..]);
        }
    }

    #[test]
    fn random_arguments_of_every_scale_match_libm_bit_for_bit() {
        let mut r = seeded(31);
        for scale in [1e-6, 1e-3, 0.1, 0.3, 0.6, 1.0, 3.0, 10.0, 25.0] {
            let xs: Vec<f64> = (0..400_000)
                .map(|_| scale * r.random_range(-1.0..1.0))
                .collect();
            same_as_libm(&xs);
        }
        // Random bit patterns: every exponent.
        let xs: Vec<f64> = (0..400_000).map(|_| f64::from_bits(r.random())).collect();
        same_as_libm(&xs);
    }
}
