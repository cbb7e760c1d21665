//! Generation and export of the training dataset.

use std::collections::HashMap;
use std::path::Path;

use safetensors::Dtype;
use safetensors::tensor::TensorView;
use serde::{Deserialize, Serialize};

use crate::{Axis, GloveError, MotionModel, ObjectSpec, Operator, OperatorProfile, Result, Sequence, Split, TaskSpec};

/// What dataset to generate (see `crates/glove/DATASET.md`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct DatasetSpec {
    /// Number of operators; operator `i` is named profile `i mod 8` with an
    /// individual variation seeded by `seed + i`.
    pub operators: usize,
    /// Individual variation (fraction, ±).
    pub spread: f64,
    /// Length of each sequence (s).
    pub duration_s: f64,
    /// Sample rate (Hz).
    pub rate_hz: f64,
    /// Sequences per (operator, object, axis).
    pub repeats: usize,
    /// Master seed.
    pub seed: u64,
    /// The model of human motion every operator follows
    /// ([`MotionModel::MoveAndWait`], the profiles' own, unless asked).
    #[serde(default)]
    pub motion: MotionModel,
}

impl Default for DatasetSpec {
    fn default() -> Self {
        Self {
            operators: 12,
            spread: 0.15,
            duration_s: 16.0,
            rate_hz: 100.0,
            repeats: 1,
            seed: 2024,
            motion: MotionModel::MoveAndWait,
        }
    }
}

impl DatasetSpec {
    /// The operators' profiles.
    pub fn roster(&self) -> Vec<OperatorProfile> {
        let named = OperatorProfile::named();
        (0..self.operators)
            .map(|i| named[i % named.len()].personalised(self.seed.wrapping_add(i as u64), self.spread))
            .collect()
    }

    /// The seed of one sequence.
    pub fn sequence_seed(&self, operator: usize, object: usize, axis: Axis, repeat: usize) -> u64 {
        let mut h = self.seed ^ 0x9E37_79B9_7F4A_7C15;
        for x in [operator as u64, object as u64, axis.index() as u64, repeat as u64] {
            h = (h ^ x).wrapping_mul(0x0100_0000_01B3).rotate_left(17);
        }
        h
    }

    /// Generates every sequence of the splits `keep` accepts: for each
    /// operator and object in the same split, each axis and repeat.
    pub fn generate(&self, keep: impl Fn(Split) -> bool) -> Result<Vec<Sequence>> {
        let roster = self.roster();
        let objects = ObjectSpec::catalogue();
        let mut out = Vec::new();
        for (i, profile) in roster.iter().enumerate() {
            let split = Split::of_operator(i, self.operators);
            if !keep(split) {
                continue;
            }
            for (j, object) in objects.iter().enumerate() {
                if Split::of_object(j) != split {
                    continue;
                }
                for axis in Axis::ALL {
                    for repeat in 0..self.repeats {
                        let task = TaskSpec::new(axis)
                            .with_duration(self.duration_s)
                            .with_rate(self.rate_hz)
                            .with_task_id(out.len() as u32);
                        let seed = self.sequence_seed(i, j, axis, repeat);
                        let mut op = Operator::with_motion(profile.clone(), *object, task, seed, self.motion)?;
                        let mut samples = Vec::with_capacity(task.samples());
                        while let Some(s) = op.step()? {
                            samples.push(s);
                        }
                        out.push(Sequence { split, operator: i, object: j, axis, repeat, samples });
                    }
                }
            }
        }
        Ok(out)
    }

