//! `[[region]]`: the shapes that fill the grid, in order.

use serde::Deserialize;

use super::grid::{Geometry, GridSpec};
use super::material::find_material;
use super::schema::{finite, positive, vec2};
use super::{DeckError, Source};
use crate::materials::Material;

#[derive(Deserialize, Debug, Clone)]
#[serde(deny_unknown_fields)]
pub struct RegionRaw {
    pub material: String,
    /// "all", "box", "cylinder" or "polyline".
    pub shape: String,
    pub lower: Option<Vec<f64>>,
    pub upper: Option<Vec<f64>>,
    pub radius: Option<f64>,
    pub center: Option<Vec<f64>>,
    pub z_range: Option<Vec<f64>>,
    pub points: Option<Vec<Vec<f64>>>,
    pub velocity: Option<Vec<f64>>,
    pub density: Option<f64>,
    pub energy: Option<f64>,
    pub pressure: Option<f64>,
}

#[derive(Clone, Debug)]
pub enum Shape {
    All,
    /// Axis-aligned box in grid coordinates ((x,y) or (r,z)).
    Box {
        lower: [f64; 2],
        upper: [f64; 2],
    },
    /// Planar: disk of `radius` about `center`. Axisymmetric: r ≤ radius, z in `z_range`.
    Cylinder {
        radius: f64,
        center: [f64; 2],
        z_range: [f64; 2],
    },
    /// Closed polygon, points in grid coordinates ((x,y); axisymmetric: given as (z,r)).
    Polygon {
        points: Vec<[f64; 2]>,
    },
}

#[derive(Clone, Debug)]
pub struct Region {
    /// Index into `Deck::materials`, or None for void.
    pub material: Option<usize>,
    pub shape: Shape,
    pub velocity_m_s: [f64; 2],
    pub density_kg_m3: Option<f64>,
    pub energy_j_kg: Option<f64>,
    pub pressure_pa: Option<f64>,
}

/// Check every `[[region]]` against the grid and the materials.
pub(super) fn check(
    raws: &[RegionRaw],
    grid: &GridSpec,
    materials: &[Material],
    src: &Source,
) -> Result<Vec<Region>, DeckError> {
    let (geometry, dim) = (grid.geometry, grid.dim);
    let find_mat = |key: &str, name: &str| find_material(materials, src, key, name);
    if raws.is_empty() {
        return Err(src.error("region", "expected at least one [[region]]"));
    }
    let sdim = dim.min(2);
    let mut regions = Vec::new();
    for (i, r) in raws.iter().enumerate() {
        let key = format!("region.{i}");
        let material = find_mat(&format!("{key}.material"), &r.material)?;
        let allowed: &[&str] = match r.shape.as_str() {
            "all" => &[],
            "box" => &["lower", "upper"],
            "cylinder" => &["radius", "center", "z_range"],
            "polyline" => &["points"],
            other => {
                return Err(src.error(
                    &format!("{key}.shape"),
                    format!(
                        "expected \"all\", \"box\", \"cylinder\" or \"polyline\", got \"{other}\""
                    ),
                ))
            }
        };
        let given = [
            ("lower", r.lower.is_some()),
            ("upper", r.upper.is_some()),
            ("radius", r.radius.is_some()),
            ("center", r.center.is_some()),
            ("z_range", r.z_range.is_some()),
            ("points", r.points.is_some()),
        ];
        for (name, present) in given {
            if present && !allowed.contains(&name) {
                return Err(src.error(
                    &format!("{key}.{name}"),
                    format!(
                        "`{name}` does not belong to shape \"{}\" (expected only {allowed:?})",
                        r.shape
                    ),
                ));
            }
        }
        let need = |name: &str| {
            src.error(
                &format!("{key}.{name}"),
                format!("shape \"{}\" needs `{name}`", r.shape),
            )
        };
        let shape = match r.shape.as_str() {
            "all" => Shape::All,
            "box" => {
                let lo = vec2(
                    src,
                    &format!("{key}.lower"),
                    r.lower.as_ref().ok_or_else(|| need("lower"))?,
                    sdim,
                )?;
                let hi = vec2(
                    src,
                    &format!("{key}.upper"),
                    r.upper.as_ref().ok_or_else(|| need("upper"))?,
                    sdim,
                )?;
                if (0..sdim).any(|d| hi[d] <= lo[d]) {
                    return Err(src.error(&format!("{key}.upper"), "expected upper > lower"));
                }
                Shape::Box {
                    lower: lo,
                    upper: hi,
                }
            }
            "cylinder" => {
                if dim != 2 {
                    return Err(src.error(&format!("{key}.shape"), "a cylinder needs a 2D grid"));
                }
                let radius = positive(
                    src,
                    &format!("{key}.radius"),
                    r.radius.ok_or_else(|| need("radius"))?,
                )?;
                match geometry {
                    Geometry::Planar => Shape::Cylinder {
                        radius,
                        center: vec2(
                            src,
                            &format!("{key}.center"),
                            r.center.as_ref().ok_or_else(|| need("center"))?,
                            2,
                        )?,
                        z_range: [0.0, 0.0],
                    },
                    Geometry::Axisymmetric => {
                        let z = vec2(
                            src,
                            &format!("{key}.z_range"),
                            r.z_range.as_ref().ok_or_else(|| need("z_range"))?,
                            2,
                        )?;
                        if z[1] <= z[0] {
                            return Err(
                                src.error(&format!("{key}.z_range"), "expected z_high > z_low")
                            );
                        }
                        Shape::Cylinder {
                            radius,
                            center: [0.0, 0.0],
                            z_range: z,
                        }
                    }
                }
            }
            _ => {
                let points = r.points.as_ref().ok_or_else(|| need("points"))?;
                if dim != 2 {
                    return Err(src.error(&format!("{key}.points"), "a polyline needs a 2D grid"));
                }
                if points.len() < 3 {
                    return Err(src.error(&format!("{key}.points"), "expected at least 3 points"));
                }
                let mut pts = Vec::new();
                for p in points {
                    let v = vec2(src, &format!("{key}.points"), p, 2)?;
                    // Axisymmetric polylines are written (z, r); store as grid (r, z).
                    pts.push(match geometry {
                        Geometry::Axisymmetric => [v[1], v[0]],
                        Geometry::Planar => v,
                    });
                }
                Shape::Polygon { points: pts }
            }
        };
        let velocity_m_s = match &r.velocity {
            Some(v) => vec2(src, &format!("{key}.velocity"), v, sdim)?,
            None => [0.0, 0.0],
        };
        if let Some(d) = r.density {
            positive(src, &format!("{key}.density"), d)?;
        }
        if let Some(e) = r.energy {
            if !(e.is_finite() && e >= 0.0) {
                return Err(src.error(
                    &format!("{key}.energy"),
                    format!("expected energy ≥ 0 [J/kg], got {e}"),
                ));
            }
        }
        if let Some(p) = r.pressure {
            finite(src, &format!("{key}.pressure"), p)?;
            if r.energy.is_some() {
                return Err(src.error(
                    &format!("{key}.pressure"),
                    "give energy or pressure, not both",
                ));
            }
        }
        if material.is_none() && (r.density.is_some() || r.energy.is_some() || r.pressure.is_some())
        {
            return Err(src.error(
                &format!("{key}.material"),
                "void carries no density, energy or pressure",
            ));
        }
        regions.push(Region {
            material,
            shape,
            velocity_m_s,
            density_kg_m3: r.density,
            energy_j_kg: r.energy,
            pressure_pa: r.pressure,
        });
    }
    Ok(regions)
}
