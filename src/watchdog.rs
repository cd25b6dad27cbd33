//! Time-step watchdog. A collapsing time step is how an Eulerian run goes wrong before it
//! breaks: one cell (a sliver, a tangled void cell, a runaway node) forces dt down by orders
//! of magnitude and the run crawls for hours. The driver feeds the dt of every sampled full
//! step (not one cut short at an output time); the watchdog compares it with the running
//! median of the healthy samples before it:
//! - below `dt_watch_fraction` × median: report the controlling cell once per episode;
//! - below `dt_stop_fraction` × median: stop the run with a field dump and that report.
//!
//! Samples below the watch fraction do not enter the median, so a sustained collapse keeps
//! being measured against the healthy step and cannot become the new normal; a slow, genuine
//! decline (every sample within the fraction of the median) moves the median with it.

use std::collections::VecDeque;

/// Healthy samples the median is taken over.
pub const WINDOW: usize = 101;
/// Samples needed before the watchdog judges (the first steps ramp up from 0.1 × CFL).
pub const MIN_SAMPLES: usize = 5;

#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Verdict {
    Fine,
    /// dt fell below the watch fraction of `median_s` (reported once per episode).
    Warn {
        median_s: f64,
    },
    /// dt fell below the stop fraction of `median_s`.
    Stop {
        median_s: f64,
    },
}

#[derive(serde::Serialize, serde::Deserialize, Clone, Debug)]
pub struct DtWatch {
    samples: VecDeque<f64>,
    watch: f64,
    stop: f64,
    warned: bool,
}

impl DtWatch {
    /// New fractions (a restart with another `[time]`), the samples kept.
    pub fn set_fractions(&mut self, watch_fraction: f64, stop_fraction: f64) {
        self.watch = watch_fraction;
        self.stop = stop_fraction;
    }

    pub fn new(watch_fraction: f64, stop_fraction: f64) -> DtWatch {
        DtWatch {
            samples: VecDeque::with_capacity(WINDOW),
            watch: watch_fraction,
            stop: stop_fraction,
            warned: false,
        }
    }

    /// Median of the healthy samples so far (None before MIN_SAMPLES).
    pub fn median_s(&self) -> Option<f64> {
        if self.samples.len() < MIN_SAMPLES {
            return None;
        }
        let mut v: Vec<f64> = self.samples.iter().copied().collect();
        v.sort_by(|a, b| a.total_cmp(b));
        Some(v[v.len() / 2])
    }

    /// Judge the dt of one full step.
    pub fn check(&mut self, dt_s: f64) -> Verdict {
        let verdict = match self.median_s() {
            Some(med) if dt_s < self.stop * med => Verdict::Stop { median_s: med },
            Some(med) if dt_s < self.watch * med => {
                if self.warned {
                    Verdict::Fine
                } else {
                    self.warned = true;
                    Verdict::Warn { median_s: med }
                }
            }
            _ => {
                self.warned = false;
                Verdict::Fine
            }
        };
        if verdict == Verdict::Fine && !self.warned {
            if self.samples.len() == WINDOW {
                self.samples.pop_front();
            }
            self.samples.push_back(dt_s);
        }
        verdict
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn warns_once_then_stops_on_a_sustained_collapse() {
        let mut w = DtWatch::new(0.1, 1e-3);
        for _ in 0..10 {
            assert_eq!(w.check(1e-8), Verdict::Fine);
        }
        // A slow decline to a half is genuine: no report.
        for k in 0..50 {
            assert_eq!(w.check(1e-8 * (1.0 - 0.01 * k as f64)), Verdict::Fine);
        }
        let med = w.median_s().unwrap();
        assert!(matches!(w.check(0.05 * med), Verdict::Warn { .. }));
        // Once per episode, and the collapsed samples do not pull the median down.
        for _ in 0..500 {
            assert_eq!(w.check(0.05 * med), Verdict::Fine);
        }
        assert_eq!(w.median_s(), Some(med));
        assert!(matches!(w.check(0.5e-3 * med), Verdict::Stop { .. }));
        // Recovery re-arms the report.
        assert_eq!(w.check(med), Verdict::Fine);
        assert!(matches!(w.check(0.05 * med), Verdict::Warn { .. }));
    }
}
