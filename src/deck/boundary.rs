//! `[boundary]`: the condition on each side of the grid.

use serde::Deserialize;

use super::grid::{Geometry, GridSpec};
use super::schema::finite;
use super::{DeckError, Source};

#[derive(Deserialize, Debug, Clone)]
#[serde(untagged)]
pub enum BcRaw {
    Name(String),
    Velocity(VelocityBcRaw),
    Open(OpenBcRaw),
}

/// `{ kind = "non_reflecting", pressure = p_ref }`.
#[derive(Deserialize, Debug, Clone)]
#[serde(deny_unknown_fields)]
pub struct OpenBcRaw {
    pub kind: String,
    #[serde(default)]
    pub pressure: f64,
}

#[derive(Deserialize, Debug, Clone)]
#[serde(deny_unknown_fields)]
pub struct VelocityBcRaw {
    pub velocity: f64,
    #[serde(default)]
    pub t_start: f64,
    pub t_stop: Option<f64>,
}

#[derive(Deserialize, Debug, Default)]
#[serde(deny_unknown_fields)]
pub struct BoundaryRaw {
    pub x_low: Option<BcRaw>,
    pub x_high: Option<BcRaw>,
    pub y_low: Option<BcRaw>,
    pub y_high: Option<BcRaw>,
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Bc {
    /// Reflecting wall / symmetry plane.
    Wall,
    /// The r = 0 axis of an axisymmetric grid (reflecting for all fields).
    Axis,
    /// Zero-gradient outflow.
    Transmit,
    /// No-slip wall: boundary nodes at rest in both directions (a clamped plate rim).
    Clamped,
    /// Non-reflecting (characteristic) side with far-field pressure p_ref.
    NonReflecting { pressure_pa: f64 },
    /// Prescribed normal velocity between t_start and t_stop (a wall outside that window).
    Velocity {
        velocity_m_s: f64,
        t_start_s: f64,
        t_stop_s: f64,
    },
}

/// Check `[boundary]`: low and high x, then low and high y.
pub(super) fn check(
    raw_b: &BoundaryRaw,
    grid: &GridSpec,
    src: &Source,
) -> Result<[Bc; 4], DeckError> {
    let (geometry, dim, lower_m) = (grid.geometry, grid.dim, grid.lower_m);
    let bc_of = |key: &str, raw: &Option<BcRaw>, axis: usize, low: bool| -> Result<Bc, DeckError> {
        let default = if geometry == Geometry::Axisymmetric && axis == 0 && low && lower_m[0] == 0.0
        {
            Bc::Axis
        } else {
            Bc::Wall
        };
        let bc = match raw {
            None => default,
            Some(BcRaw::Name(n)) => match n.as_str() {
                "wall" | "symmetry" => Bc::Wall,
                "axis" => Bc::Axis,
                "transmit" => Bc::Transmit,
                "clamped" => Bc::Clamped,
                "non_reflecting" => Bc::NonReflecting { pressure_pa: 0.0 },
                _ => {
                    return Err(src.error(
                        key,
                        format!("expected \"wall\", \"symmetry\", \"axis\", \"transmit\", \"clamped\", \"non_reflecting\", {{ velocity = … }} or {{ kind = \"non_reflecting\", pressure = … }}, got \"{n}\""),
                    ))
                }
            },
            Some(BcRaw::Open(o)) => {
                if o.kind != "non_reflecting" {
                    return Err(src.error(
                        key,
                        format!("expected kind = \"non_reflecting\", got \"{}\"", o.kind),
                    ));
                }
                if !o.pressure.is_finite() || o.pressure.abs() > f32::MAX as f64 {
                    return Err(src.error(key, "expected a finite reference pressure [Pa]"));
                }
                Bc::NonReflecting {
                    pressure_pa: o.pressure,
                }
            }
            Some(BcRaw::Velocity(v)) => {
                let t_stop = v.t_stop.unwrap_or(f64::INFINITY);
                if !v.velocity.is_finite() || !v.t_start.is_finite() || t_stop < v.t_start {
                    return Err(src.error(key, "expected finite velocity and t_stop ≥ t_start"));
                }
                finite(src, &format!("{key}.velocity"), v.velocity)?;
                Bc::Velocity {
                    velocity_m_s: v.velocity,
                    t_start_s: v.t_start,
                    t_stop_s: t_stop,
                }
            }
        };
        if bc == Bc::Axis
            && !(geometry == Geometry::Axisymmetric && axis == 0 && low && lower_m[0] == 0.0)
        {
            return Err(src.error(
                key,
                "\"axis\" is only the r = 0 side (x_low) of an axisymmetric grid",
            ));
        }
        if geometry == Geometry::Axisymmetric
            && axis == 0
            && low
            && lower_m[0] == 0.0
            && bc != Bc::Axis
        {
            return Err(src.error(
                key,
                "an axisymmetric grid starting at r = 0 needs x_low = \"axis\"",
            ));
        }
        if axis >= dim && raw.is_some() {
            return Err(src.error(key, "this boundary does not exist on a 1D grid"));
        }
        Ok(bc)
    };
    let b = raw_b;
    let boundaries = [
        bc_of("boundary.x_low", &b.x_low, 0, true)?,
        bc_of("boundary.x_high", &b.x_high, 0, false)?,
        bc_of("boundary.y_low", &b.y_low, 1, true)?,
        bc_of("boundary.y_high", &b.y_high, 1, false)?,
    ];
    Ok(boundaries)
}
