use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::{Distribution, Error, Result};

/// One-way delay of a channel: distribution, jitter, correlation, floor
/// and whether jitter may reorder packets.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct DelayConfig {
    /// Shape of the distribution.
    pub distribution: Distribution,
    /// Mean one-way delay in milliseconds (parametric shapes).
    pub mean_ms: f64,
    /// Jitter in milliseconds: the half-width for `uniform`, the standard
    /// deviation for `normal`, netem's scale for `pareto`/`paretonormal`.
    pub jitter_ms: f64,
    /// Lag-1 correlation in [0, 1] between successive packets' delays.
    ///
    /// Unlike netem (which blends each uniform with the previous one and so
    /// narrows and reshapes the distribution), the delay is driven by a
    /// Gaussian AR(1) process zₙ = ρ′zₙ₋₁ + √(1−ρ′²)·εₙ mapped through the
    /// target quantile function, Q(Φ(zₙ)) (a Gaussian copula): the marginal
    /// distribution is exactly the configured one, and ρ′ is calibrated at
    /// construction so that the Pearson lag-1 correlation of the delays is
    /// this value. Not allowed with `trace`.
    pub correlation: f64,
    /// Floor in milliseconds: a sampled delay below it is raised to it and
    /// counted in [`ChannelStats::delay_truncated`](crate::ChannelStats::delay_truncated).
    /// It is also the delay of a packet chosen by [`ReorderConfig`](crate::ReorderConfig).
    pub min_ms: f64,
    /// First in, first out: when `true` no packet is delivered before one
    /// sent earlier (delivery time = max(sampled, previous delivery)),
    /// whatever the jitter. netem only gets this as a side effect of
    /// `rate`; here it is a choice. Must be `false` to use [`ReorderConfig`](crate::ReorderConfig).
    pub fifo: bool,
    /// Delays in milliseconds for `empirical` and `trace`.
    pub samples_ms: Vec<f64>,
    /// A CSV file of one-way delays in milliseconds for `empirical` and
    /// `trace`, read when the profile is loaded (relative to the profile
    /// file, or to the working directory for [`Profile::from_toml_str`](crate::Profile::from_toml_str)).
    /// See [`DelayConfig::parse_csv`] for the format.
    pub csv: Option<PathBuf>,
}

impl Default for DelayConfig {
    fn default() -> Self {
        DelayConfig {
            distribution: Distribution::Normal,
            mean_ms: 0.0,
            jitter_ms: 0.0,
            correlation: 0.0,
            min_ms: 0.0,
            fifo: true,
            samples_ms: Vec::new(),
            csv: None,
        }
    }
}

impl DelayConfig {
    /// Parses a CSV of one-way delays in milliseconds.
    ///
    /// One record a line; the delay is the last comma-separated field (so
    /// `delay_ms`, `seq,delay_ms` and `time_s,delay_ms` all work). A first
    /// line that does not parse as a number is taken as a header; blank
    /// lines and lines starting with `#` are skipped. Negative, non-finite
    /// or malformed values are errors naming the line.
    pub fn parse_csv(text: &str) -> Result<Vec<f64>> {
        let mut out = Vec::new();
        let mut seen_record = false;
        for (i, line) in text.lines().enumerate() {
            let line = line.trim();
            if line.is_empty() || line.starts_with('#') {
                continue;
            }
            let field = line.rsplit(',').next().unwrap_or("").trim();
            match field.parse::<f64>() {
                Ok(v) if v.is_finite() && v >= 0.0 => out.push(v),
                Ok(v) => {
                    return Err(Error::Csv { line: i + 1, reason: format!("delay {v} ms must be finite and >= 0") });
                }
                Err(_) if !seen_record => {}
                Err(_) => {
                    return Err(Error::Csv { line: i + 1, reason: format!("`{field}` is not a number") });
                }
            }
            seen_record = true;
        }
        if out.is_empty() {
            return Err(Error::Csv { line: 0, reason: "no delays found".into() });
        }
        Ok(out)
    }

    /// Reads [`DelayConfig::csv`] (if set) into [`DelayConfig::samples_ms`],
    /// resolving a relative path against `base`.
    pub fn load_csv(&mut self, base: &Path) -> Result<()> {
        if let Some(csv) = &self.csv {
            let path = if csv.is_relative() { base.join(csv) } else { csv.clone() };
            let text = std::fs::read_to_string(&path).map_err(|error| Error::Io { path: path.clone(), error })?;
            self.samples_ms = Self::parse_csv(&text).map_err(|e| e.in_file(&path))?;
        }
        Ok(())
    }

    pub(crate) fn validate(&self) -> Result<()> {
        non_negative("delay.mean_ms", self.mean_ms)?;
        non_negative("delay.jitter_ms", self.jitter_ms)?;
        non_negative("delay.min_ms", self.min_ms)?;
        unit("delay.correlation", self.correlation)?;
        let d = self.distribution;
        if d.uses_samples() {
            if self.mean_ms != 0.0 || self.jitter_ms != 0.0 {
                return Err(Error::invalid(
                    "delay.mean_ms/jitter_ms",
                    format!("{}/{}", self.mean_ms, self.jitter_ms),
                    format!("not used by `{}`: the samples give the delays", d.name()),
                ));
            }
            if self.samples_ms.is_empty() {
                return Err(Error::invalid(
                    "delay.samples_ms",
                    "[]",
                    format!("`{}` needs samples_ms or a csv file", d.name()),
                ));
            }
            for (i, &v) in self.samples_ms.iter().enumerate() {
                non_negative(&format!("delay.samples_ms[{i}]"), v)?;
            }
            if d == Distribution::Trace && self.correlation != 0.0 {
                return Err(Error::invalid(
                    "delay.correlation",
                    self.correlation,
                    "a trace replays measured delays in order; correlation must be 0",
                ));
            }
        } else if !self.samples_ms.is_empty() || self.csv.is_some() {
            return Err(Error::invalid(
                "delay.samples_ms/csv",
                format!("{} samples", self.samples_ms.len()),
                format!("only `empirical` and `trace` take samples, not `{}`", d.name()),
            ));
        }
        Ok(())
    }
}

pub(crate) fn non_negative(field: &str, v: f64) -> Result<()> {
    if v.is_finite() && v >= 0.0 { Ok(()) } else { Err(Error::invalid(field, v, "must be a finite number >= 0")) }
}

pub(crate) fn unit(field: &str, v: f64) -> Result<()> {
    if (0.0..=1.0).contains(&v) { Ok(()) } else { Err(Error::invalid(field, v, "must be a probability in [0, 1]")) }
}
