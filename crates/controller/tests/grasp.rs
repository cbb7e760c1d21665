mod common;

use telehand_controller::{Finger, Grasp, GraspSpec, ObjectModel, ObjectShape};

/// The round-object tripod plans for every sphere and cylinder of the
/// catalogue's sizes (the fingertips reach their contacts) and touches
/// from the other side than the default: the index and middle contacts
/// lie on the +x side of the object (outward normal with a +x part),
/// where the default tripod's lie on the −x side; the object sits 10 mm
/// nearer the palm.
#[test]
fn the_round_tripod_touches_round_objects_from_plus_x() {
    let model = common::model();
    for size in [0.044, 0.05, 0.054, 0.06] {
        for shape in
            [ObjectShape::Sphere { radius: size / 2.0 }, ObjectShape::Cylinder { radius: size / 2.0, height: size }]
        {
            let object = ObjectModel::new(shape, 0.05, ObjectModel::friction_for("plastic"));
            let (default, round) = (GraspSpec::tripod(object), GraspSpec::round_tripod(object));
            assert!((default.centre[0] - round.centre[0] - 0.01).abs() < 1e-12);
            assert_eq!(GraspSpec::tripod_for_shape(object).contacts, round.contacts);
            for (spec, sign) in [(default, -1.0), (round, 1.0)] {
                let grasp = Grasp::build(&model, &spec).unwrap_or_else(|e| panic!("{shape:?}: {e}"));
                for c in grasp.contacts.iter().filter(|c| c.finger != Finger::Thumb) {
                    let world = grasp.reference_pose.rotation * c.normal;
                    assert!(sign * world.x > 0.05, "{shape:?} {:?}: normal {world:?}", c.finger);
                }
            }
        }
    }
    let cube = ObjectModel::new(ObjectShape::Cube { side: 0.05 }, 0.05, 0.6);
    assert_eq!(GraspSpec::tripod_for_shape(cube).contacts, GraspSpec::tripod(cube).contacts);
}
