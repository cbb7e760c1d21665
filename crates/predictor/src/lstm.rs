//! The LSTM benchmark, run in pure Rust.

use std::path::Path;

use serde::Deserialize;

use crate::history::History;
use crate::model_meta::read_file;
use crate::nn::{Dense, has_avx2, sigmoid_in_place, tanh_in_place};
use crate::predictor::check_finite;
use crate::weights::Weights;
use crate::{IntentPredictor, ModelMeta, Predictor, PredictorError, Result};

/// Hyper-parameters (the `config` metadata entry).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct LstmConfig {
    pub r: usize,
    pub m: usize,
    pub channels: usize,
    pub hidden: usize,
    pub layers: usize,
}

#[derive(Clone, Debug)]
struct Layer {
    /// Gates from `[x_t, h_{t-1}]`: weight `[W_ih | W_hh]`, bias `b_ih + b_hh`.
    gates: Dense,
    /// Input width of this layer.
    inp: usize,
}

/// The LSTM predictor (architecture `"lstm"`): PyTorch `nn.LSTM` (gate
/// order i, f, g, o) over the normalised window, the last hidden state of the
/// top layer, then `Linear(hidden -> m * C)`; same normalisation, channels
/// and traits as [`AttentionCnn`](crate::AttentionCnn) (C = 1: a
/// [`Predictor`]; C = 3: an [`IntentPredictor`], one pass for the three axes).
#[derive(Clone, Debug)]
pub struct Lstm {
    meta: ModelMeta,
    cfg: LstmConfig,
    layers: Vec<Layer>,
    fc: Dense,
    xh: Vec<f32>,
    window: Vec<f64>,
    seq_a: Vec<f32>,
    seq_b: Vec<f32>,
    gates: Vec<f32>,
    c: Vec<f32>,
    y: Vec<f32>,
    history: History,
    pred: Vec<f64>,
    fresh: bool,
    avx2: bool,
}

impl Lstm {
    /// The architecture name in the metadata.
    pub const ARCHITECTURE: &'static str = "lstm";

    /// Loads a model file (e.g. `models/lstm.safetensors`).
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
        let cfg: LstmConfig = meta.typed_config(path)?;
        if !(cfg.channels == 1 || cfg.channels == 3) || cfg.layers == 0 || cfg.hidden == 0 {
            return Err(PredictorError::Metadata {
                path: path.into(),
                key: "config".into(),
                reason: "need channels = 1 or 3, layers >= 1, hidden >= 1".into(),
            });
        }
        let (r, m, c, h) = (cfg.r, cfg.m, cfg.channels, cfg.hidden);
        let mut w = Weights::new(path, bytes)?;
        let mut layers = Vec::with_capacity(cfg.layers);
        for l in 0..cfg.layers {
            let inp = if l == 0 { c } else { h };
            let wih = w.take(&format!("lstm.weight_ih_l{l}"), &[4 * h, inp])?;
            let whh = w.take(&format!("lstm.weight_hh_l{l}"), &[4 * h, h])?;
            let bih = w.take(&format!("lstm.bias_ih_l{l}"), &[4 * h])?;
            let bhh = w.take(&format!("lstm.bias_hh_l{l}"), &[4 * h])?;
            let mut wcat = Vec::with_capacity(4 * h * (inp + h));
            for g in 0..4 * h {
                wcat.extend_from_slice(&wih[g * inp..(g + 1) * inp]);
                wcat.extend_from_slice(&whh[g * h..(g + 1) * h]);
            }
            let bias = bih.iter().zip(&bhh).map(|(a, b)| a + b).collect();
            layers.push(Layer { gates: Dense::from_torch(&wcat, bias, inp + h), inp });
        }
        let fc = Dense::from_torch(&w.take("fc.weight", &[m * c, h])?, w.take("fc.bias", &[m * c])?, h);
        w.finish()?;
        let wide = h.max(c);
        Ok(Self {
            meta,
            cfg,
            layers,
            fc,
            xh: vec![0.0; wide + h],
            window: vec![0.0; r * c],
            seq_a: vec![0.0; r * wide],
            seq_b: vec![0.0; r * wide],
            gates: vec![0.0; 4 * h],
            c: vec![0.0; h],
            y: vec![0.0; m * c],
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
        let LstmConfig { r, m, channels: c, hidden: h, .. } = self.cfg;
        assert_eq!(window.len(), r * c, "window length");
        assert_eq!(out.len(), m * c, "output length");
        self.meta.normalise(window, c, &mut self.seq_a[..r * c]);
        for layer in &self.layers {
            // seq_a: input sequence [r][inp]; seq_b: output hidden states [r][h]
            let inp = layer.inp;
            self.c.fill(0.0);
            self.xh[inp..inp + h].fill(0.0); // h_{-1} = 0
            for t in 0..r {
                self.xh[..inp].copy_from_slice(&self.seq_a[t * inp..(t + 1) * inp]);
                if t > 0 {
                    self.xh[inp..inp + h].copy_from_slice(&self.seq_b[(t - 1) * h..t * h]);
                }
                layer.gates.apply(&self.xh[..inp + h], 1, &mut self.gates);
                // gates: i, f, g, o (PyTorch order)
                sigmoid_in_place(&mut self.gates[..2 * h]);
                tanh_in_place(&mut self.gates[2 * h..3 * h]);
                sigmoid_in_place(&mut self.gates[3 * h..]);
                let (ifg, og) = self.gates.split_at(3 * h);
                for j in 0..h {
                    self.c[j] = ifg[h + j] * self.c[j] + ifg[j] * ifg[2 * h + j];
                }
                let ht = &mut self.seq_b[t * h..(t + 1) * h];
                ht.copy_from_slice(&self.c);
                tanh_in_place(ht);
                for (hj, o) in ht.iter_mut().zip(og) {
                    *hj *= *o;
                }
            }
            std::mem::swap(&mut self.seq_a, &mut self.seq_b);
        }
        // after the swap, seq_a holds the top layer's hidden states
        self.fc.apply(&self.seq_a[(r - 1) * h..r * h], 1, &mut self.y);
        self.meta.denormalise(window, c, &self.y, out);
    }

    /// Runs the pass on the history if it is full and not yet run for its
    /// latest sample; whether the cached predictions are valid.
    fn refresh(&mut self) -> bool {
        if !self.history.is_full() {
            return false;
        }
        if !self.fresh {
            let mut window = std::mem::take(&mut self.window);
            let mut pred = std::mem::take(&mut self.pred);
            self.history.copy_to(&mut window);
            self.forward(&window, &mut pred);
            self.window = window;
            self.pred = pred;
            self.fresh = true;
        }
        true
    }
}

impl Predictor for Lstm {
    fn name(&self) -> &'static str {
        "lstm"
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
            return Err(crate::model_meta::channels_error(&self.meta, self.cfg.channels, 1));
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

impl IntentPredictor for Lstm {
    fn name(&self) -> &'static str {
        "lstm"
    }

    fn max_lookahead(&self) -> usize {
        self.cfg.m
    }

    fn min_samples(&self) -> usize {
        self.cfg.r
    }

    /// Refused with [`PredictorError::Channels`] for a one-channel model.
    fn push(&mut self, _t_ns: u64, theta: [f64; 3]) -> Result<()> {
        if self.cfg.channels != 3 {
            return Err(crate::model_meta::channels_error(&self.meta, self.cfg.channels, 3));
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
