use telehand_controller::*;
use telehand_kinematics::prelude::*;
fn main() {
    let model = Model::from_urdf_file(concat!(env!("CARGO_MANIFEST_DIR"), "/../../urdf/allegro_hand_right.urdf")).unwrap();
    let a: Vec<f64> = std::env::args().skip(1).map(|s| s.parse().unwrap()).collect();
    for shape in [ObjectShape::Cube { side: 0.05 }, ObjectShape::Cube { side: 0.065 }, ObjectShape::Sphere { radius: 0.025 }, ObjectShape::Sphere { radius: 0.035 }, ObjectShape::Cylinder { radius: 0.02, height: 0.08 }, ObjectShape::Cylinder { radius: 0.03, height: 0.08 }] {
        let mut spec = GraspSpec::tripod(ObjectModel::new(shape, 0.05, 0.5));
        if a.len() >= 3 { spec.centre = [a[0], a[1], a[2]]; }
        match Grasp::build(&model, &spec) {
            Ok(g) => println!("{} ok q {:.2?}", shape.label(), g.q_ref),
            Err(e) => println!("{} ERR {e}", shape.label()),
        }
    }
}
