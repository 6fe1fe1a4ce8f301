//! The fuzz targets: one per reader of outside data, each with its seeds (the project's own
//! assets, or small files encoded from them) and the call that reads one input through the
//! same code path as `weft` does. A target answers `Ok` or a reader's error; anything else —
//! a panic, an abort, an allocation above the cap, a hang — is a failure.

use std::path::Path;
use weft_render::scene::{Overrides, Scene};

/// A reader under test.
pub struct Target {
    /// Name on the command line.
    pub name: &'static str,
    /// Extension the input file is given (readers pick formats by it).
    pub ext: &'static str,
    /// Whether text-level mutations apply.
    pub text: bool,
    /// Seconds per input rather than milliseconds (left out of `all`).
    pub slow: bool,
    /// What it reads, for `--help` and reports.
    pub about: &'static str,
    /// Seeds from the project's assets (`root` is the repository).
    pub seeds: fn(&Path) -> Vec<Vec<u8>>,
    /// Reads `file` (the input, already written into the work folder).
    pub run: fn(&Path) -> Result<(), String>,
    /// Repairs what a format checksums after mutation (PNG chunk CRCs), so that mutations
    /// reach the decoder instead of the checksum test.
    pub fixup: Option<fn(&mut [u8])>,
}

/// Every target.
pub const TARGETS: &[Target] = &[
    Target {
        name: "scene-toml",
        ext: "toml",
        text: true,
        slow: false,
        about: "weft TOML scenes, loaded, built and rendered at 4x4, 1 spp",
        seeds: toml_seeds,
        run: run_scene,
        fixup: None,
    },
    Target {
        name: "scene-synth",
        ext: "toml",
        text: true,
        slow: true,
        about:
            "weft TOML scenes that synthesize textures (slow: each new parameter set synthesizes)",
        seeds: synth_toml_seeds,
        run: run_scene,
        fixup: None,
    },
    Target {
        name: "manifest",
        ext: "toml",
        text: true,
        slow: false,
        about: "the reference manifest (reference/references.toml)",
        seeds: manifest_seeds,
        run: run_manifest,
        fixup: None,
    },
    Target {
        name: "obj",
        ext: "obj",
        text: true,
        slow: false,
        about: "Wavefront OBJ meshes (as scenes)",
        seeds: obj_seeds,
        run: run_scene,
        fixup: None,
    },
    Target {
        name: "mtl",
        ext: "mtl",
        text: true,
        slow: false,
        about: "MTL material libraries, through an OBJ that uses one",
        seeds: mtl_seeds,
        run: run_mtl,
        fixup: None,
    },
    Target {
        name: "gltf",
        ext: "gltf",
        text: true,
        slow: false,
        about: "glTF 2.0 JSON scenes (embedded buffer, external image)",
        seeds: gltf_seeds,
        run: run_scene,
        fixup: None,
    },
    Target {
        name: "glb",
        ext: "glb",
        text: false,
        slow: false,
        about: "binary glTF scenes",
        seeds: glb_seeds,
        run: run_scene,
        fixup: None,
    },
    Target {
        name: "png",
        ext: "png",
        text: false,
        slow: false,
        about: "PNG images, through the texture loader and the exemplar loader",
        seeds: png_seeds,
        run: run_image,
        fixup: Some(fix_png_crcs),
    },
    Target {
        name: "jpeg",
        ext: "jpg",
        text: false,
        slow: false,
        about: "JPEG images, through both loaders",
        seeds: jpeg_seeds,
        run: run_image,
        fixup: None,
    },
    Target {
        name: "tga",
        ext: "tga",
        text: false,
        slow: false,
        about: "TGA images, through the texture loader",
        seeds: tga_seeds,
        run: run_texture,
        fixup: None,
    },
    Target {
        name: "hdr",
        ext: "hdr",
        text: false,
        slow: false,
        about: "Radiance HDR images, through the texture loader",
        seeds: hdr_seeds,
        run: run_texture,
        fixup: None,
    },
    Target {
        name: "exr",
        ext: "exr",
        text: false,
        slow: false,
        about: "OpenEXR images, through both loaders and the comparison reader",
        seeds: exr_seeds,
        run: run_exr,
        fixup: None,
    },
    Target {
        name: "wvol",
        ext: "wvol",
        text: false,
        slow: false,
        about: "weft .wvol volumes",
        seeds: wvol_seeds,
        run: run_wvol,
        fixup: None,
    },
    Target {
        name: "btf",
        ext: "exr",
        text: false,
        slow: false,
        about: "weft BTF files (multi-part EXR), read and made renderable",
        seeds: btf_seeds,
        run: run_btf,
        fixup: None,
    },
    Target {
        name: "dfmf",
        ext: "btf",
        text: false,
        slow: false,
        about: "Bonn DFMF BTF files, imported and made renderable",
        seeds: dfmf_seeds,
        run: run_btf,
        fixup: None,
    },
    Target {
        name: "btf-tile",
        ext: "toml",
        text: true,
        slow: false,
        about: "BTF tile files, loaded and captured at 2x2 texels, 1 spp, coarse dome",
        seeds: tile_seeds,
        run: run_tile,
        fixup: None,
    },
    Target {
        name: "surface",
        ext: "obj",
        text: true,
        slow: false,
        about: "OBJ meshes as surfaces: atlas checked or generated, geometry image, graphcut on the surface, gutters, seams (64x64)",
        seeds: crate::surface::seeds,
        run: crate::surface::run,
        fixup: None,
    },
    Target {
        name: "field-keys",
        ext: "txt",
        text: true,
        slow: false,
        about: "orientation-field key files (FACE DX DY DZ) on the bunny",
        seeds: crate::surface::field_seeds,
        run: crate::surface::run_field,
        fixup: None,
    },
];

