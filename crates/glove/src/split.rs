//! Train / validation / test split.

use serde::{Deserialize, Serialize};

/// Which part of the dataset a sequence belongs to.
///
/// The split is by operator AND by object: a sequence is in a split only
/// when both its operator and its object are, so the test set holds
/// operators and objects never seen in training (see `DATASET.md`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Split {
    /// Training.
    Train,
    /// Validation.
    Val,
    /// Test (unseen operators and objects).
    Test,
}

impl Split {
    /// All three.
    pub const ALL: [Split; 3] = [Split::Train, Split::Val, Split::Test];

    /// `train`, `val` or `test`.
    pub fn name(self) -> &'static str {
        match self {
            Split::Train => "train",
            Split::Val => "val",
            Split::Test => "test",
        }
    }

    /// The split of operator `i` of `n`: the last two are test, the two
    /// before them validation, the rest training.
    pub fn of_operator(i: usize, n: usize) -> Split {
        if i + 2 >= n {
            Split::Test
        } else if i + 4 >= n {
            Split::Val
        } else {
            Split::Train
        }
    }

    /// The split of object `j` of [`crate::ObjectSpec::catalogue`] (four
    /// sizes per shape, smallest first): the second size of each shape is
    /// validation, the third test, the first and fourth training.
    pub fn of_object(j: usize) -> Split {
        match j % 4 {
            1 => Split::Val,
            2 => Split::Test,
            _ => Split::Train,
        }
    }
}
