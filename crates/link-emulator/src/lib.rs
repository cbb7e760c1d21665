//! Network channel model for telehand (see issue 6).
