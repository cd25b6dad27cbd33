//! Impact outcome (`results.impact`): what the projectile did to the stack, measured on the
//! fields. The projectile flies along −z; its material is that of its parts.
//! - A cell holds projectile material where the parts' volume fractions add up to at least
//!   `PRESENT_FRACTION`; plate material counts where its fraction is at least
//!   `SOLID_FRACTION` (the material boundary of the pictures).
//! - A plate's body is the largest 4-connected piece of its material (`plate_body`); the
//!   other pieces (plug, spall) are debris.
//! - The hole through a plate is the narrowest radius, over the rows that hold its body,
//!   of the body-free channel along the axis (zero while the body still covers the axis
//!   somewhere).
//! - Residual: projectile material below the lowest point of the last plate's body, with
//!   what of it has left the grid through the far side (y_low, counted by the remap's
//!   boundary fluxes): its mass, and the mass-weighted speed along −z of the part still in
//!   the grid.
//! - Perforated: the last plate has a hole and the residual holds at least
//!   `RESIDUAL_MASS_FRACTION` of the projectile's mass, moving away from the plate.

use serde::Serialize;

use crate::deck::ballistic::BallisticSpec;
use crate::layout::{GHOST, S_DMG};
use crate::scene::Scene;
use crate::solver::HostFields;

/// Projectile presence: the fraction of a cell its parts fill together.
pub const PRESENT_FRACTION: f32 = 0.1;
/// Plate presence: the fraction at which the material boundary is drawn.
pub const SOLID_FRACTION: f32 = 0.5;
/// A residual lighter than this share of the projectile is spall or jacket debris, not a
/// perforation.
pub const RESIDUAL_MASS_FRACTION: f64 = 0.01;
/// Mass gone through the far side below this share of the projectile's is a trace, not
/// material that reached the far side.
pub const LEFT_TRACE_FRACTION: f64 = 1.0e-4;
/// Material with damage at or above this has failed.
pub const FAILED_DAMAGE: f32 = 1.0;

#[derive(Serialize, serde::Deserialize, Clone, Debug)]
pub struct PartState {
    pub name: String,
    pub mass_kg: f64,
    /// Mass-weighted velocity along the flight direction (−z) [m/s].
    pub velocity_m_s: f64,
    pub kinetic_energy_j: f64,
    /// The part's mass below the last plate's body, with what of it has left the grid
    /// through the far side [kg] (the "navy" complete-penetration criterion).
    pub beyond_rear_kg: f64,
    /// That mass over the part's whole mass (in the grid and gone beyond).
    pub beyond_rear_fraction: f64,
}

#[derive(Serialize, serde::Deserialize, Clone, Debug)]
pub struct PlateState {
    pub material: String,
    pub front_m: f64,
    pub rear_m: f64,
    /// Deepest projectile material below the struck face, at most the thickness [m].
    pub max_penetration_m: f64,
    /// How far the rear face has moved along −z (within 2 calibres of the axis) [m].
    pub bulge_m: f64,
    /// Speed along −z of the plate material at the lowest point of the bulge [m/s].
    pub bulge_velocity_m_s: f64,
    /// Diameter of the narrowest plate-free channel along the axis [m] (0: no hole).
    pub hole_diameter_m: f64,
    /// Plate material off the plate's body, in cells it fills at least half: plug, spall,
    /// fragments [kg].
    pub debris_mass_kg: f64,
}

#[derive(Serialize, serde::Deserialize, Clone, Debug)]
pub struct Outcome {
    pub t_s: f64,
    pub perforated: bool,
    pub perforation_time_s: Option<f64>,
    pub residual_velocity_m_s: f64,
    pub residual_mass_kg: f64,
    /// Lowest and highest z holding projectile material [m].
    pub nose_m: f64,
    pub tail_m: f64,
    /// Projectile mass in the grid, and what has left it beyond the stack [kg].
    pub projectile_mass_kg: f64,
    pub left_grid_kg: f64,
    /// The part of the residual still in the grid [kg].
    pub residual_in_grid_kg: f64,
    /// Projectile material below the last plate's body in the grid, perforated or not: its
    /// mass [kg] and mass-weighted speed along −z [m/s] (what the Tracker books as leaving).
    #[serde(skip)]
    pub behind_kg: f64,
    #[serde(skip)]
    pub behind_velocity_m_s: f64,
    pub projectile_kinetic_energy_j: f64,
    pub plates: Vec<PlateState>,
    pub parts: Vec<PartState>,
    /// Mass with damage ≥ 1, per material name [kg].
    pub failed_mass_kg: serde_json::Map<String, serde_json::Value>,
    /// Plate material below the last plate's body (plug, spall), with what of it has left
    /// the grid through the far side [kg].
    pub debris_beyond_rear_kg: f64,
    /// How far the deepest material (projectile or plate, cells it fills at least
    /// `PRESENT_FRACTION` together) lies behind the last plate's original rear face now,
    /// and the most over the run so far (the Tracker's) [m]; material that has left the
    /// grid through the far side counts as at the far side.
    pub beyond_rear_m: f64,
    pub max_beyond_rear_m: f64,
}

