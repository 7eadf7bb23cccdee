//! Shared building blocks of snow_nav. Nothing here knows about ROS: the message conversions
//! live in `snow_msgs`, which depends on this crate.
pub mod camera;
pub mod config;
pub mod cpu;
pub mod frames;
pub mod grid;
pub mod geodesy;
pub mod image;
pub mod latest;
pub mod seed;
pub mod stamp;

pub use camera::PinholeCamera;
pub use grid::GridSpec;
pub use image::{DepthImage, MonoImage, RgbImage};
