//! MCAP recording: every stream as JSON messages with a JSON Schema, which
//! Foxglove opens; chunked (LZ4) and indexed.
//!
//! Chunks close every 64 KiB (about a tenth of a second of the default
//! streams) or 250 ms, whichever comes first, and each is flushed to the
//! file as it closes, so a killed recorder loses at most the chunk being
//! written; `crate::recovery` makes what it left a finished file again.
//! `finish` writes the summary and indexes.
//!
//! With a [`HandScene`] attached ([`Recorder::attach_hand_scene`]) every
//! hand state the slave publishes is also written as the hand's, the
//! object's and the goal's frames, with the URDF and the object's shape, so
//! Foxglove's 3D panel draws the run (`crate::foxglove`).
//!
//! JSON has no NaN: serde_json writes a non-finite float as `null` (a
//! stage's figures are NaN until it has samples), and every float field's
//! schema says `"type": ["number", "null"]`; `null` reads back as NaN.

use std::any::Any;
use std::collections::BTreeMap;
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use serde::Serialize;
use serde_json::{Map, Value, json};
use telehand_msgs::{
    GloveSample, HandCommand, HandState, HapticFeedback, Intent, MCAP_MESSAGE_ENCODING, StageStats, Wire, services,
};

use crate::foxglove::{self, HandScene, RobotDescription};

/// Chunk size (bytes).
pub const CHUNK_SIZE: u64 = 64 * 1024;
/// Longest time a chunk stays open (ns of log time): what a killed
/// recorder can lose.
pub const CHUNK_MAX_AGE_NS: u64 = 250_000_000;

/// An MCAP file being written.
pub struct Recorder {
    writer: mcap::Writer<BufWriter<File>>,
    path: PathBuf,
    channels: BTreeMap<&'static str, (u16, u32)>,
    last_flush_ns: u64,
    /// The JSON encoding of the message being written, reused: nothing
    /// allocates per message once it has grown to the largest.
    json: Vec<u8>,
    /// The hand drawn from the slave's streams, once attached.
    scene: Option<HandScene>,
    /// Log time the scene entities were last written (None: not yet, nor
    /// the URDF).
    scene_written_ns: Option<u64>,
    /// Messages written.
    pub messages: u64,
}

/// The JSON Schema of a message type, from its default value's shape:
/// every field required, no other; arrays of their fixed length; floats
/// `number` or `null` (NaN and ±∞, which JSON cannot write); integers
/// `integer` and at least 0 (the wire types' integers are unsigned).
pub fn json_schema<T: Serialize + Default + Wire>() -> Value {
    fn of(v: &Value) -> Value {
        match v {
            Value::Object(m) => {
                let props: Map<String, Value> = m.iter().map(|(k, v)| (k.clone(), of(v))).collect();
                let required: Vec<&String> = m.keys().collect();
                json!({"type": "object", "properties": props, "required": required, "additionalProperties": false})
            }
            Value::Array(a) => {
                json!({"type": "array", "items": a.first().map(of).unwrap_or(json!({})), "minItems": a.len(), "maxItems": a.len()})
            }
            Value::Number(n) if n.is_f64() => json!({"type": ["number", "null"]}),
            Value::Number(n) if n.is_u64() => json!({"type": "integer", "minimum": 0}),
            Value::Number(_) => json!({"type": "integer"}),
            Value::Bool(_) => json!({"type": "boolean"}),
            _ => json!({}),
        }
    }
    let mut schema = of(&serde_json::to_value(T::default()).expect("wire types serialise"));
    schema["title"] = json!(T::NAME);
    schema
}

