//! Interface geometry for the 3D remap (twin: shaders/model/interface3d.wgsl): the pieces
//! of Youngs' PLIC that change with the third dimension (method notes §10.4), for the
//! sweeps of a 3D grid to call once its passes exist (they are 2D today).
//!
//! - Normal: Youngs' 3×3×3 stencil on the cumulative fraction, the tensor product of the
//!   2D stencil's 1-2-1 weights, n = −∇F in cell-normalised coordinates
//!   (`youngs_normal`).
//! - Plane constant and cut volumes in the unit cube (Scardovelli & Zaleski 2000): the
//!   volume under m·x ≤ α (`cut_volume`) in the branch form, each branch free of the
//!   cancellation that the single inclusion-exclusion formula suffers for a normal near a
//!   coordinate plane (its smallest component a → 0; the same reason the 2D `cut_area`
//!   takes branches), and its inverse (`plane_constant`): closed form where the plane cuts
//!   off a corner or a wedge, and where it cuts all four edges along the largest
//!   component; Newton from the upper end of the branch where the volume is a cubic with
//!   three corners cut (the trigonometric root of that cubic loses f32 precision as
//!   a → 0, and the volume is convex there, so Newton from above converges monotonically;
//!   it needs only +, −, ×, ÷; the GPU's division and `pow` round differently from the
//!   CPU's, which tests/interface3d.rs bounds by what f32 costs the CPU twin).
//! - The flux strip next to a face is the cube rescaled along the sweep (`strip_volume`),
//!   as `strip_area` does in 2D.
//!
//! With m3 = 0 every function reduces to its 2D twin in interface.rs (tests/interface3d.rs).

use crate::real::Real;

/// Newton steps of `plane_constant` on the cubic branches: from the branch's upper end the
/// iteration converges monotonically and quadratically. Measured on the 20 000 normals and
/// fractions of tests/interface3d.rs, the worst round-trip error after 3, 4, 5 and 6
/// steps is 6.2e-5, 1.3e-8, 6.2e-16 and 4.4e-16 in f64 (4 reach f32's 3.6e-7), so 8 leave
/// a margin.
pub const PLANE_NEWTON_STEPS: usize = 8;

/// The components sorted ascending.
#[inline(always)]
fn sorted3<R: Real>(m: [R; 3]) -> [R; 3] {
    let [mut a, mut b, mut c] = m;
    if a > b {
        (a, b) = (b, a);
    }
    if b > c {
        (b, c) = (c, b);
    }
    if a > b {
        (a, b) = (b, a);
    }
    [a, b, c]
}

/// Volume under x ≤ α of the unit cube cut by the plane with normal (a, b, c), 0 ≤ a ≤ b ≤
/// c, a + b + c = 1, for α ≤ 1/2, and its derivative dV/dα.
#[inline(always)]
fn lower_volume<R: Real>([a, b, c]: [R; 3], x: R) -> (R, R) {
    let (two, three, six) = (R::of(2.0), R::of(3.0), R::of(6.0));
    let bc = b * c;
    if x < a {
        // A corner: a tetrahedron.
        (x * x * x / (six * a * bc), x * x / (two * a * bc))
    } else if x < b {
        // A wedge along the smallest component's axis.
        (
            (x * (x - a) + a * a / three) / (two * bc),
            (two * x - a) / (two * bc),
        )
    } else if c >= a + b && x >= a + b {
        // The four edges along c cut: a prism.
        ((two * x - a - b) / (two * c), R::ONE / c)
    } else {
        // Three corners (and, past c, a fourth) cut: the wedge less the tetrahedra beyond
        // b and c, each written with t/a ≤ 1 so that nothing cancels as a → 0.
        let mut v = (x * (x - a) + a * a / three) / (two * bc);
        let mut dv = (two * x - a) / (two * bc);
        for corner in [b, c] {
            if x > corner {
                let t = x - corner;
                v -= t * t * (t / a) / (six * bc);
                dv -= t * (t / a) / (two * bc);
            }
        }
        (v, dv)
    }
}

/// Fraction of the unit cube under the plane m·ξ ≤ α, any signs (10.4).
#[inline(always)]
pub fn cut_volume<R: Real>(m: [R; 3], alpha: R) -> R {
    let mut al = alpha;
    let mut a = m;
    for x in a.iter_mut() {
        if *x < R::ZERO {
            al -= *x;
            *x = -*x;
        }
    }
    let sum = a[0] + a[1] + a[2];
    if al <= R::ZERO || sum <= R::ZERO {
        return R::ZERO;
    }
    if al >= sum {
        return R::ONE;
    }
    let n = sorted3([a[0] / sum, a[1] / sum, a[2] / sum]);
    let x = al / sum;
    let half = R::of(0.5);
    let v = if x <= half {
        lower_volume(n, x).0
    } else {
        R::ONE - lower_volume(n, R::ONE - x).0
    };
    v.max(R::ZERO).min(R::ONE)
}

