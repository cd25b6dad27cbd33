//! `[time]`: end time, step control and the step watchdog.

use serde::Deserialize;

use super::schema::positive;
use super::{DeckError, Source};

#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
pub struct TimeRaw {
    pub t_end: f64,
    #[serde(default = "default_cfl")]
    pub cfl: f64,
    #[serde(default = "default_cfl_advection")]
    pub cfl_advection: f64,
    pub dt_initial: Option<f64>,
    pub dt_max: Option<f64>,
    #[serde(default = "default_growth")]
    pub growth: f64,
    #[serde(default = "default_dt_min")]
    pub dt_min: f64,
    #[serde(default = "default_max_steps")]
    pub max_steps: i64,
    /// Steps between host read-backs of t/step (GPU); 0 = automatic.
    #[serde(default)]
    pub sync_interval: i64,
    /// Time-step watchdog: report the controlling cell once when dt falls below this
    /// fraction of its running median, stop with a field dump below `dt_stop_fraction`.
    #[serde(default = "default_dt_watch")]
    pub dt_watch_fraction: f64,
    #[serde(default = "default_dt_stop")]
    pub dt_stop_fraction: f64,
}

fn default_dt_watch() -> f64 {
    0.1
}

fn default_dt_stop() -> f64 {
    1e-3
}

fn default_cfl() -> f64 {
    0.5
}

/// The mini-app's advective safety factor (dtu_safe = dtv_safe = 0.5): a remap sweep moves
/// at most half a cell's volume through a face.
fn default_cfl_advection() -> f64 {
    0.5
}

fn default_growth() -> f64 {
    1.1
}

fn default_dt_min() -> f64 {
    1e-15
}

fn default_max_steps() -> i64 {
    10_000_000
}

#[derive(Clone, Debug)]
pub struct TimeSpec {
    pub t_end_s: f64,
    pub cfl: f64,
    pub cfl_advection: f64,
    pub dt_initial_s: Option<f64>,
    pub dt_max_s: f64,
    pub growth: f64,
    pub dt_min_s: f64,
    pub max_steps: u64,
    pub sync_interval: u32,
    pub dt_watch_fraction: f64,
    pub dt_stop_fraction: f64,
}

/// Check `[time]`.
pub(super) fn check(t: &TimeRaw, src: &Source) -> Result<TimeSpec, DeckError> {
    let t_end_s = positive(src, "time.t_end", t.t_end)?;
    if !(t.cfl > 0.0 && t.cfl < 1.0) {
        return Err(src.error("time.cfl", format!("expected 0 < cfl < 1, got {}", t.cfl)));
    }
    if !(t.cfl_advection > 0.0 && t.cfl_advection <= 1.0) {
        return Err(src.error(
            "time.cfl_advection",
            format!(
                "expected 0 < cfl_advection ≤ 1 (a sweep's Courant number), got {}",
                t.cfl_advection
            ),
        ));
    }
    if !(t.growth >= 1.0 && t.growth.is_finite()) {
        return Err(src.error(
            "time.growth",
            format!("expected growth ≥ 1, got {}", t.growth),
        ));
    }
    let dt_initial_s = match t.dt_initial {
        Some(v) => Some(positive(src, "time.dt_initial", v)?),
        None => None,
    };
    let dt_max_s = match t.dt_max {
        Some(v) => positive(src, "time.dt_max", v)?,
        None => t_end_s,
    };
    let dt_min_s = positive(src, "time.dt_min", t.dt_min)?;
    if t.max_steps < 1 {
        return Err(src.error("time.max_steps", "expected max_steps ≥ 1"));
    }
    if t.sync_interval < 0 {
        return Err(src.error(
            "time.sync_interval",
            "expected sync_interval ≥ 0 (0 = automatic)",
        ));
    }
    if !(t.dt_stop_fraction > 0.0
        && t.dt_stop_fraction < t.dt_watch_fraction
        && t.dt_watch_fraction < 1.0)
    {
        return Err(src.error(
            "time.dt_watch_fraction",
            format!(
                "expected 0 < dt_stop_fraction < dt_watch_fraction < 1, got {} and {}",
                t.dt_stop_fraction, t.dt_watch_fraction
            ),
        ));
    }
    let time = TimeSpec {
        t_end_s,
        cfl: t.cfl,
        cfl_advection: t.cfl_advection,
        dt_initial_s,
        dt_max_s,
        growth: t.growth,
        dt_min_s,
        max_steps: t.max_steps as u64,
        sync_interval: t.sync_interval as u32,
        dt_watch_fraction: t.dt_watch_fraction,
        dt_stop_fraction: t.dt_stop_fraction,
    };
    Ok(time)
}
