//! Haptic feedback, robot to operator: the slave's mapping of fingertip
//! contact forces to per-finger glove values ([`HapticMapping`]), and the
//! master's rendering of what arrives over the link, zeroed when it is
//! stale ([`FeedbackRenderer`]). docs/haptics.md describes both.

use telehand_msgs::{FEEDBACK_FINGERS, HandState, HapticFeedback, Header};

/// The Allegro finger (URDF order: index 0, middle 1, ring 2, thumb 3)
/// whose contact drives each glove finger (thumb, index, middle, ring,
/// little). The Allegro has no little finger; the glove binding drives the
/// ring chain from the operator's ring and little bends, so the little
/// finger feels what the ring finger touches.
pub const GLOVE_FINGER_SOURCE: [usize; FEEDBACK_FINGERS] = [3, 0, 1, 2, 2];

/// Contact normal force → glove feedback value, per finger:
/// `clamp((F − deadband) / (full_scale − deadband), 0, 1)`: nothing below
/// the deadband (sensor noise, a brush), full at `full_scale` and above,
/// linear between.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HapticMapping {
    /// Below this normal force (N) the operator feels nothing.
    pub deadband_n: f64,
    /// At this normal force (N) and above, full feedback.
    pub full_scale_n: f64,
}

impl HapticMapping {
    /// The glove values for the Allegro's fingertip normal forces (N, URDF
    /// finger order).
    pub fn feedback(&self, normal_n: &[f64; 4]) -> [f64; FEEDBACK_FINGERS] {
        let span = self.full_scale_n - self.deadband_n;
        GLOVE_FINGER_SOURCE.map(|f| {
            let x = (normal_n[f] - self.deadband_n) / span;
            if x.is_finite() { x.clamp(0.0, 1.0) } else { 0.0 }
        })
    }
}

/// The master's side: the newest hand state's feedback, rendered at a
/// fixed rate, zeros once it is older than the hold time (a link that
/// drops never leaves the operator's fingers restrained).
///
/// A state's age is measured without a shared clock: the slave stamps on
/// its own, so the renderer keeps `offset`, the smallest (arrival − stamp)
/// seen (the clocks' offset plus the fastest transit; each window's
/// minimum, so it follows drift), and a state's age at `now` is
/// `now − (stamp + offset)`: the time since it would have arrived by the
/// fastest path. A state that waited in a stalled link is as old as it is,
/// not as fresh as its arrival.
#[derive(Clone, Debug)]
pub struct FeedbackRenderer {
    hold_ns: u64,
    period_ns: u64,
    next_ns: Option<u64>,
    /// (values, the state's stamp)
    latest: Option<([f64; FEEDBACK_FINGERS], u64)>,
    /// (offset, this window's minimum, the window's end)
    offset: Option<(i128, i128, u64)>,
    seq: u64,
    /// Messages rendered.
    pub rendered: u64,
    /// Of those, zeroed for staleness.
    pub zeroed: u64,
    /// The largest value rendered.
    pub peak: f64,
}

impl FeedbackRenderer {
    /// At `rate_hz`, values held for `hold_ns` after their state arrived.
    pub fn new(rate_hz: f64, hold_ns: u64) -> Self {
        Self {
            hold_ns,
            period_ns: (1e9 / rate_hz) as u64,
            next_ns: None,
            latest: None,
            offset: None,
            seq: 0,
            rendered: 0,
            zeroed: 0,
            peak: 0.0,
        }
    }

    /// A hand state arrived at `now`. Taken if it is newer (by its stamp,
    /// the slave's clock) than the one held and its values are valid.
    pub fn on_state(&mut self, s: &HandState, now: u64) -> bool {
        const WINDOW_NS: u64 = 2_000_000_000;
        let valid = s.feedback.iter().all(|v| (0.0..=1.0).contains(v));
        let older = self.latest.is_some_and(|(_, stamp)| s.header.stamp_ns <= stamp);
        if !valid || older {
            return false;
        }
        let transit = now as i128 - s.header.stamp_ns as i128;
        let (offset, window_min, window_end) = self.offset.get_or_insert((transit, transit, now + WINDOW_NS));
        *offset = (*offset).min(transit);
        *window_min = (*window_min).min(transit);
        if now >= *window_end {
            (*offset, *window_min, *window_end) = (*window_min, transit, now + WINDOW_NS);
        }
        self.latest = Some((s.feedback, s.header.stamp_ns));
        true
    }

