//! The command of the CPG: a gait (the set-points the oscillators converge
//! to) and a piecewise-constant schedule of gaits.

/// Commanded gait: the set-points the oscillators converge to.
#[derive(Debug, Clone, PartialEq)]
pub struct Gait {
    /// Oscillation frequency `f_i` of each oscillator, Hz.
    pub f: Vec<f64>,
    /// Target amplitude `K_i`, rad.
    pub amplitude: Vec<f64>,
    /// Target offset `X_i`, rad.
    pub offset: Vec<f64>,
    /// Phase lag `lag_i` of each oscillator, rad (`phi_ij = lag_i - lag_j`).
    pub lag: Vec<f64>,
}

impl Gait {
    /// All joints still (zero amplitude, offset and lag) at a nominal 1 Hz,
    /// so the phases are still well defined.
    pub fn still(oscillators: usize) -> Self {
        Self {
            f: vec![1.0; oscillators],
            amplitude: vec![0.0; oscillators],
            offset: vec![0.0; oscillators],
            lag: vec![0.0; oscillators],
        }
    }

    /// Number of oscillators.
    pub fn len(&self) -> usize {
        self.f.len()
    }

    /// Whether the gait drives no oscillator.
    pub fn is_empty(&self) -> bool {
        self.f.is_empty()
    }

    /// Every oscillator at `f_hz`; oscillator `osc` beats at `amplitude_rad`.
    pub fn beating(oscillators: usize, f_hz: f64, osc: usize, amplitude_rad: f64) -> Self {
        let mut g = Self::still(oscillators);
        g.f = vec![f_hz; oscillators];
        g.with_amplitude(osc, amplitude_rad)
    }

    /// Same gait with the offset `X_i` of oscillator `osc` replaced.
    /// Out-of-range `osc` leaves the gait unchanged.
    pub fn with_offset(mut self, osc: usize, offset_rad: f64) -> Self {
        if let Some(x) = self.offset.get_mut(osc) {
            *x = offset_rad;
        }
        self
    }

    /// Same gait with the amplitude `K_i` of oscillator `osc` replaced.
    /// Out-of-range `osc` leaves the gait unchanged.
    pub fn with_amplitude(mut self, osc: usize, amplitude_rad: f64) -> Self {
        if let Some(k) = self.amplitude.get_mut(osc) {
            *k = amplitude_rad;
        }
        self
    }

    /// True when every field is finite and all have one entry per
    /// oscillator; a NaN set-point would silently poison the simulation.
    pub fn is_finite(&self) -> bool {
        let n = self.f.len();
        self.amplitude.len() == n
            && self.offset.len() == n
            && self.lag.len() == n
            && self
                .f
                .iter()
                .chain(&self.amplitude)
                .chain(&self.offset)
                .chain(&self.lag)
                .all(|v| v.is_finite())
    }
}

/// Piecewise-constant gait command over time.
///
/// The schedule itself switches abruptly; the CPG filters turn each switch
/// into a smooth transition of the fin angles.
#[derive(Debug, Clone, PartialEq)]
pub struct Schedule {
    initial: Gait,
    changes: Vec<(f64, Gait)>,
}

impl Schedule {
    /// Schedule starting with `initial` and switching to each `(t, gait)`
    /// of `changes` at time `t`.
    ///
    /// Times must be finite and strictly increasing (two switches at the
    /// same time would make the first one dead), and every gait finite;
    /// otherwise a message naming the offending entry is returned.
    pub fn new(initial: Gait, changes: impl Into<Vec<(f64, Gait)>>) -> Result<Self, String> {
        let changes = changes.into();
        if !initial.is_finite() {
            return Err("initial gait has a non-finite field".to_string());
        }
        if let Some((t, g)) = changes.iter().find(|(_, g)| g.len() != initial.len()) {
            return Err(format!(
                "the gait change at t = {t} drives {} oscillators, the initial gait {}",
                g.len(),
                initial.len()
            ));
        }
        for (n, (t, gait)) in changes.iter().enumerate() {
            if !t.is_finite() {
                return Err(format!("gait change {n}: switch time {t} is not finite"));
            }
            if !gait.is_finite() {
                return Err(format!("gait change {n} (t = {t}): non-finite gait field"));
            }
            if n > 0 {
                let prev = changes[n - 1].0;
                if *t <= prev {
                    return Err(format!(
                        "gait change {n}: switch time {t} is not after the previous one ({prev})"
                    ));
                }
            }
        }
        Ok(Self { initial, changes })
    }

