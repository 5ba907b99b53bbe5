//! A run's state-only samples completed for the measures that read them
//! (a summary-only run's window): each sample's joint signals and
//! accelerations, [`LANES`] samples at once on lanes, then its observed
//! outputs and joint torques.
//!
//! Each lane of an evaluation on lanes is bit for bit that evaluation alone
//! (`crate::lanes`), so a sample completed here is the one a full run
//! gives. A sample whose evaluation fails is completed alone, for the
//! failure's own report.

use std::ops::Range;

use boxfish_model::{LANES, Lanes};

use crate::cpg::Signals;
use crate::dopri5::LaneSystem;
use crate::evaluation::{DynamicsError, Workspace};
use crate::lanes::{LanesSystem, coordinates_fit, lane_of};
use crate::output::Run;
use crate::robot::Robot;
use crate::samples::{full, with_outputs};

impl Run {
    /// Complete the samples of `range` that carry the state only, under the
    /// gait each was computed with: the same values a full run gives them.
    /// The first sample that cannot be evaluated stops it with its error
    /// (the samples before it are complete).
    pub fn complete(&mut self, robot: &Robot, range: Range<usize>) -> Result<(), DynamicsError> {
        let pending: Vec<usize> = range.filter(|&i| !self.samples[i].is_complete()).collect();
        if coordinates_fit(robot.info().n()).is_err() {
            return self.complete_alone(robot, &pending);
        }
        let ev = robot.evaluator();
        let l = ev.layout;
        let mut sys = LanesSystem::new(ev);
        let mut ws = Workspace::new(l);
        // Each lane's gait segment, so that a gait is set only when it changes.
        let mut segments = [None; LANES];
        let mut y = vec![Lanes::default(); l.len()];
        let mut dy = vec![Lanes::default(); l.len()];
        for chunk in pending.chunks(LANES) {
            // A lane past the chunk's end repeats its last sample, idle.
            let sample = |k: usize| chunk[k.min(chunk.len() - 1)];
            for (k, set) in segments.iter_mut().enumerate() {
                sys.idle[k] = k >= chunk.len();
                sys.errors[k] = None;
                let segment = self.segment_of(sample(k));
                if *set != Some(segment) {
                    sys.set_gait(k, &self.gaits[segment].1);
                    *set = Some(segment);
                }
            }
            for (j, v) in y.iter_mut().enumerate() {
                *v = Lanes::new(std::array::from_fn(|k| self.samples[sample(k)].y[j]));
            }
            let t = Lanes::new(std::array::from_fn(|k| self.samples[sample(k)].t));
            sys.derivative(t, &y, &mut dy);
            for (k, &i) in chunk.iter().enumerate() {
                let s = &self.samples[i];
                let done = if sys.errors[k].is_some() {
                    full(&ev, self.gait_of(i), s.t, s.y.clone(), &mut ws)?
                } else {
                    let signals = Signals {
                        theta: lane_of(&sys.u, k),
                        thetad: lane_of(&sys.ud, k),
                        thetadd: lane_of(&sys.udd, k),
                    };
                    let qdd = lane_of(&dy[l.qd()], k);
                    with_outputs(&ev, s.t, s.y.clone(), signals, qdd)
                };
                self.samples[i] = done;
            }
        }
        Ok(())
    }

    /// [`Run::complete`] of the samples `pending`, one at a time.
    fn complete_alone(&mut self, robot: &Robot, pending: &[usize]) -> Result<(), DynamicsError> {
        let ev = robot.evaluator();
        let mut ws = Workspace::new(ev.layout);
        for &i in pending {
            let s = &self.samples[i];
            let done = full(&ev, self.gait_of(i), s.t, s.y.clone(), &mut ws)?;
            self.samples[i] = done;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::output::Detail;
    use crate::robot::model_names;
    use crate::simulate::run;
    use crate::simulate::tests::beating;

    /// A summary-only run of `name` with a gait change half way (the
    /// simulator's test run, sampled every 0.01 s): its samples inside
    /// each segment carry the state only.
    fn lean(name: &str) -> (Robot, Run) {
        let (robot, schedule, init, mut settings) = beating(name, Detail::States);
        settings.output_interval = 0.01;
        let r = run(&robot, &schedule, &init, &settings, |_| {}).unwrap();
        (robot, r)
    }

    /// On lanes and one at a time, any range (a chunk cut short, a gait
    /// change inside a chunk, complete samples among the pending) gives
    /// the same samples bit for bit.
    #[test]
    fn samples_completed_on_lanes_are_those_completed_alone() {
        for &name in model_names() {
            let (robot, r) = lean(name);
            let all = r.samples.len();
            for range in [0..all, 37..all - 3, 50..50 + LANES + 1] {
                let (mut lanes, mut alone) = (r.clone(), r.clone());
                lanes.complete(&robot, range.clone()).unwrap();
                let pending: Vec<usize> = range
                    .clone()
                    .filter(|&i| !r.samples[i].is_complete())
                    .collect();
                assert!(pending.len() > LANES, "{name}");
                alone.complete_alone(&robot, &pending).unwrap();
                assert!(lanes.samples[range.clone()].iter().all(|s| s.is_complete()));
                assert_eq!(lanes.samples, alone.samples, "{name}, {range:?}");
            }
        }
    }

    /// A sample that cannot be evaluated stops the completion with its own
    /// error, the samples before it complete and the rest as they were.
    #[test]
    fn a_sample_that_cannot_be_evaluated_gives_its_own_error() {
        let (robot, r) = lean("boxfish");
        let pitch = robot.info().root_rotations[1].1;
        /// What spoils a state: given it and the pitch's coordinate.
        type Spoil = fn(&mut Vec<f64>, usize);
        let cases: [(&str, Spoil); 2] = [
            ("a NaN", |y, _| y[0] = f64::NAN),
            ("the pitch at 90 deg", |y, c| {
                y[c] = std::f64::consts::FRAC_PI_2
            }),
        ];
        for (what, spoil) in cases {
            let bad = 40 + LANES / 2;
            let mut broken = r.clone();
            spoil(&mut broken.samples[bad].y, pitch);
            let mut alone = broken.clone();
            let mut lanes = broken.clone();
            let e_lanes = lanes.complete(&robot, 30..90).unwrap_err();
            let pending: Vec<usize> = (30..90)
                .filter(|&i| !broken.samples[i].is_complete())
                .collect();
            let e_alone = alone.complete_alone(&robot, &pending).unwrap_err();
            assert_eq!(e_lanes, e_alone, "{what}");
            assert!((30..bad).all(|i| lanes.samples[i].is_complete()), "{what}");
            assert_eq!(lanes.samples[..bad], alone.samples[..bad], "{what}");
            // The rest as they were (compared by bits: one holds a NaN).
            let bits = |r: &Run| -> Vec<Vec<u64>> {
                r.samples[bad..]
                    .iter()
                    .map(|s| s.y.iter().map(|v| v.to_bits()).collect())
                    .collect()
            };
            assert_eq!(bits(&lanes), bits(&broken), "{what}");
            assert!(
                lanes.samples[bad..90]
                    .iter()
                    .zip(&broken.samples[bad..90])
                    .all(|(a, b)| a.is_complete() == b.is_complete()),
                "{what}"
            );
        }
    }
}
