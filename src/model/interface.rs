//! Interface reconstruction (twin: shaders/model/interface.wgsl): Youngs' PLIC with onion-skin
//! ordering,
//! used by the `advect_cell` sweep to split a face's volume flux among the materials of a
//! mixed donor cell (method notes §10.1–10.5).
//!
//! - Normal: Youngs' 3×3 stencil on the cumulative fraction F_k = Σ_{m≤k} f_m (10.1),
//!   n = −∇F_k, in cell-normalised coordinates (m1 = n_x Δx, m2 = n_y Δy), scaled to
//!   |m1| + |m2| = 1.
//! - Line constant and cut areas in the unit square (10.2, Scardovelli & Zaleski 2000):
//!   `line_constant` inverts `cut_area`, and the flux strip next to the face is the unit
//!   square rescaled by its width, so one function serves every flux volume.
//! - More than two materials: onion skin in deck order (10.3). Line k bounds materials
//!   0…k; material k's flux is flux(F_k) − flux(F_{k−1}), clipped to [0, its volume in the
//!   donor]; the last material of a void-free cell takes the rest of the face flux, void
//!   takes the rest otherwise.
//! - Axisymmetric radial sweeps take the annulus next to the face whose true-volume share
//!   of the donor is the Courant number (10.5 step 1); within it the cut is planar
//!   (10.4's first-version approximation, largest error next to the axis). Axial sweeps are
//!   exact strips.
//! - 3D (not yet dispatched: the kernels are 2D) uses the same structure with the 3×3×3
//!   normal and the cube formula of 10.4; nothing here assumes two materials or 2D beyond
//!   `cut_area` / `line_constant` and the 9-point stencil.
//!
//! No orientation (|m1| + |m2| below `NORMAL_MIN`, e.g. a uniform mixture): the donor's
//! content is fluxed as a homogeneous mixture, F·f_k. This differs from the reference's
//! SLIC fallback on purpose: with no gradient there is no layer to prefer, and a mixture of
//! a material with itself then advects exactly like the pure material (tests/interface.rs).

use crate::layout::{Layout, MAX_MATERIALS, PURE_TOLERANCE};
use crate::real::Real;

use super::Field;

/// Below this |m1| + |m2| (a cumulative-fraction difference across the 3×3 stencil, /8)
/// the normal is round-off: f32 fractions carry ~1e-7 noise, a real interface gives ≥ 1e-4.
pub const NORMAL_MIN: f64 = 1e-5;

/// Fraction of the unit square under the line m1 ξ + m2 η ≤ α, any signs (10.2). After the
/// reflections, the line is scaled to m1 + m2 = 1 and the area taken from the branch form
/// (Scardovelli & Zaleski 2000): with a = min, b = max, α²/(2ab) below α = a,
/// (α − a/2)/b up to α = b, 1 − (1 − α)²/(2ab) above. Unlike the single formula
/// [α² − (α−m1)₊² − (α−m2)₊²]/(2 m1 m2) of 10.2 it has no cancellation when a normal is
/// nearly along an axis (a → 0), which in f32 made the two backends disagree by 1e-3.
#[inline(always)]
pub fn cut_area<R: Real>(m1: R, m2: R, alpha: R) -> R {
    let (mut a1, mut a2, mut al) = (m1, m2, alpha);
    if a1 < R::ZERO {
        al -= a1;
        a1 = -a1;
    }
    if a2 < R::ZERO {
        al -= a2;
        a2 = -a2;
    }
    let sum = a1 + a2;
    if al <= R::ZERO || sum <= R::ZERO {
        return R::ZERO;
    }
    if al >= sum {
        return R::ONE;
    }
    let (a, b, x) = (a1.min(a2) / sum, a1.max(a2) / sum, al / sum);
    let two = R::of(2.0);
    let area = if x < a {
        x * x / (two * a * b)
    } else if x <= b {
        (x - a / two) / b
    } else {
        R::ONE - (R::ONE - x) * (R::ONE - x) / (two * a * b)
    };
    area.max(R::ZERO).min(R::ONE)
}

/// Line constant α with cut_area(m1, m2, α) = f, 0 < f < 1 (10.2, closed form).
#[inline(always)]
pub fn line_constant<R: Real>(m1: R, m2: R, f: R) -> R {
    let (a1, a2) = (m1.abs(), m2.abs());
    let a = a1.min(a2);
    let b = a1.max(a2);
    let two = R::of(2.0);
    let alpha = if a * R::of(1e12) <= b {
        f * b
    } else if f <= a / (two * b) {
        (two * f * a * b).sqrt()
    } else if f <= R::ONE - a / (two * b) {
        f * b + a / two
    } else {
        a + b - (two * a * b * (R::ONE - f)).max(R::ZERO).sqrt()
    };
    let mut shift = R::ZERO;
    if m1 < R::ZERO {
        shift += m1;
    }
    if m2 < R::ZERO {
        shift += m2;
    }
    alpha + shift
}

/// Where the flux strip lies in the donor: its sweep direction, which face it touches and
/// its width in normalised cell coordinates.
#[derive(Clone, Copy)]
pub struct Strip<R> {
    pub dir: usize,
    /// The strip touches the donor's high face (the flux leaves along +dir).
    pub high: bool,
    pub width: R,
}