/// The target called `name`.
pub fn find(name: &str) -> Option<&'static Target> {
    TARGETS.iter().find(|t| t.name == name)
}

/// Fills the work folder with the assets the seeds refer to (the scene folder, with the
/// filter scenes' meshes and images also at its top, and the OBJ the `mtl` target loads).
pub fn prepare_workdir(root: &Path, work: &Path) -> std::io::Result<()> {
    let scenes = root.join("scenes");
    copy_tree(&scenes, work)?;
    for e in std::fs::read_dir(scenes.join("filters"))? {
        let p = e?.path();
        std::fs::copy(&p, work.join(p.file_name().unwrap_or_default()))?;
    }
    std::fs::write(
        work.join("uses_mtl.obj"),
        "mtllib input.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nusemtl a\nf 1/1 2/2 3/3\n",
    )
}

fn copy_tree(from: &Path, to: &Path) -> std::io::Result<()> {
    std::fs::create_dir_all(to)?;
    for e in std::fs::read_dir(from)? {
        let e = e?;
        let p = e.path();
        if e.file_type()?.is_dir() {
            copy_tree(&p, &to.join(e.file_name()))?;
        } else {
            std::fs::copy(&p, to.join(e.file_name()))?;
        }
    }
    Ok(())
}

fn files_with(dir: &Path, ext: &str) -> Vec<Vec<u8>> {
    let mut paths: Vec<_> = std::fs::read_dir(dir)
        .into_iter()
        .flatten()
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|e| e == ext))
        .collect();
    paths.sort();
    paths.iter().filter_map(|p| std::fs::read(p).ok()).collect()
}

fn all_toml(root: &Path) -> Vec<Vec<u8>> {
    let mut s = files_with(&root.join("scenes"), "toml");
    s.extend(files_with(&root.join("scenes/filters"), "toml"));
    s
}

/// Whether a scene synthesizes from an exemplar when it loads (seconds, not microseconds).
fn synthesizes(scene: &[u8]) -> bool {
    let t = String::from_utf8_lossy(scene);
    t.contains("\"synth\"") || t.contains("exemplar")
}

fn toml_seeds(root: &Path) -> Vec<Vec<u8>> {
    // Scenes with a BTF material load megabytes per input; the `btf` target reads BTFs.
    all_toml(root)
        .into_iter()
        .filter(|s| !synthesizes(s) && !String::from_utf8_lossy(s).contains("\"btf\""))
        .collect()
}

