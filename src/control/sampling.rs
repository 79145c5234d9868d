//! Sample-and-hold timing of a digital controller.
//!
//! With a sample period Ts > 0 the law is evaluated at t0 + n Ts and its
//! output held in between; with Ts = 0 it is evaluated whenever asked
//! (continuous control, direct feedthrough). An instant counts as reached
//! within a relative 1e-9, since a host's time is a sum of rounded steps.

/// Relative slack for deciding that a sample instant has been reached.
const INSTANT_TOLERANCE: f64 = 1e-9;

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SampleClock {
    period: f64,
    first_sample: f64,
    /// Index n of the next sample instant t0 + n Ts not yet passed.
    next_index: u64,
}

impl SampleClock {
    /// A clock with period `period` (0 = continuous) whose first sample is
    /// at `start_time`.
    pub fn new(period: f64, start_time: f64) -> Self {
        Self { period, first_sample: start_time, next_index: 0 }
    }

    fn slack(t: f64) -> f64 {
        INSTANT_TOLERANCE * t.abs().max(1.0)
    }

    /// The clock's complete state (period, first sample instant, index of
    /// the next sample), for saving and restoring it.
    pub fn parts(&self) -> (f64, f64, u64) {
        (self.period, self.first_sample, self.next_index)
    }

    pub fn from_parts((period, first_sample, next_index): (f64, f64, u64)) -> Self {
        Self { period, first_sample, next_index }
    }

    /// The n-th sample instant.
    pub fn instant(&self, n: u64) -> f64 {
        self.first_sample + n as f64 * self.period
    }

    /// Whether the law must be (re-)evaluated with the inputs at time `t`:
    /// always when continuous, else when `t` is at or past the next sample
    /// instant. Until time moves on, re-evaluating at the same instant with
    /// newer inputs is allowed (a host may set inputs several times).
    pub fn is_sample_due(&self, t: f64) -> bool {
        self.period == 0.0 || t + Self::slack(t) >= self.instant(self.next_index)
    }

    /// Time leaves `t`: the next sample is the first instant after `t`.
    pub fn leave(&mut self, t: f64) {
        if self.period > 0.0 {
            while self.instant(self.next_index) <= t + Self::slack(t) {
                self.next_index += 1;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn samples_at_multiples_of_the_period_and_holds_between() {
        let mut clock = SampleClock::new(0.005, 0.0);
        let h = 0.001;
        let mut samples = Vec::new();
        let mut t = 0.0;
        for _ in 0..20 {
            if clock.is_sample_due(t) {
                samples.push(t);
                assert!(clock.is_sample_due(t), "re-evaluation at the same instant is allowed");
            }
            clock.leave(t);
            t += h;
        }
        let expected = [0.0, 0.005, 0.010, 0.015];
        assert_eq!(samples.len(), expected.len(), "{samples:?}");
        for (got, want) in samples.iter().zip(expected) {
            assert!((got - want).abs() < 1e-12, "{samples:?}");
        }
    }

    #[test]
    fn continuous_clock_is_always_due() {
        let mut clock = SampleClock::new(0.0, 0.0);
        for t in [0.0, 1e-7, 0.3, 10.0] {
            assert!(clock.is_sample_due(t));
            clock.leave(t);
        }
    }

    #[test]
    fn a_step_longer_than_the_period_skips_to_the_next_instant_after_it() {
        let mut clock = SampleClock::new(0.001, 0.0);
        clock.leave(0.0);
        assert!(!clock.is_sample_due(0.0005));
        // The host jumps from 0 to 0.0105: the instant at 0.01 has passed.
        assert!(clock.is_sample_due(0.0105));
        clock.leave(0.0105);
        assert!(!clock.is_sample_due(0.0106));
        assert!(clock.is_sample_due(0.011));
    }
}
