//! The specs shipped with the crate, as text.

/// The boxfish robot's spec, as shipped.
pub const BOXFISH_SPEC: &str = include_str!("../specs/boxfish.toml");
/// Path of the boxfish spec relative to the workspace root.
pub const BOXFISH_SPEC_PATH: &str = "model-spec/specs/boxfish.toml";
/// A second, smaller robot: a planar cart with a driven arm (closed-form check).
pub const CART_ARM_SPEC: &str = include_str!("../specs/cart_arm.toml");
/// Path of the cart-arm spec relative to the workspace root.
pub const CART_ARM_SPEC_PATH: &str = "model-spec/specs/cart_arm.toml";