/// A small analytic BTF on the coarse dome: 2 × 2 texels, its value a function of the pair.
fn small_btf() -> weft_render::btf::Btf {
    use weft_render::btf::{Btf, BtfData, Dome};
    let dome = Dome::coarse();
    let v = dome.vectors();
    let n = v.len();
    let data = (0..4 * n * n)
        .flat_map(|i| {
            let (t, p) = (i / (n * n), i % (n * n));
            let (a, b) = (v[p / n], v[p % n]);
            let x = 0.1 + 0.05 * t as f32 + 0.3 * a.dot(b).max(0.0);
            [x * b.z, 0.8 * x * b.z, 0.5 * x * b.z]
        })
        .collect();
    Btf {
        views: dome.clone(),
        lights: dome,
        width: 2,
        height: 2,
        data: BtfData::Full(data),
        error: None,
    }
}

fn btf_seeds(_: &Path) -> Vec<Vec<u8>> {
    let b = small_btf();
    let Ok((c, _)) = b.compress(3, 1) else {
        return Vec::new();
    };
    [b, c]
        .iter()
        .filter_map(|b| weft_render::btf::file::encode(b).ok())
        .collect()
}

fn dfmf_seeds(_: &Path) -> Vec<Vec<u8>> {
    let b = small_btf();
    [(1, 4), (11, 2), (12, 4), (0, 2)]
        .into_iter()
        .filter_map(|(m, s)| weft_render::btf::dfmf::encode(&b, m, s, true).ok())
        .collect()
}

fn tile_seeds(root: &Path) -> Vec<Vec<u8>> {
    // The work folder holds scenes/btf/ as btf/; the seeds are written at its top.
    files_with(&root.join("scenes/btf"), "toml")
        .into_iter()
        .filter(|s| String::from_utf8_lossy(s).contains("[btf]"))
        .map(|s| {
            String::from_utf8_lossy(&s)
                .replace("path = \"", "path = \"btf/")
                .into_bytes()
        })
        .collect()
}

fn run_btf(file: &Path) -> Result<(), String> {
    let b = weft_render::btf::file::read_any(file).map_err(|e| e.to_string())?;
    if b.terms()
        .is_some_and(|k| k <= weft_render::btf::MAX_RENDER_TERMS)
    {
        let t = weft_render::btf::BtfTexture::new(
            &b,
            weft_render::texture::FilterKind::Ewa,
            16.0,
            Default::default(),
        )?;
        let s = t.lookup(
            glam::Vec2::new(0.3, 0.7),
            glam::Vec2::new(0.01, 0.0),
            glam::Vec2::new(0.0, 0.02),
            weft_render::texture::FilterKind::Ewa,
            glam::Vec4::splat(0.5),
            &mut Default::default(),
        );
        let v = t.eval(
            &s,
            glam::Vec3::new(0.3, 0.1, 0.9).normalize(),
            glam::Vec3::Z,
        );
        if !v.is_finite() {
            panic!("a BTF evaluation is not finite: {v}");
        }
    }
    Ok(())
}

fn run_tile(file: &Path) -> Result<(), String> {
    let tile = weft_render::scene::tile::load_tile(file).map_err(|e| e.to_string())?;
    let dome = weft_render::btf::Dome::coarse();
    let o = weft_render::capture::CaptureOptions {
        texels: tile.settings.texels.min(2),
        views: dome.clone(),
        lights: dome,
        spp: 1,
        max_depth: tile.settings.max_depth.clamp(1, 4),
        seed: 1,
        shared_paths: true,
        progress: None,
    };
    let (b, _) = weft_render::capture::capture(&tile, &o);
    b.validate()?;
    Ok(())
}

fn synth_toml_seeds(root: &Path) -> Vec<Vec<u8>> {
    all_toml(root)
        .into_iter()
        .filter(|s| synthesizes(s))
        .collect()
}

pub(crate) fn obj_seeds(root: &Path) -> Vec<Vec<u8>> {
    let mut s = files_with(&root.join("scenes"), "obj");
    s.extend(files_with(&root.join("scenes/filters"), "obj"));
    s
}

