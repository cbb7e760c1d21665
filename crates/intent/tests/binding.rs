//! The binding: mirroring, shipped data, bad bindings.

use nalgebra::{DMatrix, Vector3};
use telehand_intent::*;
use telehand_kinematics::{Data, Model, ReferenceFrame, frame_jacobian, frames_forward_kinematics};

fn models() -> (Model, Model) {
    (Model::from_urdf_str(GLOVE_URDF).unwrap(), Model::from_urdf_str(HAND_URDF).unwrap())
}

/// For every glove encoder: the glove fingertip velocity of a unit rate at
/// the glove's neutral pose, mirrored into the hand frame, against the hand
/// fingertip velocity the binding produces (a column block of J_HG).
fn cosines() -> Vec<(String, f64)> {
    let (glove, _) = models();
    let est = IntentEstimator::dexmo_allegro(EstimatorConfig::default()).unwrap();
    let binding = Binding::dexmo_to_allegro();
    let mut data = Data::new(&glove);
    frames_forward_kinematics(&glove, &mut data, &GLOVE_NEUTRAL).unwrap();
    let mut out = Vec::new();
    for (c, chain) in binding.chains.iter().enumerate() {
        for b in &chain.binds {
            let gj = glove.joint_id(&b.glove).unwrap();
            let gi = glove.joints[gj].idx_v;
            // The glove tip this encoder moves.
            let tip = ["index_tip", "middle_tip", "ring_tip", "little_tip", "thumb_tip"]
                .iter()
                .map(|t| glove.frame_id(t).unwrap())
                .find(|&f| glove.frame_support(f).contains(&gj))
                .unwrap();
            let mut j = DMatrix::zeros(6, glove.nv);
            frame_jacobian(&glove, &data, tip, ReferenceFrame::LocalWorldAligned, j.as_view_mut()).unwrap();
            let vg = binding.mirror_vector(&Vector3::new(j[(0, gi)], j[(1, gi)], j[(2, gi)]));
            let jh = est.hand_twist_jacobian();
            let vh = Vector3::new(jh[(3 * c, gi)], jh[(3 * c + 1, gi)], jh[(3 * c + 2, gi)]);
            out.push((b.glove.clone(), vg.dot(&vh) / (vg.norm() * vh.norm())));
        }
    }
    out
}

#[test]
fn mirrored_tip_motion_agrees() {
    for (name, cos) in cosines() {
        println!("{name}: cos {cos:.3}");
        assert!(cos > 0.3, "{name}: mirrored glove tip motion and hand tip motion disagree (cos {cos:.3})");
    }
}

#[test]
fn left_index_flexion_is_right_index_flexion() {
    let (_, hand) = models();
    let est = IntentEstimator::dexmo_allegro(EstimatorConfig::default()).unwrap();
    // Index flexion on the glove: the Allegro index tip moves toward +x (the
    // palm normal) and its proximal joint turns positive.
    let gi = 1; // index_bend
    let jh = est.hand_twist_jacobian();
    let v = Vector3::new(jh[(0, gi)], jh[(1, gi)], jh[(2, gi)]);
    assert!(v.x > 0.0, "index tip velocity {v:?}");
    let binding = Binding::dexmo_to_allegro();
    let b = &binding.chains[0].binds[1];
    assert_eq!(b.glove, "index_bend");
    assert_eq!(b.hand[0], "joint_1");
    assert!(b.sign * b.gain[0] > 0.0);
    // and joint_1 > 0 is flexion on the Allegro: the tip goes to +x.
    let mut data = Data::new(&hand);
    let tip = hand.frame_id("index_tip").unwrap();
    let mut q = ALLEGRO_REFERENCE.to_vec();
    frames_forward_kinematics(&hand, &mut data, &q).unwrap();
    let x0 = data.omf[tip].translation.x;
    q[1] += 0.05;
    frames_forward_kinematics(&hand, &mut data, &q).unwrap();
    assert!(data.omf[tip].translation.x > x0);
}

#[test]
fn mirror_maps_rotation_vectors_as_pseudo_vectors() {
    let b = Binding::dexmo_to_allegro();
    let w = b.mirror_rotation(&Vector3::new(1.0, 2.0, 3.0));
    assert_eq!(w, Vector3::new(-1.0, 2.0, -3.0));
    assert_eq!(b.mirror_vector(&Vector3::new(1.0, 2.0, 3.0)), Vector3::new(1.0, -2.0, 3.0));
}

#[test]
fn shipped_binding_resolves_and_documents_the_little_finger() {
    let (glove, hand) = models();
    let b = Binding::dexmo_to_allegro();
    assert_eq!(b.dropped, vec!["little_split".to_string()]);
    let r = b.resolve(&glove, &hand).unwrap();
    assert_eq!(r.tips.len(), 4);
    // little_bend (glove q 7) drives the ring chain (chain 2).
    assert!(r.terms.iter().any(|&(c, g, _, _)| c == 2 && g == 7));
}

#[test]
fn a_binding_naming_a_missing_joint_is_rejected() {
    let (glove, hand) = models();
    let text = DEXMO_TO_ALLEGRO_TOML.replace("\"joint_2\"", "\"joint_99\"");
    let b = Binding::from_toml_str(&text, "test").unwrap();
    let e = b.resolve(&glove, &hand).unwrap_err();
    assert!(matches!(&e, IntentError::MissingName { name, model: "hand", .. } if name == "joint_99"), "{e}");
    assert!(e.to_string().contains("joint_99"));
    let text = DEXMO_TO_ALLEGRO_TOML.replace("\"index_bend\"", "\"index_curl\"");
    let e = Binding::from_toml_str(&text, "test").unwrap().resolve(&glove, &hand).unwrap_err();
    assert!(matches!(&e, IntentError::MissingName { model: "glove", .. }), "{e}");
    // The estimator refuses it too.
    let b = Binding::from_toml_str(&DEXMO_TO_ALLEGRO_TOML.replace("\"joint_2\"", "\"joint_99\""), "t").unwrap();
    assert!(IntentEstimator::new(&b, &glove, &hand, EstimatorConfig::default()).is_err());
}

#[test]
fn bad_bindings_are_rejected() {
    let (glove, hand) = models();
    // Unknown field.
    assert!(matches!(
        Binding::from_toml_str(&format!("{DEXMO_TO_ALLEGRO_TOML}\nextra = 1\n"), "t"),
        Err(IntentError::Toml { .. })
    ));
    // Joint on the wrong chain.
    let t = DEXMO_TO_ALLEGRO_TOML.replace("hand = [\"joint_0\"]", "hand = [\"joint_4\"]");
    assert!(matches!(
        Binding::from_toml_str(&t, "t").unwrap().resolve(&glove, &hand),
        Err(IntentError::Binding { .. })
    ));
    // An encoder neither bound nor dropped.
    let t = DEXMO_TO_ALLEGRO_TOML.replace("dropped = [\"little_split\"]", "dropped = []");
    assert!(matches!(
        Binding::from_toml_str(&t, "t").unwrap().resolve(&glove, &hand),
        Err(IntentError::Binding { .. })
    ));
    // Gains and joints of different lengths.
    let t = DEXMO_TO_ALLEGRO_TOML.replace("gain = [1.0, 0.8, 0.6]", "gain = [1.0, 0.8]");
    assert!(Binding::from_toml_str(&t, "t").unwrap().resolve(&glove, &hand).is_err());
}
