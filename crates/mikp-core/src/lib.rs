//! # mikp-core
//!
//! The Rust core of mikp, a Multiple Inverse Kinematics Problem solver and whole-body posture
//! planner after the dissertation "Stable Humanoid Whole Body Motion Generation" (the seed).
//!
//! - [`Model`]: an immutable kinematic tree of links and joints (revolute, continuous,
//!   prismatic, fixed, mimic), built from URDF ([`Model::from_urdf_str`]), from D-H tables
//!   ([`Model::from_dh`], seed Appendix A) or from parts ([`Model::new`]); [`models::nao`] is
//!   the built-in NAO.
//! - [`KinematicsData`]: forward kinematics of every link in one pass, geometric and relative
//!   Jacobians (seed Eq. 4.1-4.5), centre of mass and its Jacobian (Eq. 6.14-6.16).
//!
//! ```
//! use mikp_core::{KinematicsData, Model, math::Pose};
//! use nalgebra::{Matrix6xX, Point3};
//!
//! let nao = mikp_core::models::nao();
//! let q = nao.neutral();
//! let mut data = KinematicsData::new(&nao);
//! data.update(&nao, &q, &Pose::identity()).unwrap();
//! let hand = nao.link_id("r_gripper").unwrap();
//! let mut jac = Matrix6xX::zeros(nao.dof());
//! data.jacobian_into(&nao, hand, &Point3::origin(), &mut jac);
//! let com = data.com(&nao).unwrap();
//! assert!(com.z < 0.0); // below the torso origin, above the hips
//! ```

pub mod buffer;
pub mod collision;
pub mod constraints;
pub mod error;
pub mod kinematics;
pub mod math;
pub mod model;
pub mod models;
pub mod planning;
pub mod problem;
pub mod solve;
pub mod stability;
pub mod tracking;

pub use error::{Error, Result};
/// The nalgebra mikp's types are made of (poses, vectors, Jacobians), re-exported so that a
/// caller uses the same version: `mikp_core::nalgebra::Vector3`.
pub use nalgebra;

/// The Rust examples of the README and the user guide, compiled and run as doctests.
#[cfg(doctest)]
mod doc_examples {
    #[doc = include_str!("../../../README.md")]
    struct Readme;
    #[doc = include_str!("../../../docs/guide.md")]
    struct Guide;
}
pub use kinematics::KinematicsData;
pub use model::Model;
