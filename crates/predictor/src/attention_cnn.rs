//! The paper's attention-based CNN encoder, run in pure Rust.

use std::path::Path;

use serde::Deserialize;

use crate::attention_cnn_fixed as fixed;
use crate::history::History;
use crate::model_meta::read_file;
use crate::nn::{Dense, attention, attention_scratch, conv1d_same, has_avx2, layer_norm, relu};
use crate::predictor::check_finite;
use crate::weights::Weights;
use crate::{IntentPredictor, ModelMeta, Predictor, PredictorError, Result};

/// Hyper-parameters (the `config` metadata entry).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct AttentionCnnConfig {
    pub r: usize,
    pub m: usize,
    pub channels: usize,
    pub d_model: usize,
    pub heads: usize,
    pub ff: usize,
    pub kernel: usize,
    pub blocks: usize,
    pub hidden: usize,
}

#[derive(Clone, Debug)]
struct Block {
    ln1_g: Vec<f32>,
    ln1_b: Vec<f32>,
    in_proj: Dense,
    out_proj: Dense,
    ln2_g: Vec<f32>,
    ln2_b: Vec<f32>,
    conv1: Dense,
    conv2: Dense,
}

/// Preallocated activations.
#[derive(Clone, Debug)]
struct Scratch {
    window: Vec<f64>,
    x: Vec<f32>,
    /// The fixed pass's output (m × C).
    yf: Vec<f32>,
    h: Vec<f32>,
    a: Vec<f32>,
    qkv: Vec<f32>,
    ctx: Vec<f32>,
    scores: Vec<f32>,
    kt: Vec<f32>,
    col: Vec<f32>,
    c: Vec<f32>,
    z: Vec<f32>,
    y: Vec<f32>,
}

/// The attention-CNN predictor (architecture `"attention_cnn"`):
///
/// ```text
/// x = (window - θ(t)) / scale                      r x C (per channel)
/// h = Linear(C -> d)(x)                            no positional embedding
/// N x { h += MHA(LN1(h));  h += Conv(ff->d)(ReLU(Conv(d->ff)(LN2(h)))) }
/// y = Linear(hidden -> m*C)(ReLU(Linear(r*d -> hidden)(flatten(LN_f(h)))))
/// θ̂_c(t+k) = b_c(t+k) + scale * y[(k-1)*C + c]     b: hold or constant velocity
/// ```
///
/// Identical to `python/telehand_train/models.py`; `tests/golden.rs` checks
/// it against PyTorch to 1e-5. One forward pass per pushed sample computes
/// all m lookaheads of all C channels; `predict` of any m then reads the
/// cached vector. A one-channel model (C = 1, one axis) is a
/// [`Predictor`]; a three-channel model (θx, θy, θz) is an
/// [`IntentPredictor`](crate::IntentPredictor): one pass for the three axes.
#[derive(Clone, Debug)]
pub struct AttentionCnn {
    meta: ModelMeta,
    cfg: AttentionCnnConfig,
    inp: Dense,
    blocks: Vec<Block>,
    lnf_g: Vec<f32>,
    lnf_b: Vec<f32>,
    fc1: Dense,
    fc2: Dense,
    /// The same network compiled for its shape, where the file has the
    /// shipped model's (see `attention_cnn_fixed`); `None` runs the generic code.
    fixed: Option<Box<fixed::FixedNet>>,
    s: Scratch,
    history: History,
    pred: Vec<f64>,
    fresh: bool,
    avx2: bool,
}

impl AttentionCnn {
    /// The architecture name in the metadata.
    pub const ARCHITECTURE: &'static str = "attention_cnn";

    /// Loads a model file (e.g. `models/attention_cnn.safetensors`).
    pub fn from_file(path: impl AsRef<Path>) -> Result<Self> {
        let path = path.as_ref();
        Self::from_bytes(path, &read_file(path)?)
    }

