//! `[output]`: PNG, VTK, lineouts, history and checkpoints.

use serde::Deserialize;

use super::grid::GridSpec;
use super::time::TimeSpec;
use super::{DeckError, Source};

#[derive(Deserialize, Debug, Default)]
#[serde(deny_unknown_fields)]
pub struct OutputRaw {
    pub png_times: Option<Vec<f64>>,
    pub fields: Option<Vec<String>>,
    #[serde(default)]
    pub history_interval: Option<i64>,
    #[serde(default)]
    pub lineouts: Vec<LineoutRaw>,
    pub png_width: Option<i64>,
    /// Write VTK image data (.vti) of all fields at the png_times (default true).
    pub vtk: Option<bool>,
    /// PNG slices (and with `vtk`, VTK files) every this much simulated time [s], besides
    /// png_times.
    pub png_every: Option<f64>,
    /// VTK files every this much simulated time [s], besides those at the PNG times.
    pub vtk_every: Option<f64>,
    /// Simulated time between checkpoints [s] (src/checkpoint.rs); none by default.
    pub checkpoint_every: Option<f64>,
    /// Checkpoints kept in the output directory, newest first (default 2).
    pub checkpoint_keep: Option<i64>,
    /// Also write a checkpoint when the run ends, to extend it later (default false).
    pub checkpoint_at_end: Option<bool>,
}

#[derive(Deserialize, Debug, Clone)]
#[serde(deny_unknown_fields)]
pub struct LineoutRaw {
    /// "x" (along x at fixed y) or "y".
    pub along: String,
    /// Position of the line on the other axis [m]; default: the grid's middle.
    pub at: Option<f64>,
}

#[derive(Clone, Debug)]
pub struct Lineout {
    /// 0: along x, 1: along y.
    pub along: usize,
    pub at_m: f64,
}

#[derive(Clone, Debug)]
pub struct OutputSpec {
    pub png_times_s: Vec<f64>,
    pub fields: Vec<String>,
    pub history_interval: u32,
    pub lineouts: Vec<Lineout>,
    pub png_width: u32,
    pub vtk: bool,
    pub png_every_s: Option<f64>,
    pub vtk_every_s: Option<f64>,
    pub checkpoint_every_s: Option<f64>,
    pub checkpoint_keep: usize,
    pub checkpoint_at_end: bool,
}

/// Most output times a `png_every` or `vtk_every` cadence may make.
pub const MAX_OUTPUTS_PER_CADENCE: f64 = 10_000.0;

/// Field names that PNG slices and lineouts may show.
pub const FIELD_NAMES: &[&str] = &[
    "density",
    "pressure",
    "velocity",
    "energy",
    "volume_fraction",
    "plastic_strain",
    "von_mises",
    "temperature",
    "damage",
];

/// The fields that need a material with strength.
pub const STRENGTH_FIELDS: &[&str] = &["plastic_strain", "von_mises", "temperature", "damage"];

/// Check `[output]`.
pub(super) fn check(
    raw_o: &OutputRaw,
    grid: &GridSpec,
    time: &TimeSpec,
    src: &Source,
) -> Result<OutputSpec, DeckError> {
    let (dim, lower_m, upper_m, t_end_s) = (grid.dim, grid.lower_m, grid.upper_m, time.t_end_s);
    let o = raw_o;
    let png_times_s = match &o.png_times {
        Some(v) => {
            for t in v {
                if !(t.is_finite() && *t >= 0.0 && *t <= t_end_s) {
                    return Err(src.error(
                        "output.png_times",
                        format!("expected times in [0, t_end], got {t}"),
                    ));
                }
            }
            let mut v = v.clone();
            v.sort_by(|a, b| a.partial_cmp(b).unwrap());
            v
        }
        None => vec![t_end_s],
    };
    let fields = match &o.fields {
        Some(f) => {
            for n in f {
                if !FIELD_NAMES.contains(&n.as_str()) {
                    return Err(src.error(
                        "output.fields",
                        format!("unknown field \"{n}\"; expected one of {FIELD_NAMES:?}"),
                    ));
                }
            }
            f.clone()
        }
        None => FIELD_NAMES
            .iter()
            .filter(|f| !STRENGTH_FIELDS.contains(f))
            .map(|s| s.to_string())
            .collect(),
    };
    let history_interval = match o.history_interval {
        Some(n) if n >= 1 => n as u32,
        Some(n) => {
            return Err(src.error("output.history_interval", format!("expected ≥ 1, got {n}")))
        }
        None => 10,
    };
    let mut lineouts = Vec::new();
    for (i, l) in o.lineouts.iter().enumerate() {
        let key = format!("output.lineouts.{i}");
        let along = match l.along.as_str() {
            "x" | "r" => 0,
            "y" | "z" => 1,
            a => {
                return Err(src.error(
                    &format!("{key}.along"),
                    format!("expected \"x\" or \"y\", got \"{a}\""),
                ))
            }
        };
        if along >= dim {
            return Err(src.error(
                &format!("{key}.along"),
                "that axis does not exist on this grid",
            ));
        }
        let other = 1 - along;
        let at_m = l.at.unwrap_or(0.5 * (lower_m[other] + upper_m[other]));
        if dim > 1 && !(at_m >= lower_m[other] && at_m <= upper_m[other]) {
            return Err(src.error(&format!("{key}.at"), "expected a position inside the grid"));
        }
        lineouts.push(Lineout { along, at_m });
    }
    if dim == 1 && lineouts.is_empty() {
        lineouts.push(Lineout {
            along: 0,
            at_m: 0.5,
        });
    }
    let png_width = match o.png_width {
        Some(w) if (64..=8192).contains(&w) => w as u32,
        Some(w) => {
            return Err(src.error(
                "output.png_width",
                format!("expected 64..8192 pixels, got {w}"),
            ))
        }
        None => 900,
    };
    let every = |key: &str, v: Option<f64>| match v {
        Some(dt) if dt.is_finite() && dt > 0.0 => Ok(Some(dt)),
        Some(dt) => Err(src.error(
            &format!("output.{key}"),
            format!("expected a simulated time > 0 s, got {dt}"),
        )),
        None => Ok(None),
    };
    let checkpoint_every_s = every("checkpoint_every", o.checkpoint_every)?;
    let png_every_s = every("png_every", o.png_every)?;
    let vtk_every_s = every("vtk_every", o.vtk_every)?;
    for (key, dt) in [("png_every", png_every_s), ("vtk_every", vtk_every_s)] {
        if let Some(dt) = dt {
            // A cadence is there to thin the output, not to stop every few steps.
            if t_end_s / dt > MAX_OUTPUTS_PER_CADENCE {
                return Err(src.error(
                    &format!("output.{key}"),
                    format!(
                        "{dt:e} s gives {:.0} outputs to t_end, more than {MAX_OUTPUTS_PER_CADENCE}",
                        t_end_s / dt
                    ),
                ));
            }
        }
    }
    let checkpoint_keep = match o.checkpoint_keep {
        Some(k) if k >= 1 => k as usize,
        Some(k) => {
            return Err(src.error("output.checkpoint_keep", format!("expected ≥ 1, got {k}")))
        }
        None => 2,
    };
    let output = OutputSpec {
        png_times_s,
        fields,
        history_interval,
        lineouts,
        png_width,
        vtk: o.vtk.unwrap_or(true),
        png_every_s,
        vtk_every_s,
        checkpoint_every_s,
        checkpoint_keep,
        checkpoint_at_end: o.checkpoint_at_end.unwrap_or(false),
    };
    Ok(output)
}
