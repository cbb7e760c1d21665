//! Recordings cut short (a killed recorder, a full disk) made whole again.
//!
//! A killed recorder leaves an MCAP file without its summary and footer,
//! ending in the chunk it was writing (whose length was never filled in):
//! standard readers refuse it. [`recover`] reads such a file record by
//! record with the mcap crate's linear reader and writes every message of
//! every complete chunk to a new, finished file: the same schemas and
//! channels (same ids), the same message headers (sequence, log and
//! publish times), the same chunk boundaries (one chunk written per chunk
//! read), and the indexes and summary rewritten by the mcap writer. What is
//! lost is the chunk in flight: under [`crate::recorder::CHUNK_MAX_AGE_NS`]
//! of data.
//!
//! `teleopd recover IN OUT` runs it by hand; the supervisor repairs the part
//! of a recorder it restarts ([`repair_in_place`]), and at start-up any
//! unfinished part a killed run left in the output folder.

use std::collections::{BTreeMap, BTreeSet};
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use mcap::records::Record;

/// Takes an exclusive advisory lock (`flock`) on `file` without waiting:
/// `false` if another open file holds one. The recorder holds it while it
/// writes; the kernel drops it when the recorder dies, however it dies.
pub fn lock_exclusive(file: &File) -> std::io::Result<bool> {
    use std::os::fd::AsRawFd;
    // SAFETY: flock(2) on a descriptor `file` owns and keeps open.
    if unsafe { libc::flock(file.as_raw_fd(), libc::LOCK_EX | libc::LOCK_NB) } == 0 {
        return Ok(true);
    }
    let e = std::io::Error::last_os_error();
    if e.raw_os_error() == Some(libc::EWOULDBLOCK) { Ok(false) } else { Err(e) }
}

/// What reading (and, for a damaged file, rewriting) a recording found.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct PartReport {
    /// The file.
    pub path: PathBuf,
    /// It was finished (summary and footer) and needed no repair.
    pub intact: bool,
    /// Messages kept.
    pub messages: u64,
    /// Chunks kept.
    pub chunks: u64,
    /// Log time (ns) of the first and the last message kept.
    pub log_time_ns: Option<(u64, u64)>,
    /// Why reading stopped before a clean end (the damaged tail), if it did.
    pub stopped_by: Option<String>,
    /// Messages kept per topic.
    pub per_topic: BTreeMap<String, u64>,
}

/// Whether `bytes` is a finished MCAP file: a footer and a readable summary.
pub fn is_finished(bytes: &[u8]) -> bool {
    matches!(mcap::Summary::read(bytes), Ok(Some(_)))
}

/// The footer record and end magic: how a finished file ends.
const FOOTER_TAIL: u64 = 1 + 8 + 20 + 8;

/// A finished recording's figures from its summary section alone (its
/// statistics and channels), without reading the data section: `None` if
/// the file does not end in a footer whose summary has statistics.
pub fn summary_figures(path: &Path) -> Result<Option<PartReport>> {
    use std::io::{Read, Seek, SeekFrom};
    let name = || path.display().to_string();
    let mut f = File::open(path).with_context(|| format!("{}: cannot read", name()))?;
    let len = f.metadata().with_context(|| format!("{}: cannot read", name()))?.len();
    if len < mcap::MAGIC.len() as u64 + FOOTER_TAIL {
        return Ok(None);
    }
    let mut tail = [0u8; FOOTER_TAIL as usize];
    f.seek(SeekFrom::End(-(FOOTER_TAIL as i64)))?;
    f.read_exact(&mut tail)?;
    if &tail[29..] != mcap::MAGIC || tail[0] != 0x02 {
        return Ok(None);
    }
    let summary_start = u64::from_le_bytes(tail[9..17].try_into().expect("8 bytes"));
    if summary_start == 0 || summary_start > len - FOOTER_TAIL {
        return Ok(None);
    }
    let mut summary = vec![0u8; (len - FOOTER_TAIL - summary_start) as usize];
    f.seek(SeekFrom::Start(summary_start))?;
    f.read_exact(&mut summary)?;
    let (mut stats, mut topics, mut chunks) = (None, BTreeMap::new(), 0u64);
    for record in mcap::read::LinearReader::sans_magic(&summary) {
        match record.with_context(|| format!("{}: corrupt summary", name()))? {
            Record::Statistics(s) => stats = Some(s),
            Record::Channel(c) => {
                topics.insert(c.id, c.topic);
            }
            Record::ChunkIndex(_) => chunks += 1,
            _ => {}
        }
    }
    let Some(s) = stats else { return Ok(None) };
    let mut per_topic = BTreeMap::new();
    for (id, n) in &s.channel_message_counts {
        *per_topic.entry(topics.get(id).cloned().unwrap_or_else(|| format!("channel {id}"))).or_default() += n;
    }
    Ok(Some(PartReport {
        path: path.to_path_buf(),
        intact: true,
        messages: s.message_count,
        chunks,
        log_time_ns: (s.message_count > 0).then_some((s.message_start_time, s.message_end_time)),
        stopped_by: None,
        per_topic,
    }))
}

