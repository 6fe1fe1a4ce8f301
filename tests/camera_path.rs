//! Camera paths end to end: `[[camera.keys]]` in a scene, `weft render --frame/--frames`
//! writing numbered files that are bit-identical whatever the thread count, and `weft filters`
//! measuring flicker along a path and along the built-in pan and orbit.

mod common;
use common::{expect_one_line_failure, run_weft, s, scene_file};

const FILM: &str = "[film]\nwidth = 48\nheight = 32\nspp = 4\n";
const WORLD: &str = r#"
[integrator]
type = "albedo"

[textures.checker]
path = "CHECKER"
filter = "ewa"

[materials.floor]
type = "diffuse"
albedo = "checker"

[[shapes]]
type = "obj"
path = "FLOOR"
material = "floor"
"#;

fn world() -> String {
    let root = env!("CARGO_MANIFEST_DIR");
    WORLD
        .replace("CHECKER", &format!("{root}/scenes/checker.png"))
        .replace("FLOOR", &format!("{root}/scenes/filters/floor.obj"))
}

/// A path of three keys at 4 fps (frames 0..8), the middle one with its own fov.
fn path_scene() -> String {
    format!(
        r#"{FILM}
[camera]
fov = 60.0
fps = 4.0
interpolation = "catmull-rom"

[[camera.keys]]
time = 0.0
eye = [0.0, 0.4, 0.0]
target = [0.0, 0.0, -6.0]

[[camera.keys]]
time = 1.0
eye = [0.5, 0.6, -1.0]
target = [2.0, 0.0, -6.5]
fov = 45.0

[[camera.keys]]
time = 2.0
eye = [1.5, 1.0, -2.5]
target = [4.0, 0.0, -6.0]
{}"#,
        world()
    )
}

fn exr_pixels(p: &std::path::Path) -> Vec<f32> {
    let (_, _, px) = weft_render::io::exr::read_rgb_exr(p).unwrap();
    px
}