fn mtl_seeds(_: &Path) -> Vec<Vec<u8>> {
    vec![
        b"newmtl a\nKd 0.8 0.2 0.1\nKs 0.1 0.1 0.1\nNs 20\nmap_Kd checker.png\n".to_vec(),
        b"newmtl a\nKa 0 0 0\nKd 1 1 1\nKe 2 2 2\nd 1\nillum 2\nNi 1.5\n".to_vec(),
        b"newmtl b\nKd 0.5 0.5 0.5\nnewmtl a\nKd 0.1 0.9 0.1\nmap_Kd textures/brick.png\n".to_vec(),
    ]
}

fn gltf_seeds(root: &Path) -> Vec<Vec<u8>> {
    files_with(&root.join("scenes"), "gltf")
}

/// box.gltf as a GLB: its base64 buffer moved into the binary chunk.
fn glb_seeds(root: &Path) -> Vec<Vec<u8>> {
    let Ok(text) = std::fs::read(root.join("scenes/box.gltf")) else {
        return Vec::new();
    };
    let Ok(mut json) = serde_json::from_slice::<serde_json::Value>(&text) else {
        return Vec::new();
    };
    let uri = json["buffers"][0]["uri"].as_str().unwrap_or_default();
    let Some(b64) = uri.split("base64,").nth(1) else {
        return Vec::new();
    };
    let mut bin = base64::decode(b64).unwrap_or_default();
    while bin.len() % 4 != 0 {
        bin.push(0);
    }
    json["buffers"][0] = serde_json::json!({ "byteLength": bin.len() });
    let mut js = serde_json::to_vec(&json).unwrap_or_default();
    while js.len() % 4 != 0 {
        js.push(b' ');
    }
    let glb = gltf::binary::Glb {
        header: gltf::binary::Header {
            magic: *b"glTF",
            version: 2,
            length: 0,
        },
        json: js.into(),
        bin: Some(bin.into()),
    };
    glb.to_vec().map(|v| vec![v]).unwrap_or_default()
}

fn png_seeds(root: &Path) -> Vec<Vec<u8>> {
    let mut s = files_with(&root.join("scenes"), "png");
    // Small textures only: mutation time goes where headers and chunk structure are.
    s.retain(|b| b.len() < 64 << 10);
    s.push(encode(small_image(root), image::ImageFormat::Png));
    s
}

fn small_image(root: &Path) -> image::DynamicImage {
    image::open(root.join("scenes/textures/brick.png"))
        .map(|i| i.resize_exact(24, 16, image::imageops::FilterType::Triangle))
        .unwrap_or_else(|_| image::DynamicImage::new_rgb8(8, 8))
}

fn encode(img: image::DynamicImage, format: image::ImageFormat) -> Vec<u8> {
    let mut out = std::io::Cursor::new(Vec::new());
    let _ = img.write_to(&mut out, format);
    out.into_inner()
}

fn jpeg_seeds(root: &Path) -> Vec<Vec<u8>> {
    let img = small_image(root);
    vec![
        encode(img.clone(), image::ImageFormat::Jpeg),
        encode(img.grayscale(), image::ImageFormat::Jpeg),
    ]
}

fn tga_seeds(root: &Path) -> Vec<Vec<u8>> {
    let img = small_image(root);
    vec![
        encode(img.clone(), image::ImageFormat::Tga),
        encode(
            image::DynamicImage::ImageRgba8(img.to_rgba8()),
            image::ImageFormat::Tga,
        ),
    ]
}

fn hdr_seeds(root: &Path) -> Vec<Vec<u8>> {
    files_with(&root.join("scenes"), "hdr")
}

fn exr_seeds(root: &Path) -> Vec<Vec<u8>> {
    let img = small_image(root);
    vec![
        encode(
            image::DynamicImage::ImageRgb32F(img.to_rgb32f()),
            image::ImageFormat::OpenExr,
        ),
        encode(
            image::DynamicImage::ImageRgba32F(img.to_rgba32f()),
            image::ImageFormat::OpenExr,
        ),
    ]
}

