//! The instruction sets the kernel's draws run on, chosen when a batch of runs starts: the portable code
//! (SSE2, which every x86-64 CPU has; the lane loops elsewhere), AVX2, or AVX-512, whichever is the
//! widest the processor has. Every one gives the same bits (each is the same IEEE operations per lane,
//! adding in the same order), so the choice changes only the speed: a sweep's files are the same on
//! every machine and every width (`tests/it/kernel.rs` holds each width the processor has to the reference
//! agent, `policy::lanes` and `policy::simd_draws` each function to its definition).
//!
//! As simdjson does, the choice is made once at run time and then compiled in: [`dispatch`] calls a
//! [`WithIsa`] with a token of the chosen instruction set, inside a function compiled for that set, so
//! the whole loop below it (which is `#[inline(always)]` down to the lane functions) is built once per
//! width. A token ([`Avx2`], [`Avx512`]) can only be made once the processor was checked, which is what
//! makes calling the functions compiled for it sound.
//!
//! `RGOAL_LANES` (`portable`, `avx2` or `avx512`) asks for a width, for checking one against another; the
//! command line refuses a value it does not know or a width this processor lacks ([`LaneWidth::from_env`]).

use super::Lanes;
use super::weights::Chunk;

/// The kernel's draws on one instruction set; `self` is the token that proves the processor has it.
pub trait Isa: Copy + std::fmt::Debug + Send + Sync + 'static {
    /// Which width this is.
    const WIDTH: LaneWidth;
    /// [`super::simd_draws::sample8_scalar`]: the softmax draw over 8 live moves.
    fn sample8(self, q: &Lanes, beta: f32, u: f32) -> usize;
    /// [`super::weights::sample`]: the draw over a landmark row's stored weights.
    fn sample_weights(self, w: &[Chunk], u: f32) -> usize;
    /// [`super::weights::expectation`] over a row stored as its moves and its calls in whole chunks.
    fn expectation_weights(self, w: &[Chunk], moves: &Lanes, calls: &[f32]) -> f32;
}

/// The widths of the kernel's lanes, narrowest first.
#[derive(Copy, Clone, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum LaneWidth {
    /// SSE2 on x86-64 (two registers per 8-lane chunk), the lane loops elsewhere.
    Portable,
    /// AVX2: a chunk in one register.
    Avx2,
    /// AVX-512 (F, VL, DQ and BW): chunks in one register with mask registers for its comparisons, and two
    /// chunks at a time over a landmark row.
    Avx512,
}

impl LaneWidth {
    /// Every width, narrowest first.
    pub const ALL: [LaneWidth; 3] = [LaneWidth::Portable, LaneWidth::Avx2, LaneWidth::Avx512];

    /// The name `RGOAL_LANES` and the reports use.
    pub fn name(self) -> &'static str {
        match self {
            LaneWidth::Portable => "portable",
            LaneWidth::Avx2 => "avx2",
            LaneWidth::Avx512 => "avx512",
        }
    }

    /// Whether this processor can run the width.
    pub fn is_available(self) -> bool {
        match self {
            LaneWidth::Portable => true,
            #[cfg(target_arch = "x86_64")]
            LaneWidth::Avx2 => Avx2::detect().is_some(),
            #[cfg(target_arch = "x86_64")]
            LaneWidth::Avx512 => Avx512::detect().is_some(),
            #[cfg(not(target_arch = "x86_64"))]
            _ => false,
        }
    }

    /// The widths this processor can run, narrowest first.
    pub fn available() -> Vec<LaneWidth> {
        LaneWidth::ALL.into_iter().filter(|w| w.is_available()).collect()
    }

    /// The widest width this processor can run.
    pub fn widest() -> LaneWidth {
        *LaneWidth::available()
            .last()
            .expect("the portable width is always available")
    }

    /// The width `RGOAL_LANES` asks for (the widest available when it is unset or empty), or what is wrong
    /// with its value.
    pub fn from_env() -> Result<LaneWidth, String> {
        let Ok(value) = std::env::var("RGOAL_LANES") else {
            return Ok(LaneWidth::widest());
        };
        let value = value.trim();
        if value.is_empty() {
            return Ok(LaneWidth::widest());
        }
        let Some(width) = LaneWidth::ALL.into_iter().find(|w| w.name() == value) else {
            return Err(format!(
                "RGOAL_LANES={value:?} is not a lane width: use portable, avx2 or avx512 (or unset it for the widest this processor has)"
            ));
        };
        if !width.is_available() {
            let have: Vec<&str> = LaneWidth::available().into_iter().map(LaneWidth::name).collect();
            return Err(format!(
                "RGOAL_LANES={value}: this processor cannot run {value}; it can run {} (or unset RGOAL_LANES)",
                have.join(", ")
            ));
        }
        Ok(width)
    }

    /// The width runs use: [`LaneWidth::from_env`], read once. A value it refuses (which the command line
    /// reports before any run) gives the portable width here, the one every processor runs.
    pub fn selected() -> LaneWidth {
        static SELECTED: std::sync::OnceLock<LaneWidth> = std::sync::OnceLock::new();
        *SELECTED.get_or_init(|| LaneWidth::from_env().unwrap_or(LaneWidth::Portable))
    }
}