    /// Loads a model from safetensors bytes; `path` names them in errors.
    pub fn from_bytes(path: &Path, bytes: &[u8]) -> Result<Self> {
        let meta = ModelMeta::from_bytes(path, bytes)?;
        if meta.architecture != Self::ARCHITECTURE {
            return Err(PredictorError::Architecture {
                path: path.into(),
                found: meta.architecture,
                expected: Self::ARCHITECTURE,
            });
        }
        let cfg: AttentionCnnConfig = meta.typed_config(path)?;
        let bad =
            |reason: &str| PredictorError::Metadata { path: path.into(), key: "config".into(), reason: reason.into() };
        if cfg.channels != 1 && cfg.channels != 3 {
            return Err(bad("channels must be 1 (one axis) or 3 (θx, θy, θz)"));
        }
        if cfg.heads == 0 || !cfg.d_model.is_multiple_of(cfg.heads) || cfg.kernel.is_multiple_of(2) || cfg.blocks == 0 {
            return Err(bad("d_model must be a multiple of heads, kernel odd, blocks >= 1"));
        }
        let (r, m, c, d, ff, k, hid) = (cfg.r, cfg.m, cfg.channels, cfg.d_model, cfg.ff, cfg.kernel, cfg.hidden);
        let mut w = Weights::new(path, bytes)?;
        let (inp_w, inp_b) = (w.take("inp.weight", &[d, c])?, w.take("inp.bias", &[d])?);
        let mut raw = Vec::with_capacity(cfg.blocks);
        for i in 0..cfg.blocks {
            let mut t = |n: &str, s: &[usize]| w.take(&format!("blocks.{i}.{n}"), s);
            raw.push([
                t("ln1.weight", &[d])?,
                t("ln1.bias", &[d])?,
                t("attn.in_proj_weight", &[3 * d, d])?,
                t("attn.in_proj_bias", &[3 * d])?,
                t("attn.out_proj.weight", &[d, d])?,
                t("attn.out_proj.bias", &[d])?,
                t("ln2.weight", &[d])?,
                t("ln2.bias", &[d])?,
                t("conv1.weight", &[ff, d, k])?,
                t("conv1.bias", &[ff])?,
                t("conv2.weight", &[d, ff, k])?,
                t("conv2.bias", &[d])?,
            ]);
        }
        let lnf_g = w.take("ln_f.weight", &[d])?;
        let lnf_b = w.take("ln_f.bias", &[d])?;
        let (fc1_w, fc1_b) = (w.take("fc1.weight", &[hid, r * d])?, w.take("fc1.bias", &[hid])?);
        let (fc2_w, fc2_b) = (w.take("fc2.weight", &[m * c, hid])?, w.take("fc2.bias", &[m * c])?);
        w.finish()?;
        let fixed =
            fixed::FixedNet::new(&cfg, (&inp_w, &inp_b), &raw, (&lnf_g, &lnf_b), (&fc1_w, &fc1_b), (&fc2_w, &fc2_b))
                .map(Box::new);
        let inp = Dense::from_torch(&inp_w, inp_b, c);
        let blocks = raw
            .into_iter()
            .map(|[ln1_g, ln1_b, in_w, in_b, out_w, out_b, ln2_g, ln2_b, c1_w, c1_b, c2_w, c2_b]| Block {
                ln1_g,
                ln1_b,
                in_proj: Dense::from_torch(&in_w, in_b, d),
                out_proj: Dense::from_torch(&out_w, out_b, d),
                ln2_g,
                ln2_b,
                conv1: Dense::from_torch_conv(&c1_w, c1_b, d, k),
                conv2: Dense::from_torch_conv(&c2_w, c2_b, ff, k),
            })
            .collect();
        let fc1 = Dense::from_torch(&fc1_w, fc1_b, r * d);
        let fc2 = Dense::from_torch(&fc2_w, fc2_b, hid);
        let s = Scratch {
            window: vec![0.0; r * c],
            x: vec![0.0; r * c],
            yf: vec![0.0; m * c],
            h: vec![0.0; r * d],
            a: vec![0.0; r * d],
            qkv: vec![0.0; r * 3 * d],
            ctx: vec![0.0; r * d],
            scores: vec![0.0; attention_scratch(r, d).1],
            kt: vec![0.0; attention_scratch(r, d).0],
            col: vec![0.0; r * k * d.max(ff)],
            c: vec![0.0; r * ff],
            z: vec![0.0; hid],
            y: vec![0.0; m * c],
        };
        Ok(Self {
            meta,
            cfg,
            inp,
            blocks,
            lnf_g,
            lnf_b,
            fc1,
            fc2,
            fixed,
            s,
            history: History::new(r * c),
            pred: vec![0.0; m * c],
            fresh: false,
            avx2: has_avx2(),
        })
    }

