use telehand_glove::{ENCODER_NAMES, GLOVE_URDF};
use telehand_kinematics::Model;

#[test]
fn encoder_names_follow_the_glove_urdf() {
    let m = Model::from_urdf_str(GLOVE_URDF).unwrap();
    let names: Vec<&str> = m.joint_names().collect();
    assert_eq!(names, ENCODER_NAMES.to_vec());
}
