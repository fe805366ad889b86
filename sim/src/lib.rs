//! # relkin-sim: the worlds of Höfer, Lang & Brock (ICRA 2014)
//!
//! Two articulated-object worlds in which a robot discovers joints by acting:
//! kinematic **chains** of boxes and **cupboards** with doors and drawers
//! (the experimental protocol of the ICRA 2014 paper, reconstructed).
//!
//! * [`world`] — physics-free object description shared by both simulators:
//!   specs and seeded generators, parts with libPRADA object names, attached
//!   connections with true joints and locks, actions, belief, rewards, the
//!   relational vocabulary;
//! * [`relational`] — the worlds' states and actions as engine facts and
//!   ground atoms (the one module that depends on relkin-engine);
//! * [`symbolic`] — the pure-symbolic twin (the tables of docs/experiments.md §3.3/§4.3);
//! * [`physics`] (feature `physics`) — rapier3d worlds with real rigid-body
//!   dynamics, locks as joint limits, and perception of the recorded poses;
//! * [`perception`] — classify relative motion as rigid / prismatic / revolute;
//! * [`geometry`] — action directions and drawable snapshots;
//! * [`render`] (feature `render`) — front + top view PNG snapshots;
//! * [`Simulator`] — the trait both simulators implement.
//!
//! Frame: x = right, y = forward (away from the robot), z = up, gravity −z.
//!
//! ```
//! use relkin_sim::{Simulator, symbolic::SymbolicSim, world::*};
//! use rand::SeedableRng;
//! let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
//! let chain = ChainSpec::random(4, &mut rng).unwrap();
//! let mut sim = SymbolicSim::new(&chain.into(), WorldOptions::default());
//! assert_eq!(sim.legal_actions().len(), 6 * 4 + 12 * 3);
//! // The revolute joint is at the right end: push the last box forward.
//! let last = PartId(3);
//! let out = sim.step(&Action::unary(ActionKind::PushForward, last).unwrap()).unwrap();
//! assert_eq!(out.reward, 1.0);
//! ```
#![warn(missing_docs)]

pub mod error;
pub mod geometry;
pub mod perception;
#[cfg(feature = "physics")]
pub mod physics;
pub mod relational;
#[cfg(feature = "render")]
pub mod render;
mod sim;
pub mod symbolic;
pub mod world;

pub use error::SimError;
pub use sim::Simulator;
pub use world::vocab::Literal;
