use telehand_glove::{Axis, ENCODER_NAMES, GLOVE_URDF, ObjectSpec, Operator, OperatorProfile, TaskSpec};
use telehand_kinematics::Model;

#[test]
fn encoder_names_follow_the_glove_urdf() {
    let m = Model::from_urdf_str(GLOVE_URDF).unwrap();
    let names: Vec<&str> = m.joint_names().collect();
    assert_eq!(names, ENCODER_NAMES.to_vec());
}

/// While the object is held still, the glove is all but still: a noise-
/// and tremor-free operator that holds every catalogue object turned far
/// (±0.9 rad about each axis) and back moves its encoders, over all the
/// samples where the object does not move, by less than 0.2 rad in all
/// (the fingers settling after each move). Released at every IK iteration,
/// the synthetic thumb chattered on its stop (0.14 rad between samples, a
/// cycle of four), and where its target was out of reach the lightly
/// damped step flipped it between two configurations (0.04 rad at every
/// sample): up to 5.8 rad over the holds, which the glove-grasp estimate
/// read as rotation (its gain at 0.7 rad about x reached 1.4).
#[test]
fn a_held_object_leaves_the_glove_still() {
    let mut profile = OperatorProfile::by_name("steady").unwrap();
    profile.noise_std = 0.0;
    profile.tremor_amp = 0.0;
    let prompts = [(0.5, 0.9), (3.0, 0.0), (5.5, -0.9), (8.0, 0.0)];
    let mut failures = Vec::new();
    for object in ObjectSpec::catalogue() {
        for axis in Axis::ALL {
            let task = TaskSpec::new(axis).with_duration(10.5);
            let mut op = Operator::scripted(profile.clone(), object, task, 7, &prompts).unwrap();
            let mut last: Option<([f64; 11], [f64; 3])> = None;
            let mut path = 0.0;
            while let Some(s) = op.step().unwrap() {
                if let Some((q, r)) = last
                    && (0..3).all(|k| s.truth_rotation[k] == r[k])
                {
                    path += (0..11).map(|i| (s.encoders[i] - q[i]).abs()).fold(0.0, f64::max);
                }
                last = Some((s.encoders, s.truth_rotation));
            }
            if path > 0.2 {
                failures.push(format!("{} about {}: the encoders moved {path:.3} rad", object.name(), axis.name()));
            }
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
}