/// Per material: [mass kg, axial momentum kg m/s, kinetic J, internal J] over the interior
/// (kinetic energy as the reduce counts it, M/8 Σ_corners |u|², by the material's mass).
pub fn material_sums(scene: &Scene, f: &HostFields) -> Vec<[f64; 4]> {
    let l = &scene.layout;
    let mut out = vec![[0f64; 4]; l.nmat];
    for j in GHOST..GHOST + l.ny {
        for i in GHOST..GHOST + l.nx {
            let c = l.idx(i, j);
            let vol = l.volume(i).abs() as f64;
            let (mut u2, mut uz) = (0f64, 0f64);
            for n in [c, c + 1, c + l.w, c + l.w + 1] {
                let (x, y) = (f.ux[n] as f64, f.uy[n] as f64);
                u2 += x * x + y * y;
                uz += y;
            }
            for (m, s) in out.iter_mut().enumerate() {
                let k = m * l.n + c;
                let mass = f.vf[k] as f64 * f.rho[k] as f64 * vol;
                if mass > 0.0 {
                    s[0] += mass;
                    s[1] += 0.25 * mass * uz;
                    s[2] += 0.125 * mass * u2;
                    s[3] += mass * f.e[k] as f64;
                }
            }
        }
    }
    out
}

/// Lowest and highest cell-centre z holding projectile material (± ∞ when none).
pub fn extent(scene: &Scene, spec: &BallisticSpec, f: &HostFields) -> (f64, f64) {
    let l = &scene.layout;
    let (mut nose, mut tail) = (f64::INFINITY, f64::NEG_INFINITY);
    for j in GHOST..GHOST + l.ny {
        for i in GHOST..GHOST + l.nx {
            let c = l.idx(i, j);
            let fsum: f32 = spec.parts.iter().map(|p| f.vf[p.1 * l.n + c]).sum();
            if fsum >= PRESENT_FRACTION {
                nose = nose.min(l.y_cell(j) as f64);
                tail = tail.max(l.y_cell(j) as f64);
            }
        }
    }
    (nose, tail)
}

