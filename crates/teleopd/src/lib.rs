//! teleopd: the telehand daemon. Stage processes (master, link, slave,
//! record) linked by iceoryx2 zero-copy shared memory, a supervisor that
//! starts and watches them, MCAP recording and replay.
//!
//! The binary is thin (`main.rs`); everything is here so the integration
//! tests can drive the same code.

pub mod bridge;
pub mod calibrate;
pub mod cli;
pub mod clock;
pub mod config;
pub mod eval;
pub mod foxglove;
pub mod lockstep;
pub mod pipeline;
pub mod preflight;
pub mod recorder;
pub mod recovery;
pub mod report;
pub mod runner;
pub mod stages;
pub mod supervisor;
pub mod transport;
