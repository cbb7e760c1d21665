//! The hand's joints by name where they leave or enter telehand: which
//! telehand URDF joint is which joint of the hand's driver, and where it
//! sits in the driver's command array (`bridge.hand_joints`).
//!
//! telehand's URDF numbers the Allegro's joints index, middle, ring, thumb
//! (`joint_0` .. `joint_15`). Wonik Robotics' ROS 2 driver for the Allegro
//! Hand V4 names them `ah_joint{f}{j}` with finger f = 0 thumb, 1 index,
//! 2 middle, 3 ring, and its position controller (a
//! `forward_command_controller/ForwardCommandController`) takes the 16
//! values in that thumb-first order. The default table
//! ([`HandJointRow::wonik_v4`]) says so; another driver is another table.

use serde::{Deserialize, Serialize};
use telehand_msgs::HAND_JOINTS;

use super::convert::{HandJoints, JointStateError};
use super::ros_msgs::JointState;

/// One row of `bridge.hand_joints`.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq, Eq)]
#[serde(deny_unknown_fields)]
pub struct HandJointRow {
    /// The joint's name in telehand's URDF (`urdf/allegro_hand_right.urdf`).
    pub urdf: String,
    /// The driver's name for it (`sensor_msgs/JointState` names).
    pub driver: String,
    /// Its position in the driver's command array
    /// (`std_msgs/Float64MultiArray` data), 0-based.
    pub command_index: usize,
}

impl HandJointRow {
    /// Wonik's Allegro Hand V4 (allegro_hand_ros2): thumb (`joint_12..15`)
    /// first as `ah_joint00..03`, then index, middle, ring.
    pub fn wonik_v4() -> Vec<HandJointRow> {
        // telehand's fingers in URDF order, with Wonik's finger number.
        const FINGERS: [(usize, usize); 4] = [(0, 1), (1, 2), (2, 3), (3, 0)]; // (urdf finger, wonik finger)
        let mut rows: Vec<HandJointRow> = FINGERS
            .iter()
            .flat_map(|&(uf, wf)| {
                (0..4).map(move |j| HandJointRow {
                    urdf: format!("joint_{}", uf * 4 + j),
                    driver: format!("ah_joint{wf}{j}"),
                    command_index: wf * 4 + j,
                })
            })
            .collect();
        rows.sort_by_key(|r| r.command_index);
        rows
    }
}

/// Why a joint table was refused.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum JointMapError {
    /// A row names a joint the URDF does not have.
    #[error("row {row}: URDF joint {name:?} does not exist (the URDF's joints: {known})")]
    UnknownUrdfJoint {
        /// Row (0-based).
        row: usize,
        /// The name.
        name: String,
        /// The URDF's joint names.
        known: String,
    },
    /// A URDF joint appears in two rows.
    #[error("URDF joint {name:?} is mapped twice (rows {first} and {second})")]
    RepeatedUrdfJoint {
        /// The name.
        name: String,
        /// First row.
        first: usize,
        /// Second row.
        second: usize,
    },
    /// A URDF joint appears in no row.
    #[error("URDF joint {0:?} is not mapped")]
    UnmappedUrdfJoint(String),
    /// Two rows give the same driver name.
    #[error("driver joint {name:?} is used twice (rows {first} and {second})")]
    RepeatedDriverJoint {
        /// The name.
        name: String,
        /// First row.
        first: usize,
        /// Second row.
        second: usize,
    },
    /// A row without a driver name.
    #[error("row {0}: the driver joint name is empty")]
    EmptyDriverJoint(usize),
    /// A command index outside the array.
    #[error("row {row}: command_index {index} is outside the {len}-value command array")]
    CommandIndexOutOfRange {
        /// Row.
        row: usize,
        /// The index.
        index: usize,
        /// Array length.
        len: usize,
    },
    /// Two rows at one place in the command array.
    #[error("command_index {index} is used twice (rows {first} and {second})")]
    RepeatedCommandIndex {
        /// The index.
        index: usize,
        /// First row.
        first: usize,
        /// Second row.
        second: usize,
    },
    /// More rows than joints.
    #[error("{got} rows for {want} joints")]
    Count {
        /// Rows.
        got: usize,
        /// Joints.
        want: usize,
    },
}

/// A checked joint table: every URDF joint mapped once, to a distinct
/// driver name and a distinct place in the command array.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct JointMap {
    /// `command_index[i]`: where URDF joint `i` (q order) sits in the driver's arrays.
    command_index: [usize; HAND_JOINTS],
    /// The driver's names in command order.
    driver_names: Vec<String>,
}

