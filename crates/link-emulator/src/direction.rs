/// One of the two directions of a [`Link`](crate::Link).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Direction {
    /// Operator (master) to robot (slave): intents.
    ToRobot,
    /// Robot (slave) to operator (master): hand state, haptic feedback.
    ToOperator,
}

impl Direction {
    /// The RNG stream of this direction (independent streams of one seed).
    pub fn stream(self) -> u64 {
        match self {
            Direction::ToRobot => 0,
            Direction::ToOperator => 1,
        }
    }
}
