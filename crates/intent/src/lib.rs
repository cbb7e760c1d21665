//! telehand-intent (in progress).
