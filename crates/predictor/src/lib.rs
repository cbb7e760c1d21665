//! telehand-predictor (in progress).
