//! The paper's figures 4-7 regenerated from the boxfish model, and one on
//! where the paper's fin law as printed fails.
//!
//! Both fin laws are drawn where they run. The `paper` law with Table I's
//! inertia read as 1e-5 kg m^2 (the model's default) diverges within the
//! first second for the forward gait at K_T >= 20 deg and for the turning
//! gait; read as 1e-4 kg m^2 for the body (the variant "paper, I_b x10",
//! [`crate::variant::Variant`]) it runs, and is drawn beside the default
//! law for comparison.

pub mod fig4;
pub mod fig5;
pub mod fig6;
pub mod fig7;
pub mod paper_law;

/// The boxfish's body length, m, from its spec (`[model] body_length`).
pub fn body_length() -> f64 {
    boxfish_sim::robot::Robot::new("boxfish")
        .ok()
        .and_then(|r| r.info().body_length)
        .expect("the shipped boxfish spec gives its body length")
}