    /// When the next feedback is due (ns); `None` before the first render
    /// (due at once).
    pub fn next_due(&self) -> Option<u64> {
        self.next_ns
    }

    /// The feedback to render at `now`, when one is due (every period,
    /// on the period's own grid).
    pub fn render(&mut self, now: u64) -> Option<HapticFeedback> {
        let next = *self.next_ns.get_or_insert(now);
        if now < next {
            return None;
        }
        let after = next + self.period_ns;
        self.next_ns = Some(if after <= now { now + self.period_ns } else { after });
        Some(self.at(now))
    }

    /// What the glove should feel at `now`.
    pub fn at(&mut self, now: u64) -> HapticFeedback {
        let mut f = HapticFeedback { header: Header { seq: self.seq, stamp_ns: now }, ..HapticFeedback::default() };
        self.seq += 1;
        self.rendered += 1;
        match (self.latest, self.offset) {
            (Some((values, stamp)), Some((offset, _, _))) => {
                f.state_stamp_ns = stamp;
                f.age_ns = (now as i128 - (stamp as i128 + offset)).max(0) as u64;
                if f.age_ns <= self.hold_ns {
                    f.values = values;
                } else {
                    f.zeroed = 1;
                }
            }
            _ => f.zeroed = 1,
        }
        if f.zeroed == 1 {
            self.zeroed += 1;
        }
        self.peak = f.values.iter().fold(self.peak, |m, v| m.max(*v));
        f
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const MS: u64 = 1_000_000;

    #[test]
    fn the_mapping_is_zero_without_contact_linear_then_full() {
        let m = HapticMapping { deadband_n: 0.2, full_scale_n: 4.2 };
        // index 1.2 N, middle 0.1 N (under the deadband), ring none, thumb 9 N (over full scale)
        let f = m.feedback(&[1.2, 0.1, 0.0, 9.0]);
        assert_eq!(f, [1.0, 0.25, 0.0, 0.0, 0.0]);
        assert_eq!(m.feedback(&[0.0; 4]), [0.0; FEEDBACK_FINGERS]);
        // The little finger follows the ring finger.
        assert_eq!(m.feedback(&[0.0, 0.0, 2.2, 0.0])[3..], [0.5, 0.5]);
        assert_eq!(m.feedback(&[f64::NAN, 0.0, 0.0, 0.0])[1], 0.0);
    }

    fn state(stamp_ms: u64, v: f64) -> HandState {
        let mut s = HandState::default();
        s.header.stamp_ns = stamp_ms * MS;
        s.feedback = [v; FEEDBACK_FINGERS];
        s
    }

    #[test]
    fn feedback_is_held_for_the_hold_time_then_zeroed() {
        let mut r = FeedbackRenderer::new(50.0, 100 * MS);
        assert_eq!(r.render(1_000 * MS).unwrap().zeroed, 1, "nothing yet: zero");
        assert!(r.on_state(&state(10, 0.5), 1_005 * MS));
        assert!(r.render(1_010 * MS).is_none(), "not due: 50 Hz");
        let f = r.render(1_020 * MS).unwrap();
        assert_eq!((f.values, f.zeroed, f.state_stamp_ns, f.age_ns), ([0.5; 5], 0, 10 * MS, 15 * MS));
        assert!(!r.on_state(&state(9, 0.9), 1_030 * MS), "an older state (reordered by the link)");
        assert!(!r.on_state(&state(11, 1.5), 1_030 * MS), "out of range");
        assert_eq!(r.at(1_105 * MS).values, [0.5; 5], "within the hold time");
        let f = r.at(1_106 * MS);
        assert_eq!((f.values, f.zeroed), ([0.0; 5], 1), "stale: zeroed, never held");
        assert!(r.on_state(&state(200, 0.25), 1_200 * MS));
        assert_eq!(r.at(1_200 * MS).values, [0.25; 5]);
        // A state that waited 400 ms in a stalled link: stale on arrival.
        assert!(r.on_state(&state(300, 0.75), 1_700 * MS));
        let f = r.at(1_700 * MS);
        assert_eq!((f.values, f.zeroed, f.age_ns), ([0.0; 5], 1, 405 * MS));
        assert_eq!((r.rendered, r.zeroed, r.peak), (6, 3, 0.5));
    }
}
