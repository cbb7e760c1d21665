use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::{DelayConfig, Error, EventConfig, LossConfig, RateConfig, ReorderConfig, Result};

/// The built-in profiles, shipped as TOML in `crates/link-emulator/profiles/`.
const BUILTIN: &[(&str, &str)] = &[
    ("ideal", include_str!("../profiles/ideal.toml")),
    ("lan", include_str!("../profiles/lan.toml")),
    ("5g", include_str!("../profiles/5g.toml")),
    ("wan-lossy", include_str!("../profiles/wan-lossy.toml")),
    ("satellite", include_str!("../profiles/satellite.toml")),
];

fn default_queue_limit() -> usize {
    1000
}

/// A named channel model for one direction: what `tc netem` would be
/// given, as a TOML file.
///
/// ```
/// use telehand_link_emulator::Profile;
/// let p = Profile::from_toml_str(r#"
///     name = "mine"
///     [delay]
///     distribution = "uniform"
///     mean_ms = 10.0
///     jitter_ms = 2.0
///     [loss]
///     model = "random"
///     probability = 0.01
/// "#)?;
/// assert_eq!(p.delay.mean_ms, 10.0);
/// assert!(Profile::from_toml_str("[delay]\nmean_ms = -1.0").is_err());
/// # Ok::<(), telehand_link_emulator::Error>(())
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Profile {
    /// Name (for a file without one, its stem).
    #[serde(default)]
    pub name: String,
    /// One line for humans.
    #[serde(default)]
    pub description: String,
    /// One-way delay.
    #[serde(default)]
    pub delay: DelayConfig,
    /// Loss.
    #[serde(default)]
    pub loss: LossConfig,
    /// Duplication: a delivered message is delivered twice (the copy has its
    /// own delay and corruption).
    #[serde(default)]
    pub duplicate: EventConfig,
    /// Explicit reordering.
    #[serde(default)]
    pub reorder: ReorderConfig,
    /// Corruption: one uniformly chosen bit of the payload is flipped.
    #[serde(default)]
    pub corrupt: EventConfig,
    /// Rate limit.
    #[serde(default)]
    pub rate: RateConfig,
    /// Most packets in flight (netem's `limit`); a push beyond it is
    /// dropped and counted in `dropped_queue_full`.
    #[serde(default = "default_queue_limit")]
    pub queue_limit: usize,
}

impl Default for Profile {
    /// The `ideal` link: no delay, nothing lost.
    fn default() -> Self {
        Profile {
            name: "ideal".into(),
            description: String::new(),
            delay: DelayConfig::default(),
            loss: LossConfig::None,
            duplicate: EventConfig::default(),
            reorder: ReorderConfig::default(),
            corrupt: EventConfig::default(),
            rate: RateConfig::default(),
            queue_limit: default_queue_limit(),
        }
    }
}

impl Profile {
    /// Names of the built-in profiles.
    pub fn builtin_names() -> impl Iterator<Item = &'static str> {
        BUILTIN.iter().map(|(n, _)| *n)
    }

    /// A built-in profile by name: `ideal`, `lan`, `5g`, `wan-lossy`, `satellite`.
    pub fn builtin(name: &str) -> Result<Profile> {
        let (_, text) = BUILTIN.iter().find(|(n, _)| *n == name).ok_or_else(|| Error::UnknownProfile {
            name: name.into(),
            known: Self::builtin_names().collect::<Vec<_>>().join(", "),
        })?;
        Self::from_toml_str(text)
    }

    /// The TOML text of a built-in profile (to print or copy as a start).
    pub fn builtin_toml(name: &str) -> Option<&'static str> {
        BUILTIN.iter().find(|(n, _)| *n == name).map(|(_, t)| *t)
    }

    /// Parses and validates a profile; a `delay.csv` path is read relative
    /// to the working directory.
    pub fn from_toml_str(text: &str) -> Result<Profile> {
        Self::parse(text, Path::new("."))
    }

    /// Loads and validates a profile file; errors name the file. A
    /// `delay.csv` path is read relative to the file's directory.
    pub fn from_file(path: impl AsRef<Path>) -> Result<Profile> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|error| Error::Io { path: path.into(), error })?;
        let base = path.parent().unwrap_or(Path::new("."));
        let mut p = Self::parse(&text, base).map_err(|e| e.in_file(path))?;
        if p.name.is_empty() {
            p.name = path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
        }
        Ok(p)
    }

    /// A built-in name, or else a path to a TOML file (anything with a `/`
    /// or a `.toml` ending is a path: a missing file is an I/O error naming
    /// it, not an unknown name).
    pub fn by_name_or_path(name_or_path: &str) -> Result<Profile> {
        let looks_like_a_path = name_or_path.contains('/') || name_or_path.ends_with(".toml");
        if Self::builtin_toml(name_or_path).is_some() {
            Self::builtin(name_or_path)
        } else if looks_like_a_path || Path::new(name_or_path).is_file() {
            Self::from_file(name_or_path)
        } else {
            Self::builtin(name_or_path)
        }
    }

    /// The profile as TOML.
    pub fn to_toml_string(&self) -> String {
        toml::to_string(self).unwrap_or_default()
    }

    fn parse(text: &str, base: &Path) -> Result<Profile> {
        let mut p: Profile = toml::from_str(text)?;
        p.delay.load_csv(base)?;
        p.validate()?;
        Ok(p)
    }

    /// Checks every value; the error names the field and the bad value.
    pub fn validate(&self) -> Result<()> {
        self.delay.validate()?;
        self.loss.validate()?;
        self.duplicate.validate("duplicate")?;
        self.reorder.validate()?;
        self.corrupt.validate("corrupt")?;
        if self.reorder.probability > 0.0 && self.delay.fifo {
            return Err(Error::invalid(
                "reorder.probability",
                self.reorder.probability,
                "reordering needs delay.fifo = false",
            ));
        }
        if self.queue_limit == 0 {
            return Err(Error::invalid("queue_limit", 0, "must be >= 1"));
        }
        Ok(())
    }
}
