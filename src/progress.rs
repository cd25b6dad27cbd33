//! What a running deck tells its user: on a terminal, a bar with the simulated time, dt,
//! steps per second and an ETA from the recent rate; without one (a batch job, a log file),
//! the same numbers as a line every `log_every_s` seconds. `--quiet` silences both.

use std::collections::VecDeque;
use std::time::{Duration, Instant};

/// Wall-clock span the ETA's rate is measured over: long enough to smooth batch jitter,
/// short enough to follow a run whose step shrinks (an impact) or grows.
pub const RATE_WINDOW_S: f64 = 30.0;
/// Default interval of the log lines without a terminal [s].
pub const LOG_EVERY_S: f64 = 10.0;

pub struct Progress {
    bar: Option<indicatif::ProgressBar>,
    /// Log lines instead of a bar (stderr is not a terminal).
    log_every: Option<Duration>,
    last_log: Instant,
    t_end_s: f64,
    /// (wall, simulated time, step) samples over the last RATE_WINDOW_S.
    recent: VecDeque<(Instant, f64, u64)>,
}

impl Progress {
    /// `show`: report at all; `log_every_s`: interval of the lines without a terminal.
    pub fn new(show: bool, log_every_s: f64, t_end_s: f64) -> Progress {
        let (bar, log_every) = if !show {
            (None, None)
        } else if console_is_terminal() {
            let b = indicatif::ProgressBar::new(1000);
            b.set_style(
                indicatif::ProgressStyle::with_template(
                    "{spinner} [{elapsed_precise}] {bar:30} {percent:>3}% {msg}",
                )
                .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
            );
            (Some(b), None)
        } else {
            // Any interval from 0.1 s to a day; NaN or ∞: once a day.
            let s = if log_every_s.is_finite() {
                log_every_s.clamp(0.1, 86_400.0)
            } else {
                86_400.0
            };
            (None, Some(Duration::from_secs_f64(s)))
        };
        Progress {
            bar,
            log_every,
            last_log: Instant::now(),
            t_end_s,
            recent: VecDeque::new(),
        }
    }

    /// The bar (for lines printed above it).
    pub fn bar(&self) -> &Option<indicatif::ProgressBar> {
        &self.bar
    }

    /// After a batch: the run stands at simulated time t with step dt, `step` steps done.
    pub fn update(&mut self, t_s: f64, dt_s: f64, step: u64) {
        if self.bar.is_none() && self.log_every.is_none() {
            return;
        }
        let now = Instant::now();
        self.recent.push_back((now, t_s, step));
        while self.recent.len() > 2
            && now.duration_since(self.recent[0].0).as_secs_f64() > RATE_WINDOW_S
        {
            self.recent.pop_front();
        }
        let line = self.line(t_s, dt_s, step);
        if let Some(b) = &self.bar {
            b.set_position((1000.0 * t_s / self.t_end_s).clamp(0.0, 1000.0) as u64);
            b.set_message(line);
        } else if let Some(every) = self.log_every {
            if now.duration_since(self.last_log) >= every {
                self.last_log = now;
                eprintln!("{:5.1} % {line}", 100.0 * t_s / self.t_end_s);
            }
        }
    }

    /// "t = … s, dt = … s, step N, … steps/s, ETA …" from the recent rate.
    fn line(&self, t_s: f64, dt_s: f64, step: u64) -> String {
        let mut s = format!("t = {t_s:.4e} s, dt = {dt_s:.3e} s, step {step}");
        if let (Some(a), Some(b)) = (self.recent.front(), self.recent.back()) {
            let wall = b.0.duration_since(a.0).as_secs_f64();
            if wall > 0.0 && b.2 > a.2 {
                s += &format!(", {:.0} steps/s", (b.2 - a.2) as f64 / wall);
                let rate = (b.1 - a.1) / wall;
                if rate > 0.0 {
                    s += &format!(", ETA {}", hms((self.t_end_s - t_s).max(0.0) / rate));
                }
            }
        }
        s
    }

    pub fn finish(&self) {
        if let Some(b) = &self.bar {
            b.finish_and_clear();
        }
    }

    pub fn abandon(&self) {
        if let Some(b) = &self.bar {
            b.abandon();
        }
    }
}

/// Seconds as "1h02m03s", "2m05s" or "12s".
pub fn hms(s: f64) -> String {
    let s = s.round() as u64;
    match (s / 3600, (s / 60) % 60, s % 60) {
        (0, 0, x) => format!("{x}s"),
        (0, m, x) => format!("{m}m{x:02}s"),
        (h, m, x) => format!("{h}h{m:02}m{x:02}s"),
    }
}

fn console_is_terminal() -> bool {
    use std::io::IsTerminal;
    std::io::stderr().is_terminal()
}

#[cfg(test)]
mod tests {
    #[test]
    fn hms_reads_as_a_clock() {
        assert_eq!(super::hms(12.4), "12s");
        assert_eq!(super::hms(125.0), "2m05s");
        assert_eq!(super::hms(3723.0), "1h02m03s");
    }
}
