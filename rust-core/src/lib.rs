//! `reactive_grasp`: the reactive grasp controller of Maranci, Avizzano and D'Avella,
//! "Reactive grasp controller for dynamic grasping of moving objects", Robotics and
//! Autonomous Systems (2026), §3.
#![allow(non_snake_case)]
#![warn(missing_docs)]

pub mod error;
pub mod kinematics;
pub mod model;
pub mod spatial;

pub use error::Error;
pub mod acceleration;
pub mod advance;
pub mod baseline;
pub mod config;
pub mod controller;
pub mod cycle;
pub mod estimate;
pub mod goal;
pub mod grasp_symmetry;
pub mod gripper;
pub mod interpolation;
pub mod law;
pub mod limits;
pub mod line;
pub mod orientation;
pub mod param;
pub mod pick;
pub mod regulation;
pub mod strategy;
pub mod trace;
pub mod tracker;
pub mod value_enum;
