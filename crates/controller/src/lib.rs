//! telehand-controller (in progress).
