//! Command line.

use std::path::PathBuf;

use clap::{Parser, Subcommand};

/// telehand's teleoperation daemon.
#[derive(Parser, Debug)]
#[command(name = "teleopd", version, about)]
pub struct Cli {
    /// Configuration file (TOML); the embedded default when absent.
    #[arg(long, global = true)]
    pub config: Option<PathBuf>,
    /// Override run.duration_s (seconds; 0 = until SIGINT).
    #[arg(long, global = true)]
    pub duration: Option<f64>,
    /// Override run.out_dir.
    #[arg(long, global = true)]
    pub out: Option<PathBuf>,
    /// What to do (default: run).
    #[command(subcommand)]
    pub command: Option<Command>,
}

/// Subcommands.
#[derive(Subcommand, Debug, Clone)]
pub enum Command {
    /// Supervisor: start the stage processes, watch them, report.
    Run,
    /// Operator site: glove source, intent estimator, predictor.
    Master,
    /// The channel model in both directions.
    Link,
    /// Robot site: controller and the Rust hand plant.
    Slave,
    /// ROS 2 bridge: publish telehand's streams on ROS 2 (see docs/ros2.md).
    Bridge,
    /// Record every stream to MCAP.
    Record {
        /// The MCAP file (default: <out_dir>/teleopd.mcap). A file that
        /// exists is never overwritten: a number is added to the name.
        #[arg(long)]
        output: Option<PathBuf>,
    },
    /// Run the pipeline on a simulated clock in one process (deterministic).
    Sim {
        /// Record to this MCAP file.
        #[arg(long)]
        record: Option<PathBuf>,
    },
    /// Feed a recorded glove stream back through the pipeline (simulated
    /// clock), recording the outputs.
    Replay {
        /// The MCAP file recorded by `teleopd run` or `teleopd sim`.
        input: PathBuf,
        /// Where to record the replay's outputs.
        #[arg(long)]
        record: Option<PathBuf>,
    },
    /// Repair a recording cut short (a killed recorder): every message of
    /// every complete chunk is written to a finished file, with indexes and
    /// summary, which standard MCAP readers open.
    Recover {
        /// The damaged MCAP file (left as it is).
        input: PathBuf,
        /// The repaired file to write.
        output: PathBuf,
    },
    /// Print the default configuration.
    Config,
}
