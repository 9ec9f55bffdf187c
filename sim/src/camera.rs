//! The overhead camera and an OpenPose-like pose estimator: a pinhole camera above
//! and behind the partner projects the partner's BODY_25 upper-body keypoints to
//! pixels, with pixel noise, dropped keypoints reported as (0, 0, confidence 0) and
//! occasional left/right swaps. Distance to the robot is only implicit, through the
//! vertical image position.
//!
//! Camera frame (OpenCV): x right, y down, z along the optical axis;
//! u = fx·x/z + cx, v = fy·y/z + cy.

use nalgebra::{Matrix3, Point3, Vector3};
use rand::RngExt;
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;
use serde::{Deserialize, Serialize};

use crate::partner::KEYPOINT_COUNT;
use crate::partner::spec::check_range;
use crate::{Error, Result};

/// BODY_25 indices of the 8 keypoints, in order.
pub const BODY25_INDICES: [usize; KEYPOINT_COUNT] = [1, 2, 3, 4, 5, 6, 7, 8];
/// Number of pose DoFs (x and y per keypoint).
pub const POSE_DOFS: usize = 2 * KEYPOINT_COUNT;
/// Names of the pose DoFs, in [`to_dofs`] order.
pub const POSE_DOF_NAMES: [&str; POSE_DOFS] = [
    "neck_x",
    "neck_y",
    "right_shoulder_x",
    "right_shoulder_y",
    "right_elbow_x",
    "right_elbow_y",
    "right_wrist_x",
    "right_wrist_y",
    "left_shoulder_x",
    "left_shoulder_y",
    "left_elbow_x",
    "left_elbow_y",
    "left_wrist_x",
    "left_wrist_y",
    "mid_hip_x",
    "mid_hip_y",
];

/// Pairs of keypoint slots exchanged by a left/right swap (shoulder, elbow, wrist).
const SWAP_PAIRS: [(usize, usize); 3] = [(1, 4), (2, 5), (3, 6)];

/// One detected keypoint, as OpenPose reports it: pixels and a confidence in (0, 1];
/// a missed keypoint is (0, 0, 0).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Keypoint {
    pub x_px: f64,
    pub y_px: f64,
    pub confidence: f64,
}

impl Keypoint {
    /// A missed keypoint.
    pub const MISSING: Keypoint = Keypoint {
        x_px: 0.0,
        y_px: 0.0,
        confidence: 0.0,
    };

    /// Whether this keypoint was detected.
    pub fn detected(&self) -> bool {
        self.confidence > 0.0
    }
}

/// Camera intrinsics, pose and detector noise.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CameraConfig {
    /// Image width (px), 16–10000.
    pub width_px: u32,
    /// Image height (px), 16–10000.
    pub height_px: u32,
    /// Focal length along x (px), > 0.
    pub fx_px: f64,
    /// Focal length along y (px), > 0.
    pub fy_px: f64,
    /// Principal point x (px), inside the image.
    pub cx_px: f64,
    /// Principal point y (px), inside the image.
    pub cy_px: f64,
    /// Camera centre in the world (m).
    pub position_m: [f64; 3],
    /// Point the optical axis passes through (m).
    pub look_at_m: [f64; 3],
    /// Frame rate (Hz); the caller observes at this rate (1–1000).
    pub rate_hz: f64,
    /// Standard deviation of the Gaussian pixel noise per coordinate (px), 0–50.
    pub pixel_noise_px: f64,
    /// Probability that a visible keypoint is missed, per keypoint and frame (0–1).
    pub drop_probability: f64,
    /// Probability that a frame's left and right arm keypoints are exchanged (0–1).
    pub swap_probability: f64,
    /// Confidence of detected keypoints is uniform in [min, max] (0 < min ≤ max ≤ 1).
    pub confidence_min: f64,
    pub confidence_max: f64,
}

impl Default for CameraConfig {
    /// A 1280×720 wide-angle camera 2.6 m up, 3.2 m in front of the robot (behind a
    /// partner who starts at 2 m), looking at the robot's chest: the whole upper body
    /// of a partner at the start stays in the image.
    fn default() -> Self {
        Self {
            width_px: 1280,
            height_px: 720,
            fx_px: 480.0,
            fy_px: 480.0,
            cx_px: 640.0,
            cy_px: 360.0,
            position_m: [3.2, 0.0, 2.6],
            look_at_m: [0.0, 0.0, 1.3],
            rate_hz: 30.0,
            pixel_noise_px: 2.0,
            drop_probability: 0.02,
            swap_probability: 0.01,
            confidence_min: 0.5,
            confidence_max: 0.95,
        }
    }
}

