//! Camera: pinhole projection against hand-computed cases, miss/swap/noise
//! statistics, the OpenPose DoF layout, and the default view of a partner.

use nalgebra::Point3;
use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::SeedableRng;
use sim::camera::*;
use sim::partner::*;

fn level_camera() -> CameraConfig {
    // Optical axis horizontal along −x from (3, 0, 1): image right = +y, down = −z.
    CameraConfig {
        width_px: 1280,
        height_px: 720,
        fx_px: 500.0,
        fy_px: 400.0,
        cx_px: 640.0,
        cy_px: 360.0,
        position_m: [3.0, 0.0, 1.0],
        look_at_m: [0.0, 0.0, 1.0],
        pixel_noise_px: 0.0,
        drop_probability: 0.0,
        swap_probability: 0.0,
        ..CameraConfig::default()
    }
}

fn points() -> [Point3<f64>; KEYPOINT_COUNT] {
    std::array::from_fn(|i| Point3::new(1.0, -0.3 + 0.08 * i as f64, 1.0 + 0.05 * i as f64))
}

#[test]
fn projects_like_a_hand_computed_pinhole() {
    let cam = Camera::new(&level_camera()).expect("camera");
    // Depth 2 m; 0.5 m right, 0.25 m up → u = 500·0.25 + 640, v = 400·(−0.125) + 360.
    let (u, v) = cam.project(&Point3::new(1.0, 0.5, 1.25)).expect("visible");
    assert!(
        (u - 765.0).abs() < 1e-9 && (v - 310.0).abs() < 1e-9,
        "({u}, {v})"
    );
    // On the optical axis: the principal point.
    let (u, v) = cam.project(&Point3::new(-5.0, 0.0, 1.0)).expect("visible");
    assert!((u - 640.0).abs() < 1e-9 && (v - 360.0).abs() < 1e-9);
    // Behind the camera, and outside the image.
    assert!(cam.project(&Point3::new(4.0, 0.0, 1.0)).is_none());
    assert!(cam.project(&Point3::new(1.0, 3.0, 1.0)).is_none());
    // A tilted camera: the point it looks at lands on the principal point.
    let tilted = Camera::new(&CameraConfig {
        pixel_noise_px: 0.0,
        ..CameraConfig::default()
    })
    .expect("cam");
    let (u, v) = tilted
        .project(&Point3::new(0.0, 0.0, 1.3))
        .expect("target visible");
    assert!((u - 640.0).abs() < 1e-9 && (v - 360.0).abs() < 1e-9);
}

#[test]
fn noise_free_observation_equals_projection_and_reports_confidence() {
    let cam = Camera::new(&level_camera()).expect("camera");
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let pts = points();
    let kps = cam.observe(&pts, &mut rng);
    for (k, p) in kps.iter().zip(&pts) {
        let (u, v) = cam.project(p).expect("visible");
        assert_eq!((k.x_px, k.y_px), (u, v));
        assert!(k.confidence >= 0.5 && k.confidence <= 0.95);
    }
    let dofs = to_dofs(&kps);
    assert_eq!(dofs[2], kps[1].x_px);
    assert_eq!(dofs[15], kps[7].y_px);
    assert!(dof_mask(&kps).iter().all(|&m| m));
    assert_eq!(POSE_DOF_NAMES[2], "right_shoulder_x");
    assert_eq!(BODY25_INDICES, [1, 2, 3, 4, 5, 6, 7, 8]);
    // A point behind the camera is dropped as OpenPose reports misses.
    let mut pts2 = pts;
    pts2[3] = Point3::new(5.0, 0.0, 1.0);
    let kps = cam.observe(&pts2, &mut rng);
    assert_eq!(kps[3], Keypoint::MISSING);
    let (d, m) = (to_dofs(&kps), dof_mask(&kps));
    assert_eq!((d[6], d[7], m[6], m[7]), (0.0, 0.0, false, false));
}