/// The outcome at time t (`perforation_time_s` is the caller's: the first time it held);
/// `left_kg`: mass of each material that has left through the far side (y_low) so far.
pub fn measure(
    scene: &Scene,
    spec: &BallisticSpec,
    f: &HostFields,
    t: f64,
    left_kg: &[f64],
) -> Outcome {
    let l = &scene.layout;
    let deck = &scene.deck;
    let pm: Vec<usize> = spec.parts.iter().map(|p| p.1).collect();
    let cell_u = |i: usize, j: usize| -> (f64, f64) {
        let c = l.idx(i, j);
        let nodes = [c, c + 1, c + l.w, c + l.w + 1];
        let ux: f64 = nodes.iter().map(|&n| f.ux[n] as f64).sum::<f64>() * 0.25;
        let uy: f64 = nodes.iter().map(|&n| f.uy[n] as f64).sum::<f64>() * 0.25;
        (ux, uy)
    };
    let z_of = |j: usize| l.y_cell(j) as f64;
    let r_lo = |i: usize| l.x_node(i) as f64;
    let sums = material_sums(scene, f);
    let mut parts = Vec::new();
    let (mut pmass, mut pke) = (0.0, 0.0);
    for (name, m) in &spec.parts {
        let s = sums[*m];
        parts.push(PartState {
            name: name.clone(),
            mass_kg: s[0],
            velocity_m_s: if s[0] > 0.0 { -s[1] / s[0] } else { 0.0 },
            kinetic_energy_j: s[2],
            beyond_rear_kg: 0.0,
            beyond_rear_fraction: 0.0,
        });
        pmass += s[0];
        pke += s[2];
    }
    let (nose, tail) = extent(scene, spec, f);
    let calibre = spec.diameter_m;
    let mut plates = Vec::new();
    let mut floors = Vec::new();
    for p in &spec.plates {
        let m = p.material;
        let body = plate_body(scene, f, m);
        let in_body = |i: usize, j: usize| body[(j - GHOST) * l.nx + (i - GHOST)];
        // Lowest point of the plate's body near the axis: the bulge (fragments, a plug
        // among them, are not the plate).
        let mut low: Option<(usize, f64)> = None;
        // Narrowest body-free channel along the axis, over the rows holding the body.
        let mut hole = f64::INFINITY;
        for j in GHOST..GHOST + l.ny {
            let mut first_solid = None;
            for i in GHOST..GHOST + l.nx {
                if in_body(i, j) {
                    first_solid = Some(i);
                    if r_lo(i) <= 2.0 * calibre && low.is_none_or(|(_, z)| z_of(j) < z) {
                        low = Some((j, z_of(j)));
                    }
                    break;
                }
            }
            if let Some(i) = first_solid {
                hole = hole.min(r_lo(i));
            }
        }
        let mut lowest_any = f64::INFINITY;
        for j in GHOST..GHOST + l.ny {
            if (GHOST..GHOST + l.nx).any(|i| in_body(i, j)) {
                lowest_any = z_of(j) - 0.5 * l.dy as f64;
                break;
            }
        }
        floors.push(lowest_any);
        let mut debris = 0.0;
        for j in GHOST..GHOST + l.ny {
            for i in GHOST..GHOST + l.nx {
                let k = m * l.n + l.idx(i, j);
                // Pieces off the body (cells holding at least SOLID_FRACTION): the body's own
                // partly filled edge cells are not debris.
                if !in_body(i, j) && f.vf[k] >= SOLID_FRACTION {
                    debris += f.vf[k] as f64 * f.rho[k] as f64 * l.volume(i).abs() as f64;
                }
            }
        }
        let (bulge, bulge_v) = match low {
            Some((j, z)) => {
                // Speed of the plate material in that row within 2 calibres, by mass.
                let (mut mv, mut mm) = (0.0, 0.0);
                for i in GHOST..GHOST + l.nx {
                    if r_lo(i) > 2.0 * calibre {
                        break;
                    }
                    let k = m * l.n + l.idx(i, j);
                    let mass = f.vf[k] as f64 * f.rho[k] as f64 * l.volume(i).abs() as f64;
                    mv += mass * -cell_u(i, j).1;
                    mm += mass;
                }
                // z is a cell centre: the face lies half a cell lower.
                let face = z - 0.5 * l.dy as f64;
                (
                    (p.rear_m - face).max(0.0),
                    if mm > 0.0 { mv / mm } else { 0.0 },
                )
            }
            None => (0.0, 0.0),
        };
        let thickness = p.front_m - p.rear_m;
        let pen = if nose.is_finite() {
            (p.front_m - (nose - 0.5 * l.dy as f64)).clamp(0.0, thickness)
        } else {
            0.0
        };
        plates.push(PlateState {
            material: deck.materials[m].name.clone(),
            front_m: p.front_m,
            rear_m: p.rear_m,
            max_penetration_m: pen,
            bulge_m: bulge,
            bulge_velocity_m_s: bulge_v,
            hole_diameter_m: if hole.is_finite() { 2.0 * hole } else { 0.0 },
            debris_mass_kg: debris,
        });
    }
    // Residual: projectile material below the lowest point of the last plate's body; and,
    // for the complete-penetration criteria of a ballistic-limit study, what else lies
    // there: each part's mass, the plate debris, the deepest material.
    let z_floor = *floors.last().expect("a ballistic scene has a plate");
    let left = |m: usize| left_kg.get(m).copied().unwrap_or(0.0).max(0.0);
    let plate_mats: Vec<usize> = spec.plates.iter().map(|p| p.material).collect();
    let mut part_beyond: Vec<f64> = pm.iter().map(|&m| left(m)).collect();
    let mut debris_beyond: f64 = plate_mats.iter().map(|&m| left(m)).sum();
    let rear = spec.plates.last().map_or(0.0, |p| p.rear_m);
    // Material gone through the far side puts the deepest point there, unless it is a trace.
    let gone: f64 = pm.iter().map(|&m| left(m)).sum();
    let left_total: f64 = (0..l.nmat).map(left).sum();
    let mut deepest = if left_total > LEFT_TRACE_FRACTION * (pmass + gone) {
        rear - l.y0 as f64
    } else {
        0.0f64
    };
    let (mut rmass, mut rmom) = (0.0, 0.0);
    for j in GHOST..GHOST + l.ny {
        if z_of(j) >= z_floor {
            break;
        }
        for i in GHOST..GHOST + l.nx {
            let c = l.idx(i, j);
            let vol = l.volume(i).abs() as f64;
            let (_, uz) = cell_u(i, j);
            let mass_of = |m: usize| f.vf[m * l.n + c] as f64 * f.rho[m * l.n + c] as f64 * vol;
            for (k, &m) in pm.iter().enumerate() {
                let mass = mass_of(m);
                rmass += mass;
                rmom += mass * -uz;
                part_beyond[k] += mass;
            }
            for &m in &plate_mats {
                debris_beyond += mass_of(m);
            }
            let fill: f32 = (0..l.nmat).map(|m| f.vf[m * l.n + c]).sum();
            if fill >= PRESENT_FRACTION {
                deepest = deepest.max(rear - (z_of(j) - 0.5 * l.dy as f64));
            }
        }
    }
    // Speed of what is still in the grid; the mass includes what has left it beyond (the
    // Tracker books the speed that part left with).
    let rvel = if rmass > 0.0 { rmom / rmass } else { 0.0 };
    let in_grid = rmass;
    let rmass = rmass + gone;
    for ((p, b), &m) in parts.iter_mut().zip(&part_beyond).zip(&pm) {
        p.beyond_rear_kg = *b;
        let whole = p.mass_kg + left(m);
        p.beyond_rear_fraction = if whole > 0.0 { b / whole } else { 0.0 };
    }
    let holed = plates.last().is_some_and(|p| p.hole_diameter_m > 0.0);
    let moving_away = rvel > 0.0 || (in_grid < RESIDUAL_MASS_FRACTION * pmass && gone > 0.0);
    let perforated = holed && rmass >= RESIDUAL_MASS_FRACTION * (pmass + gone) && moving_away;
    let mut failed = serde_json::Map::new();
    if l.strength {
        for (m, mat) in deck.materials.iter().enumerate() {
            let mut mf = 0.0;
            for j in GHOST..GHOST + l.ny {
                for i in GHOST..GHOST + l.nx {
                    let c = l.idx(i, j);
                    let k = m * l.n + c;
                    // A fluid carries no damage.
                    if l.solid(m) && f.vf[k] > 0.0 && f.sv[l.sidx(S_DMG, m, c)] >= FAILED_DAMAGE {
                        mf += f.vf[k] as f64 * f.rho[k] as f64 * l.volume(i).abs() as f64;
                    }
                }
            }
            failed.insert(mat.name.clone(), serde_json::json!(mf));
        }
    }
    Outcome {
        t_s: t,
        perforated,
        perforation_time_s: None,
        residual_velocity_m_s: if perforated { rvel } else { 0.0 },
        residual_mass_kg: if perforated { rmass } else { 0.0 },
        nose_m: if nose.is_finite() { nose } else { f64::NAN },
        tail_m: if tail.is_finite() { tail } else { f64::NAN },
        projectile_mass_kg: pmass,
        left_grid_kg: gone,
        residual_in_grid_kg: if perforated { in_grid } else { 0.0 },
        behind_kg: in_grid,
        behind_velocity_m_s: rvel,
        projectile_kinetic_energy_j: pke,
        plates,
        parts,
        failed_mass_kg: failed,
        debris_beyond_rear_kg: debris_beyond,
        beyond_rear_m: deepest,
        max_beyond_rear_m: deepest,
    }
}

