//! telehand-glove (in progress).