    /// The file's metadata.
    pub fn meta(&self) -> &ModelMeta {
        &self.meta
    }

    crate::nn::avx2_forward!();

    /// Input channels C (1: one axis; 3: θx, θy, θz).
    pub fn channels(&self) -> usize {
        self.cfg.channels
    }

    #[inline(always)]
    fn forward_impl(&mut self, window: &[f64], out: &mut [f64]) {
        let AttentionCnnConfig { r, m, channels: c, .. } = self.cfg;
        assert_eq!(window.len(), r * c, "window length");
        assert_eq!(out.len(), m * c, "output length");
        if let Some(net) = &mut self.fixed {
            let s = &mut self.s;
            self.meta.normalise(window, c, &mut s.x);
            net.forward(&s.x, &mut s.yf);
            self.meta.denormalise(window, c, &s.yf, out);
            return;
        }
        self.generic_impl(window, out);
    }

    /// Which code runs [`forward`](Self::forward): `"avx512-shipped-shape"`
    /// (the hand-vectorised pass for the shipped model's shape on a CPU with
    /// AVX-512), `"avx2-fma-shipped-shape"` (the same on one with AVX2 and
    /// FMA) or `"generic"`.
    pub fn kernel(&self) -> &'static str {
        self.fixed.as_ref().map_or("generic", |f| f.isa().kernel_name())
    }

    /// Makes [`forward`](Self::forward) run `kernel` (a name
    /// [`kernel`](Self::kernel) reports) if this model's shape and this CPU
    /// allow it, for comparing the kernels; false (and nothing changed)
    /// otherwise. `"generic"` is always allowed and drops the
    /// hand-vectorised pass for good.
    pub fn use_kernel(&mut self, kernel: &str) -> bool {
        if kernel == "generic" {
            self.fixed = None;
            return true;
        }
        let isa = fixed::Isa::WIDEST_FIRST.into_iter().find(|i| i.kernel_name() == kernel);
        match (isa, self.fixed.as_mut()) {
            (Some(isa), Some(f)) => f.set_isa(isa),
            _ => false,
        }
    }

    crate::nn::avx2_forward!(
        /// The shape-generic forward pass, whatever [`kernel`](Self::kernel)
        /// says: what files of other shapes and other CPUs run. For comparing
        /// the two; same contract as [`forward`](Self::forward).
        forward_generic, generic_avx2, generic_impl
    );

    #[inline(always)]
    fn generic_impl(&mut self, window: &[f64], out: &mut [f64]) {
        let AttentionCnnConfig { r, m, channels: c, d_model: d, heads, ff, kernel, .. } = self.cfg;
        assert_eq!(window.len(), r * c, "window length");
        assert_eq!(out.len(), m * c, "output length");
        let s = &mut self.s;
        self.meta.normalise(window, c, &mut s.x);
        self.inp.apply(&s.x, r, &mut s.h);
        for b in &self.blocks {
            layer_norm(&s.h, d, &b.ln1_g, &b.ln1_b, &mut s.a);
            b.in_proj.apply(&s.a, r, &mut s.qkv);
            attention(&s.qkv, r, d, heads, &mut s.kt, &mut s.scores, &mut s.ctx);
            b.out_proj.apply(&s.ctx, r, &mut s.a);
            for (h, a) in s.h.iter_mut().zip(&s.a) {
                *h += *a;
            }
            layer_norm(&s.h, d, &b.ln2_g, &b.ln2_b, &mut s.a);
            conv1d_same(&s.a, r, d, &b.conv1, kernel, &mut s.col, &mut s.c);
            relu(&mut s.c);
            conv1d_same(&s.c, r, ff, &b.conv2, kernel, &mut s.col, &mut s.a);
            for (h, a) in s.h.iter_mut().zip(&s.a) {
                *h += *a;
            }
        }
        layer_norm(&s.h, d, &self.lnf_g, &self.lnf_b, &mut s.a);
        self.fc1.apply(&s.a, 1, &mut s.z);
        relu(&mut s.z);
        self.fc2.apply(&s.z, 1, &mut s.y);
        self.meta.denormalise(window, c, &s.y, out);
    }

    /// Runs the pass on the history if it is full and not yet run for its
    /// latest sample; whether the cached predictions are valid.
    fn refresh(&mut self) -> bool {
        if !self.history.is_full() {
            return false;
        }
        if !self.fresh {
            let mut window = std::mem::take(&mut self.s.window);
            let mut pred = std::mem::take(&mut self.pred);
            self.history.copy_to(&mut window);
            self.forward(&window, &mut pred);
            self.s.window = window;
            self.pred = pred;
            self.fresh = true;
        }
        true
    }

    fn wrong_channels(&self, expected: usize) -> PredictorError {
        crate::model_meta::channels_error(&self.meta, self.cfg.channels, expected)
    }
}

