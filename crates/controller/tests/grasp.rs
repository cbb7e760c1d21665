mod common;

use nalgebra::Vector3;
use telehand_controller::{
    ALONG_CYLINDER_PALM_SHIFT, BY_SHAPE_CENTRE, Finger, Grasp, GraspSpec, ObjectModel, ObjectShape, TIP_RADIUS,
    WIDE_TRIPOD_SPREAD,
};
use telehand_kinematics::spatial::so3::exp_so3;

/// The catalogue's sizes (docs/fidelity.md: 44-60 mm) and a few beyond.
const SIZES: [f64; 6] = [0.04, 0.044, 0.05, 0.054, 0.06, 0.065];

/// The round-object tripod plans for every sphere and cylinder of the
/// catalogue's sizes (the fingertips reach their contacts) and touches
/// from the other side than the default: the index's and middle's outward
/// normals have no −x part (a ball's a +x part), where the default
/// tripod's point to −x; the object sits 10 mm nearer the palm than
/// `BY_SHAPE_CENTRE`, a cylinder lying along the fingers (its axis along
/// the palm's x) 26 mm.
#[test]
fn the_round_tripod_touches_round_objects_from_plus_x() {
    let model = common::model();
    for size in SIZES {
        for shape in
            [ObjectShape::Sphere { radius: size / 2.0 }, ObjectShape::Cylinder { radius: size / 2.0, height: size }]
        {
            let object = ObjectModel::new(shape, 0.05, ObjectModel::friction_for("plastic"));
            let (default, round) = (GraspSpec::tripod(object), GraspSpec::round_tripod(object));
            let along = (exp_so3(&Vector3::from(round.orientation)) * Vector3::z()).x.abs() > 0.5;
            let shift = if along { 0.01 + ALONG_CYLINDER_PALM_SHIFT } else { 0.01 };
            assert!((BY_SHAPE_CENTRE[0] - round.centre[0] - shift).abs() < 1e-12, "{shape:?}");
            assert!(
                along == (!ball_shape(&shape) && WIDE_TRIPOD_SPREAD * size / 2.0 + TIP_RADIUS > size / 2.0),
                "{shape:?}"
            );
            assert_eq!(GraspSpec::for_shape(object).contacts, round.contacts);
            let ball = ball_shape(&shape);
            for (spec, is_round) in [(default, false), (round, true)] {
                let grasp = Grasp::build(&model, &spec).unwrap_or_else(|e| panic!("{shape:?}: {e}"));
                for c in grasp.contacts.iter().filter(|c| c.finger != Finger::Thumb) {
                    let x = (grasp.reference_pose.rotation * c.normal).x;
                    match (is_round, ball) {
                        (false, _) => assert!(x < -0.05, "{shape:?} default {:?}: normal x {x}", c.finger),
                        (true, true) => assert!(x > 0.05, "{shape:?} round {:?}: normal x {x}", c.finger),
                        (true, false) => assert!(x > -1e-9, "{shape:?} round {:?}: normal x {x}", c.finger),
                    }
                }
            }
        }
    }
    let cube = ObjectModel::new(ObjectShape::Cube { side: 0.05 }, 0.05, 0.6);
    assert_eq!(GraspSpec::for_shape(cube).contacts, GraspSpec::wide_cube_tripod(cube).contacts);
}

/// The by-shape grasps put index and middle [`WIDE_TRIPOD_SPREAD`] of the
/// object's half-width to either side of its centre across the palm (the
/// lever of a turn about the palm's z, measured on the planned contacts in
/// the palm frame), the thumb on the centre line. A cylinder as long as it
/// is wide lies along the fingers (its axis, the object frame's z, along
/// the palm's x), a long one across them (along y); either way the
/// contacts are on the round side, at least a fingertip's radius off both
/// rims.
#[test]
fn the_by_shape_grasps_spread_index_and_middle_wide() {
    let model = common::model();
    for size in SIZES {
        for shape in [
            ObjectShape::Cube { side: size },
            ObjectShape::Sphere { radius: size / 2.0 },
            ObjectShape::Cylinder { radius: size / 2.0, height: size },
            ObjectShape::Cylinder { radius: size / 2.0, height: 1.5 * size },
        ] {
            let object = ObjectModel::new(shape, 0.05, ObjectModel::friction_for("plastic"));
            let grasp =
                Grasp::build(&model, &GraspSpec::for_shape(object)).unwrap_or_else(|e| panic!("{shape:?}: {e}"));
            let r = grasp.reference_pose.rotation;
            let half = size / 2.0;
            for c in &grasp.contacts {
                let offset = r * c.point;
                let want = match c.finger {
                    Finger::Index => WIDE_TRIPOD_SPREAD * half,
                    Finger::Middle => -WIDE_TRIPOD_SPREAD * half,
                    _ => 0.0,
                };
                assert!((offset.y - want).abs() < 1e-9, "{shape:?} {:?}: y offset {} want {want}", c.finger, offset.y);
                if let ObjectShape::Cylinder { height, .. } = shape {
                    let rim = 0.5 * height - c.point.z.abs();
                    assert!(rim >= TIP_RADIUS - 1e-9, "{shape:?} {:?}: {rim} m from a rim", c.finger);
                }
            }
            if let ObjectShape::Cylinder { radius, height } = shape {
                let axis = r * Vector3::z();
                // Across when the spread contact and its fingertip fit in
                // half the length: never for one as long as wide.
                let across = WIDE_TRIPOD_SPREAD * radius + TIP_RADIUS <= 0.5 * height;
                assert!(!across || height > 2.0 * radius);
                let along = if across { axis.y } else { axis.x };
                assert!((along.abs() - 1.0).abs() < 1e-9, "{shape:?}: axis {axis:?}, across {across}");
            }
            // The narrower default: index and middle 0.45 of the half-width
            // apart (a cube's top face), or less.
            let default = Grasp::build(&model, &GraspSpec::tripod(object)).unwrap();
            let r0 = default.reference_pose.rotation;
            for c in default.contacts.iter().filter(|c| c.finger != Finger::Thumb) {
                assert!(
                    (r0 * c.point).y.abs() < 0.46 * half,
                    "{shape:?}: default {:?} at {:?}",
                    c.finger,
                    r0 * c.point
                );
            }
        }
    }
}

fn ball_shape(shape: &ObjectShape) -> bool {
    matches!(shape, ObjectShape::Sphere { .. })
}