impl CameraConfig {
    /// Checks every field; errors name it.
    pub fn validate(&self) -> Result<()> {
        check_range("camera.width_px", self.width_px as f64, 16.0, 10000.0, "px")?;
        check_range(
            "camera.height_px",
            self.height_px as f64,
            16.0,
            10000.0,
            "px",
        )?;
        check_range("camera.fx_px", self.fx_px, 1e-3, 1e6, "px")?;
        check_range("camera.fy_px", self.fy_px, 1e-3, 1e6, "px")?;
        check_range("camera.cx_px", self.cx_px, 0.0, self.width_px as f64, "px")?;
        check_range("camera.cy_px", self.cy_px, 0.0, self.height_px as f64, "px")?;
        for i in 0..3 {
            check_range(
                &format!("camera.position_m[{i}]"),
                self.position_m[i],
                -1e3,
                1e3,
                "m",
            )?;
            check_range(
                &format!("camera.look_at_m[{i}]"),
                self.look_at_m[i],
                -1e3,
                1e3,
                "m",
            )?;
        }
        check_range("camera.rate_hz", self.rate_hz, 1.0, 1000.0, "Hz")?;
        check_range(
            "camera.pixel_noise_px",
            self.pixel_noise_px,
            0.0,
            50.0,
            "px",
        )?;
        check_range(
            "camera.drop_probability",
            self.drop_probability,
            0.0,
            1.0,
            "",
        )?;
        check_range(
            "camera.swap_probability",
            self.swap_probability,
            0.0,
            1.0,
            "",
        )?;
        check_range("camera.confidence_min", self.confidence_min, 1e-6, 1.0, "")?;
        check_range(
            "camera.confidence_max",
            self.confidence_max,
            self.confidence_min,
            1.0,
            "",
        )?;
        let axis = Vector3::from(self.look_at_m) - Vector3::from(self.position_m);
        if axis.norm() < 1e-6 {
            return Err(Error::Invalid {
                field: "camera.look_at_m".into(),
                reason: "coincides with camera.position_m".into(),
            });
        }
        if axis.normalize().cross(&Vector3::z()).norm() < 1e-6 {
            return Err(Error::Invalid {
                field: "camera.look_at_m".into(),
                reason: "the optical axis is vertical; the image's up direction is undefined"
                    .into(),
            });
        }
        Ok(())
    }
}

/// A validated camera with its world-to-camera rotation.
#[derive(Debug, Clone, PartialEq)]
pub struct Camera {
    config: CameraConfig,
    /// Rows: camera x (right), y (down), z (forward) axes in world coordinates.
    world_to_cam: Matrix3<f64>,
    centre: Point3<f64>,
}

/// Nearest depth in front of the camera at which points are still projected (m).
const NEAR_M: f64 = 0.05;

impl Camera {
    /// Validates `config` and builds the camera (image up = world +z).
    pub fn new(config: &CameraConfig) -> Result<Camera> {
        config.validate()?;
        let centre = Point3::from(config.position_m);
        let forward = (Point3::from(config.look_at_m) - centre).normalize();
        let right = forward.cross(&Vector3::z()).normalize();
        let down = forward.cross(&right);
        let world_to_cam =
            Matrix3::from_rows(&[right.transpose(), down.transpose(), forward.transpose()]);
        Ok(Camera {
            config: config.clone(),
            world_to_cam,
            centre,
        })
    }

    /// The configuration.
    pub fn config(&self) -> &CameraConfig {
        &self.config
    }

    /// A world point in camera coordinates (m).
    pub fn to_camera(&self, p: &Point3<f64>) -> Vector3<f64> {
        self.world_to_cam * (p - self.centre)
    }

    /// Noise-free pixel of a world point, or `None` if it is behind the camera or
    /// outside the image.
    pub fn project(&self, p: &Point3<f64>) -> Option<(f64, f64)> {
        let c = self.to_camera(p);
        if c.z.is_nan() || c.z <= NEAR_M {
            return None;
        }
        let u = self.config.fx_px * c.x / c.z + self.config.cx_px;
        let v = self.config.fy_px * c.y / c.z + self.config.cy_px;
        self.inside(u, v).then_some((u, v))
    }

    fn inside(&self, u: f64, v: f64) -> bool {
        u >= 0.0 && v >= 0.0 && u < self.config.width_px as f64 && v < self.config.height_px as f64
    }

    /// One frame of the pose estimator: projection, noise, misses, swaps. The RNG is
    /// the caller's (seed a stream per episode for reproducibility).
    pub fn observe(
        &self,
        keypoints_3d: &[Point3<f64>; KEYPOINT_COUNT],
        rng: &mut ChaCha8Rng,
    ) -> [Keypoint; KEYPOINT_COUNT] {
        let cfg = &self.config;
        let mut out = [Keypoint::MISSING; KEYPOINT_COUNT];
        for (slot, p) in out.iter_mut().zip(keypoints_3d) {
            // Draw every random number for every keypoint, so a miss never shifts
            // the stream of later frames.
            let nx: f64 = rng.sample(StandardNormal);
            let ny: f64 = rng.sample(StandardNormal);
            let dropped = rng.random_bool(cfg.drop_probability);
            let conf = cfg.confidence_min
                + (cfg.confidence_max - cfg.confidence_min) * rng.random::<f64>();
            let Some((u, v)) = self.project(p) else {
                continue;
            };
            let (u, v) = (u + cfg.pixel_noise_px * nx, v + cfg.pixel_noise_px * ny);
            if dropped || !self.inside(u, v) {
                continue;
            }
            *slot = Keypoint {
                x_px: u,
                y_px: v,
                confidence: conf,
            };
        }
        if rng.random_bool(cfg.swap_probability) {
            for (a, b) in SWAP_PAIRS {
                out.swap(a, b);
            }
        }
        out
    }
}

/// The 16 pose DoFs (x, y per keypoint, [`POSE_DOF_NAMES`] order); missed keypoints
/// stay (0, 0) as OpenPose writes them.
pub fn to_dofs(kps: &[Keypoint; KEYPOINT_COUNT]) -> [f64; POSE_DOFS] {
    let mut d = [0.0; POSE_DOFS];
    for (i, k) in kps.iter().enumerate() {
        d[2 * i] = k.x_px;
        d[2 * i + 1] = k.y_px;
    }
    d
}

/// Which of the 16 pose DoFs were detected (true) or missed (false).
pub fn dof_mask(kps: &[Keypoint; KEYPOINT_COUNT]) -> [bool; POSE_DOFS] {
    std::array::from_fn(|i| kps[i / 2].detected())
}
