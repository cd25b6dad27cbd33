//! The bullet library `decks/bullets.toml` (compiled in): parametric axisymmetric outlines
//! and their parts as disjoint polygons in (z, r), z from the tip towards the base. The
//! file's header describes the outline; `tests/bullets.rs` checks every bullet's masses.

use serde::Deserialize;

/// The library text, as shipped.
pub const BULLETS_TOML: &str = include_str!("../../decks/bullets.toml");

/// Samples along a curved nose: the ogive's chord error is then below 1e-4 of the radius.
const NOSE_SEGMENTS: usize = 96;

#[derive(Deserialize, Debug, Clone)]
#[serde(deny_unknown_fields)]
pub struct JacketRaw {
    pub material: String,
    /// Radial wall thickness [m].
    pub wall: f64,
    /// Length of the solid jacket nose from the tip [m].
    pub tip: f64,
    pub mass: f64,
}

#[derive(Deserialize, Debug, Clone)]
#[serde(deny_unknown_fields)]
pub struct PenetratorRaw {
    pub material: String,
    /// Distance of its point behind the bullet's tip [m].
    pub front: f64,
    pub length: f64,
    pub diameter: f64,
    pub mass: f64,
}

#[derive(Deserialize, Debug, Clone)]
#[serde(deny_unknown_fields)]
pub struct CoreRaw {
    pub material: String,
    pub mass: f64,
}

#[derive(Deserialize, Debug, Clone)]
#[serde(deny_unknown_fields)]
pub struct Bullet {
    pub description: String,
    pub threat: String,
    /// Nominal impact speed of the threat [m/s].
    pub velocity: f64,
    pub diameter: f64,
    pub length: f64,
    /// "ogive" or "cone".
    pub nose: String,
    pub nose_length: f64,
    #[serde(default)]
    pub meplat_diameter: f64,
    #[serde(default)]
    pub boat_tail_length: f64,
    pub base_diameter: Option<f64>,
    /// Nominal total mass [kg].
    pub mass: f64,
    pub jacket: Option<JacketRaw>,
    pub penetrator: Option<PenetratorRaw>,
    pub core: CoreRaw,
    pub source: String,
}

/// One part of a bullet: its name ("penetrator", "core", "jacket"), library material,
/// nominal mass and outline (closed polygon of (z, r) points, z from the tip).
#[derive(Clone, Debug)]
pub struct Part {
    pub name: &'static str,
    pub material: String,
    pub nominal_mass_kg: f64,
    pub polygon: Vec<[f64; 2]>,
}

/// All bullets, in file order.
pub fn library() -> Result<Vec<(String, Bullet)>, String> {
    let table: toml::Table =
        toml::from_str(BULLETS_TOML).map_err(|e| format!("decks/bullets.toml: {e}"))?;
    let mut out = Vec::new();
    for (name, v) in table {
        let b: Bullet = v
            .try_into()
            .map_err(|e| format!("decks/bullets.toml: bullet \"{name}\": {e}"))?;
        b.check()
            .map_err(|e| format!("decks/bullets.toml: bullet \"{name}\": {e}"))?;
        out.push((name, b));
    }
    Ok(out)
}

/// One bullet by name.
pub fn lookup(name: &str) -> Result<Bullet, String> {
    let all = library()?;
    let names: Vec<&str> = all.iter().map(|(n, _)| n.as_str()).collect();
    all.iter()
        .find(|(n, _)| n == name)
        .map(|(_, b)| b.clone())
        .ok_or_else(|| {
            format!("no bullet \"{name}\" in decks/bullets.toml; expected one of {names:?}")
        })
}

/// Volume of the solid a closed (z, r) polygon sweeps about the axis [m³]: the sum over
/// its edges of the frustum volumes π/3 Δz (r₁² + r₁r₂ + r₂²) (Pappus), magnitude.
pub fn revolved_volume(poly: &[[f64; 2]]) -> f64 {
    let n = poly.len();
    let mut v = 0.0;
    for k in 0..n {
        let (a, b) = (poly[k], poly[(k + 1) % n]);
        v += std::f64::consts::PI / 3.0 * (b[0] - a[0]) * (a[1] * a[1] + a[1] * b[1] + b[1] * b[1]);
    }
    v.abs()
}