/// Reads a finished recording's figures without rewriting it: from its
/// summary where that has statistics, else by reading every message.
pub fn inspect(path: &Path) -> Result<PartReport> {
    if let Some(r) = summary_figures(path)? {
        return Ok(r);
    }
    let bytes = std::fs::read(path).with_context(|| format!("{}: cannot read", path.display()))?;
    if !is_finished(&bytes) {
        bail!("{}: not a finished MCAP file (no summary or footer); `teleopd recover` repairs it", path.display());
    }
    let mut r = PartReport { path: path.to_path_buf(), intact: true, ..PartReport::default() };
    r.chunks = mcap::Summary::read(&bytes)?.map_or(0, |s| s.chunk_indexes.len() as u64);
    for m in mcap::MessageStream::new(&bytes).with_context(|| format!("{}: not an MCAP file", path.display()))? {
        let m = m.with_context(|| format!("{}: corrupt MCAP record", path.display()))?;
        r.count(&m.channel.topic, m.log_time);
    }
    Ok(r)
}

impl PartReport {
    fn count(&mut self, topic: &str, log_time: u64) {
        self.messages += 1;
        *self.per_topic.entry(topic.to_string()).or_default() += 1;
        self.log_time_ns = Some(match self.log_time_ns {
            None => (log_time, log_time),
            Some((a, b)) => (a.min(log_time), b.max(log_time)),
        });
    }
}

/// A record of the data section, owned, as it will be written again.
enum Owned {
    Schema { id: u16, name: String, encoding: String, data: Vec<u8> },
    Channel(mcap::records::Channel),
    Message { header: mcap::records::MessageHeader, data: Vec<u8> },
}

fn owned(r: Record<'_>) -> Option<Owned> {
    match r {
        Record::Schema { header, data } => {
            Some(Owned::Schema { id: header.id, name: header.name, encoding: header.encoding, data: data.into_owned() })
        }
        Record::Channel(c) => Some(Owned::Channel(c)),
        Record::Message { header, data } => Some(Owned::Message { header, data: data.into_owned() }),
        _ => None,
    }
}

/// Reads `input` up to its first damaged record and writes what it holds to
/// `output` as a finished file (see the module's docs). `output` must not
/// be `input`; [`repair_in_place`] rewrites a file where it is.
pub fn recover(input: &Path, output: &Path) -> Result<PartReport> {
    let bytes = std::fs::read(input).with_context(|| format!("{}: cannot read", input.display()))?;
    if !bytes.starts_with(mcap::MAGIC) {
        bail!("{}: not an MCAP file (no magic bytes at the start)", input.display());
    }
    let report = PartReport { path: output.to_path_buf(), intact: is_finished(&bytes), ..PartReport::default() };
    let mut records = mcap::read::LinearReader::new_with_options(&bytes, mcap::read::Options::IgnoreEndMagic.into())
        .with_context(|| format!("{}: not an MCAP file", input.display()))?
        .peekable();
    let profile = match records.peek() {
        Some(Ok(Record::Header(h))) => h.profile.clone(),
        _ => String::new(),
    };
    let file = File::create(output).with_context(|| format!("{}: cannot create", output.display()))?;
    let writer = mcap::WriteOptions::new()
        .compression(Some(mcap::Compression::Lz4))
        // Chunks end where the original's ended (`flush` after each).
        .chunk_size(None)
        .profile(profile)
        .create(BufWriter::new(file))
        .with_context(|| format!("{}: starting MCAP", output.display()))?;
    let mut out = Rewriter { writer, schemas: BTreeSet::new(), topics: BTreeMap::new(), report };
    for record in records {
        let record = match record {
            Ok(r) => r,
            Err(e) => {
                out.report.stopped_by = Some(match e {
                    // A chunk header whose length the killed writer never filled in.
                    mcap::McapError::RecordTooLarge { opcode: 0x06, .. } => {
                        "its last chunk was never closed (its length never written)".to_string()
                    }
                    mcap::McapError::RecordTooLarge { .. } | mcap::McapError::UnexpectedEof => {
                        format!("it ends in a record cut short: {e}")
                    }
                    e => format!("the rest is unreadable: {e}"),
                });
                break;
            }
        };
        match record {
            Record::Chunk { header, data } => {
                // A chunk is kept whole or not at all.
                let held: Result<Vec<Owned>, _> =
                    mcap::read::ChunkReader::new(header, &data)?.filter_map(|r| r.map(owned).transpose()).collect();
                match held {
                    Ok(held) => {
                        for r in held {
                            out.put(r)?;
                        }
                        out.writer.flush()?;
                        out.report.chunks += 1;
                    }
                    Err(e) => {
                        out.report.stopped_by = Some(format!("a chunk that cannot be read, and what follows it: {e}"));
                        break;
                    }
                }
            }
            Record::DataEnd(_) | Record::Footer(_) => break,
            Record::Metadata(m) => out.writer.write_metadata(&m)?,
            Record::Attachment { header, data, .. } => out.writer.attach(&mcap::Attachment {
                log_time: header.log_time,
                create_time: header.create_time,
                name: header.name,
                media_type: header.media_type,
                data,
            })?,
            r => {
                if let Some(r) = owned(r) {
                    out.put(r)?;
                }
            }
        }
    }
    out.writer.finish().with_context(|| format!("{}: finishing MCAP", output.display()))?;
    Ok(out.report)
}

