use boxfish::scenario::Scenario;
use boxfish::simulate::run;
fn main() {
    let args: Vec<String> = std::env::args().collect();
    let mut sc = Scenario::builtin(&args[1]).unwrap();
    for kv in &args[2..] {
        let (k, v) = kv.split_once('=').unwrap();
        sc.set(k, v).unwrap();
    }
    let r = run(&sc.model, &sc.schedule(), &sc.initial, &sc.settings, |_| {});
    let samples = match r { Ok(r) => r.samples, Err(e) => { println!("FAILED {e}"); e.partial } };
    for c in samples.chunks(500) { let s=&c[0]; println!("t={:.0} X={:.3} Y={:.3} psi={:.1} v={:.4} vbx={:.4}", s.t, s.y[0], s.y[1], s.y[5].to_degrees(), s.y[6].hypot(s.y[7]), s.observed.velocity_body[0]); }
    let mut n = 0;
    for s in &samples {
        let o = &s.observed;
        let all: Vec<f64> = o.F_L.iter().chain(&o.F_R).chain(&o.F_T).chain(&o.F_body).chain(&o.Q).copied().chain([o.alpha_T, o.alpha_L, o.alpha_R, o.speed_T]).collect();
        if all.iter().any(|v| !v.is_finite()) || s.qdd.iter().any(|v| !v.is_finite()) {
            n += 1;
            if n < 5 { println!("t={} F_T={:?} F_L={:?} F_R={:?} alpha={} {} {} Q={:?} thetad={:?} theta={:?}", s.t, o.F_T, o.F_L, o.F_R, o.alpha_T, o.alpha_L, o.alpha_R, o.Q, s.signals.thetad, s.signals.theta); }
        }
    }
    println!("{} of {} samples with non-finite observed values", n, samples.len());
}
