//! The supervisor's start-up check: every resource the configured stages
//! will open is opened once, by the code the stages themselves use, before
//! any stage starts. A missing or bad file is then one error naming the
//! file (and the configuration key), and `teleopd run` exits 2 instead of
//! restarting a stage that can never start.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};

use crate::config::{Config, Stage};
use crate::pipeline::{GloveInput, LinkStage, MasterStage, SlaveStage};

/// Checks what each configured stage needs:
///
/// - `master`: the predictor's weights (`master.model`, loaded and checked
///   as the master loads them: format, checksum, shapes, kind) and the
///   intent estimator's glove and hand models;
/// - `slave`: the hand's URDF (`slave.urdf`), the grasp and the controller
///   built on it;
/// - `link`: both link profiles (`link.to_robot`, `link.to_operator`, a
///   built-in name or a profile file and the delay trace it names);
/// - `record`: that the output folder takes a file;
/// - `plant`: that `plant.command`'s program exists and is executable.
///
/// The configuration itself was parsed and validated before.
pub fn check(config: &Config, out_dir: &Path) -> Result<()> {
    let stages = &config.run.stages;
    if stages.contains(&Stage::Master) {
        // The ROS 2 glove input opens a DDS participant, not a file: the
        // synthetic input stands in for it here.
        MasterStage::new(&config.master, config.run.seed, GloveInput::Synthetic).context("master")?;
    }
    if stages.contains(&Stage::Slave) {
        SlaveStage::new(&config.slave).context("slave")?;
    }
    if stages.contains(&Stage::Link) {
        LinkStage::new(&config.link.to_robot, &config.link.to_operator, config.run.seed).context("link")?;
    }
    if stages.contains(&Stage::Record) {
        let probe = out_dir.join(".teleopd-write-check");
        std::fs::write(&probe, b"").with_context(|| format!("record: {}: cannot write there", out_dir.display()))?;
        let _ = std::fs::remove_file(&probe);
    }
    if stages.contains(&Stage::Plant) {
        let program = config.plant.command.first().context("plant.command is empty")?;
        executable(program).with_context(|| format!("plant.command {:?}", config.plant.command))?;
    }
    Ok(())
}

/// Where `program` is: itself when it names a path, else the first
/// executable of that name on `PATH`.
fn executable(program: &str) -> Result<PathBuf> {
    use std::os::unix::fs::PermissionsExt;
    let is_exe = |p: &Path| p.metadata().is_ok_and(|m| m.is_file() && m.permissions().mode() & 0o111 != 0);
    if program.contains('/') {
        let p = PathBuf::from(program);
        if !p.exists() {
            bail!("{program}: no such file");
        }
        if !is_exe(&p) {
            bail!("{program}: not an executable file");
        }
        return Ok(p);
    }
    let path = std::env::var_os("PATH").unwrap_or_default();
    std::env::split_paths(&path)
        .map(|d| d.join(program))
        .find(|p| is_exe(p))
        .with_context(|| format!("{program}: not found on PATH"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_default_configuration_passes() {
        let dir = tempfile::tempdir().unwrap();
        check(&Config::default(), dir.path()).unwrap();
    }

    #[test]
    fn a_missing_urdf_names_the_key_and_the_file_and_says_why_once() {
        let dir = tempfile::tempdir().unwrap();
        let mut c = Config::default();
        c.slave.urdf = "/nonexistent/hand.urdf".into();
        let e = format!("{:#}", check(&c, dir.path()).unwrap_err());
        assert!(e.contains("slave.urdf") && e.contains("/nonexistent/hand.urdf"), "{e}");
        assert_eq!(e.matches("no such file").count(), 1, "{e}");
    }

    #[test]
    fn a_missing_program_is_named() {
        assert!(executable("sh").is_ok());
        let e = format!("{:#}", executable("teleopd-no-such-program").unwrap_err());
        assert!(e.contains("teleopd-no-such-program") && e.contains("PATH"), "{e}");
        assert!(executable("/nonexistent/python3").is_err());
    }
}
