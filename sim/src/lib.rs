//! Closed-loop simulation of a Franka Panda running the `reactive_grasp` controller on
//! the scenarios of the paper, and the metrics of its §5.
#![allow(non_snake_case)]

pub mod bar_plot;
pub mod bench;
pub mod method;
pub mod metrics;
pub mod plot;
pub mod rng;
pub mod scenario;
pub mod simulate;