#[test]
fn frames_are_numbered_keyed_and_the_same_whatever_the_thread_count() {
    let (dir, scene) = scene_file("path.toml", &path_scene());
    let out = |name: &str| dir.path().join(name);
    for threads in ["1", "2"] {
        let pattern = out(&format!("t{threads}_##.exr"));
        let (code, _, err) = run_weft(&[
            "render",
            s(&scene),
            "--frames",
            "0..8",
            "-o",
            s(&pattern),
            "--threads",
            threads,
            "-q",
        ]);
        assert_eq!(code, 0, "{err}");
    }
    for n in 0..=8 {
        let (a, b) = (
            out(&format!("t1_{n:02}.exr")),
            out(&format!("t2_{n:02}.exr")),
        );
        assert_eq!(
            std::fs::read(&a).unwrap(),
            std::fs::read(&b).unwrap(),
            "frame {n}"
        );
    }
    // Consecutive frames differ: the camera moves.
    assert_ne!(exr_pixels(&out("t1_03.exr")), exr_pixels(&out("t1_04.exr")));
    // Frame 4 is t = 1 s, the middle key: the same image as a still camera placed there.
    let still = format!(
        "{FILM}\n[camera]\neye = [0.5, 0.6, -1.0]\ntarget = [2.0, 0.0, -6.5]\nfov = 45.0\n{}",
        world()
    );
    let (d2, still_scene) = scene_file("still.toml", &still);
    let still_out = d2.path().join("still.exr");
    let (code, _, err) = run_weft(&["render", s(&still_scene), "-o", s(&still_out), "-q"]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(exr_pixels(&still_out), exr_pixels(&out("t1_04.exr")));
    // A plain name gets _NNNN; the header says which frame and time.
    let plain = out("plain.exr");
    let (code, _, err) = run_weft(&["render", s(&scene), "--frame", "6", "-o", s(&plain), "-q"]);
    assert_eq!(code, 0, "{err}");
    let meta = weft_render::io::read_exr_metadata(&out("plain_0006.exr")).unwrap();
    let get = |k: &str| meta.iter().find(|(m, _)| m == k).map(|(_, v)| v.clone());
    assert_eq!(get("frame").as_deref(), Some("6"));
    assert_eq!(get("time").as_deref(), Some("1.5"));
    // Without --frame the path's first frame renders, with a note saying so.
    let first = out("first.exr");
    let (code, _, err) = run_weft(&["render", s(&scene), "-o", s(&first)]);
    assert_eq!(code, 0, "{err}");
    assert!(err.contains("first frame (0)"), "{err}");
    assert_eq!(exr_pixels(&first), exr_pixels(&out("t1_00.exr")));
}

#[test]
fn bad_frames_and_paths_fail_in_one_line() {
    let (dir, scene) = scene_file("path.toml", &path_scene());
    let out = dir.path().join("out.exr");
    let e = expect_one_line_failure(&["render", s(&scene), "--frame", "9", "-o", s(&out)], &out);
    assert!(
        e.contains("frame 9 is outside the camera path's frames 0..8"),
        "{e}"
    );
    let still = concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/default.toml");
    let e = expect_one_line_failure(&["render", still, "--frames", "all", "-o", s(&out)], &out);
    assert!(e.contains("no camera path"), "{e}");
    let e = expect_one_line_failure(
        &["render", s(&scene), "--frames", "3..1", "-o", s(&out)],
        &out,
    );
    assert!(e.contains("after the last"), "{e}");
    for (bad, want) in [
        (
            "interpolation = \"catmull-rom\"",
            "unknown interpolation `spline`",
        ),
        ("time = 1.0", "times must increase"),
        ("fps = 4.0", "fps must be a positive number"),
    ] {
        let broken = path_scene().replacen(
            bad,
            match bad {
                "interpolation = \"catmull-rom\"" => "interpolation = \"spline\"",
                "time = 1.0" => "time = 0.0",
                _ => "fps = -1.0",
            },
            1,
        );
        let (_d, p) = scene_file("bad.toml", &broken);
        let e = expect_one_line_failure(&["render", s(&p), "-o", s(&out)], &out);
        assert!(e.contains(want), "{bad}: {e}");
    }
}

/// Flicker along the scene's path and along the built-in pan and orbit: one figure per frame
/// pair, animated frames beside the report, and EWA flickering less than bilinear level 0.
#[test]
fn filters_measure_flicker_along_any_camera_move() {
    let (dir, scene) = scene_file("path.toml", &path_scene());
    for motion in ["path", "pan", "orbit"] {
        let rep = dir.path().join(motion);
        let (code, _, err) = run_weft(&[
            "filters",
            s(&scene),
            "--out",
            s(&rep),
            "--filters",
            "bilinear,ewa",
            "--sampler",
            "center",
            "--gt-spp",
            "64",
            "--frames",
            "4",
            "--motion",
            motion,
        ]);
        assert_eq!(code, 0, "{motion}: {err}");
        let json: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(rep.join("report.json")).unwrap())
                .unwrap();
        assert_eq!(json["motion"], motion);
        let flicker = |f: &str| -> (f64, Vec<f64>) {
            let r = json["results"]
                .as_array()
                .unwrap()
                .iter()
                .find(|r| r["filter"] == f)
                .unwrap();
            let per: Vec<f64> = r["flicker_per_frame"]
                .as_array()
                .unwrap()
                .iter()
                .map(|v| v.as_f64().unwrap())
                .collect();
            (r["flicker"].as_f64().unwrap(), per)
        };
        let (ewa, per) = flicker("ewa");
        let (bilinear, _) = flicker("bilinear");
        assert_eq!(per.len(), 3, "{motion}: one figure per frame pair");
        let mean = per.iter().sum::<f64>() / 3.0;
        assert!(
            (mean - ewa).abs() < 1e-9 * ewa.max(1.0),
            "{motion}: {mean} vs {ewa}"
        );
        assert!(
            ewa > 0.0 && ewa < 0.7 * bilinear,
            "{motion}: ewa {ewa}, bilinear {bilinear}"
        );
        for gif in [
            "ground_truth_frames.gif",
            "ewa_center_frames.gif",
            "bilinear_center_frames.gif",
        ] {
            let img = image::open(rep.join(gif)).unwrap_or_else(|e| panic!("{gif}: {e}"));
            assert_eq!((img.width(), img.height()), (48, 32));
        }
        let html = std::fs::read_to_string(rep.join("report.html")).unwrap();
        assert!(
            html.contains("ewa_center_frames.gif")
                && html.contains("|Δt(filter) − Δt(ground truth)|")
        );
    }
}
