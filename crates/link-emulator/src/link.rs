use crate::{Channel, Corruptible, Delivered, Direction, Nanos, Profile, PushOutcome, Result};

/// Both directions of a link, each a [`Channel`] with its own profile and
/// an independent RNG stream of one seed.
///
/// ```
/// use telehand_link_emulator::{Direction, Link, Nanos, Profile};
/// let mut link: Link<Vec<u8>> = Link::symmetric(&Profile::builtin("5g")?, 42)?;
/// link.push(Direction::ToRobot, vec![1, 2, 3], Nanos::ZERO);
/// let mut got = Vec::new();
/// link.pop_ready(Direction::ToRobot, Nanos::from_secs(1), |d| got.push(d.payload));
/// assert!(got.len() <= 1); // 0.1 % loss
/// # Ok::<(), telehand_link_emulator::Error>(())
/// ```
#[derive(Debug)]
pub struct Link<T> {
    to_robot: Channel<T>,
    to_operator: Channel<T>,
}

impl<T> Link<T> {
    /// A link with one profile per direction.
    pub fn new(to_robot: &Profile, to_operator: &Profile, seed: u64) -> Result<Self> {
        Ok(Link {
            to_robot: Channel::with_stream(to_robot, seed, Direction::ToRobot.stream())?,
            to_operator: Channel::with_stream(to_operator, seed, Direction::ToOperator.stream())?,
        })
    }

    /// The same profile both ways (the two directions still draw
    /// independent fates).
    pub fn symmetric(profile: &Profile, seed: u64) -> Result<Self> {
        Self::new(profile, profile, seed)
    }

    /// One direction.
    pub fn channel(&self, dir: Direction) -> &Channel<T> {
        match dir {
            Direction::ToRobot => &self.to_robot,
            Direction::ToOperator => &self.to_operator,
        }
    }

    /// One direction, mutably.
    pub fn channel_mut(&mut self, dir: Direction) -> &mut Channel<T> {
        match dir {
            Direction::ToRobot => &mut self.to_robot,
            Direction::ToOperator => &mut self.to_operator,
        }
    }

    /// See [`Channel::pop_ready`].
    pub fn pop_ready(&mut self, dir: Direction, now: Nanos, out: impl FnMut(Delivered<T>)) -> usize {
        self.channel_mut(dir).pop_ready(now, out)
    }

    /// The earliest delivery time over both directions.
    pub fn next_delivery_time(&self) -> Option<Nanos> {
        match (self.to_robot.next_delivery_time(), self.to_operator.next_delivery_time()) {
            (Some(a), Some(b)) => Some(a.min(b)),
            (a, b) => a.or(b),
        }
    }
}

impl<T: Clone + Corruptible> Link<T> {
    /// See [`Channel::push`].
    pub fn push(&mut self, dir: Direction, msg: T, send_time: Nanos) -> PushOutcome {
        self.channel_mut(dir).push(msg, send_time)
    }
}
