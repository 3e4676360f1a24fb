//! Progress lines on stderr for long runs.

/// A progress spinner (`{spinner} {elapsed} {msg}`) on stderr. All spinners
/// of one process share a `MultiProgress`, so the points of a scan running
/// in parallel each keep their own line; like every indicatif bar they hide
/// themselves when stderr is not a terminal.
pub fn spinner() -> indicatif::ProgressBar {
    static MULTI: std::sync::OnceLock<indicatif::MultiProgress> = std::sync::OnceLock::new();
    let bar = MULTI
        .get_or_init(indicatif::MultiProgress::new)
        .add(indicatif::ProgressBar::new_spinner());
    bar.set_style(
        indicatif::ProgressStyle::with_template("{spinner} {elapsed} {msg}")
            .expect("a valid template"),
    );
    bar
}

/// The least time between two redraws of a spinner's message, in
/// milliseconds: a run reports every step, and formatting every one would
/// cost more than some steps do.
pub const REDRAW_MS: u128 = 100;

/// When a progress message is due: the first time more than `REDRAW_MS`
/// have passed since the last one (or since the throttle was made).
pub struct Throttle {
    last: std::time::Instant,
}

impl Throttle {
    /// A throttle whose first message is due `REDRAW_MS` after `now`.
    pub fn new(now: std::time::Instant) -> Self {
        Throttle { last: now }
    }

    /// Whether a message is due at `now`; if so, the next one is due
    /// `REDRAW_MS` after `now`.
    pub fn due(&mut self, now: std::time::Instant) -> bool {
        let due = now.saturating_duration_since(self.last).as_millis() > REDRAW_MS;
        if due {
            self.last = now;
        }
        due
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::time::{Duration, Instant};

    /// A step every 7 ms for 1.05 s redraws at 105, 210, …, 945 ms and
    /// 1050 ms (the first step past each 100 ms since the last redraw):
    /// ten redraws, none within 100 ms of the last, whether a step lands on
    /// the 100th millisecond or not.
    #[test]
    fn messages_are_due_the_first_step_past_each_interval() {
        let start = Instant::now();
        let mut throttle = Throttle::new(start);
        let due: Vec<u64> = (1..=150)
            .map(|k| 7 * k)
            .filter(|&ms| throttle.due(start + Duration::from_millis(ms)))
            .collect();
        assert_eq!(due, [105, 210, 315, 420, 525, 630, 735, 840, 945, 1050]);
        // exactly the interval is not yet due, a millisecond more is
        let mut throttle = Throttle::new(start);
        assert!(!throttle.due(start + Duration::from_millis(100)));
        assert!(throttle.due(start + Duration::from_millis(101)));
        assert!(!throttle.due(start + Duration::from_millis(150)));
    }
}