/// The one-line verdict, e.g. "stopped: penetrator at rest 3.1 mm into the plate, bulge
/// 2.4 mm, 42 µs" (`decided`: why the run ended).
pub fn verdict(o: &Outcome, ke0_j: f64, decided: &str) -> String {
    let mm = |x: f64| x * 1e3;
    let last = o.plates.last();
    let t_us = o.t_s * 1e6;
    if o.perforated {
        format!(
            "perforated: residual {:.0} m/s, {:.2} g beyond the plate, hole {:.1} mm, at {:.1} µs ({decided})",
            o.residual_velocity_m_s,
            o.residual_mass_kg * 1e3,
            last.map_or(0.0, |p| mm(p.hole_diameter_m)),
            o.perforation_time_s.unwrap_or(o.t_s) * 1e6
        )
    } else {
        let ke = if ke0_j > 0.0 {
            o.projectile_kinetic_energy_j / ke0_j
        } else {
            0.0
        };
        // The plate the nose got deepest into, in flight order.
        let (k, p) = o
            .plates
            .iter()
            .enumerate()
            .rfind(|(_, p)| p.max_penetration_m > 0.0)
            .unwrap_or((0, &o.plates[0]));
        let what = if decided == "stopped" {
            "stopped"
        } else {
            "undecided"
        };
        format!(
            "{what}: nose {:.2} mm into plate {} of {}, bulge {:.2} mm, projectile KE {:.1} % of its start, {t_us:.1} µs",
            mm(p.max_penetration_m),
            k + 1,
            o.plates.len(),
            mm(p.bulge_m),
            100.0 * ke
        )
    }
}

