//! `[run]` and `[plant]`: what the supervisor starts and how.

use anyhow::{Result, bail};
use serde::{Deserialize, Serialize};

use super::check;

/// `[run]`.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct RunConfig {
    /// Run length (s); 0 = until a signal.
    pub duration_s: f64,
    /// Seed of the operator and the link.
    pub seed: u64,
    /// Stages to start.
    pub stages: Vec<Stage>,
    /// Output folder.
    pub out_dir: String,
    /// Heartbeat timeout (ms).
    pub heartbeat_timeout_ms: u64,
    /// Start-up handshake timeout (ms).
    pub handshake_timeout_ms: u64,
    /// Shared-memory namespace of this daemon's services.
    pub ipc_namespace: String,
    /// How the event-driven stages (link, slave) wait for samples.
    #[serde(default)]
    pub wait: crate::transport::WaitMode,
}

impl RunConfig {
    /// Checks ranges and names; errors name the key (`run.…`).
    pub fn validate(&self) -> Result<()> {
        check::non_negative("run.duration_s", self.duration_s)?;
        if !self.ipc_namespace.chars().all(|c| c.is_ascii_alphanumeric() || c == '_') || self.ipc_namespace.len() > 32 {
            bail!("run.ipc_namespace: must be at most 32 letters, digits or '_', got {:?}", self.ipc_namespace);
        }
        if self.stages.is_empty() {
            bail!("run.stages: must name at least one stage, got []");
        }
        for (i, s) in self.stages.iter().enumerate() {
            if self.stages[..i].contains(s) {
                bail!("run.stages: {:?} is listed twice", s.name());
            }
        }
        if self.out_dir.is_empty() {
            bail!("run.out_dir: must name a folder, got \"\"");
        }
        check::positive_count("run.heartbeat_timeout_ms", self.heartbeat_timeout_ms)?;
        check::positive_count("run.handshake_timeout_ms", self.handshake_timeout_ms)?;
        Ok(())
    }
}

/// A stage process.
#[derive(Clone, Copy, Debug, Deserialize, Serialize, PartialEq, Eq, Hash)]
#[serde(rename_all = "lowercase")]
pub enum Stage {
    /// Glove, estimator, predictor.
    Master,
    /// Channel model.
    Link,
    /// Controller and plant.
    Slave,
    /// MCAP recorder.
    Record,
    /// ROS 2 bridge.
    Bridge,
    /// External plant (`[plant] command`, the MuJoCo hand by default).
    Plant,
}

impl Stage {
    /// The subcommand name.
    pub fn name(self) -> &'static str {
        match self {
            Stage::Master => "master",
            Stage::Link => "link",
            Stage::Slave => "slave",
            Stage::Record => "record",
            Stage::Bridge => "bridge",
            Stage::Plant => "plant",
        }
    }

    /// The wire id.
    pub fn id(self) -> telehand_msgs::StageId {
        match self {
            Stage::Master => telehand_msgs::StageId::Master,
            Stage::Link => telehand_msgs::StageId::Link,
            Stage::Slave => telehand_msgs::StageId::Slave,
            Stage::Record => telehand_msgs::StageId::Record,
            Stage::Bridge => telehand_msgs::StageId::Bridge,
            Stage::Plant => telehand_msgs::StageId::Plant,
        }
    }
}

/// `[plant]`: how the supervisor starts the external plant (the stage
/// `plant`), used with `slave.plant = "external"`.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct PlantProcessConfig {
    /// The command line; the supervisor appends `--config <file>`.
    pub command: Vec<String>,
}

impl Default for PlantProcessConfig {
    fn default() -> Self {
        Self { command: ["python3", "-m", "telehand.sim.plant"].map(String::from).to_vec() }
    }
}

impl PlantProcessConfig {
    /// Checks the command line.
    pub fn validate(&self) -> Result<()> {
        match self.command.first() {
            None => bail!("plant.command: must name a program, got []"),
            Some(p) if p.is_empty() => bail!("plant.command: the program is \"\""),
            Some(_) => Ok(()),
        }
    }
}
