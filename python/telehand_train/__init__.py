"""Training and evaluation of the telehand intent predictors (PyTorch).

A plain Python package (no bindings): the models of the paper's prediction
section (attention-based CNN encoder, LSTM benchmark), trained on the glove
dataset (``crates/glove/DATASET.md``) and exported to ``models/`` as
safetensors that ``crates/predictor`` runs in pure Rust.

Modules:

* :mod:`telehand_train.normalise` - the input normalisation shared with Rust.
* :mod:`telehand_train.models` - the two networks.
* :mod:`telehand_train.data` - dataset loading, windowing, test-only stand-in.
* :mod:`telehand_train.train` - training CLI (``python -m telehand_train.train``).
* :mod:`telehand_train.export` - safetensors export, metadata, golden vectors.
* :mod:`telehand_train.evaluate` - the results table and plot.
* :mod:`telehand_train.bench_torch` - PyTorch eager timing for BENCHMARKS.md.
"""

FORMAT = "telehand-predictor"
FORMAT_VERSION = "1"
