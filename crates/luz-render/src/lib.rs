//! The renderer of luz. It knows nothing of POV-Ray's syntax: it takes a
//! [`luz_scene::Scene`], prepares it for tracing ([`world::World`]: flattened
//! objects, CSG, a BVH), and renders it with an integrator
//! ([`integrator::whitted`]) through the driver in [`render`].
#![deny(missing_docs)]

pub mod bvh;
pub mod integrator;
pub mod render;
pub mod shapes;
pub mod texture;
pub mod world;

pub use integrator::whitted::{RayStats, TracerOptions};
pub use render::{render, Antialias, Film, RenderSettings, View};
pub use world::World;
