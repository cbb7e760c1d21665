//! Replay of recorded glove samples.

use std::path::{Path, PathBuf};

use telehand_msgs::GloveSample;
use telehand_msgs::services::GLOVE;

use crate::{GloveError, GloveSource, Result};

/// Glove samples replayed from an MCAP file in the format the daemon
/// records: every [`GloveSample`] as a JSON message (`serde_json` of the
/// struct, message encoding `json`) on topic `telehand/master/glove`
/// ([`GLOVE`]), schema `telehand/GloveSample` (jsonschema). Other topics are
/// skipped. The file is read and decoded when opened, so a bad record is
/// reported at once, with its file, topic and index.
#[derive(Clone, Debug)]
pub struct McapReplay {
    path: PathBuf,
    samples: Vec<GloveSample>,
    next: usize,
}

impl McapReplay {
    /// Opens a recording and reads the glove topic.
    pub fn open(path: impl AsRef<Path>) -> Result<Self> {
        Self::open_topic(path, GLOVE)
    }

    /// Opens a recording and reads one topic.
    pub fn open_topic(path: impl AsRef<Path>, topic: &str) -> Result<Self> {
        let path = path.as_ref().to_path_buf();
        let bytes = std::fs::read(&path).map_err(|error| GloveError::Io { path: path.clone(), error })?;
        let samples = Self::decode(&bytes, topic, &path)?;
        Ok(Self { path, samples, next: 0 })
    }

    /// Decodes the glove samples of an MCAP file held in memory.
    pub fn from_bytes(bytes: &[u8], topic: &str) -> Result<Self> {
        let path = PathBuf::from("<memory>");
        let samples = Self::decode(bytes, topic, &path)?;
        Ok(Self { path, samples, next: 0 })
    }

    fn decode(bytes: &[u8], topic: &str, path: &Path) -> Result<Vec<GloveSample>> {
        let stream = mcap::MessageStream::new(bytes)
            .map_err(|e| GloveError::Mcap { path: path.to_path_buf(), message: e.to_string() })?;
        let mut out = Vec::new();
        for m in stream {
            let m = m.map_err(|e| GloveError::Mcap { path: path.to_path_buf(), message: e.to_string() })?;
            if m.channel.topic != topic {
                continue;
            }
            let rec = |message: String| GloveError::Record {
                path: path.to_path_buf(),
                topic: topic.to_string(),
                index: out.len(),
                message,
            };
            if m.channel.message_encoding != telehand_msgs::MCAP_MESSAGE_ENCODING {
                return Err(rec(format!("message encoding '{}', expected 'json'", m.channel.message_encoding)));
            }
            let s: GloveSample = serde_json::from_slice(&m.data).map_err(|e| rec(e.to_string()))?;
            out.push(s);
        }
        Ok(out)
    }

    /// The file replayed.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Number of samples in the recording.
    pub fn len(&self) -> usize {
        self.samples.len()
    }

    /// Whether the recording holds no glove sample.
    pub fn is_empty(&self) -> bool {
        self.samples.is_empty()
    }

    /// All samples.
    pub fn samples(&self) -> &[GloveSample] {
        &self.samples
    }

    /// Starts again from the first sample.
    pub fn rewind(&mut self) {
        self.next = 0;
    }
}

impl GloveSource for McapReplay {
    fn next_sample(&mut self) -> Result<Option<GloveSample>> {
        let s = self.samples.get(self.next).copied();
        if s.is_some() {
            self.next += 1;
        }
        Ok(s)
    }

    fn is_exhausted(&self) -> bool {
        self.next >= self.samples.len()
    }
}