/// The new file being written, and what went into it.
struct Rewriter {
    writer: mcap::Writer<BufWriter<File>>,
    schemas: BTreeSet<u16>,
    /// Topic by channel id (channels written).
    topics: BTreeMap<u16, String>,
    report: PartReport,
}

impl Rewriter {
    fn put(&mut self, r: Owned) -> Result<()> {
        match r {
            Owned::Schema { id, name, encoding, data } => {
                if self.schemas.insert(id) {
                    self.writer.add_schema_with_id(id, &name, &encoding, &data)?;
                }
            }
            Owned::Channel(c) => {
                if !self.topics.contains_key(&c.id) {
                    self.writer.add_channel_with_id(c.id, c.schema_id, &c.topic, &c.message_encoding, &c.metadata)?;
                    self.topics.insert(c.id, c.topic);
                }
            }
            Owned::Message { header, data } => {
                let topic = self.topics.get(&header.channel_id).with_context(|| {
                    format!("message {} on channel {}, which was never defined", header.sequence, header.channel_id)
                })?;
                self.writer.write_to_known_channel(&header, &data)?;
                let topic = topic.clone();
                self.report.count(&topic, header.log_time);
            }
        }
        Ok(())
    }
}

/// Repairs `path` where it is if it is not a finished MCAP file: the
/// recovered file is written beside it and then renamed over it. A finished
/// file is left untouched. Either way, the figures of what it now holds.
///
/// A file a live recorder is writing (it holds an exclusive `flock` on it,
/// see [`lock_exclusive`]) is an error and left alone: two daemons may share
/// an output folder.
pub fn repair_in_place(path: &Path) -> Result<PartReport> {
    if let Some(r) = summary_figures(path)? {
        return Ok(r);
    }
    let held = File::open(path).with_context(|| format!("{}: cannot read", path.display()))?;
    if !lock_exclusive(&held).with_context(|| format!("{}: cannot lock", path.display()))? {
        bail!("{}: a running recorder is writing it; left as it is", path.display());
    }
    let bytes = std::fs::read(path).with_context(|| format!("{}: cannot read", path.display()))?;
    if is_finished(&bytes) {
        return inspect(path);
    }
    drop(bytes);
    let tmp = path.with_extension("mcap.repairing");
    let mut report = recover(path, &tmp)?;
    std::fs::rename(&tmp, path).with_context(|| format!("{}: replacing it with its repair", path.display()))?;
    report.path = path.to_path_buf();
    Ok(report)
}

#[cfg(test)]
mod tests {
    use telehand_msgs::{GloveSample, HandState, Header, services};

    use super::*;
    use crate::recorder::{CHUNK_MAX_AGE_NS, Recorder};

