//! snow_sim: the project's own simulator (Gazebo is not available here). A seeded procedural
//! snow world, a quadrotor UAV with a downward RGB-D camera, IMU and GPS, and a car-like UGV
//! with snow slip, driven only by velocity commands. No ROS in this crate: the node and the
//! CLI wrap it.
pub mod dataset;
pub mod noise;
pub mod render;
pub mod scenario;
pub mod sensors;
pub mod uav;
pub mod ugv;
pub mod weather;
pub mod world;