impl Bullet {
    fn check(&self) -> Result<(), String> {
        let pos = |what: &str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(format!("{what} must be positive, got {v}"))
            }
        };
        pos("diameter", self.diameter)?;
        pos("length", self.length)?;
        pos("nose_length", self.nose_length)?;
        if self.nose != "ogive" && self.nose != "cone" {
            return Err(format!(
                "nose: expected \"ogive\" or \"cone\", got \"{}\"",
                self.nose
            ));
        }
        if self.nose_length + self.boat_tail_length > self.length {
            return Err("nose_length + boat_tail_length exceed the length".into());
        }
        if !(0.0..self.diameter).contains(&self.meplat_diameter) {
            return Err("meplat_diameter must lie in [0, diameter)".into());
        }
        if let Some(j) = &self.jacket {
            pos("jacket.wall", j.wall)?;
            if j.wall * 2.0 >= self.diameter || j.tip < 0.0 || j.tip >= self.length {
                return Err("the jacket's wall or tip leaves no cavity".into());
            }
        }
        if let Some(p) = &self.penetrator {
            pos("penetrator.length", p.length)?;
            pos("penetrator.diameter", p.diameter)?;
            if p.front < self.cavity_start() || p.front + p.length > self.length {
                return Err("the penetrator must lie inside the jacket's cavity".into());
            }
        }
        Ok(())
    }

    fn radius(&self) -> f64 {
        0.5 * self.diameter
    }

    /// Outer radius at distance z behind the tip.
    pub fn outer_radius(&self, z: f64) -> f64 {
        let (r, ln, l) = (self.radius(), self.nose_length, self.length);
        let rm = 0.5 * self.meplat_diameter;
        if z < ln {
            if self.nose == "cone" {
                return rm + (r - rm) * z / ln;
            }
            // Tangent ogive through (0, r_m) meeting the body at (ln, r): its radius is
            // ρ = ((r − r_m)² + ln²) / (2 (r − r_m)).
            let a = r - rm;
            let rho = (a * a + ln * ln) / (2.0 * a);
            return (rho * rho - (ln - z) * (ln - z)).max(0.0).sqrt() + r - rho;
        }
        let bt = self.boat_tail_length;
        if bt > 0.0 && z > l - bt {
            let rb = 0.5 * self.base_diameter.unwrap_or(self.diameter);
            return r + (rb - r) * (z - (l - bt)) / bt;
        }
        r
    }

    fn cavity_start(&self) -> f64 {
        self.jacket.as_ref().map_or(0.0, |j| j.tip)
    }

    /// Cavity radius (inside the jacket) at z; the whole outline without a jacket.
    pub fn cavity_radius(&self, z: f64) -> f64 {
        match &self.jacket {
            None => self.outer_radius(z),
            Some(j) if z >= j.tip => (self.outer_radius(z) - j.wall).max(0.0),
            Some(_) => 0.0,
        }
    }

    /// Sample positions: the nose finely, every corner, and where the cavity or the
    /// penetrator's radius limit meets the jacket's inner surface.
    fn samples(&self) -> Vec<f64> {
        let l = self.length;
        let mut z: Vec<f64> = (0..=NOSE_SEGMENTS)
            .map(|k| self.nose_length * k as f64 / NOSE_SEGMENTS as f64)
            .collect();
        z.extend([l - self.boat_tail_length, l, self.cavity_start()]);
        let crossing = |f: &dyn Fn(f64) -> f64| -> Option<f64> {
            // f rises along the nose; bisect its sign change on [tip, nose_length].
            let (mut a, mut b) = (self.cavity_start(), self.nose_length);
            if a >= b || f(a) >= 0.0 || f(b) <= 0.0 {
                return None;
            }
            for _ in 0..80 {
                let c = 0.5 * (a + b);
                if f(c) < 0.0 {
                    a = c;
                } else {
                    b = c;
                }
            }
            Some(0.5 * (a + b))
        };
        if let Some(j) = &self.jacket {
            z.extend(crossing(&|x| self.outer_radius(x) - j.wall));
        }
        if let Some(p) = &self.penetrator {
            z.extend([p.front, p.front + p.length]);
            let rp = 0.5 * p.diameter;
            z.extend(crossing(&|x| self.cavity_radius(x) - rp));
        }
        z.sort_by(f64::total_cmp);
        z.dedup_by(|a, b| (*a - *b).abs() < 1e-12);
        z.retain(|x| (0.0..=l).contains(x));
        z
    }

    /// The parts, innermost first (penetrator, core, jacket: the onion-skin order of a
    /// deck's materials), as disjoint polygons that together fill the outline.
    pub fn parts(&self) -> Vec<Part> {
        let z = self.samples();
        let l = self.length;
        let tip = self.cavity_start();
        let inner: Vec<[f64; 2]> = z
            .iter()
            .filter(|&&x| x >= tip)
            .map(|&x| [x, self.cavity_radius(x)])
            .collect();
        let mut parts = Vec::new();
        let pen_limit = |x: f64| match &self.penetrator {
            Some(p) => self.cavity_radius(x).min(0.5 * p.diameter),
            None => 0.0,
        };
        if let Some(p) = &self.penetrator {
            let (a, b) = (p.front, p.front + p.length);
            let mut poly = vec![[a, 0.0]];
            poly.extend(
                z.iter()
                    .filter(|&&x| x >= a && x <= b)
                    .map(|&x| [x, pen_limit(x)]),
            );
            poly.push([b, 0.0]);
            parts.push(Part {
                name: "penetrator",
                material: p.material.clone(),
                nominal_mass_kg: p.mass,
                polygon: poly,
            });
        }
        // Core: the cavity, less the penetrator.
        let mut core = vec![[tip, 0.0]];
        core.extend(inner.iter().copied());
        core.push([l, 0.0]);
        if let Some(p) = &self.penetrator {
            let (a, b) = (p.front, p.front + p.length);
            core.push([b, 0.0]);
            core.extend(
                z.iter()
                    .rev()
                    .filter(|&&x| x >= a && x <= b)
                    .map(|&x| [x, pen_limit(x)]),
            );
            core.push([a, 0.0]);
        }
        parts.push(Part {
            name: "core",
            material: self.core.material.clone(),
            nominal_mass_kg: self.core.mass,
            polygon: core,
        });
        if let Some(j) = &self.jacket {
            // The outline out along the surface, back along the cavity, down the axis.
            let mut poly = vec![[0.0, 0.0]];
            poly.extend(z.iter().map(|&x| [x, self.outer_radius(x)]));
            poly.extend(inner.iter().rev().copied());
            poly.push([tip, 0.0]);
            parts.push(Part {
                name: "jacket",
                material: j.material.clone(),
                nominal_mass_kg: j.mass,
                polygon: poly,
            });
        }
        parts
    }

    /// The whole outline as one polygon.
    pub fn outline(&self) -> Vec<[f64; 2]> {
        let mut poly = vec![[0.0, 0.0]];
        poly.extend(self.samples().iter().map(|&x| [x, self.outer_radius(x)]));
        poly.push([self.length, 0.0]);
        poly
    }
}