    /// Writes sequences to a safetensors file in the format of
    /// `DATASET.md`. `extra` holds further per-sample 3-vectors per
    /// sequence (e.g. `("theta_est", ...)` from the intent estimator), each
    /// with one entry per sequence of the same length as its samples.
    pub fn write_safetensors(
        &self,
        path: impl AsRef<Path>,
        sequences: &[Sequence],
        extra: &[(&str, Vec<Vec<[f64; 3]>>)],
    ) -> Result<()> {
        let path = path.as_ref();
        let bytes = self.to_safetensors(sequences, extra)?;
        if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir).map_err(|error| GloveError::Io { path: dir.to_path_buf(), error })?;
        }
        std::fs::write(path, bytes).map_err(|error| GloveError::Io { path: path.to_path_buf(), error })
    }

    /// The safetensors bytes of [`DatasetSpec::write_safetensors`].
    pub fn to_safetensors(&self, sequences: &[Sequence], extra: &[(&str, Vec<Vec<[f64; 3]>>)]) -> Result<Vec<u8>> {
        let t = (self.duration_s * self.rate_hz).round() as usize;
        for (name, v) in extra {
            if v.len() != sequences.len() {
                return Err(GloveError::Dataset(format!(
                    "extra '{name}': {} sequences, expected {}",
                    v.len(),
                    sequences.len()
                )));
            }
        }
        let mut buffers: Vec<(String, Dtype, Vec<usize>, Vec<u8>)> = Vec::new();
        for split in Split::ALL {
            let idx: Vec<usize> = (0..sequences.len()).filter(|&k| sequences[k].split == split).collect();
            if idx.is_empty() {
                continue;
            }
            let n = idx.len();
            let s = split.name();
            let mut enc = Vec::with_capacity(n * t * 11 * 4);
            let mut truth = Vec::with_capacity(n * t * 3 * 4);
            let mut stamp = Vec::with_capacity(n * t * 8);
            let (mut op, mut obj, mut ax) = (Vec::new(), Vec::new(), Vec::new());
            for &k in &idx {
                let q = &sequences[k];
                if q.samples.len() != t {
                    return Err(GloveError::Dataset(format!(
                        "sequence {k}: {} samples, expected {t}",
                        q.samples.len()
                    )));
                }
                for x in &q.samples {
                    x.encoders.iter().for_each(|v| enc.extend((*v as f32).to_le_bytes()));
                    x.truth_rotation.iter().for_each(|v| truth.extend((*v as f32).to_le_bytes()));
                    stamp.extend((x.header.stamp_ns as i64).to_le_bytes());
                }
                op.extend((q.operator as i32).to_le_bytes());
                obj.extend((q.object as i32).to_le_bytes());
                ax.extend((q.axis.index() as i32).to_le_bytes());
            }
            buffers.push((format!("{s}/encoders"), Dtype::F32, vec![n, t, 11], enc));
            buffers.push((format!("{s}/theta_true"), Dtype::F32, vec![n, t, 3], truth));
            buffers.push((format!("{s}/stamp_ns"), Dtype::I64, vec![n, t], stamp));
            buffers.push((format!("{s}/operator"), Dtype::I32, vec![n], op));
            buffers.push((format!("{s}/object"), Dtype::I32, vec![n], obj));
            buffers.push((format!("{s}/axis"), Dtype::I32, vec![n], ax));
            for (name, v) in extra {
                let mut b = Vec::with_capacity(n * t * 12);
                for &k in &idx {
                    if v[k].len() != t {
                        return Err(GloveError::Dataset(format!("extra '{name}' sequence {k}: wrong length")));
                    }
                    v[k].iter().flatten().for_each(|x| b.extend((*x as f32).to_le_bytes()));
                }
                buffers.push((format!("{s}/{name}"), Dtype::F32, vec![n, t, 3], b));
            }
        }
        let views: Vec<(String, TensorView<'_>)> = buffers
            .iter()
            .map(|(name, dt, shape, data)| {
                TensorView::new(*dt, shape.clone(), data)
                    .map(|v| (name.clone(), v))
                    .map_err(|e| GloveError::Dataset(e.to_string()))
            })
            .collect::<Result<_>>()?;
        let roster = self.roster();
        let objects = ObjectSpec::catalogue();
        let json = |v: &dyn erased::Json| v.to_json();
        let mut meta = HashMap::new();
        meta.insert("format".to_string(), "telehand-glove-dataset".to_string());
        meta.insert("version".to_string(), "1".to_string());
        meta.insert("spec".to_string(), json(self));
        meta.insert("operators".to_string(), json(&roster));
        meta.insert(
            "operator_split".to_string(),
            json(&(0..self.operators).map(|i| Split::of_operator(i, self.operators)).collect::<Vec<_>>()),
        );
        meta.insert("objects".to_string(), json(&objects.iter().map(|o| (o.name(), *o)).collect::<Vec<_>>()));
        meta.insert("object_split".to_string(), json(&(0..objects.len()).map(Split::of_object).collect::<Vec<_>>()));
        meta.insert("motion".to_string(), self.motion.name().to_string());
        meta.insert("axes".to_string(), r#"["x","y","z"]"#.to_string());
        meta.insert("encoder_names".to_string(), json(&crate::ENCODER_NAMES.to_vec()));
        meta.insert("extra".to_string(), json(&extra.iter().map(|(n, _)| *n).collect::<Vec<_>>()));
        meta.insert(
            "split_rule".to_string(),
            "a sequence is in split S iff its operator and its object are both in S (test: unseen operators and objects)".to_string(),
        );
        safetensors::serialize(views, Some(meta)).map_err(|e| GloveError::Dataset(e.to_string()))
    }
}

mod erased {
    pub trait Json {
        fn to_json(&self) -> String;
    }
    impl<T: serde::Serialize> Json for T {
        fn to_json(&self) -> String {
            serde_json::to_string(self).expect("plain data serialises")
        }
    }
}
