//! # loadplan-collision
//!
//! Scenes and certified clearance. A [`Scene`] (TOML or JSON, MoveIt's `.scene` text or its PlanningScene YAML)
//! holds obstacles, the robot's base pose, a safety margin, objects attached to links
//! (the carried column) and allowed pairs; an SRDF adds its `<disable_collisions>` pairs.
//! A [`CollisionWorld`] combines it with a robot and answers:
//!
//! - [`CollisionWorld::clearance`]: signed distances at one configuration, nearest pair
//!   with witness points, with a bounding-box broad phase;
//! - [`CollisionWorld::check`]: the certified continuous check of a whole trajectory
//!   (conservative advancement with exact motion bounds, see [`sweep`]), which never
//!   reports clear when a collision exists;
//! - [`CollisionWorld::segment_clear`]: the certified check of one straight joint-space
//!   segment, all pairs at once;
//! - [`CollisionWorld::edge_clear`]: the same answer for a search's edges, from the
//!   bodies' spheres first, each sphere proven clear by its own clearance and speed (see
//!   [`rake`]);
//! - [`CollisionWorld::check_sampled`]: the sampled baseline other tools use.
//!
//! Frames: the world frame is the scene's; the robot's root link sits at the scene's
//! `[robot]` pose (identity by default). Metres and radians throughout.
//!
//! ```no_run
//! use loadplan_collision::{CollisionWorld, Scene};
//! use loadplan_robot::{LoadOptions, Robot};
//! let robot = Robot::load("robots/loader6/loader6.urdf".as_ref(), &LoadOptions::default())?;
//! let scene = Scene::load("scenes/loading_cell.toml".as_ref())?;
//! let world = CollisionWorld::new(&robot, &scene, &[], None)?;
//! let report = world.clearance(&[0.0; 6], 0.1, &mut world.workspace());
//! println!("clear: {}, nearest {:?}", report.clear, report.nearest.map(|n| n.pair));
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

mod allowed;
mod bodies;
mod load;
pub mod moveit;
mod narrow;
mod pairs;
pub mod planning_scene;
pub mod proxy;
pub mod rake;
pub mod scene;
pub mod segment;
pub mod spheres;
pub mod srdf;
pub mod sweep;
mod targets;
mod world;

pub use bodies::LinkBodies;
pub use pairs::point_motion_terms;
pub use scene::{Attached, Object, Scene};
pub use segment::{SegmentOptions, SegmentResult};
pub use spheres::SphereModel;
pub use srdf::{DisabledPair, read_disabled_pairs, read_group_chain};
pub use sweep::{CheckOptions, CheckReport, ClearanceReport, Collision, PairDistance};
pub use world::{AllowedPair, CollisionWorld, WorldWorkspace};
