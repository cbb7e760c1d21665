#![allow(dead_code)]
use telehand_controller::{Grasp, ObjectModel, ObjectShape};
use telehand_kinematics::Model;

pub fn model() -> Model {
    Model::from_urdf_file(concat!(env!("CARGO_MANIFEST_DIR"), "/../../urdf/allegro_hand_right.urdf")).unwrap()
}

pub fn sphere_grasp(model: &Model) -> Grasp {
    Grasp::tripod(model, ObjectModel::new(ObjectShape::Sphere { radius: 0.035 }, 0.1, 0.6)).unwrap()
}

pub fn cube_grasp(model: &Model) -> Grasp {
    Grasp::tripod(model, ObjectModel::new(ObjectShape::Cube { side: 0.05 }, 0.1, 0.6)).unwrap()
}
