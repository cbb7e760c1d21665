//! Agreement with Pinocchio on both project URDFs.
//!
//! The fixtures are written by `scripts/gen_kinematics_fixtures.py` with the
//! pip package `pin`; `python/tests/test_kinematics_fixtures.py` checks that
//! they still match what Pinocchio computes, so they cannot go stale.
//! Pinocchio orders sibling joints by name, telehand by file order: every
//! vector and matrix is permuted through the joint names.

use std::collections::HashMap;
use std::path::PathBuf;

use nalgebra::{DMatrix, DVector, Matrix3, Vector3};
use serde::Deserialize;
use telehand_kinematics::prelude::*;
use telehand_kinematics::{coriolis_torque, update_frame_placements};

const TOL: f64 = 1e-9;

#[derive(Deserialize)]
struct Fixture {
    urdf: String,
    gravity: [f64; 3],
    joint_names: Vec<String>,
    frame_names: Vec<String>,
    jacobian_frames: Vec<String>,
    total_mass: f64,
    samples: Vec<Sample>,
}

#[derive(Deserialize)]
struct Placement {
    translation: [f64; 3],
    rotation: [[f64; 3]; 3],
}

#[derive(Deserialize)]
struct Sample {
    q: Vec<f64>,
    v: Vec<f64>,
    a: Vec<f64>,
    tau_in: Vec<f64>,
    frames: HashMap<String, Placement>,
    jacobians_world: HashMap<String, Vec<Vec<f64>>>,
    jacobians_local_world_aligned: HashMap<String, Vec<Vec<f64>>>,
    jacobians_local: HashMap<String, Vec<Vec<f64>>>,
    rnea: Vec<f64>,
    crba: Vec<Vec<f64>>,
    gravity: Vec<f64>,
    nle: Vec<f64>,
    aba: Vec<f64>,
}

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

struct Case {
    fixture: Fixture,
    model: Model,
    /// ours[k] = pinocchio[perm[k]]
    perm: Vec<usize>,
}

impl Case {
    fn load(name: &str) -> Case {
        let path = root().join("crates/kinematics/tests/fixtures").join(format!("{name}.json"));
        let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        let fixture: Fixture = serde_json::from_str(&text).unwrap();
        let model = Model::from_urdf_file(root().join(&fixture.urdf)).unwrap();
        assert_eq!(model.gravity, Vector3::from(fixture.gravity));
        let ours: Vec<&str> = model.joint_names().collect();
        assert_eq!(ours.len(), fixture.joint_names.len());
        let perm = ours
            .iter()
            .map(|n| fixture.joint_names.iter().position(|p| p == n).unwrap_or_else(|| panic!("joint {n} missing")))
            .collect();
        Case { fixture, model, perm }
    }

    fn vec(&self, pin: &[f64]) -> Vec<f64> {
        self.perm.iter().map(|&k| pin[k]).collect()
    }

    fn mat_cols(&self, pin: &[Vec<f64>]) -> DMatrix<f64> {
        DMatrix::from_fn(pin.len(), self.perm.len(), |r, c| pin[r][self.perm[c]])
    }

    fn mat_both(&self, pin: &[Vec<f64>]) -> DMatrix<f64> {
        let n = self.perm.len();
        DMatrix::from_fn(n, n, |r, c| pin[self.perm[r]][self.perm[c]])
    }
}

fn assert_vec(what: &str, ours: &DVector<f64>, expected: &[f64]) {
    let err = (ours - DVector::from_column_slice(expected)).amax();
    assert!(err <= TOL, "{what}: max error {err:e}");
}

fn assert_mat(what: &str, ours: &DMatrix<f64>, expected: &DMatrix<f64>) {
    let err = (ours - expected).amax();
    assert!(err <= TOL, "{what}: max error {err:e}\nours {ours}\npinocchio {expected}");
}

fn check(name: &str) {
    let case = Case::load(name);
    let model = &case.model;
    let mut data = Data::new(model);
    assert!(!case.fixture.samples.is_empty());
    // Pinocchio's computeTotalMass leaves out the universe, i.e. the fixed root link.
    let moving: f64 = model.inertias[1..].iter().map(|y| y.mass).sum();
    assert!((moving - case.fixture.total_mass).abs() < 1e-12, "{name}: mass {moving} vs {}", case.fixture.total_mass);
    for (si, s) in case.fixture.samples.iter().enumerate() {
        let (q, v, a, tau_in) = (case.vec(&s.q), case.vec(&s.v), case.vec(&s.a), case.vec(&s.tau_in));
        frames_forward_kinematics(model, &mut data, &q).unwrap();
        for fname in &case.fixture.frame_names {
            let fid = model.frame_id(fname).unwrap();
            let p = &s.frames[fname];
            let omf = data.omf[fid];
            let r = Matrix3::from_fn(|i, j| p.rotation[i][j]);
            let err_t = (omf.translation - Vector3::from(p.translation)).amax();
            let err_r = (omf.rotation - r).amax();
            assert!(err_t <= TOL && err_r <= TOL, "{name} sample {si} frame {fname}: {err_t:e} {err_r:e}");
        }
        let mut j = DMatrix::zeros(6, model.nv);
        for tip in &case.fixture.jacobian_frames {
            let fid = model.frame_id(tip).unwrap();
            for (rf, expected) in [
                (ReferenceFrame::World, &s.jacobians_world[tip]),
                (ReferenceFrame::LocalWorldAligned, &s.jacobians_local_world_aligned[tip]),
                (ReferenceFrame::Local, &s.jacobians_local[tip]),
            ] {
                frame_jacobian(model, &data, fid, rf, j.as_view_mut()).unwrap();
                assert_mat(&format!("{name} sample {si} J {tip} {rf:?}"), &j, &case.mat_cols(expected));
            }
        }
        assert_vec(&format!("{name} {si} rnea"), rnea(model, &mut data, &q, &v, &a).unwrap(), &case.vec(&s.rnea));
        assert_mat(&format!("{name} {si} crba"), crba(model, &mut data, &q).unwrap(), &case.mat_both(&s.crba));
        assert_vec(
            &format!("{name} {si} gravity"),
            compute_generalized_gravity(model, &mut data, &q).unwrap(),
            &case.vec(&s.gravity),
        );
        assert_vec(
            &format!("{name} {si} nle"),
            nonlinear_effects(model, &mut data, &q, &v).unwrap(),
            &case.vec(&s.nle),
        );
        let c = coriolis_torque(model, &mut data, &q, &v).unwrap().clone();
        let expected_c: Vec<f64> = case.vec(&s.nle).iter().zip(case.vec(&s.gravity)).map(|(n, g)| n - g).collect();
        assert_vec(&format!("{name} {si} coriolis"), &c, &expected_c);
        // Forward dynamics: the fixtures' aba; accelerations are large for
        // light fingers, so compare relative to their size.
        let ddq = forward_dynamics(model, &mut data, &q, &v, &tau_in).unwrap().clone();
        let expected = DVector::from_column_slice(&case.vec(&s.aba));
        let rel = (&ddq - &expected).amax() / expected.amax().max(1.0);
        assert!(rel <= TOL, "{name} {si} forward dynamics: relative error {rel:e}");
        update_frame_placements(model, &mut data);
    }
}

#[test]
fn allegro_matches_pinocchio() {
    check("allegro_hand_right");
}

#[test]
fn dexmo_glove_matches_pinocchio() {
    check("dexmo_glove_left");
}
