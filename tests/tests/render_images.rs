//! Rendering a short synthetic recording (built-in model FK + a scripted capsule
//! partner): image sizes, content, the pad overlay read back from pixels, the
//! projections, and the `hugbench render` command's files.

use benchmarks::render::overlay::{is_idle_colour, is_loaded_colour};
use benchmarks::render::scene::{PARTNER_FILL, ROBOT_FILL, pad_centre};
use benchmarks::render::synthetic::synthetic_hug;
use benchmarks::render::{BACKGROUND, Image, RenderOptions, Renderer, View};
use robots::RobotModel;
use sim::record::Recording;

const VIEWS: [View; 4] = [View::Top, View::Side, View::Front, View::Camera];

fn recording(seconds: f64) -> Recording {
    synthetic_hug(&RobotModel::builtin().unwrap(), seconds).unwrap()
}

fn count(img: &Image, rows: u32, pred: impl Fn([u8; 3]) -> bool) -> usize {
    (0..rows)
        .flat_map(|y| (0..img.width).map(move |x| (x, y)))
        .filter(|&(x, y)| pred(img.pixel(x, y).unwrap()))
        .count()
}

fn sensor(rec: &Recording, prefix: &str) -> usize {
    rec.header
        .robot
        .sensors
        .iter()
        .position(|s| s.name.starts_with(prefix))
        .unwrap()
}

#[test]
fn every_view_has_the_expected_size_and_draws_both_bodies() {
    let rec = recording(2.0);
    let mid = rec.frames.len() / 2;
    for view in VIEWS {
        let r = Renderer::new(&rec, view, &RenderOptions::default()).unwrap();
        let img = r.render(mid).unwrap();
        // 640 wide; scene 0.68 × width (orthographic) or the camera's 16:9; 45 px caption.
        let scene_h = if view == View::Camera { 360 } else { 435 };
        assert_eq!((img.width, img.height), (640, scene_h + 45), "{view:?}");
        assert_eq!(img.rgb.len(), 3 * 640 * (scene_h + 45) as usize);
        let total = (640 * scene_h) as usize;
        let not_bg = count(&img, scene_h, |p| p != BACKGROUND);
        assert!(
            not_bg > total / 20,
            "{view:?}: only {not_bg} of {total} scene pixels drawn"
        );
        let robot = count(&img, scene_h, |p| {
            p == [ROBOT_FILL.0, ROBOT_FILL.1, ROBOT_FILL.2]
        });
        let partner = count(&img, scene_h, |p| {
            p == [PARTNER_FILL.0, PARTNER_FILL.1, PARTNER_FILL.2]
        });
        assert!(
            robot > 200 && partner > 100,
            "{view:?}: robot {robot} px, partner {partner} px"
        );
        // Caption band: dark text on white.
        let caption_dark = (scene_h..img.height)
            .flat_map(|y| (0..img.width).map(move |x| (x, y)))
            .filter(|&(x, y)| img.pixel(x, y).unwrap().iter().all(|c| *c < 100))
            .count();
        assert!(
            caption_dark > 200,
            "{view:?}: caption has {caption_dark} dark pixels"
        );
    }
}

