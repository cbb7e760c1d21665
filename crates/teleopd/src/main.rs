//! `teleopd`: see `teleopd --help` and crates/teleopd/src/lib.rs.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{Context, Result};
use clap::Parser;
use teleopd::cli::{Cli, Command};
use teleopd::config::{Config, DEFAULT_TOML};
use teleopd::pipeline::GloveInput;
use teleopd::{lockstep, stages, supervisor};

fn main() -> ExitCode {
    tracing_subscriber::fmt()
        .with_env_filter(
            tracing_subscriber::EnvFilter::try_from_default_env()
                // rustdds logs discovery chatter at info/warn; keep it to errors.
                .unwrap_or_else(|_| tracing_subscriber::EnvFilter::new("info,rustdds=error")),
        )
        .with_writer(std::io::stderr)
        .init();
    match run(Cli::parse()) {
        Ok(code) => code,
        Err(e) => {
            eprintln!("teleopd: error: {e:#}");
            ExitCode::from(2)
        }
    }
}

fn run(cli: Cli) -> Result<ExitCode> {
    let mut config = match &cli.config {
        Some(path) => Config::from_file(path)?,
        None => Config::default(),
    };
    if let Some(d) = cli.duration {
        config.run.duration_s = d;
    }
    if let Some(out) = &cli.out {
        config.run.out_dir = out.display().to_string();
    }
    config.validate().context("the configuration with --duration and --out applied")?;
    let command = cli.command.unwrap_or(Command::Run);
    let stop = stages::stop_flag()?;
    let standalone_end = || stages::end_after(if cli.duration.is_some() { config.run.duration_s } else { 0.0 });
    match command {
        Command::Config => {
            print!("{DEFAULT_TOML}");
        }
        Command::Recover { input, output } => {
            if input.canonicalize().ok().is_some_and(|i| output.canonicalize().ok() == Some(i)) {
                anyhow::bail!("{}: recover writes a new file; give another output path", output.display());
            }
            let r = teleopd::recovery::recover(&input, &output)?;
            let span = r.log_time_ns.map_or(0.0, |(a, b)| (b - a) as f64 * 1e-9);
            println!(
                "{}: {} messages in {} chunks ({span:.1} s of log time) written to {}",
                input.display(),
                r.messages,
                r.chunks,
                output.display()
            );
            match &r.stopped_by {
                Some(why) => println!("the rest was unreadable and is left out: {why}"),
                None if r.intact => println!("the input was finished already; rewritten as it was"),
                None => println!("the input had no summary; nothing was unreadable"),
            }
            for (topic, n) in &r.per_topic {
                println!("  {topic}: {n}");
            }
        }
        Command::Run => {
            let (outcome, report) = supervisor::run(&config, stop)?;
            eprintln!("report: {}", report.display());
            return Ok(ExitCode::from(outcome as u8));
        }
        Command::Master => stages::run_master(&config, stop, standalone_end())?,
        Command::Link => stages::run_link(&config, stop, standalone_end())?,
        Command::Slave => stages::run_slave(&config, stop, standalone_end())?,
        Command::Bridge => teleopd::bridge::run_bridge(&config, stop, standalone_end())?,
        Command::Record { output } => {
            let path = output.unwrap_or_else(|| PathBuf::from(&config.run.out_dir).join("teleopd.mcap"));
            stages::run_record(&config, stop, &stages::unused_path(&path))?;
        }
        Command::Sim { record } => {
            let s = lockstep::run(&config, GloveInput::Synthetic, config.run.duration_s, record.as_deref())?;
            print!("{}", s.to_markdown("teleopd sim (simulated clock)"));
        }
        Command::Calibrate { operator, shape, size, live, output } => {
            // The routine fits the uncalibrated estimator.
            config.master.calibration = String::new();
            let routine = telehand_intent::Routine::default();
            let calibration = if live {
                let mut glove = teleopd::bridge::RosGlove::open(&config)?;
                teleopd::calibrate::live(&config, &operator, &mut glove, &routine, |line| eprintln!("{line}"))?
            } else {
                let profile = telehand_glove::OperatorProfile::resolve(&operator)
                    .map_err(|e| anyhow::anyhow!("--operator: {e}"))?;
                let shape = match shape.as_str() {
                    "cube" => telehand_glove::Shape::Cube,
                    "cylinder" => telehand_glove::Shape::Cylinder,
                    "sphere" => telehand_glove::Shape::Sphere,
                    other => anyhow::bail!("--shape {other:?}: expected cube, cylinder or sphere"),
                };
                let object = telehand_glove::ObjectSpec::new(shape, size);
                teleopd::calibrate::synthetic(&config, &profile, object, config.run.seed, &routine)?
            };
            calibration.write(&output)?;
            eprintln!(
                "calibration: {} holds, residual {:.4} rad RMS; wrote {}",
                calibration.fit.holds,
                calibration.fit.residual_rms_rad,
                output.display()
            );
        }
        Command::Eval { output, quick, threads, task_s, links, predictors, operators, objects, axes, motion } => {
            let motion = teleopd::eval::motion_by_name(motion.as_deref())?;
            // Another motion's page beside the main one, not over it.
            let output = output.unwrap_or_else(|| match motion {
                telehand_glove::MotionModel::MoveAndWait => "docs/fidelity.md".into(),
                m => format!("docs/fidelity-{}.md", m.name()).into(),
            });
            let only = teleopd::eval::Only { links, predictors, operators, objects, axes, motion };
            teleopd::eval::main(&config, &output, quick, threads, task_s, &only)?;
        }
        Command::Replay { input, record } => {
            let replay = telehand_glove::McapReplay::open(&input).with_context(|| format!("{}", input.display()))?;
            let s = lockstep::run(&config, GloveInput::Recorded(Box::new(replay)), f64::INFINITY, record.as_deref())?;
            print!("{}", s.to_markdown(&format!("teleopd replay of {}", input.display())));
        }
    }
    Ok(ExitCode::SUCCESS)
}