/// Follows the outcome through a run and decides when it is settled (`[stop]`).
#[derive(Serialize, serde::Deserialize, Clone, Debug)]
pub struct Tracker {
    /// The projectile's kinetic energy at the start [J].
    pub ke0_j: f64,
    pub next_check_s: f64,
    pub perforation_time_s: Option<f64>,
    /// Since when every part has been at rest or moving back (`rest_velocity_fraction`).
    pub rest_since_s: Option<f64>,
    /// The nose's z when that window began [m].
    rest_nose_m: f64,
    /// Projectile mass that has left through the far side, the momentum it took along −z,
    /// and the speed of the projectile material behind the plate at the last measurement.
    gone_kg: f64,
    gone_momentum: f64,
    behind_velocity_m_s: Option<f64>,
    /// (t, residual velocity, residual mass) since the perforation.
    samples: Vec<(f64, f64, f64)>,
    pub last: Option<Outcome>,
    /// At every measurement: t, the projectile's and each part's velocity along the flight
    /// [m/s], and the nose's depth below the first plate's struck face [m].
    pub series: Vec<(f64, Vec<f64>, f64)>,
}

impl Tracker {
    pub fn new(scene: &Scene, spec: &BallisticSpec, f: &HostFields, t: f64) -> Tracker {
        let o = measure(scene, spec, f, t, &[]);
        Tracker {
            ke0_j: o.projectile_kinetic_energy_j,
            next_check_s: t,
            perforation_time_s: None,
            rest_since_s: None,
            rest_nose_m: f64::NAN,
            gone_kg: 0.0,
            gone_momentum: 0.0,
            behind_velocity_m_s: None,
            samples: Vec::new(),
            series: Vec::new(),
            last: Some(o),
        }
    }