#[test]
fn a_loaded_pad_is_drawn_loaded_and_an_idle_pad_idle() {
    let mut rec = recording(2.0);
    // First frame: the partner is 2 m away; clear every reading, then load one pad.
    for f in &mut rec.frames {
        f.sensors_raw.iter_mut().for_each(|r| *r = 0);
    }
    let hand = sensor(&rec, "left_hand");
    // An idle pad facing the viewer (pads farther back may sit under nearer ones).
    let (back_pad, chest_pad) = (sensor(&rec, "back"), sensor(&rec, "chest"));
    let idle_for = |view: View| match view {
        View::Top | View::Side => back_pad,
        View::Front | View::Camera => chest_pad,
    };
    for view in VIEWS {
        let back = idle_for(view);
        for raw in [3u8, 60, 200] {
            rec.frames[0].sensors_raw[hand] = raw;
            let r = Renderer::new(&rec, view, &RenderOptions::default()).unwrap();
            let img = r.render(0).unwrap();
            let at = |s: usize| {
                let (x, y) = r.pad_pixel(0, s).unwrap();
                img.pixel(x.round() as u32, y.round() as u32).unwrap()
            };
            assert!(
                is_loaded_colour(at(hand)),
                "{view:?} raw {raw}: loaded pad pixel {:?}",
                at(hand)
            );
            assert!(
                is_idle_colour(at(back)),
                "{view:?}: idle pad pixel {:?}",
                at(back)
            );
        }
        // The same pad unloaded is not drawn in the loaded range.
        rec.frames[0].sensors_raw[hand] = 0;
        let r = Renderer::new(&rec, view, &RenderOptions::default()).unwrap();
        let img = r.render(0).unwrap();
        let (x, y) = r.pad_pixel(0, hand).unwrap();
        let p = img.pixel(x.round() as u32, y.round() as u32).unwrap();
        assert!(
            !is_loaded_colour(p) && is_idle_colour(p),
            "{view:?}: unloaded pad pixel {p:?}"
        );
        // And nothing anywhere is in the loaded range.
        assert_eq!(
            count(&img, r.viewport().height, is_loaded_colour),
            0,
            "{view:?}"
        );
    }
}

#[test]
fn a_harder_press_draws_a_larger_sphere() {
    let mut rec = recording(1.0);
    let hand = sensor(&rec, "right_hand");
    let mut areas = Vec::new();
    for raw in [10u8, 60, 128] {
        for f in &mut rec.frames {
            f.sensors_raw.iter_mut().for_each(|r| *r = 0);
        }
        rec.frames[0].sensors_raw[hand] = raw;
        let r = Renderer::new(&rec, View::Front, &RenderOptions::default()).unwrap();
        let img = r.render(0).unwrap();
        areas.push(count(&img, r.viewport().height, is_loaded_colour));
    }
    assert!(
        areas[0] > 0 && areas[0] < areas[1] && areas[1] < areas[2],
        "{areas:?}"
    );
}

#[test]
fn orthographic_views_project_along_their_axes_and_the_camera_like_the_estimator() {
    let rec = recording(1.0);
    let (a, b) = (
        pad_centre(&rec, 0, 0).unwrap(),
        pad_centre(&rec, 0, 40).unwrap(),
    );
    let d = b - a;
    for (view, right, up) in [(View::Top, 0, 1), (View::Side, 0, 2), (View::Front, 1, 2)] {
        let r = Renderer::new(&rec, view, &RenderOptions::default()).unwrap();
        let vp = r.viewport();
        let (pa, pb) = (vp.project(&a).unwrap(), vp.project(&b).unwrap());
        let s = vp.px_per_m(&a);
        assert!((pb.0 - pa.0 - s * d[right]).abs() < 1e-9, "{view:?} x");
        assert!(
            (pb.1 - pa.1 + s * d[up]).abs() < 1e-9,
            "{view:?} y (image y points down)"
        );
    }
    let r = Renderer::new(&rec, View::Camera, &RenderOptions::default()).unwrap();
    let vp = r.viewport();
    let camera = sim::camera::Camera::new(&rec.header.camera.to_config()).unwrap();
    for p in [a, b] {
        let (u, v) = camera.project(&p).expect("pad inside the camera image");
        let want = vp.from_camera_px(u, v).unwrap();
        let got = vp.project(&p).unwrap();
        assert!((want.0 - got.0).abs() < 1e-9 && (want.1 - got.1).abs() < 1e-9);
    }
    // The keypoints of the synthetic recording are the estimator's projection of the
    // partner; they must land inside the cropped view.
    let f = rec.frames.len() - 1;
    for k in &rec.frames[f].keypoints {
        let (x, y) = vp.from_camera_px(k[0] as f64, k[1] as f64).unwrap();
        assert!(
            k[2] > 0.0 && x >= 0.0 && y >= 0.0 && x < vp.width as f64 && y < vp.height as f64,
            "{k:?}"
        );
    }
}