impl Recorder {
    /// Creates `path` with a channel for every telehand stream.
    pub fn create(path: &Path) -> Result<Self> {
        if let Some(dir) = path.parent() {
            std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
        }
        let file = File::create(path).with_context(|| format!("{}: cannot create", path.display()))?;
        // Held while the file is written, so no repair touches it
        // (`crate::recovery::repair_in_place`); the kernel drops it when
        // this process ends, however it ends.
        if !crate::recovery::lock_exclusive(&file).with_context(|| format!("{}: cannot lock", path.display()))? {
            anyhow::bail!("{}: another recorder is writing it", path.display());
        }
        let writer = mcap::WriteOptions::new()
            .compression(Some(mcap::Compression::Lz4))
            .chunk_size(Some(CHUNK_SIZE))
            .profile("telehand")
            .create(BufWriter::new(file))
            .with_context(|| format!("{}: starting MCAP", path.display()))?;
        let mut r = Self {
            writer,
            path: path.to_path_buf(),
            channels: BTreeMap::new(),
            last_flush_ns: 0,
            json: Vec::with_capacity(4096),
            scene: None,
            scene_written_ns: None,
            messages: 0,
        };
        r.add::<GloveSample>(services::GLOVE)?;
        r.add::<Intent>(services::INTENT_TX)?;
        r.add::<Intent>(services::INTENT_RX)?;
        r.add::<HandCommand>(services::HAND_COMMAND)?;
        r.add::<HandState>(services::HAND_STATE_TX)?;
        r.add::<HandState>(services::HAND_STATE_RX)?;
        r.add::<HandState>(services::PLANT_STATE)?;
        r.add::<HapticFeedback>(services::FEEDBACK)?;
        r.add::<StageStats>(services::STAGE_STATS)?;
        Ok(r)
    }

    fn add<T: Serialize + Default + Wire>(&mut self, topic: &'static str) -> Result<()> {
        self.add_channel(topic, T::NAME, &json_schema::<T>())
    }

    fn add_channel(&mut self, topic: &'static str, schema_name: &str, schema: &Value) -> Result<()> {
        let schema = serde_json::to_vec(schema)?;
        let schema_id = self.writer.add_schema(schema_name, "jsonschema", &schema).context("MCAP schema")?;
        let channel = self
            .writer
            .add_channel(schema_id, topic, MCAP_MESSAGE_ENCODING, &BTreeMap::new())
            .context("MCAP channel")?;
        self.channels.insert(topic, (channel, 0));
        Ok(())
    }

    /// Draws the hand from now on: adds the channels of `crate::foxglove`;
    /// from the first hand state on `telehand/slave/hand_state`, writes the
    /// URDF (attachment and `/robot_description`), the scene entities
    /// (again every [`foxglove::SCENE_PERIOD_NS`]) and, with every hand
    /// state, its frames. Intents on `telehand/slave/intent` give the goals.
    pub fn attach_hand_scene(&mut self, scene: HandScene) -> Result<()> {
        self.add_channel(foxglove::TF_TOPIC, "foxglove.FrameTransforms", &foxglove::frame_transforms_schema())?;
        self.add_channel(foxglove::SCENE_TOPIC, "foxglove.SceneUpdate", &foxglove::scene_update_schema())?;
        self.add_channel(foxglove::ROBOT_DESCRIPTION_TOPIC, "std_msgs/String", &foxglove::robot_description_schema())?;
        self.scene = Some(scene);
        Ok(())
    }