#[test]
fn drop_swap_and_noise_rates_match_the_config() {
    let cfg = CameraConfig {
        drop_probability: 0.1,
        swap_probability: 0.2,
        pixel_noise_px: 3.0,
        ..level_camera()
    };
    let cam = Camera::new(&cfg).expect("camera");
    let clean = Camera::new(&level_camera()).expect("clean");
    let pts = points();
    let truth: Vec<(f64, f64)> = pts
        .iter()
        .map(|p| clean.project(p).expect("visible"))
        .collect();
    let mut rng = ChaCha8Rng::seed_from_u64(99);
    let frames = 10_000;
    let (mut dropped, mut swapped, mut err_sq, mut n_err) = (0usize, 0usize, 0.0, 0usize);
    for _ in 0..frames {
        let kps = cam.observe(&pts, &mut rng);
        dropped += kps.iter().filter(|k| !k.detected()).count();
        // Decide the swap from the neck-independent slots: slot 1 near the truth of
        // slot 4 (and vice versa) means a swap; the points are 0.24 m apart, far
        // beyond the noise.
        let d =
            |k: &Keypoint, t: (f64, f64)| ((k.x_px - t.0).powi(2) + (k.y_px - t.1).powi(2)).sqrt();
        let witness = (1..4).find(|&i| kps[i].detected());
        if let Some(i) = witness {
            if d(&kps[i], truth[i + 3]) < d(&kps[i], truth[i]) {
                swapped += 1;
            }
        } else {
            // No detected right-arm slot this frame (rare): count as unswapped.
        }
        for i in [0usize, 7] {
            if kps[i].detected() {
                err_sq += (kps[i].x_px - truth[i].0).powi(2);
                n_err += 1;
            }
        }
    }
    let p_drop = dropped as f64 / (frames * KEYPOINT_COUNT) as f64;
    let se = (0.1f64 * 0.9 / (frames * KEYPOINT_COUNT) as f64).sqrt();
    assert!((p_drop - 0.1).abs() < 4.0 * se, "drop rate {p_drop}");
    let p_swap = swapped as f64 / frames as f64;
    // All three right-arm slots missing happens with p = 1e-3: a bias below 4 se.
    let se = (0.2f64 * 0.8 / frames as f64).sqrt();
    assert!((p_swap - 0.2).abs() < 4.0 * se, "swap rate {p_swap}");
    let sigma = (err_sq / n_err as f64).sqrt();
    assert!((sigma / 3.0 - 1.0).abs() < 0.05, "noise sd {sigma}");
}

#[test]
fn default_camera_sees_the_partner_and_distance_shows_as_height_in_the_image() {
    let cam = Camera::new(&CameraConfig {
        pixel_noise_px: 0.0,
        drop_probability: 0.0,
        swap_probability: 0.0,
        ..CameraConfig::default()
    })
    .expect("camera");
    let mut rng = ChaCha8Rng::seed_from_u64(4);
    let necks: Vec<f64> = [2.0, 1.2, 0.45]
        .iter()
        .map(|&x| {
            let mut world = rapier3d::prelude::PhysicsWorld::default();
            let spec = PartnerSpec::at_percentile(Sex::Male, 0.95).expect("spec");
            let p = Partner::spawn(
                &mut world,
                &spec,
                StartPose::facing_robot(x),
                &Trial {
                    behaviour: Behaviour::DoingNothing,
                    seed: 0,
                },
            )
            .expect("spawn");
            let kps = cam.observe(&p.keypoints_3d(&world), &mut rng);
            assert!(
                kps.iter().all(|k| k.detected()),
                "partner at x = {x} not fully in view: {kps:?}"
            );
            // Seen from behind: the partner's right shoulder is on the image's right.
            assert!(kps[1].x_px > kps[4].x_px);
            kps[0].y_px
        })
        .collect();
    assert!(
        necks[0] > necks[1] && necks[1] > necks[2],
        "neck rows {necks:?}"
    );
}

#[test]
fn config_validation_and_toml() {
    let good = CameraConfig::default();
    good.validate().expect("default valid");
    let text = toml::to_string(&good).expect("toml");
    let back: CameraConfig = toml::from_str(&text).expect("parse");
    assert_eq!(back, good);
    assert!(toml::from_str::<CameraConfig>("fx = 3.0").is_err());
    let field = |c: CameraConfig| match c.validate() {
        Err(sim::Error::Invalid { field, .. }) => field,
        other => format!("{other:?}"),
    };
    assert_eq!(
        field(CameraConfig {
            fx_px: f64::NAN,
            ..good.clone()
        }),
        "camera.fx_px"
    );
    assert_eq!(
        field(CameraConfig {
            drop_probability: 1.5,
            ..good.clone()
        }),
        "camera.drop_probability"
    );
    assert_eq!(
        field(CameraConfig {
            look_at_m: good.position_m,
            ..good.clone()
        }),
        "camera.look_at_m"
    );
    assert_eq!(
        field(CameraConfig {
            look_at_m: [3.2, 0.0, 0.0],
            ..good.clone()
        }),
        "camera.look_at_m"
    );
    assert!(
        Camera::new(&CameraConfig {
            confidence_min: 0.0,
            ..good
        })
        .is_err()
    );
}