fn png_size(path: &std::path::Path) -> (u32, u32) {
    let b = std::fs::read(path).unwrap();
    assert_eq!(&b[..8], b"\x89PNG\r\n\x1a\n", "{}", path.display());
    let be = |i: usize| u32::from_be_bytes([b[i], b[i + 1], b[i + 2], b[i + 3]]);
    (be(16), be(20))
}

#[test]
fn the_render_command_writes_snapshots_a_strip_and_a_gif() {
    let dir = tempfile::tempdir().unwrap();
    let rec = recording(3.0);
    let file = dir.path().join("episode.jsonl");
    rec.write(&file).unwrap();
    let out = dir.path().join("out");
    let s = |p: &std::path::Path| p.to_str().unwrap().to_string();
    benchmarks::cli::run_args([
        "hugbench",
        "-q",
        "render",
        "--episode",
        &s(&file),
        "--out",
        &s(&out),
        "--view",
        "side",
        "--gif",
    ])
    .unwrap();
    let mut pngs: Vec<_> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .filter(|n| n.starts_with("side_") && n.ends_with(".png"))
        .collect();
    pngs.sort();
    // Five evenly spaced: centres of five equal parts of 0–3 s.
    assert_eq!(
        pngs,
        [
            "side_0.30s.png",
            "side_0.90s.png",
            "side_1.50s.png",
            "side_2.10s.png",
            "side_2.70s.png"
        ]
    );
    for p in &pngs {
        assert_eq!(png_size(&out.join(p)), (640, 480));
    }
    assert_eq!(
        png_size(&out.join("strip_side.png")),
        (5 * 400 + 4 * 4, 272 + 28)
    );
    let gif = std::fs::read(out.join("episode_side.gif")).unwrap();
    assert_eq!(&gif[..6], b"GIF89a");
    assert_eq!(u16::from_le_bytes([gif[6], gif[7]]), 480);
    // Explicit times; one outside the episode is refused with its value named.
    let out2 = dir.path().join("out2");
    benchmarks::cli::run_args([
        "hugbench",
        "-q",
        "render",
        "--episode",
        &s(&file),
        "--out",
        &s(&out2),
        "--view",
        "camera",
        "--times",
        "0.5,1.25",
    ])
    .unwrap();
    assert!(out2.join("camera_0.50s.png").is_file() && out2.join("camera_1.23s.png").is_file());
    let e = benchmarks::cli::run_args([
        "hugbench",
        "render",
        "--episode",
        &s(&file),
        "--out",
        &s(&out2),
        "--times",
        "9",
    ])
    .unwrap_err();
    assert!(
        format!("{e:#}").contains("9 s is outside the episode"),
        "{e:#}"
    );
}

#[test]
fn gif_keeps_every_third_frame_and_stays_small() {
    let dir = tempfile::tempdir().unwrap();
    let rec = recording(4.0);
    let path = dir.path().join("hug.gif");
    let opts = benchmarks::render::GifOptions::default();
    let s = benchmarks::render::write_gif(&rec, View::Top, &path, &opts).unwrap();
    assert_eq!(s.frame_skip, 3);
    assert_eq!(s.frames, rec.frames.len().div_ceil(3));
    assert_eq!(std::fs::metadata(&path).unwrap().len(), s.bytes);
    assert!(
        s.bytes < 40_000 * s.frames as u64,
        "{} bytes for {} frames",
        s.bytes,
        s.frames
    );
}

#[test]
fn the_snapshot_strip_for_reports() {
    let dir = tempfile::tempdir().unwrap();
    let rec = recording(2.0);
    let p = dir.path().join("strip.png");
    benchmarks::render::write_snapshot_strip(&rec, View::Top, &p).unwrap();
    assert_eq!(png_size(&p), (5 * 400 + 4 * 4, 272 + 28));
}