    /// Writes `msg` on `topic` at `log_time` (ns); `publish_time` is the
    /// message's own stamp. With a hand scene attached, a hand state on
    /// `telehand/slave/hand_state` also writes its frames, and an intent on
    /// `telehand/slave/intent` is remembered for the goals.
    pub fn write<T: Serialize + 'static>(
        &mut self,
        topic: &'static str,
        log_time: u64,
        publish_time: u64,
        msg: &T,
    ) -> Result<()> {
        self.write_json(topic, log_time, publish_time, msg)?;
        if self.scene.is_some() {
            self.draw(topic, log_time, msg as &dyn Any)?;
        }
        Ok(())
    }

    /// The scene's share of a message written on `topic`.
    fn draw(&mut self, topic: &'static str, log_time: u64, msg: &dyn Any) -> Result<()> {
        let Some(mut scene) = self.scene.take() else { return Ok(()) };
        let result = (|| -> Result<()> {
            if topic == services::INTENT_RX
                && let Some(intent) = msg.downcast_ref::<Intent>()
            {
                scene.on_intent(intent);
            } else if topic == services::HAND_STATE_TX
                && let Some(state) = msg.downcast_ref::<HandState>()
            {
                if self.scene_written_ns.is_none() {
                    let urdf = mcap::Attachment {
                        log_time,
                        create_time: log_time,
                        name: scene.urdf_name(),
                        media_type: "application/xml".into(),
                        data: std::borrow::Cow::Borrowed(scene.urdf().as_bytes()),
                    };
                    self.writer.attach(&urdf).with_context(|| format!("{}: URDF attachment", self.path.display()))?;
                    let description = RobotDescription { data: scene.urdf() };
                    self.write_json(foxglove::ROBOT_DESCRIPTION_TOPIC, log_time, log_time, &description)?;
                }
                if self.scene_written_ns.is_none_or(|t| log_time.saturating_sub(t) >= foxglove::SCENE_PERIOD_NS) {
                    self.write_json(foxglove::SCENE_TOPIC, log_time, log_time, &scene.scene_update(log_time))?;
                    self.scene_written_ns = Some(log_time);
                }
                let frames = scene.transforms(state)?;
                self.write_json(foxglove::TF_TOPIC, log_time, state.header.stamp_ns, frames)?;
            }
            Ok(())
        })();
        self.scene = Some(scene);
        result
    }

    fn write_json<T: Serialize>(
        &mut self,
        topic: &'static str,
        log_time: u64,
        publish_time: u64,
        msg: &T,
    ) -> Result<()> {
        let (channel_id, seq) = self.channels.get_mut(topic).with_context(|| format!("no MCAP channel {topic}"))?;
        self.json.clear();
        serde_json::to_writer(&mut self.json, msg)?;
        let header = mcap::records::MessageHeader { channel_id: *channel_id, sequence: *seq, log_time, publish_time };
        *seq = seq.wrapping_add(1);
        self.writer
            .write_to_known_channel(&header, &self.json)
            .with_context(|| format!("{}: write", self.path.display()))?;
        self.messages += 1;
        if log_time.saturating_sub(self.last_flush_ns) >= CHUNK_MAX_AGE_NS {
            self.writer.flush().with_context(|| format!("{}: flush", self.path.display()))?;
            self.last_flush_ns = log_time;
        }
        Ok(())
    }

    /// Writes the summary and indexes and closes the file.
    /// Writes an MCAP metadata record `name` (for example which operator
    /// calibration the master applied).
    pub fn write_metadata(&mut self, name: &str, entries: BTreeMap<String, String>) -> Result<()> {
        let record = mcap::records::Metadata { name: name.to_string(), metadata: entries };
        self.writer.write_metadata(&record).with_context(|| format!("{}: metadata {name}", self.path.display()))?;
        Ok(())
    }

    pub fn finish(mut self) -> Result<PathBuf> {
        self.writer.finish().with_context(|| format!("{}: finishing MCAP", self.path.display()))?;
        Ok(self.path)
    }
}

/// Reads every message of `topic` from an MCAP file, decoded.
pub fn read_topic<T: serde::de::DeserializeOwned>(path: &Path, topic: &str) -> Result<Vec<(u64, T)>> {
    let bytes = std::fs::read(path).with_context(|| format!("{}: cannot read", path.display()))?;
    let mut out = Vec::new();
    for m in mcap::MessageStream::new(&bytes).with_context(|| format!("{}: not an MCAP file", path.display()))? {
        let m = m.with_context(|| format!("{}: corrupt MCAP record", path.display()))?;
        if m.channel.topic == topic {
            let v: T =
                serde_json::from_slice(&m.data).with_context(|| format!("{}: bad {topic} message", path.display()))?;
            out.push((m.log_time, v));
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A stage's figures are NaN until it has samples; JSON writes NaN as
    /// `null`, and the recording must still read back (as NaN).
    #[test]
    fn statistics_with_nan_figures_read_back() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("stats.mcap");
        let mut r = Recorder::create(&path).unwrap();
        let mut s = StageStats { iterations: 7, latency_p50_ms: f64::NAN, error_rms_rad: 0.25, ..Default::default() };
        s.tracking_rms_rad = f64::NAN;
        r.write(services::STAGE_STATS, 10, 10, &s).unwrap();
        r.finish().unwrap();
        let back = read_topic::<StageStats>(&path, services::STAGE_STATS).unwrap();
        assert_eq!(back.len(), 1);
        let b = back[0].1;
        assert_eq!((b.iterations, b.error_rms_rad), (7, 0.25));
        assert!(b.latency_p50_ms.is_nan() && b.tracking_rms_rad.is_nan());
    }
}