/// Plane constant α with cut_volume(m, α) = f, 0 < f < 1 (10.4); 0 for m = 0 (no plane:
/// callers treat a normal below NORMAL_MIN as no orientation). In f32 a normal whose two
/// smallest normalised components are both below ~1e-19 underflows in the corner branch.
#[inline(always)]
pub fn plane_constant<R: Real>(m: [R; 3], f: R) -> R {
    let mut shift = R::ZERO;
    let mut a = m;
    for x in a.iter_mut() {
        if *x < R::ZERO {
            shift += *x;
            *x = -*x;
        }
    }
    let sum = a[0] + a[1] + a[2];
    if sum <= R::ZERO {
        return R::ZERO;
    }
    let n = sorted3([a[0] / sum, a[1] / sum, a[2] / sum]);
    let [a, b, c] = n;
    let (half, two, three, six) = (R::of(0.5), R::of(2.0), R::of(3.0), R::of(6.0));
    // By the symmetry V(1 − x) = 1 − V(x): solve for g ≤ 1/2.
    let upper = f > half;
    let g = if upper { R::ONE - f } else { f };
    let bc = b * c;
    // The volumes at the branch ends: the tetrahedron (x = a), the wedge (x = b), and
    // where the cubic branch ends (a + b, or 1/2 where c < a + b).
    let v_a = a * a / (six * bc);
    let v_b = if b > R::ZERO {
        (b * (b - a) + a * a / three) / (two * bc)
    } else {
        R::ZERO
    };
    let prism = c >= a + b;
    let x = if a > R::ZERO && g <= v_a {
        (six * a * bc * g).powf(R::ONE / three)
    } else if b > R::ZERO && g <= v_b {
        (a + (R::of(8.0) * bc * g - a * a / three).max(R::ZERO).sqrt()) / two
    } else if prism && g >= lower_volume(n, a + b).0 {
        c * g + (a + b) / two
    } else {
        // The cubic branch [b, top]: Newton from the top.
        let top = if prism { a + b } else { half };
        let mut x = top;
        for _ in 0..PLANE_NEWTON_STEPS {
            let (v, dv) = lower_volume(n, x);
            x = (x - (v - g) / dv).max(b).min(top);
        }
        x
    };
    let x = if upper { R::ONE - x } else { x };
    x * sum + shift
}

/// Share of the flux strip under the plane (10.4, last item): the strip is the cell's
/// slab of normalised width `w` along `dir` that touches the high face (`high`) or the
/// low one, rescaled to the unit cube.
#[inline(always)]
pub fn strip_volume<R: Real>(m: [R; 3], alpha: R, dir: usize, high: bool, w: R) -> R {
    if w <= R::ZERO {
        return R::ZERO;
    }
    let start = if high { R::ONE - w } else { R::ZERO };
    let mut ms = m;
    ms[dir] = m[dir] * w;
    cut_volume(ms, alpha - m[dir] * start)
}

/// Youngs' normal m = −∇F of the 3×3×3 block of cumulative fractions `f` (index
/// 9(k + 1) + 3(j + 1) + (i + 1) for the offsets i, j, k ∈ {−1, 0, 1} along x, y, z), in
/// cell-normalised coordinates, not normalised: the difference of the two outer planes
/// weighted 1-2-1 by 1-2-1, over 32 (the 2D stencil's scale: a unit step across the
/// block gives 1/2).
#[inline(always)]
pub fn youngs_normal<R: Real>(f: &[R; 27]) -> [R; 3] {
    let w = [R::ONE, R::of(2.0), R::ONE];
    let at = |i: usize, j: usize, k: usize| f[9 * k + 3 * j + i];
    let mut g = [R::ZERO; 3];
    for p in 0..3 {
        for q in 0..3 {
            let wt = w[p] * w[q];
            g[0] += wt * (at(2, p, q) - at(0, p, q));
            g[1] += wt * (at(p, 2, q) - at(p, 0, q));
            g[2] += wt * (at(p, q, 2) - at(p, q, 0));
        }
    }
    let scale = R::of(1.0 / 32.0);
    [-g[0] * scale, -g[1] * scale, -g[2] * scale]
}
