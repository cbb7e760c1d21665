//! Malformed URDF input gives a typed error naming the element; never a panic.

use telehand_kinematics::{KinematicsError, Model};

fn robot(body: &str) -> String {
    format!(r#"<?xml version="1.0"?><robot name="r">{body}</robot>"#)
}

const LINKS: &str = r#"<link name="a"/><link name="b"/>"#;

fn revolute(name: &str, parent: &str, child: &str, extra: &str) -> String {
    format!(
        r#"<joint name="{name}" type="revolute"><parent link="{parent}"/><child link="{child}"/><axis xyz="0 0 1"/>{extra}</joint>"#
    )
}

const LIMIT: &str = r#"<limit lower="-1" upper="1" effort="1" velocity="1"/>"#;

fn err(text: &str) -> KinematicsError {
    Model::from_urdf_str(text).expect_err("must be rejected")
}

#[test]
fn a_valid_two_link_robot_loads() {
    let m = Model::from_urdf_str(&robot(&format!("{LINKS}{}", revolute("j", "a", "b", LIMIT)))).unwrap();
    assert_eq!(m.nv, 1);
}

#[test]
fn bad_xml() {
    let e = err("<robot name='r'><link name='a'></robot>");
    assert!(matches!(e, KinematicsError::Parse { .. }), "{e}");
    assert!(e.to_string().contains("<string>"));
}

#[test]
fn unknown_joint_type() {
    let e = err(&robot(&format!(
        r#"{LINKS}<joint name="hinge_j" type="hinge"><parent link="a"/><child link="b"/></joint>"#
    )));
    assert!(matches!(e, KinematicsError::Parse { .. }), "{e}");
    assert!(e.to_string().contains("hinge"), "{e}");
}

#[test]
fn unsupported_joint_type_names_the_joint() {
    let e = err(&robot(&format!(
        r#"{LINKS}<joint name="free_j" type="floating"><parent link="a"/><child link="b"/></joint>"#
    )));
    match e {
        KinematicsError::UnsupportedJointType { joint, kind, .. } => {
            assert_eq!(joint, "free_j");
            assert_eq!(kind, "floating");
        }
        e => panic!("{e}"),
    }
}

#[test]
fn cycle() {
    let text = robot(&format!(
        r#"<link name="root"/>{LINKS}{}{}"#,
        revolute("j1", "a", "b", LIMIT),
        revolute("j2", "b", "a", LIMIT)
    ));
    match err(&text) {
        KinematicsError::Cycle { link, .. } => assert!(link == "a" || link == "b"),
        e => panic!("{e}"),
    }
    // A cycle through every link leaves no root at all.
    let text = robot(&format!("{LINKS}{}{}", revolute("j1", "a", "b", LIMIT), revolute("j2", "b", "a", LIMIT)));
    assert!(matches!(err(&text), KinematicsError::Cycle { .. }));
}

#[test]
fn missing_parent_and_child() {
    match err(&robot(&format!("{LINKS}{}", revolute("j", "ghost", "b", LIMIT)))) {
        KinematicsError::MissingParent { joint, link, .. } => {
            assert_eq!((joint.as_str(), link.as_str()), ("j", "ghost"))
        }
        e => panic!("{e}"),
    }
    match err(&robot(&format!("{LINKS}{}", revolute("j", "a", "ghost", LIMIT)))) {
        KinematicsError::MissingChild { joint, link, .. } => {
            assert_eq!((joint.as_str(), link.as_str()), ("j", "ghost"))
        }
        e => panic!("{e}"),
    }
}

#[test]
fn joint_without_limits() {
    match err(&robot(&format!("{LINKS}{}", revolute("no_limit_j", "a", "b", "")))) {
        KinematicsError::MissingLimits { joint, .. } => assert_eq!(joint, "no_limit_j"),
        e => panic!("{e}"),
    }
    // Continuous joints need none.
    let text = robot(&format!(
        r#"{LINKS}<joint name="c" type="continuous"><parent link="a"/><child link="b"/><axis xyz="1 0 0"/></joint>"#
    ));
    let m = Model::from_urdf_str(&text).unwrap();
    assert!(m.joints[1].limits.upper.is_infinite());
}

#[test]
fn inverted_limits() {
    let bad = r#"<limit lower="1" upper="-1" effort="1" velocity="1"/>"#;
    assert!(matches!(
        err(&robot(&format!("{LINKS}{}", revolute("j", "a", "b", bad)))),
        KinematicsError::InvalidLimits { .. }
    ));
}

#[test]
fn nan_in_an_origin() {
    let text = robot(&format!("{LINKS}{}", revolute("nan_j", "a", "b", &format!(r#"<origin xyz="0 nan 0"/>{LIMIT}"#))));
    match err(&text) {
        KinematicsError::NonFinite { name, field, .. } => {
            assert_eq!(name, "nan_j");
            assert_eq!(field, "origin xyz");
        }
        e => panic!("{e}"),
    }
}

#[test]
fn zero_axis() {
    let text = robot(&format!(
        r#"{LINKS}<joint name="z" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 0"/>{LIMIT}</joint>"#
    ));
    assert!(matches!(err(&text), KinematicsError::ZeroAxis { .. }));
}

#[test]
fn negative_mass_and_bad_inertia() {
    let link = |m: &str, ixx: &str| {
        format!(
            r#"<link name="a"/><link name="b"><inertial><mass value="{m}"/><inertia ixx="{ixx}" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>"#
        )
    };
    let text = robot(&format!("{}{}", link("-1", "1"), revolute("j", "a", "b", LIMIT)));
    assert!(matches!(err(&text), KinematicsError::InvalidInertia { link, .. } if link == "b"));
    let text = robot(&format!("{}{}", link("1", "-5"), revolute("j", "a", "b", LIMIT)));
    assert!(matches!(err(&text), KinematicsError::InvalidInertia { .. }));
}

#[test]
fn two_roots_and_duplicates() {
    let text = robot(r#"<link name="a"/><link name="b"/>"#);
    assert!(matches!(err(&text), KinematicsError::MultipleRoots { .. }));
    let text = robot(r#"<link name="a"/><link name="a"/>"#);
    assert!(matches!(err(&text), KinematicsError::DuplicateName { element: "link", .. }));
    let text = robot(&format!(
        r#"<link name="root"/>{LINKS}{}{}"#,
        revolute("j", "root", "a", LIMIT),
        revolute("j2", "root", "a", LIMIT)
    ));
    assert!(matches!(err(&text), KinematicsError::MultipleParents { .. }));
}

#[test]
fn missing_file_names_the_file() {
    let e = Model::from_urdf_file("/nonexistent/hand.urdf").unwrap_err();
    assert!(e.to_string().contains("/nonexistent/hand.urdf"), "{e}");
}

#[test]
fn wrong_argument_sizes_are_errors() {
    let m = Model::from_urdf_str(&robot(&format!("{LINKS}{}", revolute("j", "a", "b", LIMIT)))).unwrap();
    let mut d = telehand_kinematics::Data::new(&m);
    let e = telehand_kinematics::rnea(&m, &mut d, &[0.0, 0.0], &[0.0], &[0.0]).unwrap_err();
    assert!(matches!(e, KinematicsError::DimensionMismatch { what: "q", expected: 1, got: 2 }));
    assert!(m.frame_id("nope").is_err());
}