fn wvol_seeds(_: &Path) -> Vec<Vec<u8>> {
    let mut out = Vec::new();
    for (w, h, d, c) in [(4, 3, 2, 3), (2, 2, 2, 1)] {
        let mut v = weft_synth::volume::Volume::new(w, h, d, c);
        for (i, x) in v.data.iter_mut().enumerate() {
            *x = (i % 7) as f32 / 7.0;
        }
        let dir = tempfile::tempdir().expect("temporary folder");
        let p = dir.path().join("seed.wvol");
        if v.save(&p).is_ok() {
            out.extend(std::fs::read(&p).ok());
        }
    }
    out
}

fn run_scene(file: &Path) -> Result<(), String> {
    let o = Overrides {
        size: Some((4, 4)),
        spp: Some(1),
        ..Default::default()
    };
    let scene = Scene::load_with(file, &o).map_err(|e| e.to_string())?;
    let accel = weft_render::accel::Accel::build(&scene);
    let opts = weft_render::render::RenderOptions {
        threads: Some(1),
        aovs: weft_render::film::Aovs {
            albedo: true,
            normal: true,
            depth: true,
            ..Default::default()
        },
        progress: None,
    };
    let out = weft_render::render::render(&scene, &accel, &opts);
    match out.pixels.iter().find(|v| !v.is_finite()) {
        Some(v) => panic!("the render holds a non-finite value {v}"),
        None => Ok(()),
    }
}

fn manifest_seeds(root: &Path) -> Vec<Vec<u8>> {
    std::fs::read(root.join("reference/references.toml"))
        .map(|b| vec![b])
        .unwrap_or_default()
}

fn run_manifest(file: &Path) -> Result<(), String> {
    let text = weft_render::io::read_text(file)?;
    weft_render::regress::manifest::parse(file, &text)
        .map(drop)
        .map_err(|e| e.to_string())
}

fn run_mtl(file: &Path) -> Result<(), String> {
    run_scene(&file.with_file_name("uses_mtl.obj"))
}

fn run_image(file: &Path) -> Result<(), String> {
    let a = weft_render::texture::Image::load(file, None).map(drop);
    let b = weft_synth::Image::load(file).map(drop);
    a.map_err(|e| e.to_string())?;
    b.map_err(|e| e.to_string())
}

fn run_texture(file: &Path) -> Result<(), String> {
    weft_render::texture::Image::load(file, None)
        .map(drop)
        .map_err(|e| e.to_string())
}

/// Rewrites every PNG chunk's CRC-32 (ISO 3309, the PNG specification's; a few lines, no
/// crate needed) so that a mutated chunk is decoded rather than rejected by its checksum.
fn fix_png_crcs(v: &mut [u8]) {
    let mut table = [0u32; 256];
    for (n, t) in table.iter_mut().enumerate() {
        let mut c = n as u32;
        for _ in 0..8 {
            c = if c & 1 != 0 {
                0xedb8_8320 ^ (c >> 1)
            } else {
                c >> 1
            };
        }
        *t = c;
    }
    let mut i = 8; // the signature
    while i + 12 <= v.len() {
        let len = u32::from_be_bytes([v[i], v[i + 1], v[i + 2], v[i + 3]]) as usize;
        let Some(end) = (i + 8).checked_add(len).filter(|&e| e + 4 <= v.len()) else {
            break;
        };
        let crc = !v[i + 4..end].iter().fold(!0u32, |c, &b| {
            table[((c ^ b as u32) & 0xff) as usize] ^ (c >> 8)
        });
        v[end..end + 4].copy_from_slice(&crc.to_be_bytes());
        i = end + 4;
    }
}

fn run_exr(file: &Path) -> Result<(), String> {
    let a = run_image(file);
    let b = weft_render::io::read_rgb_exr(file).map(drop);
    a?;
    b.map_err(|e| e.to_string())
}

fn run_wvol(file: &Path) -> Result<(), String> {
    weft_synth::volume::Volume::load(file)
        .map(drop)
        .map_err(|e| e.to_string())
}
