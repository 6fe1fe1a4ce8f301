//! Surface textures from scene files: a `synth` texture with `surface = "NAME"` is synthesized
//! into the named mesh's atlas, the shape is rendered with that atlas, every texture filter
//! reads it alike (gutters keep mipmapped filters from reading background at chart borders),
//! and bad references are one-line errors at their key.

mod common;
use common::*;

const ROOT: &str = env!("CARGO_MANIFEST_DIR");

fn bunny_scene(filter: &str, extra: &str) -> String {
    format!(
        r#"
[film]
width = 48
height = 36
spp = 1
sampler = "center"
pixel_filter = "box"

[camera]
eye = [0.0, 0.75, 2.6]
target = [0.0, 0.7, 0.0]
fov = 40.0

[integrator]
type = "direct"

[textures.bricks]
type = "synth"
surface = "bunny"
exemplar = "{ROOT}/scenes/textures/bricks_color.png"
resolution = [256, 256]
texel_size = 0.06
filter = "{filter}"
{extra}

[materials.bunny]
type = "diffuse"
albedo = "bricks"

[[shapes]]
type = "obj"
name = "bunny"
path = "{ROOT}/scenes/atlas/bunny.obj"
material = "bunny"
transform = {{ scale = 0.15 }}

[[lights]]
type = "directional"
direction = [0.0, -0.3, -1.0]
irradiance = [3.0, 3.0, 3.0]
"#
    )
}

#[test]
fn every_filter_reads_the_surface_texture_alike() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("bunny.toml");
    let mut means = Vec::new();
    for filter in [
        "point",
        "bilinear",
        "trilinear",
        "ripmap",
        "aniso",
        "ewa",
        "stochastic",
        "area",
    ] {
        std::fs::write(&path, bunny_scene(filter, "")).unwrap();
        let out = render_file(&path);
        // The bunny's body, which fills the middle of the frame.
        let m = mean_rgb(&out, 15, 33, 15, 30);
        eprintln!("{filter}: {m:?}");
        means.push((filter, m));
    }
    let (_, base) = means[1];
    // Bricks: red above green above blue, and the albedo of a texture, not of the background.
    assert!(
        base[0] > base[1] && base[1] > base[2] && base[0] > 0.15,
        "{base:?}"
    );
    for (filter, m) in &means {
        for c in 0..3 {
            let rel = (m[c] - base[c]).abs() / base[c];
            assert!(
                rel < 0.04,
                "{filter} channel {c}: {m:?} vs bilinear {base:?}"
            );
        }
    }
    // A minified texture: the mipmapping filters read coarser levels than bilinear does.
    let trilinear = means[2].1;
    assert!(
        (trilinear[0] - base[0]).abs() > 1e-4,
        "{trilinear:?} {base:?}"
    );
    // One synthesis, cached: the filter is not part of the texture.
    let cached = std::fs::read_dir(dir.path().join(".weft-cache"))
        .unwrap()
        .count();
    assert_eq!(cached, 1);
}

#[test]
fn bad_surface_references_are_errors_at_their_key() {
    let dir = tempfile::tempdir().unwrap();
    let scene = dir.path().join("bad.toml");
    let out = dir.path().join("out.exr");
    let base = bunny_scene("bilinear", "");
    for (from, to, want) in [
        (
            "surface = \"bunny\"",
            "surface = \"dragon\"",
            "no shape is named `dragon`",
        ),
        (
            "resolution = [256, 256]",
            "resolution = [256, 128]",
            "an atlas is square",
        ),
        (
            "surface = \"bunny\"",
            "surface = \"bunny\"\nmethod = \"quilt\"",
            "unknown surface synthesis method `quilt`",
        ),
        (
            "texel_size = 0.06",
            "texel_size = 0.06\nmax_seam = -1.0",
            "max_seam -1 ≥ 0",
        ),
    ] {
        std::fs::write(&scene, base.replacen(from, to, 1)).unwrap();
        let e = expect_one_line_failure(&["render", s(&scene), "-o", s(&out)], &out);
        assert!(e.contains(want) && e.contains("bad.toml:"), "{e}");
    }
    // Naming a quad, and two shapes of one name.
    let quad = base.replace(
        "[[shapes]]\ntype = \"obj\"",
        "[[shapes]]\ntype = \"quad\"\nname = \"bunny\"\n\n[[shapes]]\ntype = \"obj\"",
    );
    std::fs::write(&scene, &quad).unwrap();
    let e = expect_one_line_failure(&["render", s(&scene), "-o", s(&out)], &out);
    assert!(e.contains("two shapes are named `bunny`"), "{e}");
    let quad_only = base
        .replace("type = \"obj\"", "type = \"quad\"")
        .replace(&format!("path = \"{ROOT}/scenes/atlas/bunny.obj\"\n"), "");
    std::fs::write(&scene, &quad_only).unwrap();
    let e = expect_one_line_failure(&["render", s(&scene), "-o", s(&out)], &out);
    assert!(e.contains("shape `bunny` is a quad"), "{e}");
}