    /// A recording of `n` glove samples 1 ms apart whose recorder "dies"
    /// after the last: nothing is finished, the buffered bytes are lost.
    /// (What is on disk is copied to `path` while the recorder still holds
    /// its lock: the copy is what a killed one leaves.)
    fn killed_recording(path: &Path, n: u64) {
        let live = path.with_extension("live.mcap");
        let mut r = Recorder::create(&live).unwrap();
        for i in 0..n {
            let g = GloveSample { header: Header { seq: i, stamp_ns: i * 1_000_000 }, ..Default::default() };
            r.write(services::GLOVE, 1_000_000_000 + i * 1_000_000, g.header.stamp_ns, &g).unwrap();
        }
        // As SIGKILL would: no finish, no flush of what is buffered.
        std::mem::forget(r);
        std::fs::copy(&live, path).unwrap();
    }

    fn glove_seqs(path: &Path) -> Vec<u64> {
        crate::recorder::read_topic::<GloveSample>(path, services::GLOVE)
            .unwrap()
            .into_iter()
            .map(|(_, g)| g.header.seq)
            .collect()
    }

    /// A killed recorder that drew the hand: its repaired part still has
    /// the URDF attachment, the description and the frames of every kept
    /// hand state.
    #[test]
    fn a_killed_recording_keeps_the_hand_scene() {
        let dir = tempfile::tempdir().unwrap();
        let (live, damaged, repaired) =
            (dir.path().join("live.mcap"), dir.path().join("killed.mcap"), dir.path().join("repaired.mcap"));
        let mut r = Recorder::create(&live).unwrap();
        let urdf = crate::config::Resource::embedded(crate::config::HAND_URDF_NAME).unwrap();
        let scene = crate::foxglove::HandScene::new(&urdf, telehand_glove::Shape::Cube, 0.055, 0.0).unwrap();
        r.attach_hand_scene(scene).unwrap();
        for i in 0..2000u64 {
            let mut s = HandState { header: Header { seq: i, stamp_ns: i * 1_000_000 }, ..Default::default() };
            s.object.orientation = [0.0, 0.0, 0.0, 1.0];
            r.write(services::HAND_STATE_TX, 1_000_000_000 + i * 1_000_000, s.header.stamp_ns, &s).unwrap();
        }
        std::mem::forget(r);
        std::fs::copy(&live, &damaged).unwrap();
        recover(&damaged, &repaired).unwrap();
        let bytes = std::fs::read(&repaired).unwrap();
        let summary = mcap::Summary::read(&bytes).unwrap().unwrap();
        assert_eq!(summary.attachment_indexes.len(), 1);
        let attachment = mcap::read::attachment(&bytes, &summary.attachment_indexes[0]).unwrap();
        assert_eq!(attachment.name, "allegro_hand_right.urdf");
        assert_eq!(&attachment.data[..], urdf.bytes());
        let count = |topic: &str| {
            mcap::MessageStream::new(&bytes).unwrap().filter(|m| m.as_ref().unwrap().channel.topic == topic).count()
        };
        let states = count(services::HAND_STATE_TX);
        assert!(states > 1000, "{states}");
        assert_eq!(count(crate::foxglove::TF_TOPIC), states);
        assert_eq!(count(crate::foxglove::ROBOT_DESCRIPTION_TOPIC), 1);
    }

    #[test]
    fn a_killed_recording_keeps_every_complete_chunk() {
        let dir = tempfile::tempdir().unwrap();
        let (damaged, repaired) = (dir.path().join("killed.mcap"), dir.path().join("repaired.mcap"));
        let n = 5000;
        killed_recording(&damaged, n);
        assert!(!is_finished(&std::fs::read(&damaged).unwrap()), "a killed recording has no summary");
        let r = recover(&damaged, &repaired).unwrap();
        assert!(!r.intact && r.stopped_by.is_some(), "{r:?}");
        let bytes = std::fs::read(&repaired).unwrap();
        assert!(is_finished(&bytes));
        // Every message kept, in order, from the first: a prefix of what was written.
        let seqs = glove_seqs(&repaired);
        assert_eq!(seqs, (0..seqs.len() as u64).collect::<Vec<_>>());
        assert_eq!(r.messages, seqs.len() as u64);
        assert_eq!(r.per_topic.get(services::GLOVE), Some(&r.messages));
        // Lost: at most the chunk in flight, under CHUNK_MAX_AGE_NS of log time (1 ms apart).
        let lost = n - seqs.len() as u64;
        assert!(lost > 0 && lost <= CHUNK_MAX_AGE_NS / 1_000_000, "lost {lost} of {n}");
        // The summary indexes the chunks that were kept, and the channels keep their ids.
        let summary = mcap::Summary::read(&bytes).unwrap().unwrap();
        assert_eq!(summary.chunk_indexes.len() as u64, r.chunks);
        assert_eq!(summary.channels.len(), 9, "every channel of the recorder");
        let original_ids: BTreeSet<u16> = mcap::MessageStream::new_with_options(
            &std::fs::read(&damaged).unwrap(),
            mcap::read::Options::IgnoreEndMagic.into(),
        )
        .unwrap()
        .take_while(|m| m.is_ok())
        .map(|m| m.unwrap().channel.id)
        .collect();
        let kept_ids: BTreeSet<u16> =
            mcap::MessageStream::new(&bytes).unwrap().map(|m| m.unwrap().channel.id).collect();
        assert_eq!(original_ids, kept_ids);
    }