impl JointMap {
    /// Checks `rows` against the URDF's movable joints (`urdf_joints`, in q order).
    pub fn new(rows: &[HandJointRow], urdf_joints: &[&str]) -> Result<Self, JointMapError> {
        if urdf_joints.len() != HAND_JOINTS || rows.len() > HAND_JOINTS {
            return Err(JointMapError::Count { got: rows.len(), want: HAND_JOINTS });
        }
        let mut by_urdf: [Option<usize>; HAND_JOINTS] = [None; HAND_JOINTS];
        let mut by_index: [Option<usize>; HAND_JOINTS] = [None; HAND_JOINTS];
        for (row, r) in rows.iter().enumerate() {
            let Some(i) = urdf_joints.iter().position(|n| *n == r.urdf) else {
                return Err(JointMapError::UnknownUrdfJoint {
                    row,
                    name: r.urdf.clone(),
                    known: urdf_joints.join(", "),
                });
            };
            if let Some(first) = by_urdf[i] {
                return Err(JointMapError::RepeatedUrdfJoint { name: r.urdf.clone(), first, second: row });
            }
            by_urdf[i] = Some(row);
            if r.driver.trim().is_empty() {
                return Err(JointMapError::EmptyDriverJoint(row));
            }
            if let Some(first) = rows[..row].iter().position(|o| o.driver == r.driver) {
                return Err(JointMapError::RepeatedDriverJoint { name: r.driver.clone(), first, second: row });
            }
            if r.command_index >= HAND_JOINTS {
                return Err(JointMapError::CommandIndexOutOfRange { row, index: r.command_index, len: HAND_JOINTS });
            }
            if let Some(first) = by_index[r.command_index] {
                return Err(JointMapError::RepeatedCommandIndex { index: r.command_index, first, second: row });
            }
            by_index[r.command_index] = Some(row);
        }
        if let Some(i) = by_urdf.iter().position(Option::is_none) {
            return Err(JointMapError::UnmappedUrdfJoint(urdf_joints[i].to_string()));
        }
        // 16 distinct rows with 16 distinct indices below 16: a permutation.
        let mut command_index = [0; HAND_JOINTS];
        let mut driver_names = vec![String::new(); HAND_JOINTS];
        for (i, row) in by_urdf.iter().enumerate() {
            let r = &rows[row.expect("checked above")];
            command_index[i] = r.command_index;
            driver_names[r.command_index] = r.driver.clone();
        }
        Ok(Self { command_index, driver_names })
    }

    /// The driver's joint names in command order.
    pub fn driver_names(&self) -> &[String] {
        &self.driver_names
    }

    /// Where URDF joint `i` sits in the driver's arrays.
    pub fn command_index(&self, urdf_joint: usize) -> usize {
        self.command_index[urdf_joint]
    }

    /// Values in telehand's URDF order → the driver's command order.
    pub fn to_driver(&self, urdf_order: &[f64; HAND_JOINTS]) -> [f64; HAND_JOINTS] {
        let mut out = [0.0; HAND_JOINTS];
        for (i, v) in urdf_order.iter().enumerate() {
            out[self.command_index[i]] = *v;
        }
        out
    }

    /// Values in the driver's command order → telehand's URDF order.
    pub fn to_urdf(&self, driver_order: &[f64; HAND_JOINTS]) -> [f64; HAND_JOINTS] {
        std::array::from_fn(|i| driver_order[self.command_index[i]])
    }