/// Work generic over the instruction set, for [`dispatch`]: `call` and everything it calls on the hot
/// path should be `#[inline(always)]`, so that it is compiled into the function built for the width.
pub trait WithIsa {
    /// What the work gives back.
    type Output;
    /// Does the work with the lane functions of `isa`.
    fn call<I: Isa>(self, isa: I) -> Self::Output;
}

/// Does `work` with the lane functions of `width`, compiled for it. `width` must be available
/// ([`LaneWidth::is_available`]); a width the processor lacks runs the portable code.
#[inline]
pub fn dispatch<W: WithIsa>(width: LaneWidth, work: W) -> W::Output {
    #[cfg(target_arch = "x86_64")]
    {
        if width == LaneWidth::Avx512
            && let Some(isa) = Avx512::detect()
        {
            // SAFETY: the token exists, so the processor has every feature `with_avx512` is compiled for.
            return unsafe { with_avx512(isa, work) };
        }
        if width >= LaneWidth::Avx2
            && let Some(isa) = Avx2::detect()
        {
            // SAFETY: the token exists, so the processor has AVX2, which `with_avx2` is compiled for.
            return unsafe { with_avx2(isa, work) };
        }
    }
    let _ = width;
    work.call(Portable)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn with_avx2<W: WithIsa>(isa: Avx2, work: W) -> W::Output {
    work.call(isa)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,avx512f,avx512vl,avx512dq,avx512bw")]
fn with_avx512<W: WithIsa>(isa: Avx512, work: W) -> W::Output {
    work.call(isa)
}

/// The portable lane functions: SSE2 on x86-64, the lane loops elsewhere.
#[derive(Copy, Clone, Debug, Default)]
pub struct Portable;

impl Isa for Portable {
    const WIDTH: LaneWidth = LaneWidth::Portable;

    #[inline(always)]
    fn sample8(self, q: &Lanes, beta: f32, u: f32) -> usize {
        super::simd_draws::sample8(q, beta, u)
    }

    #[inline(always)]
    fn sample_weights(self, w: &[Chunk], u: f32) -> usize {
        super::simd_draws::sample_weights(w, u)
    }

    #[inline(always)]
    fn expectation_weights(self, w: &[Chunk], moves: &Lanes, calls: &[f32]) -> f32 {
        super::simd_draws::expectation_weights(w, moves, calls)
    }
}

/// The AVX2 lane functions; a value proves the processor has AVX2.
#[cfg(target_arch = "x86_64")]
#[derive(Copy, Clone, Debug)]
pub struct Avx2(());

#[cfg(target_arch = "x86_64")]
impl Avx2 {
    /// The token, if this processor has AVX2.
    #[inline]
    pub fn detect() -> Option<Avx2> {
        std::arch::is_x86_feature_detected!("avx2").then_some(Avx2(()))
    }
}

#[cfg(target_arch = "x86_64")]
impl Isa for Avx2 {
    const WIDTH: LaneWidth = LaneWidth::Avx2;

    #[inline(always)]
    fn sample8(self, q: &Lanes, beta: f32, u: f32) -> usize {
        // SAFETY: `self` exists, so the processor has AVX2 (see `Avx2::detect`).
        unsafe { super::avx2::sample8(q, beta, u) }
    }

    #[inline(always)]
    fn sample_weights(self, w: &[Chunk], u: f32) -> usize {
        // SAFETY: as in `sample8`.
        unsafe { super::avx2::sample_weights(w, u) }
    }

    #[inline(always)]
    fn expectation_weights(self, w: &[Chunk], moves: &Lanes, calls: &[f32]) -> f32 {
        // SAFETY: as in `sample8`.
        unsafe { super::avx2::expectation_weights(w, moves, calls) }
    }
}

/// The AVX-512 lane functions; a value proves the processor has AVX-512 F, VL, DQ and BW, and AVX2.
#[cfg(target_arch = "x86_64")]
#[derive(Copy, Clone, Debug)]
pub struct Avx512(());

#[cfg(target_arch = "x86_64")]
impl Avx512 {
    /// The token, if this processor has every feature the AVX-512 functions are compiled for.
    #[inline]
    pub fn detect() -> Option<Avx512> {
        use std::arch::is_x86_feature_detected as has;
        (has!("avx2") && has!("avx512f") && has!("avx512vl") && has!("avx512dq") && has!("avx512bw"))
            .then_some(Avx512(()))
    }
}

#[cfg(target_arch = "x86_64")]
impl Isa for Avx512 {
    const WIDTH: LaneWidth = LaneWidth::Avx512;

    #[inline(always)]
    fn sample8(self, q: &Lanes, beta: f32, u: f32) -> usize {
        // SAFETY: `self` exists, so the processor has the features (see `Avx512::detect`).
        unsafe { super::avx512::sample8(q, beta, u) }
    }

    #[inline(always)]
    fn sample_weights(self, w: &[Chunk], u: f32) -> usize {
        // SAFETY: as in `sample8`.
        unsafe { super::avx512::sample_weights(w, u) }
    }

    #[inline(always)]
    fn expectation_weights(self, w: &[Chunk], moves: &Lanes, calls: &[f32]) -> f32 {
        // SAFETY: as in `sample8`.
        unsafe { super::avx512::expectation_weights(w, moves, calls) }
    }
}

#[cfg(test)]
mod tests {
    use proptest::prelude::*;

    use super::*;
    use crate::policy::LANES;
    use crate::policy::lanes::{exp8_scalar, max8_scalar, scan8_scalar, sum8};
    use crate::policy::simd_draws::sample8_scalar;
    use crate::policy::weights::{self, RowWeights, Stored};
    use crate::world::Landmark;

    /// Values as rows hold them, with the edges of the exp and of the comparisons among them.
    fn value() -> impl Strategy<Value = f32> {
        prop_oneof![
            4 => -60f32..0.0,
            1 => -1e4f32..1e4,
            1 => prop::sample::select(vec![
                0.0, -0.0, -1e-30, -86.99, -87.0, -87.01, -50.0, 39.9, 40.0, 40.1, 1e4, f32::NEG_INFINITY
            ]),
        ]
    }

    fn beta() -> impl Strategy<Value = f32> {
        prop_oneof![Just(0.0f32), Just(1.0f32), 0.001f32..100.0]
    }

    /// A landmark row of 8 moves and `l` calls with its stored weights, after a few updates (offsets above
    /// and below the row's maximum), as the kernel holds it: the calls then other finite values up to
    /// whole chunks.
    fn stored_row(mut row: Vec<f32>, beta: f32, updates: &[(usize, f32)]) -> StoredRow {
        let l = row.len() - LANES;
        let (m, g) = (Landmark(1), Landmark(0));
        for q in row.iter_mut() {
            if !q.is_finite() {
                *q = -50.0;
            }
        }
        let mut w = RowWeights::new(l, beta);
        w.rebuild(m, g, &row);
        for &(col, delta) in updates {
            let col = col % row.len();
            row[col] += delta / beta.max(1.0);
            if w.set(m, g, col, row[col]) == Stored::RebuildRow {
                w.rebuild(m, g, &row);
            }
        }
        let moves: Lanes = row[..LANES].try_into().unwrap();
        let mut calls = row[LANES..].to_vec();
        calls.resize(l.div_ceil(LANES) * LANES, -7.0);
        (w, moves, calls, row)
    }

    /// A row's weights, its moves, its calls in whole chunks, and the whole row (8 + L values).
    type StoredRow = (RowWeights, Lanes, Vec<f32>, Vec<f32>);

    /// The draws of `isa` against their definitions, bit for bit.
    fn draws_equal_definitions<I: Isa>(isa: I, q: Lanes, beta: f32, u: f32, row: &StoredRow) {
        let finite = q.map(|v| if v.is_finite() { v } else { -50.0 });
        assert_eq!(
            isa.sample8(&finite, beta, u),
            sample8_scalar(finite, beta, u),
            "{:?} {finite:?} {beta} {u}",
            I::WIDTH
        );
        let (w, moves, calls, whole) = row;
        let (m, g) = (Landmark(1), Landmark(0));
        assert_eq!(
            isa.sample_weights(w.row(m, g), u),
            weights::sample(w.row(m, g), u),
            "{:?} {u}",
            I::WIDTH
        );
        // The reference's row is its 8 + L values; the kernel's calls run on to whole chunks.
        let got = isa.expectation_weights(w.row(m, g), moves, calls);
        let want = weights::expectation(w.row(m, g), whole);
        assert_eq!(got.to_bits(), want.to_bits(), "{:?} {got} {want}", I::WIDTH);
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(2000))]

        /// Every width this processor has draws and takes expectations as the definitions do, bit for bit:
        /// the 8-move softmax draw from fresh weights, and the draw and the expectation over a landmark
        /// row's stored weights (2 to 50 calls, so 2 to 8 chunks, odd and even counts).
        #[test]
        fn every_width_draws_as_the_definitions(
            q in prop::array::uniform8(value()),
            calls in prop::collection::vec(-60f32..0.0, 2..50),
            beta in beta(),
            u in 0f32..1.0,
            updates in prop::collection::vec((0usize..64, -30f32..30.0), 0..5),
        ) {
            let row: Vec<f32> = q.iter().copied().chain(calls).collect();
            let stored = stored_row(row, beta, &updates);
            draws_equal_definitions(Portable, q, beta, u, &stored);
            #[cfg(target_arch = "x86_64")]
            {
                if let Some(isa) = Avx2::detect() {
                    draws_equal_definitions(isa, q, beta, u, &stored);
                }
                if let Some(isa) = Avx512::detect() {
                    draws_equal_definitions(isa, q, beta, u, &stored);
                }
            }
        }
    }

    #[cfg(target_arch = "x86_64")]
    proptest! {
        #![proptest_config(ProptestConfig::with_cases(4000))]

        /// The AVX2 lane functions (the exp, the tree maximum, the doubling scan, the tree sum) equal their
        /// lane-by-lane definitions bit for bit (the scan and the sum on weights, which are >= 0).
        #[test]
        fn the_avx2_lane_functions_equal_their_definitions(x in prop::array::uniform8(value())) {
            use crate::policy::avx2;
            if Avx2::detect().is_none() {
                return Ok(());
            }
            let bits = |l: Lanes| l.map(f32::to_bits);
            let w = exp8_scalar(x);
            // SAFETY: the processor has AVX2 (checked just above).
            let (e, m, s, t) = unsafe {
                let v = avx2::load(&x);
                let wv = avx2::load(&w);
                (avx2::store(avx2::exp8v(v)), avx2::store(avx2::max8v(v)), avx2::store(avx2::scan8v(wv)), avx2::sum8v(wv))
            };
            prop_assert_eq!(bits(e), bits(w));
            prop_assert_eq!(bits(m), [max8_scalar(x).to_bits(); LANES]);
            prop_assert_eq!(bits(s), bits(scan8_scalar(w)));
            prop_assert_eq!(t.to_bits(), sum8(w).to_bits());
        }
    }

    #[test]
    fn rgoal_lanes_names_a_width_this_processor_has() {
        // The parsing alone: `from_env` reads the process's environment, which other tests share.
        assert_eq!(LaneWidth::ALL.map(LaneWidth::name), ["portable", "avx2", "avx512"]);
        assert!(LaneWidth::Portable.is_available());
        assert_eq!(LaneWidth::available()[0], LaneWidth::Portable);
        assert!(LaneWidth::widest().is_available());
    }
}
