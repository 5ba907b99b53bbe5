use boxfish::cpg::{Gait, Schedule};
use boxfish::model::Model;
use boxfish::simulate::{Initial, Settings, run};
fn main() {
    let law = std::env::args().nth(1).unwrap_or("quasi-steady".into());
    let f: f64 = std::env::args()
        .nth(2)
        .map(|s| s.parse().unwrap())
        .unwrap_or(1.0);
    let xt: f64 = std::env::args()
        .nth(3)
        .map(|s| s.parse().unwrap())
        .unwrap_or(0.0);
    let dur: f64 = std::env::args()
        .nth(4)
        .map(|s| s.parse().unwrap())
        .unwrap_or(20.0);
    let mut model = Model::default();
    model.laws.fin_law = boxfish::model::FinLaw::from_name(&law).unwrap();
    let gait = Gait::forward(f, 20f64.to_radians()).with_offset(2, xt.to_radians());
    let sched = Schedule::constant(gait);
    let mut init = Initial::default();
    init.qd[0] = 0.1;
    let t = std::time::Instant::now();
    let r = run(
        &model,
        &sched,
        &init,
        &Settings {
            duration: dur,
            ..Default::default()
        },
        |_| {},
    );
    let el = t.elapsed();
    match r {
        Ok(r) => {
            if std::env::var("TRACE").is_ok() {
                for s in r.samples.iter().step_by(5) {
                    println!(
                        "t={:.2} psid={:.4} vx={:.4} alphaT={:.3} thetadT={:.3} FT={:?}",
                        s.t,
                        s.y[11],
                        s.observed.velocity_body[0],
                        s.observed.alpha_T,
                        s.signals.thetad[2],
                        s.observed.F_T
                    );
                }
            }
            let l = r.samples.last().unwrap();
            let n = r.samples.len();
            let last: Vec<_> = r.samples[n - 500..].iter().collect();
            let vx: f64 = last
                .iter()
                .map(|s| s.observed.velocity_body[0])
                .sum::<f64>()
                / last.len() as f64;
            let (ymin, ymax) = last.iter().fold((f64::MAX, f64::MIN), |a, s| {
                (a.0.min(s.y[5]), a.1.max(s.y[5]))
            });
            let (amin, amax) = last.iter().fold((f64::MAX, f64::MIN), |a, s| {
                (a.0.min(s.observed.alpha_T), a.1.max(s.observed.alpha_T))
            });
            println!(
                "{law} f={f} {:?} samples {n} counts {:?}\n final X={:.3} Y={:.3} psi={:.1}deg mean vx(last5s)={:.4} yaw p2p={:.2}deg alphaT [{:.1},{:.1}]deg",
                el,
                r.counts,
                l.y[0],
                l.y[1],
                l.y[5].to_degrees(),
                vx,
                (ymax - ymin).to_degrees(),
                amin.to_degrees(),
                amax.to_degrees()
            );
        }
        Err(e) => println!("{law}: {:?} FAILED {e}", el),
    }
}