    /// A hand's `sensor_msgs/JointState` → (q, q̇, τ) in URDF order: by
    /// name, in any order and among other joints; a message without names
    /// is read in the driver's command order. A joint missing by name is
    /// an error; missing velocities or efforts are zero.
    pub fn read_joint_state(&self, js: &JointState) -> Result<HandJoints, JointStateError> {
        let column = |values: &[f64], required: bool| -> Result<[f64; HAND_JOINTS], JointStateError> {
            if values.is_empty() && !required {
                return Ok([0.0; HAND_JOINTS]);
            }
            let mut driver = [0.0; HAND_JOINTS];
            if js.name.is_empty() {
                if values.len() < HAND_JOINTS {
                    return Err(JointStateError::Length { got: values.len(), want: HAND_JOINTS });
                }
                driver.copy_from_slice(&values[..HAND_JOINTS]);
            } else {
                if values.len() != js.name.len() {
                    return Err(JointStateError::Length { got: values.len(), want: js.name.len() });
                }
                for (d, want) in driver.iter_mut().zip(&self.driver_names) {
                    let k =
                        js.name.iter().position(|n| n == want).ok_or_else(|| JointStateError::Missing(want.clone()))?;
                    *d = values[k];
                }
            }
            Ok(self.to_urdf(&driver))
        };
        Ok((column(&js.position, true)?, column(&js.velocity, false)?, column(&js.effort, false)?))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn urdf_names() -> Vec<String> {
        (0..HAND_JOINTS).map(|i| format!("joint_{i}")).collect()
    }

    fn map(rows: &[HandJointRow]) -> Result<JointMap, JointMapError> {
        let names = urdf_names();
        JointMap::new(rows, &names.iter().map(String::as_str).collect::<Vec<_>>())
    }

    #[test]
    fn wonik_v4_puts_the_thumb_first() {
        let m = map(&HandJointRow::wonik_v4()).unwrap();
        let names: Vec<String> = (0..4).flat_map(|f| (0..4).map(move |j| format!("ah_joint{f}{j}"))).collect();
        assert_eq!(m.driver_names(), &names[..]);
        // URDF q: index 0..3, middle 4..7, ring 8..11, thumb 12..15.
        let q: [f64; HAND_JOINTS] = std::array::from_fn(|i| i as f64);
        let d = m.to_driver(&q);
        assert_eq!(&d[0..4], &[12.0, 13.0, 14.0, 15.0], "ah_joint00..03 carry the thumb");
        assert_eq!(&d[4..8], &[0.0, 1.0, 2.0, 3.0], "ah_joint10..13 carry the index finger");
        assert_eq!(&d[12..16], &[8.0, 9.0, 10.0, 11.0], "ah_joint30..33 carry the ring finger");
        assert_eq!(m.to_urdf(&d), q);
    }

    #[test]
    fn a_joint_state_is_read_by_name_in_any_order_among_other_joints() {
        let m = map(&HandJointRow::wonik_v4()).unwrap();
        let q: [f64; HAND_JOINTS] = std::array::from_fn(|i| 0.1 * i as f64);
        let d = m.to_driver(&q);
        let mut js = JointState {
            name: m.driver_names().iter().rev().cloned().collect(),
            position: d.iter().rev().copied().collect(),
            ..JointState::default()
        };
        js.name.insert(3, "wrist".into());
        js.position.insert(3, 99.0);
        let (got, qd, tau) = m.read_joint_state(&js).unwrap();
        assert_eq!((got, qd, tau), (q, [0.0; HAND_JOINTS], [0.0; HAND_JOINTS]));
        // Without names: the driver's command order.
        let bare = JointState { position: d.to_vec(), ..JointState::default() };
        assert_eq!(m.read_joint_state(&bare).unwrap().0, q);
        js.name[0] = "ah_jointXX".into(); // was ah_joint33
        assert_eq!(m.read_joint_state(&js), Err(JointStateError::Missing("ah_joint33".into())));
    }

    #[test]
    fn a_missing_or_repeated_joint_is_named() {
        let good = HandJointRow::wonik_v4();
        let mut rows = good.clone();
        let gone = rows.remove(5);
        assert_eq!(map(&rows), Err(JointMapError::UnmappedUrdfJoint(gone.urdf.clone())));
        let mut rows = good.clone();
        rows[5].urdf = rows[2].urdf.clone();
        let e = map(&rows).unwrap_err();
        assert!(e.to_string().contains(&format!("{:?} is mapped twice (rows 2 and 5)", rows[2].urdf)), "{e}");
        let mut rows = good.clone();
        rows[9].driver = "ah_joint00".into();
        assert!(map(&rows).unwrap_err().to_string().contains("\"ah_joint00\" is used twice"));
        let mut rows = good.clone();
        rows[9].command_index = 0;
        assert!(map(&rows).unwrap_err().to_string().contains("command_index 0 is used twice"));
        let mut rows = good.clone();
        rows[1].urdf = "joint_16".into();
        assert!(map(&rows).unwrap_err().to_string().contains("\"joint_16\" does not exist"));
        let mut rows = good;
        rows[1].command_index = 16;
        assert!(matches!(map(&rows), Err(JointMapError::CommandIndexOutOfRange { .. })));
    }
}
