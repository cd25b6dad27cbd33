//! Counting the arithmetic of the CPU passes: `Counted` is an f32 that counts every
//! operation it does, so a CPU run in `Counted` is the f32 run (the same values, bit for
//! bit, and so the same branches) with an exact tally of its floating-point work per pass.
//! `ballista bench` turns the tallies into the flops column of its roofline table
//! (docs/performance.md, "Roofline"): the virtual machine this project is measured on does
//! not expose hardware counters, and a count from the code itself is exact and the same on
//! every machine.
//!
//! What counts as a flop: add, subtract, multiply, divide and square root, one each (the
//! usual convention; WGSL's `fma` is not used by the kernels). Transcendentals (exp, ln,
//! pow) are tallied on their own, as are min/max/abs, negation and comparisons, which cost
//! an instruction but are not flops.

use std::cell::Cell;
use std::cmp::Ordering;
use std::ops::{Add, AddAssign, Div, DivAssign, Mul, MulAssign, Neg, Sub, SubAssign};

use crate::real::Real;

/// Operation tallies.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Ops {
    pub add: u64,
    pub mul: u64,
    pub div: u64,
    pub sqrt: u64,
    /// exp, ln, pow.
    pub transcendental: u64,
    /// min, max, abs, negation and comparisons.
    pub compare: u64,
}

impl Ops {
    /// Floating-point operations: add, multiply, divide, square root.
    pub fn flops(&self) -> u64 {
        self.add + self.mul + self.div + self.sqrt
    }
    pub fn minus(&self, o: &Ops) -> Ops {
        Ops {
            add: self.add - o.add,
            mul: self.mul - o.mul,
            div: self.div - o.div,
            sqrt: self.sqrt - o.sqrt,
            transcendental: self.transcendental - o.transcendental,
            compare: self.compare - o.compare,
        }
    }
    pub fn plus(&self, o: &Ops) -> Ops {
        Ops {
            add: self.add + o.add,
            mul: self.mul + o.mul,
            div: self.div + o.div,
            sqrt: self.sqrt + o.sqrt,
            transcendental: self.transcendental + o.transcendental,
            compare: self.compare + o.compare,
        }
    }
}

thread_local! {
    /// Per thread: a counted run steps on a one-thread pool, so its passes run on the
    /// thread that reads the tally (`bench::count_ops`).
    static OPS: Cell<Ops> = const { Cell::new(Ops { add: 0, mul: 0, div: 0, sqrt: 0, transcendental: 0, compare: 0 }) };
}

#[inline(always)]
fn tally(f: impl FnOnce(&mut Ops)) {
    OPS.with(|c| {
        let mut o = c.get();
        f(&mut o);
        c.set(o);
    });
}

/// An f32 that counts its operations (module docs).
#[repr(transparent)]
#[derive(Clone, Copy, Debug, Default, bytemuck::Pod, bytemuck::Zeroable)]
pub struct Counted(pub f32);

impl PartialEq for Counted {
    fn eq(&self, o: &Self) -> bool {
        tally(|t| t.compare += 1);
        self.0 == o.0
    }
}

impl PartialOrd for Counted {
    fn partial_cmp(&self, o: &Self) -> Option<Ordering> {
        tally(|t| t.compare += 1);
        self.0.partial_cmp(&o.0)
    }
}

// The tally's `+= 1` inside Sub/Mul/Div is the count, not the operation.
macro_rules! counted_binop {
    ($tr:ident, $f:ident, $op:tt, $field:ident, $tra:ident, $fa:ident) => {
        impl $tr for Counted {
            type Output = Counted;
            #[inline(always)]
            #[allow(clippy::suspicious_arithmetic_impl)]
            fn $f(self, o: Counted) -> Counted {
                tally(|t| t.$field += 1);
                Counted(self.0 $op o.0)
            }
        }
        impl $tra for Counted {
            #[inline(always)]
            fn $fa(&mut self, o: Counted) {
                *self = *self $op o;
            }
        }
    };
}
counted_binop!(Add, add, +, add, AddAssign, add_assign);
counted_binop!(Sub, sub, -, add, SubAssign, sub_assign);
counted_binop!(Mul, mul, *, mul, MulAssign, mul_assign);
counted_binop!(Div, div, /, div, DivAssign, div_assign);

impl Neg for Counted {
    type Output = Counted;
    #[inline(always)]
    fn neg(self) -> Counted {
        tally(|t| t.compare += 1);
        Counted(-self.0)
    }
}

impl Real for Counted {
    const ZERO: Self = Counted(0.0);
    const ONE: Self = Counted(1.0);
    fn of(x: f64) -> Self {
        Counted(x as f32)
    }
    fn f64(self) -> f64 {
        self.0 as f64
    }
    fn sqrt(self) -> Self {
        tally(|t| t.sqrt += 1);
        Counted(self.0.sqrt())
    }
    fn abs(self) -> Self {
        tally(|t| t.compare += 1);
        Counted(self.0.abs())
    }
    fn exp(self) -> Self {
        tally(|t| t.transcendental += 1);
        Counted(self.0.exp())
    }
    fn ln(self) -> Self {
        tally(|t| t.transcendental += 1);
        Counted(self.0.ln())
    }
    fn powf(self, e: Self) -> Self {
        tally(|t| t.transcendental += 1);
        Counted(self.0.powf(e.0))
    }
    fn is_finite(self) -> bool {
        self.0.is_finite()
    }
    // As f32's (real.rs): a plain comparison, so NaN takes the same way.
    fn max(self, o: Self) -> Self {
        tally(|t| t.compare += 1);
        if self.0 > o.0 {
            self
        } else {
            o
        }
    }
    fn min(self, o: Self) -> Self {
        tally(|t| t.compare += 1);
        if self.0 < o.0 {
            self
        } else {
            o
        }
    }
    fn op_counts() -> Option<Ops> {
        Some(OPS.with(|c| c.get()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_operation_is_counted_once_and_the_value_is_f32s() {
        let before = Counted::op_counts().unwrap();
        let (a, b, c) = (Counted(1.5), Counted(-2.25), Counted(3.0));
        let mut r = a * b + c / a - b.sqrt().max(a).abs();
        r += Counted::ONE;
        let _ = r > a;
        let d = Counted::op_counts().unwrap().minus(&before);
        assert_eq!(
            d,
            Ops {
                add: 3,
                mul: 1,
                div: 1,
                sqrt: 1,
                transcendental: 0,
                compare: 3
            }
        );
        assert_eq!(d.flops(), 6);
        let f = 1.5f32 * -2.25 + 3.0 / 1.5 - (-2.25f32).sqrt().max(1.5).abs() + 1.0;
        assert_eq!(r.0.to_bits(), f.to_bits());
    }
}
