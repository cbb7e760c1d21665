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
    /// Calibrate an operator: the guided routine (turn a reference object
    /// to prompted angles about x, y and z and hold), then write the
    /// calibration file that master.calibration loads.
    Calibrate {
        /// Who performs it: a synthetic operator profile, or with --live
        /// the person's name.
        #[arg(long, default_value = "steady")]
        operator: String,
        /// The reference object (synthetic operator): cube, cylinder or
        /// sphere.
        #[arg(long, default_value = "cube")]
        shape: String,
        /// Its size (m).
        #[arg(long, default_value_t = 0.06)]
        size: f64,
        /// Read a person's live glove (bridge.glove_topic over ROS 2)
        /// instead of running the synthetic operator; prompts are printed.
        #[arg(long)]
        live: bool,
        /// The calibration file to write.
        #[arg(long)]
        output: PathBuf,
    },
    /// The operator's view: run the evaluation grid on the simulated clock
    /// and write the fidelity page and tables.
    Eval {
        /// The markdown page (the CSV tables go beside it) [default:
        /// docs/fidelity.md; with --motion other than move-and-wait,
        /// docs/fidelity-<motion>.md]
        #[arg(long)]
        output: Option<PathBuf>,
        /// A small grid (two operators, four objects, the 5g link) for a
        /// quick look.
        #[arg(long)]
        quick: bool,
        /// Worker threads (default: the CPUs).
        #[arg(long)]
        threads: Option<usize>,
        /// Length of each task (s).
        #[arg(long, default_value_t = 8.0)]
        task_s: f64,
        /// Only these link profiles (comma-separated).
        #[arg(long, value_delimiter = ',')]
        links: Option<Vec<String>>,
        /// Only these predictors (comma-separated).
        #[arg(long, value_delimiter = ',')]
        predictors: Option<Vec<String>>,
        /// Only these operators (comma-separated): a named profile
        /// (`fast`), or a personalised one with any seed (`fast#77`; the
        /// dataset's spread, so `hesitant#2034` is its test operator).
        #[arg(long, value_delimiter = ',')]
        operators: Option<Vec<String>>,
        /// Only these objects (comma-separated keys, O1-O12).
        #[arg(long, value_delimiter = ',')]
        objects: Option<Vec<String>>,
        /// Only these axes (comma-separated: x, y, z).
        #[arg(long, value_delimiter = ',')]
        axes: Option<Vec<String>>,
        /// The operators' motion: `move-and-wait` (the profiles' own, the
        /// default), `sines` or `via-points` (never trained on).
        #[arg(long)]
        motion: Option<String>,
    },
}