/// Normalised width of the donor strip whose share of the donor volume is the Courant
/// number σ (10.5 step 1): σ itself, except in an axisymmetric radial sweep, where it is
/// the annulus next to the face holding σ of the cell's true volume.
#[inline(always)]
pub fn strip_width<R: Real>(l: &Layout, i_donor: usize, dir: usize, high: bool, sigma: R) -> R {
    let s = sigma.min(R::ONE).max(R::ZERO);
    if !(l.axisymmetric && dir == 0) {
        return s;
    }
    let r_lo = R::of(l.x_node(i_donor) as f64);
    let r_hi = R::of(l.x_node(i_donor + 1) as f64);
    if r_lo < R::ZERO {
        // A ghost column across the axis: its faces carry no radial flux.
        return s;
    }
    let span = r_hi * r_hi - r_lo * r_lo;
    let dx = R::of(l.dx as f64);
    let delta = if high {
        r_hi - (r_hi * r_hi - s * span).max(R::ZERO).sqrt()
    } else {
        (r_lo * r_lo + s * span).sqrt() - r_lo
    };
    (delta / dx).min(R::ONE).max(R::ZERO)
}

/// Share of the strip occupied by {m1 ξ + m2 η ≤ α}: the strip rescaled to the unit
/// square (10.2, last item).
#[inline(always)]
pub fn strip_area<R: Real>(m1: R, m2: R, alpha: R, st: Strip<R>) -> R {
    let w = st.width;
    if w <= R::ZERO {
        return R::ZERO;
    }
    let start = if st.high { R::ONE - w } else { R::ZERO };
    if st.dir == 0 {
        cut_area(m1 * w, m2, alpha - m1 * start)
    } else {
        cut_area(m1, m2 * w, alpha - m2 * start)
    }
}

/// Volume flux of each material through one face from donor cell d (the magnitude; the
/// caller signs it). `af` is |face volume flux|, `avail` the donor's pre-sweep volume (a
/// material cannot send more than f_m · avail). `live`: bit m unset for a material known
/// to hold +0 around the donor (`cpu::tiles::Tiles::mats`; all bits: none known), whose
/// flux is +0 and whose onion-skin line adds nothing, so it is not read.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub fn material_volume_fluxes<R: Real, F: Field<R> + ?Sized>(
    l: &Layout,
    vf: &F,
    d: usize,
    af: R,
    avail: R,
    strip: Strip<R>,
    has_void: bool,
    live: u32,
    out: &mut [R; MAX_MATERIALS],
) {
    let pure_lim = R::ONE - R::of(PURE_TOLERANCE as f64);
    let mut mixed = true;
    let here = |m: usize| live & (1 << m) != 0;
    for (m, o) in out.iter_mut().enumerate().take(l.nmat) {
        if !here(m) {
            *o = R::ZERO;
            continue;
        }
        let f = vf[m * l.n + d];
        *o = af * f;
        if f > pure_lim {
            mixed = false;
        }
    }
    if !mixed || af <= R::ZERO || !l.plic {
        return;
    }
    // Stencil offsets: column −1, 0, +1 at rows −1, 0, +1 (index 3·row + col).
    let w = l.w as isize;
    let offs: [isize; 9] = [-w - 1, -w, -w + 1, -1, 0, 1, w - 1, w, w + 1];
    let mut cum = [R::ZERO; 9];
    let lines = if has_void { l.nmat } else { l.nmat - 1 };
    let tiny = R::of(PURE_TOLERANCE as f64);
    let eighth = R::of(0.125);
    let two = R::of(2.0);
    let mut prev = R::ZERO;
    let mut used = R::ZERO;
    for (k, o) in out.iter_mut().enumerate().take(lines) {
        // A material with +0 fractions leaves `cum`, hence the line and `prev`, as the
        // material before it had them: its share is +0, as stored above.
        if !here(k) {
            continue;
        }
        for (s, off) in offs.iter().enumerate() {
            cum[s] += vf[(k * l.n + d).wrapping_add_signed(*off)];
        }
        let fk = cum[4];
        let flux_k = if fk <= tiny {
            R::ZERO
        } else if fk >= R::ONE - tiny {
            af
        } else {
            // n = −∇F (10.1) in cell-normalised coordinates.
            let gx = (cum[2] + two * cum[5] + cum[8]) - (cum[0] + two * cum[3] + cum[6]);
            let gy = (cum[6] + two * cum[7] + cum[8]) - (cum[0] + two * cum[1] + cum[2]);
            let (m1, m2) = (-gx * eighth, -gy * eighth);
            let norm = m1.abs() + m2.abs();
            if norm < R::of(NORMAL_MIN) {
                af * fk
            } else {
                let (m1, m2) = (m1 / norm, m2 / norm);
                let alpha = line_constant(m1, m2, fk);
                af * strip_area(m1, m2, alpha, strip)
            }
        };
        let have = vf[k * l.n + d] * avail;
        *o = (flux_k - prev).max(R::ZERO).min(have);
        used += *o;
        prev = flux_k;
    }
    if !has_void {
        let last = l.nmat - 1;
        let have = vf[last * l.n + d] * avail;
        out[last] = (af - used).max(R::ZERO).min(have);
    }
}
