//! The progress line of long runs on a terminal: `simulating: t = 12.3 of
//! 100 (12%)`, or `sweeping: 12 of 64 values (19%)`, on stderr, shown once a run has taken a second, refreshed
//! five times a second and erased at its end. Shared by the REPL and the
//! command line; the library itself never prints.

use std::io::{IsTerminal, Write};
use std::time::{Duration, Instant};

use crate::Monitor;

/// A [`Monitor`] that draws a progress line on stderr when it is a terminal.
pub struct TerminalProgress {
    enabled: bool,
    start: Instant,
    last: Instant,
    t_end: f64,
    shown: bool,
    /// Counting values of a sweep, not time.
    values: bool,
}

impl TerminalProgress {
    /// A progress line on stderr, drawn only when stderr is a terminal.
    pub fn on_stderr() -> TerminalProgress {
        let now = Instant::now();
        TerminalProgress {
            enabled: std::io::stderr().is_terminal(),
            start: now,
            last: now,
            t_end: 0.0,
            shown: false,
            values: false,
        }
    }
}

impl Monitor for TerminalProgress {
    fn begin(&mut self, _t0: f64, t_end: f64) {
        let now = Instant::now();
        (self.start, self.last, self.t_end, self.shown, self.values) = (now, now, t_end, false, false);
    }

    fn begin_values(&mut self, count: usize) {
        self.begin(0.0, count as f64);
        self.values = true;
    }

    fn on_step(&mut self, t: f64) -> bool {
        if self.enabled
            && self.start.elapsed() > Duration::from_secs(1)
            && self.last.elapsed() > Duration::from_millis(200)
        {
            self.last = Instant::now();
            self.shown = true;
            let pct = if self.t_end > 0.0 { 100.0 * t / self.t_end } else { 100.0 };
            if self.values {
                eprint!("\rsweeping: {t} of {} values ({pct:.0}%)", self.t_end);
            } else {
                eprint!("\rsimulating: t = {t:.3} of {} ({pct:.0}%)", self.t_end);
            }
            let _ = std::io::stderr().flush();
        }
        true
    }

    fn end(&mut self) {
        if self.shown {
            eprint!("\r\x1b[K");
            self.shown = false;
        }
    }
}
