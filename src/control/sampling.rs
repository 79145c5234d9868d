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
    ///
    /// Takes bounded time for any `t`: the index is computed, then corrected
    /// for rounding by a few comparisons (counting sample by sample took
    /// t / Ts iterations, for ever once a host stepped to t = 1e300). Beyond
    /// 2^53 periods the instants are no longer distinct f64 numbers, and the
    /// index is only approximately the first after `t`; past u64::MAX
    /// periods it saturates and every call samples.
    pub fn leave(&mut self, t: f64) {
        if self.period > 0.0 {
            let reached = t + Self::slack(t);
            let old = self.next_index;
            let estimate = ((reached - self.first_sample) / self.period).floor() + 1.0;
            // `as` saturates: NaN gives 0, beyond u64 gives u64::MAX.
            let mut n = if estimate > old as f64 { estimate as u64 } else { old };
            for _ in 0..8 {
                if n > old && self.instant(n - 1) > reached {
                    n -= 1;
                } else if self.instant(n) <= reached && n < u64::MAX {
                    n += 1;
                } else {
                    break;
                }
            }
            self.next_index = n;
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

    /// What `leave` computes, counted sample by sample: the first index at
    /// or after the current one whose instant lies after `t`.
    fn counted(clock: &SampleClock, t: f64) -> u64 {
        let mut n = clock.next_index;
        while clock.instant(n) <= t + SampleClock::slack(t) {
            n += 1;
        }
        n
    }

    #[test]
    fn leaving_gives_the_first_instant_after_t_as_counting_does() {
        // Host times as sums of rounded steps, as integer nanoseconds, and
        // long jumps; several periods and start times.
        for (period, start) in [(0.005, 0.0), (0.001, 0.3), (1e-4, -2.0), (0.1, 1e-9), (3e-3, 1e6)] {
            let mut clock = SampleClock::new(period, start);
            let mut t = start;
            for k in 0..3000u64 {
                let h = match k % 7 {
                    0 => period,
                    1 => 1e-3,
                    2 => period * 2.5,
                    3 => 1e-9 * ((k * 997) % 10_000) as f64,
                    4 => period * 1000.0,
                    _ => 7e-4,
                };
                t = if k % 2 == 0 { t + h } else { start + (((t - start + h) * 1e9).round() * 1e-9) };
                let expected = counted(&clock, t);
                clock.leave(t);
                assert_eq!(clock.next_index, expected, "period {period}, start {start}, t {t}");
                assert!(clock.instant(clock.next_index) > t + SampleClock::slack(t));
            }
        }
    }

    #[test]
    fn leaving_a_huge_time_takes_no_time() {
        for t in [1e6, 1e15, 1e300, f64::MAX] {
            let mut clock = SampleClock::new(0.005, 0.0);
            let started = std::time::Instant::now();
            clock.leave(t);
            assert!(started.elapsed().as_secs_f64() < 0.01, "t = {t}");
            // Past u64::MAX periods (t > 9e16 s here) the index saturates and
            // every instant counts as a sample.
            if t < 1e16 {
                assert!(!clock.is_sample_due(t * (1.0 - 1e-6)), "t = {t}");
            }
        }
        let mut clock = SampleClock::new(0.005, 0.0);
        clock.leave(1e6);
        assert_eq!(clock.next_index, 200_000_001);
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