    /// Schedule that never changes gait.
    pub fn constant(gait: Gait) -> Self {
        Self {
            initial: gait,
            changes: Vec::new(),
        }
    }

    /// Gait in force at time `t`: the latest change with switch time
    /// `<= t` (so a switch applies from its own instant on), or the
    /// initial gait before the first change. A NaN `t` gives the initial
    /// gait.
    pub fn gait_at(&self, t: f64) -> &Gait {
        let n = self.changes.partition_point(|(ts, _)| *ts <= t);
        match n {
            0 => &self.initial,
            _ => &self.changes[n - 1].1,
        }
    }

    /// Switch times in increasing order, e.g. to stop an adaptive
    /// integrator exactly at each discontinuity of the vector field.
    pub fn switch_times(&self) -> Vec<f64> {
        self.changes.iter().map(|(t, _)| *t).collect()
    }

    /// The switch times inside `(0, end)`: where a run of `end` seconds
    /// starts a new gait segment.
    pub fn switches_within(&self, end: f64) -> Vec<f64> {
        self.changes
            .iter()
            .map(|(t, _)| *t)
            .filter(|&t| t > 0.0 && t < end)
            .collect()
    }

    /// Gait before the first switch.
    pub fn initial(&self) -> &Gait {
        &self.initial
    }

    /// The `(switch time, gait)` entries, sorted by time.
    pub fn changes(&self) -> &[(f64, Gait)] {
        &self.changes
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The boxfish's three oscillators, for these tests.
    const OSCILLATORS: usize = 3;
    const TAIL: usize = 2;

    fn forward(f: f64, k: f64) -> Gait {
        Gait::beating(OSCILLATORS, f, TAIL, k)
    }

    #[test]
    fn schedule_lookup_is_piecewise_constant_including_switch_instants() {
        let g0 = Gait::still(OSCILLATORS);
        let g1 = forward(1.0, 0.3);
        let g2 = forward(2.0, 0.3).with_offset(TAIL, 0.1);
        let sched = Schedule::new(g0.clone(), vec![(1.0, g1.clone()), (2.5, g2.clone())]).unwrap();
        assert_eq!(sched.switch_times(), vec![1.0, 2.5]);
        assert_eq!(sched.switches_within(2.5), vec![1.0]);
        assert_eq!(sched.gait_at(-5.0), &g0);
        assert_eq!(sched.gait_at(0.0), &g0);
        assert_eq!(sched.gait_at(1.0 - 1e-12), &g0);
        assert_eq!(sched.gait_at(1.0), &g1);
        assert_eq!(sched.gait_at(2.0), &g1);
        assert_eq!(sched.gait_at(2.5), &g2);
        assert_eq!(sched.gait_at(1e9), &g2);
        assert_eq!(sched.gait_at(f64::NAN), &g0);
        assert_eq!(sched.initial(), &g0);
        assert_eq!(sched.changes().len(), 2);

        let c = Schedule::constant(g1.clone());
        assert!(c.switch_times().is_empty());
        assert_eq!(c.gait_at(123.0), &g1);
        // Arrays are accepted too.
        assert!(Schedule::new(g0.clone(), [(0.5, g1)]).is_ok());
        assert!(Schedule::new(g0, Vec::new()).is_ok());
    }

    #[test]
    fn schedule_rejects_unsorted_duplicate_and_non_finite_entries() {
        let g = Gait::still(OSCILLATORS);
        let c = || g.clone();
        assert!(Schedule::new(c(), vec![(2.0, c()), (1.0, c())]).is_err());
        assert!(Schedule::new(c(), vec![(1.0, c()), (1.0, c())]).is_err());
        assert!(Schedule::new(c(), vec![(f64::NAN, c())]).is_err());
        assert!(Schedule::new(c(), vec![(0.0, c()), (f64::INFINITY, c())]).is_err());
        // Every gait drives the same oscillators.
        assert!(Schedule::new(c(), vec![(1.0, Gait::still(2))]).is_err());
        let bad = forward(f64::NAN, 0.1);
        assert!(Schedule::new(bad.clone(), Vec::new()).is_err());
        assert!(Schedule::new(c(), vec![(1.0, bad)]).is_err());
    }
}