impl Predictor for AttentionCnn {
    fn name(&self) -> &'static str {
        "attention-cnn"
    }

    fn max_lookahead(&self) -> usize {
        self.cfg.m
    }

    fn min_samples(&self) -> usize {
        self.cfg.r
    }

    /// Refused with [`PredictorError::Channels`] for a three-channel model.
    fn push(&mut self, _t_ns: u64, theta: f64) -> Result<()> {
        if self.cfg.channels != 1 {
            return Err(self.wrong_channels(1));
        }
        check_finite(theta)?;
        self.history.push(theta);
        self.fresh = false;
        Ok(())
    }

    fn predict(&mut self, m: usize) -> Option<f64> {
        if m == 0 || m > self.cfg.m || self.cfg.channels != 1 || !self.refresh() {
            return None;
        }
        Some(self.pred[m - 1])
    }

    fn reset(&mut self) {
        self.history.clear();
        self.fresh = false;
    }
    fn clone_boxed(&self) -> Box<dyn Predictor + Send> {
        Box::new(self.clone())
    }
}

impl IntentPredictor for AttentionCnn {
    fn name(&self) -> &'static str {
        "attention-cnn"
    }

    fn max_lookahead(&self) -> usize {
        self.cfg.m
    }

    fn min_samples(&self) -> usize {
        self.cfg.r
    }

    /// Refused with [`PredictorError::Channels`] for a one-channel model
    /// (run three of those in [`AxisPredictors`](crate::AxisPredictors)).
    fn push(&mut self, _t_ns: u64, theta: [f64; 3]) -> Result<()> {
        if self.cfg.channels != 3 {
            return Err(self.wrong_channels(3));
        }
        theta.iter().try_for_each(|&v| check_finite(v))?;
        theta.iter().for_each(|&v| self.history.push(v));
        self.fresh = false;
        Ok(())
    }

    fn predict(&mut self, m: usize) -> Option<[f64; 3]> {
        if m == 0 || m > self.cfg.m || self.cfg.channels != 3 || !self.refresh() {
            return None;
        }
        let p = &self.pred[3 * (m - 1)..3 * m];
        Some([p[0], p[1], p[2]])
    }

    fn reset(&mut self) {
        self.history.clear();
        self.fresh = false;
    }
}
