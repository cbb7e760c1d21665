"""The attention-based CNN encoder (the paper's model) and the LSTM benchmark.

Both take a normalised window ``(B, r, C)`` (see :mod:`normalise`) and
return ``(B, m, C)``: the normalised predictions of θ(t+1..t+m) for each of
the C channels (C = 1: one axis at a time, as in the paper; C = 3: the three
axes as channels).

Attention-CNN (``architecture = "attention_cnn"``)::

    h = Linear(C -> d)(x)                      # per time step, no positional embedding
    N times (pre-norm encoder block):
        h = h + MHA(LN1(h))                    # multi-head self-attention over the r steps
        h = h + Conv1d(ff -> d, k)(ReLU(Conv1d(d -> ff, k)(LN2(h))))   # "same" padding
    h = LN_f(h); flatten (r*d)
    y = Linear(hidden -> m*C)(ReLU(Linear(r*d -> hidden)(h)))   # two dense layers

ReLU everywhere (no erf-GELU, so Rust matches bit-for-bit-ish). LayerNorm
eps = 1e-5. The Rust implementation (``crates/predictor/src/attention_cnn.rs``)
follows this exactly; tensor names are the ``state_dict`` keys.

LSTM (``architecture = "lstm"``): ``nn.LSTM(C, hidden, layers)`` over the r
steps, the last hidden state of the top layer, then ``Linear(hidden -> m*C)``.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import torch
from torch import nn


@dataclass
class AttentionCnnConfig:
    """Hyper-parameters of the attention-CNN."""

    r: int = 20
    m: int = 20
    channels: int = 1
    d_model: int = 16
    heads: int = 2
    ff: int = 16
    kernel: int = 3
    blocks: int = 2
    hidden: int = 32

    def to_dict(self) -> dict:
        return asdict(self)


@dataclass
class LstmConfig:
    """Hyper-parameters of the LSTM benchmark."""

    r: int = 20
    m: int = 20
    channels: int = 1
    hidden: int = 32
    layers: int = 1

    def to_dict(self) -> dict:
        return asdict(self)


class EncoderBlock(nn.Module):
    """Self-attention then two 1-D convolutions, each with LayerNorm and a residual."""

    def __init__(self, d: int, heads: int, ff: int, kernel: int):
        super().__init__()
        if kernel % 2 != 1:
            raise ValueError("kernel must be odd ('same' padding)")
        self.ln1 = nn.LayerNorm(d)
        self.attn = nn.MultiheadAttention(d, heads, batch_first=True)
        self.ln2 = nn.LayerNorm(d)
        self.conv1 = nn.Conv1d(d, ff, kernel, padding=kernel // 2)
        self.conv2 = nn.Conv1d(ff, d, kernel, padding=kernel // 2)

    def forward(self, h: torch.Tensor) -> torch.Tensor:
        a = self.ln1(h)
        a, _ = self.attn(a, a, a, need_weights=False)
        h = h + a
        c = self.ln2(h).transpose(1, 2)
        c = self.conv2(torch.relu(self.conv1(c))).transpose(1, 2)
        return h + c


class AttentionCnn(nn.Module):
    """The paper's attention-based CNN encoder with two dense layers."""

    architecture = "attention_cnn"

    def __init__(self, cfg: AttentionCnnConfig):
        super().__init__()
        if cfg.d_model % cfg.heads != 0:
            raise ValueError("d_model must be a multiple of heads")
        self.cfg = cfg
        self.inp = nn.Linear(cfg.channels, cfg.d_model)
        self.blocks = nn.ModuleList(
            EncoderBlock(cfg.d_model, cfg.heads, cfg.ff, cfg.kernel) for _ in range(cfg.blocks)
        )
        self.ln_f = nn.LayerNorm(cfg.d_model)
        self.fc1 = nn.Linear(cfg.r * cfg.d_model, cfg.hidden)
        self.fc2 = nn.Linear(cfg.hidden, cfg.m * cfg.channels)

    def output_layer(self) -> nn.Linear:
        """The last dense layer (rows ``k * C + c``: lookahead k+1, channel c)."""
        return self.fc2

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        b = x.shape[0]
        h = self.inp(x)
        for blk in self.blocks:
            h = blk(h)
        h = self.ln_f(h).flatten(1)
        y = self.fc2(torch.relu(self.fc1(h)))
        return y.view(b, self.cfg.m, self.cfg.channels)


class Lstm(nn.Module):
    """The LSTM benchmark: stacked LSTM, last hidden state, one dense layer."""

    architecture = "lstm"

    def __init__(self, cfg: LstmConfig):
        super().__init__()
        self.cfg = cfg
        self.lstm = nn.LSTM(cfg.channels, cfg.hidden, cfg.layers, batch_first=True)
        self.fc = nn.Linear(cfg.hidden, cfg.m * cfg.channels)

    def output_layer(self) -> nn.Linear:
        """The last dense layer (rows ``k * C + c``: lookahead k+1, channel c)."""
        return self.fc

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        out, _ = self.lstm(x)
        y = self.fc(out[:, -1, :])
        return y.view(x.shape[0], self.cfg.m, self.cfg.channels)


def zero_output(model: nn.Module) -> None:
    """Zeroes the output layer: the model then predicts exactly its
    normalisation's base (hold or constant velocity), where training starts."""
    with torch.no_grad():
        model.output_layer().weight.zero_()
        model.output_layer().bias.zero_()


def build(architecture: str, config: dict) -> nn.Module:
    """A model from its architecture name and config dict (as in the metadata)."""
    if architecture == "attention_cnn":
        return AttentionCnn(AttentionCnnConfig(**config))
    if architecture == "lstm":
        return Lstm(LstmConfig(**config))
    raise ValueError(f"unknown architecture {architecture!r}")
