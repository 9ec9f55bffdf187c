//! Calibration: every pad responds monotonically to the probe ladder, crosstalk small.

use robots::RobotModel;
use sim::calibration::{CalibrationConfig, calibrate};

#[test]
fn every_sensor_responds_monotonically_with_small_crosstalk() {
    let model = RobotModel::builtin().unwrap();
    let cfg = CalibrationConfig::default();
    let t0 = std::time::Instant::now();
    let report = calibrate(&model, &cfg).unwrap();
    println!("{}", report.to_markdown());
    println!("calibration took {:?}", t0.elapsed());
    assert_eq!(report.count, 61);
    assert_eq!(report.groups, 14);
    assert_eq!(report.sensors.len(), 61);
    assert!(report.dead.is_empty(), "dead: {:?}", report.dead);
    let gain = cfg.sensor.gain_n_per_count;
    for s in &report.sensors {
        assert!(s.monotonic, "{} not monotonic: {:?}", s.name, s.response);
        // The top rung reads the probe force's normal share through the gain (lag
        // settled, within 5 %); the arm yields little (the hand pads turn most, 2.8°
        // at 40 N).
        let top = s.response.last().unwrap();
        assert!(
            top.tilt_deg < 30.0,
            "{}: turned {:.1}°",
            s.name,
            top.tilt_deg
        );
        let want = top.force_n * top.tilt_deg.to_radians().cos() / gain;
        assert!(
            (top.raw - want).abs() < 0.05 * want,
            "{}: {} counts vs {want}",
            s.name,
            top.raw
        );
    }
    assert!(
        report.crosstalk_max < 0.05,
        "crosstalk {}",
        report.crosstalk_max
    );
    let json = report.to_json().unwrap();
    let back: sim::calibration::CalibrationReport = serde_json::from_str(&json).unwrap();
    assert_eq!(back.count, 61);
}
