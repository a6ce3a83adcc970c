//! rodilc runtime: iterative learning control of a simulated, uncertain robot
//! (SPEC §3–§5).

pub mod interrupt;
pub mod observer;
pub mod recording;
