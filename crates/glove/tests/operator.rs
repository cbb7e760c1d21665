use telehand_glove::prelude::*;
use telehand_glove::{ENCODER_NAMES, GLOVE_URDF};
use telehand_kinematics::Model;

#[test]
fn encoder_names_follow_the_glove_urdf() {
    let m = Model::from_urdf_str(GLOVE_URDF).unwrap();
    let names: Vec<&str> = m.joint_names().collect();
    assert_eq!(names, ENCODER_NAMES.to_vec());
}

#[test]
fn probe() {
    for shape in [Shape::Cube, Shape::Cylinder, Shape::Sphere] {
        for axis in Axis::ALL {
            let task = TaskSpec::new(axis).with_duration(6.0);
            let mut op =
                Operator::new(OperatorProfile::by_name("steady").unwrap(), ObjectSpec::new(shape, 0.06), task, 3)
                    .unwrap();
            let first = op.next_sample().unwrap().unwrap();
            let mut maxdev = [0.0f64; 11];
            let mut maxang = 0.0f64;
            while let Some(s) = op.next_sample().unwrap() {
                for i in 0..11 {
                    maxdev[i] = maxdev[i].max((s.encoders[i] - first.encoders[i]).abs());
                }
                maxang = maxang.max(s.truth_rotation[axis.index()].abs());
            }
            println!(
                "{:?} {:?} centre {:?} ang {:.2} dev {:?}",
                shape,
                axis,
                op.object_centre().as_slice(),
                maxang,
                maxdev.map(|x| (x * 100.0).round() / 100.0)
            );
            println!("   q0 {:?}", first.encoders.map(|x| (x * 100.0).round() / 100.0));
        }
    }
}
