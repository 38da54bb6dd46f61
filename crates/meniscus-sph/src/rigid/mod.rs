//! Rigid solids: mass properties of meshes, prescribed (kinematic) motions and the dynamics of free bodies.

pub(crate) mod body;
pub(crate) mod coupling;
pub(crate) mod mass_properties;
pub(crate) mod motion;

pub(crate) use body::RigidBody;
pub(crate) use mass_properties::mass_properties;
pub use motion::{Interpolation, Keyframe, Motion, Pose};
