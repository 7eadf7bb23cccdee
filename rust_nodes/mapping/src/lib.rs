//! Semantic mapping (see README.md).
pub mod ground;
pub mod mapper;
pub mod octree;

pub use mapper::{Mapper, MapperConfig};
