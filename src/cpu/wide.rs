//! Wide vectors for the row loops: each row loop is compiled twice, for the baseline
//! x86-64 instruction set (SSE2, four f32 lanes) and for AVX2 (eight), and the AVX2 copy
//! runs where the CPU has it (checked once at run time, so one binary serves every
//! x86-64 machine).
//!
//! Both copies do the same IEEE operations in the same order: Rust does not contract a
//! multiply and an add into a fused multiply-add, and the loops have no floating-point
//! reductions the vectoriser could reorder (the time-step minimum is taken by the caller,
//! value by value). So the width changes no bit; `tests/row_loops.rs` checks that by
//! running the decks with the wide copies switched off (`set_wide`).

use std::sync::atomic::{AtomicBool, Ordering};

/// Whether the wide copies may run (on unless a test switches them off).
static ALLOW_WIDE: AtomicBool = AtomicBool::new(true);

/// Allow or forbid the wide (AVX2) copies of the row loops (`ALLOW_WIDE`).
pub fn set_wide(on: bool) {
    ALLOW_WIDE.store(on, Ordering::Relaxed);
}

/// Whether the row loops take their wide copies: allowed, and the CPU has AVX2.
#[inline]
pub fn wide() -> bool {
    ALLOW_WIDE.load(Ordering::Relaxed) && has_avx2()
}

/// Whether this CPU runs AVX2 (std caches the CPUID probe).
#[inline]
pub fn has_avx2() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::arch::is_x86_feature_detected!("avx2")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

/// The instruction set the row loops run with here, for run and bench headers.
pub fn describe() -> &'static str {
    if wide() {
        "AVX2"
    } else {
        "SSE2"
    }
}

/// A row-loop function compiled for both widths: `row_fn! { attrs fn name[generics]
/// [generic args](args) body }` defines `name`, never inlined (so its `&mut` slices
/// are known to overlap nothing, which the vectoriser needs), which runs the AVX2 copy
/// of the body where `wide()` and the baseline copy elsewhere.
macro_rules! row_fn {
    (
        $(#[$attr:meta])*
        fn $name:ident [$($gen:tt)*] [$($garg:tt)*] ($($arg:ident : $ty:ty),* $(,)?) $body:block
    ) => {
        $(#[$attr])*
        #[inline(never)]
        fn $name<$($gen)*>($($arg: $ty),*) {
            #[allow(clippy::too_many_arguments, clippy::type_complexity)]
            #[inline(always)]
            fn body<$($gen)*>($($arg: $ty),*) $body
            #[cfg(target_arch = "x86_64")]
            {
                #[allow(clippy::too_many_arguments, clippy::type_complexity)]
                #[target_feature(enable = "avx2")]
                fn avx2<$($gen)*>($($arg: $ty),*) {
                    body::<$($garg)*>($($arg),*)
                }
                if $crate::cpu::wide::wide() {
                    // SAFETY: the CPU runs AVX2 (`wide` checked it).
                    return unsafe { avx2::<$($garg)*>($($arg),*) };
                }
            }
            body::<$($garg)*>($($arg),*)
        }
    };
}
pub(crate) use row_fn;
