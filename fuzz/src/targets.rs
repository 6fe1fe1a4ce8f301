//! The fuzz targets: one per reader of outside data, each with its seeds (the project's own
//! assets, or small files encoded from them) and the call that reads one input through the
//! same code path as `weft` does. A target answers `Ok` or a reader's error; anything else —
//! a panic, an abort, an allocation above the cap, a hang — is a failure.

use std::path::Path;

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
        seeds: crate::scenes::toml_seeds,
        run: crate::scenes::run_scene,
        fixup: None,
    },
    Target {
        name: "scene-synth",
        ext: "toml",
        text: true,
        slow: true,
        about:
            "weft TOML scenes that synthesize textures (slow: each new parameter set synthesizes)",
        seeds: crate::scenes::synth_toml_seeds,
        run: crate::scenes::run_scene,
        fixup: None,
    },
    Target {
        name: "manifest",
        ext: "toml",
        text: true,
        slow: false,
        about: "the reference manifest (reference/references.toml)",
        seeds: crate::scenes::manifest_seeds,
        run: crate::scenes::run_manifest,
        fixup: None,
    },
    Target {
        name: "obj",
        ext: "obj",
        text: true,
        slow: false,
        about: "Wavefront OBJ meshes (as scenes)",
        seeds: crate::scenes::obj_seeds,
        run: crate::scenes::run_scene,
        fixup: None,
    },
    Target {
        name: "mtl",
        ext: "mtl",
        text: true,
        slow: false,
        about: "MTL material libraries, through an OBJ that uses one",
        seeds: crate::scenes::mtl_seeds,
        run: crate::scenes::run_mtl,
        fixup: None,
    },
    Target {
        name: "gltf",
        ext: "gltf",
        text: true,
        slow: false,
        about: "glTF 2.0 JSON scenes (embedded buffer, external image)",
        seeds: crate::scenes::gltf_seeds,
        run: crate::scenes::run_scene,
        fixup: None,
    },
    Target {
        name: "glb",
        ext: "glb",
        text: false,
        slow: false,
        about: "binary glTF scenes",
        seeds: crate::scenes::glb_seeds,
        run: crate::scenes::run_scene,
        fixup: None,
    },
    Target {
        name: "png",
        ext: "png",
        text: false,
        slow: false,
        about: "PNG images, through the texture loader and the exemplar loader",
        seeds: crate::images::png_seeds,
        run: crate::images::run_image,
        fixup: Some(crate::images::fix_png_crcs),
    },
    Target {
        name: "jpeg",
        ext: "jpg",
        text: false,
        slow: false,
        about: "JPEG images, through both loaders",
        seeds: crate::images::jpeg_seeds,
        run: crate::images::run_image,
        fixup: None,
    },
    Target {
        name: "tga",
        ext: "tga",
        text: false,
        slow: false,
        about: "TGA images, through the texture loader",
        seeds: crate::images::tga_seeds,
        run: crate::images::run_texture,
        fixup: None,
    },
    Target {
        name: "hdr",
        ext: "hdr",
        text: false,
        slow: false,
        about: "Radiance HDR images, through the texture loader",
        seeds: crate::images::hdr_seeds,
        run: crate::images::run_texture,
        fixup: None,
    },
    Target {
        name: "exr",
        ext: "exr",
        text: false,
        slow: false,
        about: "OpenEXR images, through both loaders and the comparison reader",
        seeds: crate::images::exr_seeds,
        run: crate::images::run_exr,
        fixup: None,
    },
    Target {
        name: "exr-levels",
        ext: "exr",
        text: false,
        slow: false,
        about: "tiled mipmap and ripmap EXRs, read with their own levels (levels = \"file\")",
        seeds: crate::images::levels_seeds,
        run: crate::images::run_levels,
        fixup: None,
    },
    Target {
        name: "exr-part",
        ext: "exr",
        text: false,
        slow: false,
        about: "render parts (weft render --tile/--crop EXRs), as weft merge reads them",
        seeds: crate::images::part_seeds,
        run: crate::images::run_part,
        fixup: None,
    },
    Target {
        name: "shard-report",
        ext: "json",
        text: true,
        slow: false,
        about: "shards' reports (regress report.json, filters shard.json), as the merges read them",
        seeds: crate::reports::seeds,
        run: crate::reports::run,
        fixup: None,
    },
    Target {
        name: "wvol",
        ext: "wvol",
        text: false,
        slow: false,
        about: "weft .wvol volumes",
        seeds: crate::images::wvol_seeds,
        run: crate::images::run_wvol,
        fixup: None,
    },
    Target {
        name: "btf",
        ext: "exr",
        text: false,
        slow: false,
        about: "weft BTF files (multi-part EXR), read and made renderable",
        seeds: crate::btf::btf_seeds,
        run: crate::btf::run_btf,
        fixup: None,
    },
    Target {
        name: "dfmf",
        ext: "btf",
        text: false,
        slow: false,
        about: "Bonn DFMF BTF files, imported and made renderable",
        seeds: crate::btf::dfmf_seeds,
        run: crate::btf::run_btf,
        fixup: None,
    },
    Target {
        name: "btf-atlas",
        ext: "exr",
        text: false,
        slow: false,
        about: "BTF atlas indirections (RGB EXR), read and baked from a small sample",
        seeds: crate::btf::atlas_seeds,
        run: crate::btf::run_atlas,
        fixup: None,
    },
    Target {
        name: "btf-tile",
        ext: "toml",
        text: true,
        slow: false,
        about: "BTF tile files, loaded and captured at 2x2 texels, 1 spp, coarse dome",
        seeds: crate::btf::tile_seeds,
        run: crate::btf::run_tile,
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

/// The contents of every file in `dir` ending in `.ext`, in name order.
pub(crate) fn files_with(dir: &Path, ext: &str) -> Vec<Vec<u8>> {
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