    #[test]
    fn a_file_a_live_recorder_writes_is_left_alone() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("teleopd.mcap");
        let mut live = Recorder::create(&path).unwrap();
        let g = GloveSample::default();
        live.write(services::GLOVE, 1, 1, &g).unwrap();
        let before = std::fs::read(&path).unwrap();
        let e = format!("{:#}", repair_in_place(&path).unwrap_err());
        assert!(e.contains("running recorder") && e.contains("teleopd.mcap"), "{e}");
        assert_eq!(std::fs::read(&path).unwrap(), before);
        // Once it is gone (here: finished), the file is whole.
        live.finish().unwrap();
        assert!(repair_in_place(&path).unwrap().intact);
    }

    #[test]
    fn repair_in_place_finishes_a_killed_file_and_leaves_a_finished_one_alone() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("teleopd.mcap");
        killed_recording(&path, 2000);
        let r = repair_in_place(&path).unwrap();
        assert!(!r.intact && r.messages > 1000);
        let once = std::fs::read(&path).unwrap();
        assert!(is_finished(&once));
        let again = repair_in_place(&path).unwrap();
        assert!(again.intact && again.messages == r.messages && again.chunks == r.chunks, "{again:?} {r:?}");
        assert_eq!(again.log_time_ns, r.log_time_ns);
        assert_eq!(again.per_topic, r.per_topic);
        // The summary's figures are those of reading every message.
        let mut full = PartReport { path: path.clone(), intact: true, chunks: r.chunks, ..Default::default() };
        for m in mcap::MessageStream::new(&once).unwrap() {
            let m = m.unwrap();
            full.count(&m.channel.topic, m.log_time);
        }
        assert_eq!(again, full);
        assert_eq!(std::fs::read(&path).unwrap(), once, "a finished file is not rewritten");
        assert!(!path.with_extension("mcap.repairing").exists());
    }

    /// Cut anywhere, a finished recording recovers to a finished file whose
    /// messages are a prefix of the original's; never a panic.
    #[test]
    fn a_file_cut_anywhere_recovers_to_a_prefix() {
        let dir = tempfile::tempdir().unwrap();
        let whole = dir.path().join("whole.mcap");
        let mut r = Recorder::create(&whole).unwrap();
        for i in 0..1500u64 {
            let g = GloveSample { header: Header { seq: i, stamp_ns: i }, ..Default::default() };
            r.write(services::GLOVE, i * 1_000_000, i, &g).unwrap();
        }
        r.finish().unwrap();
        let bytes = std::fs::read(&whole).unwrap();
        let (cut, out) = (dir.path().join("cut.mcap"), dir.path().join("out.mcap"));
        let mut kept_before = 0;
        for k in 1..=60 {
            let at = bytes.len() * k / 60;
            std::fs::write(&cut, &bytes[..at]).unwrap();
            match recover(&cut, &out) {
                Ok(rep) => {
                    assert!(is_finished(&std::fs::read(&out).unwrap()), "cut at {at}");
                    let seqs = glove_seqs(&out);
                    assert_eq!(seqs, (0..seqs.len() as u64).collect::<Vec<_>>(), "cut at {at}");
                    assert!(seqs.len() >= kept_before, "a longer file keeps as much");
                    kept_before = seqs.len();
                    assert_eq!(rep.messages, seqs.len() as u64);
                }
                Err(e) => assert!(at < 8 && e.to_string().contains("cut.mcap"), "cut at {at}: {e:#}"),
            }
        }
        assert_eq!(kept_before, 1500, "the whole file keeps everything");
    }
}
