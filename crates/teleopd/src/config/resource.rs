//! Files a configuration names (weights, URDFs, calibrations, the Foxglove
//! layout): read from disk, or the copy built into the binary, so an
//! installed `teleopd` needs no source tree.

use std::borrow::Cow;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};

/// The files built into `teleopd`, by the relative path the embedded
/// default configuration names them with.
pub const EMBEDDED: [(&str, &[u8]); 5] = [
    ("models/attention_cnn.safetensors", include_bytes!("../../../../models/attention_cnn.safetensors")),
    ("models/lstm.safetensors", include_bytes!("../../../../models/lstm.safetensors")),
    ("urdf/allegro_hand_right.urdf", include_bytes!("../../../../urdf/allegro_hand_right.urdf")),
    ("calibration/synthetic-steady.toml", include_bytes!("../../../../calibration/synthetic-steady.toml")),
    ("config/foxglove-layout.json", include_bytes!("../../../../config/foxglove-layout.json")),
];

/// The hand URDF built into `teleopd` (the default `slave.urdf`).
pub const HAND_URDF_NAME: &str = "urdf/allegro_hand_right.urdf";

/// The Foxglove layout built into `teleopd`.
pub const FOXGLOVE_LAYOUT_NAME: &str = "config/foxglove-layout.json";

/// The contents of a file a configuration key names, and where they came from.
#[derive(Clone, Debug)]
pub struct Resource {
    origin: String,
    path: Option<PathBuf>,
    bytes: Cow<'static, [u8]>,
}

impl Resource {
    /// The file `path` names: the file itself when it exists (an absolute
    /// path, or relative to the working directory); otherwise, for a
    /// relative path that names one of the [`EMBEDDED`] files, the copy built
    /// into the binary. Anything else is an error naming the path (callers
    /// add the configuration key).
    pub fn open(path: &str) -> Result<Self> {
        if path.is_empty() {
            bail!("empty path");
        }
        let p = Path::new(path);
        if p.exists() {
            let bytes = std::fs::read(p).with_context(|| format!("{path}: cannot read"))?;
            return Ok(Self { origin: path.to_string(), path: Some(p.to_path_buf()), bytes: Cow::Owned(bytes) });
        }
        if p.is_absolute() {
            bail!("{path}: no such file");
        }
        if let Some(r) = Self::embedded(path.strip_prefix("./").unwrap_or(path)) {
            return Ok(r);
        }
        let cwd = std::env::current_dir().map_or_else(|_| "?".into(), |d| d.display().to_string());
        let names: Vec<&str> = EMBEDDED.iter().map(|(n, _)| *n).collect();
        bail!(
            "{path}: no such file (relative paths are read from the working directory, {cwd}; built into teleopd: {})",
            names.join(", ")
        )
    }

    /// The built-in copy of `name` (one of [`EMBEDDED`]).
    pub fn embedded(name: &str) -> Option<Self> {
        EMBEDDED.iter().find(|(n, _)| *n == name).map(|(n, bytes)| Self {
            origin: format!("{n} (built into teleopd)"),
            path: None,
            bytes: Cow::Borrowed(*bytes),
        })
    }

    /// Where the contents came from, for messages and recordings: the path
    /// as configured, or `NAME (built into teleopd)`.
    pub fn origin(&self) -> &str {
        &self.origin
    }

    /// The file on disk, `None` for a built-in copy.
    pub fn path(&self) -> Option<&Path> {
        self.path.as_deref()
    }

    /// The file's name (without folders).
    pub fn file_name(&self) -> String {
        let name = self.path.as_deref().unwrap_or(Path::new(self.origin.split(' ').next().unwrap_or_default()));
        name.file_name().map_or_else(|| self.origin.clone(), |n| n.to_string_lossy().into_owned())
    }

    /// The contents.
    pub fn bytes(&self) -> &[u8] {
        &self.bytes
    }

    /// The contents as text.
    pub fn text(&self) -> Result<&str> {
        std::str::from_utf8(&self.bytes).with_context(|| format!("{}: not UTF-8 text", self.origin))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn built_in_copies_equal_the_source_tree_and_a_file_on_disk_wins() {
        let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
        for (name, bytes) in EMBEDDED {
            assert_eq!(std::fs::read(root.join(name)).unwrap(), bytes, "{name}");
        }
        // The tests run in crates/teleopd, where models/ does not exist.
        let r = Resource::open("models/lstm.safetensors").unwrap();
        assert_eq!((r.path(), r.file_name().as_str()), (None, "lstm.safetensors"));
        assert!(r.origin().contains("built into teleopd"), "{}", r.origin());
        let dir = tempfile::tempdir().unwrap();
        let mine = dir.path().join("hand.urdf");
        std::fs::write(&mine, "<robot name=\"x\"/>").unwrap();
        let r = Resource::open(mine.to_str().unwrap()).unwrap();
        assert_eq!((r.text().unwrap(), r.path()), ("<robot name=\"x\"/>", Some(mine.as_path())));
    }

    #[test]
    fn a_missing_file_is_an_error_naming_it() {
        let e = format!("{:#}", Resource::open("models/nope.safetensors").unwrap_err());
        assert!(e.contains("models/nope.safetensors: no such file") && e.contains("built into teleopd"), "{e}");
        // An absolute path is never replaced by a built-in copy.
        assert!(Resource::open("/nonexistent/urdf/allegro_hand_right.urdf").is_err());
        assert!(Resource::open("").is_err());
    }
}