    /// Measure at time t; the stop reason once the outcome is decided: "stopped" (the
    /// projectile's kinetic energy below `ke_fraction` of its start, or every part at rest
    /// or moving back for the steady window; no perforation) or
    /// "perforated" (the residual's velocity and mass steady to `steady_tolerance` over
    /// `steady_window`).
    pub fn update(
        &mut self,
        scene: &Scene,
        spec: &BallisticSpec,
        stop: &crate::deck::ballistic::StopSpec,
        f: &HostFields,
        t: f64,
        left_kg: &[f64],
    ) -> Option<&'static str> {
        let mut o = measure(scene, spec, f, t, left_kg);
        self.next_check_s = t + stop.check_interval_s;
        // Projectile material that left through the far side since the last measurement
        // left at the speed it had then (in void nothing slows it down): its momentum is
        // booked, so the residual speed is that of the whole residual, not of the bits still
        // in the grid.
        let dm = o.left_grid_kg - self.gone_kg;
        if dm > 0.0 {
            let v = self.behind_velocity_m_s.unwrap_or(o.behind_velocity_m_s);
            self.gone_momentum += dm * v;
            self.gone_kg = o.left_grid_kg;
        }
        if o.behind_kg > 0.0 {
            self.behind_velocity_m_s = Some(o.behind_velocity_m_s);
        }
        let mut decided = None;
        if o.perforated {
            let whole = o.residual_in_grid_kg + self.gone_kg;
            if whole > 0.0 {
                o.residual_velocity_m_s =
                    (o.residual_in_grid_kg * o.behind_velocity_m_s + self.gone_momentum) / whole;
            }
            self.rest_since_s = None;
            let tp = *self.perforation_time_s.get_or_insert(t);
            let (v, m) = (o.residual_velocity_m_s, o.residual_mass_kg);
            self.samples.push((t, v, m));
            if t - tp >= stop.steady_window_s {
                // Steady: neither the residual's speed nor its mass (the projectile still
                // coming through the hole) moved by more than the tolerance.
                let (mut dv, mut dm) = (0f64, 0f64);
                for (_, x, y) in self
                    .samples
                    .iter()
                    .filter(|s| s.0 >= t - stop.steady_window_s)
                {
                    dv = dv.max((x - v).abs());
                    dm = dm.max((y - m).abs());
                }
                if dv <= stop.steady_tolerance * v.abs() && dm <= stop.steady_tolerance * m {
                    decided = Some("perforated");
                }
            }
        } else {
            // A perforation that does not hold is none: its time and samples start again.
            self.samples.clear();
            self.perforation_time_s = None;
            if self.ke0_j > 0.0 && o.projectile_kinetic_energy_j < stop.ke_fraction * self.ke0_j {
                decided = Some("stopped");
            }
            // Arrested: no part still advancing (their splash and rebound keep kinetic
            // energy), held over the steady window.
            // A part's mean speed can hide a piece still advancing under its own backward
            // splash: the nose (the deepest projectile material) must also have held its
            // depth, to a cell, since the window began.
            let v_rest = stop.rest_velocity_fraction * spec.velocity_m_s;
            let arrested = o
                .parts
                .iter()
                .all(|p| p.mass_kg <= 0.0 || p.velocity_m_s <= v_rest);
            let dz = scene.layout.dy as f64;
            match (arrested, self.rest_since_s) {
                (true, Some(t0)) if o.nose_m >= self.rest_nose_m - dz => {
                    if t - t0 >= stop.steady_window_s {
                        decided = Some("stopped");
                    }
                }
                (true, _) => {
                    self.rest_since_s = Some(t);
                    self.rest_nose_m = o.nose_m;
                }
                (false, _) => self.rest_since_s = None,
            }
        }
        o.perforation_time_s = self.perforation_time_s;
        if let Some(prev) = &self.last {
            o.max_beyond_rear_m = o.max_beyond_rear_m.max(prev.max_beyond_rear_m);
        }
        let (mut mv, mut mass) = (0.0, 0.0);
        let mut v = vec![0.0];
        for p in &o.parts {
            mv += p.mass_kg * p.velocity_m_s;
            mass += p.mass_kg;
            v.push(p.velocity_m_s);
        }
        v[0] = if mass > 0.0 { mv / mass } else { 0.0 };
        // The nose's lower face, as max_penetration_m measures it.
        let depth = spec.plates[0].front_m - (o.nose_m - 0.5 * scene.layout.dy as f64);
        self.series
            .push((t, v, if depth.is_finite() { depth } else { 0.0 }));
        self.last = Some(o);
        decided
    }
}

/// The plate's body: the 4-connected set of cells holding at least SOLID_FRACTION of
/// material m with the most mass (its other pieces are debris). Indexed (j − G)·nx + (i − G).
pub fn plate_body(scene: &Scene, f: &HostFields, m: usize) -> Vec<bool> {
    let l = &scene.layout;
    let (nx, ny) = (l.nx, l.ny);
    let solid = |a: usize, b: usize| f.vf[m * l.n + l.idx(a + GHOST, b + GHOST)] >= SOLID_FRACTION;
    let mut label = vec![usize::MAX; nx * ny];
    let mut best = (0.0, usize::MAX);
    let mut stack = Vec::new();
    let mut next = 0;
    for b0 in 0..ny {
        for a0 in 0..nx {
            if label[b0 * nx + a0] != usize::MAX || !solid(a0, b0) {
                continue;
            }
            let id = next;
            next += 1;
            let mut mass = 0.0;
            label[b0 * nx + a0] = id;
            stack.push((a0, b0));
            while let Some((a, b)) = stack.pop() {
                let k = m * l.n + l.idx(a + GHOST, b + GHOST);
                mass += f.vf[k] as f64 * f.rho[k] as f64 * l.volume(a + GHOST).abs() as f64;
                let mut visit = |x: usize, y: usize| {
                    if label[y * nx + x] == usize::MAX && solid(x, y) {
                        label[y * nx + x] = id;
                        stack.push((x, y));
                    }
                };
                if a > 0 {
                    visit(a - 1, b);
                }
                if a + 1 < nx {
                    visit(a + 1, b);
                }
                if b > 0 {
                    visit(a, b - 1);
                }
                if b + 1 < ny {
                    visit(a, b + 1);
                }
            }
            if mass > best.0 {
                best = (mass, id);
            }
        }
    }
    label
        .iter()
        .map(|&x| x == best.1 && x != usize::MAX)
        .collect()
}
