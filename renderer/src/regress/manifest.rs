//! `reference/references.toml`: which scenes have references, and how each reference and each
//! regression render is made. `weft regress` and `reference/crosscheck.py` both read it.
//!
//! ```toml
//! [defaults]          # every key optional; these are the built-in values
//! spp = 1024          # samples per pixel of the reference (NAME.exr, NAME.var.exr)
//! seed = 1            # its seed
//! test_spp = 64       # samples per pixel of a `weft regress` render
//! test_seed = 2       # its seed: a different one, so every run is also a null test
//! mitsuba_spp = 1024  # samples per pixel of crosscheck.py's Mitsuba render
//!
//! [[scene]]
//! path = "cornell.toml"   # under --scenes; the reference's NAME is this without extension
//! filter = "bilinear"     # optional texture-filter override, as `weft render --filter`
//! ci = true               # optional: in the subset `.ci/run` cross-checks (default false)
//! crosscheck = false      # optional: crosscheck.py skips it (default true)
//! # spp, seed, test_spp, test_seed, mitsuba_spp override the defaults per scene
//! ```
//!
//! Every reference renders with the box pixel filter, whatever its scene says: the variance
//! of a pixel's mean needs pixels that share no samples.

use crate::error::{Error, Result};
use crate::texture::FilterKind;
use serde::Deserialize;
use std::path::{Path, PathBuf};

/// The manifest's file name inside the reference folder.
pub const FILE_NAME: &str = "references.toml";

#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct Settings {
    spp: Option<u32>,
    seed: Option<u64>,
    test_spp: Option<u32>,
    test_seed: Option<u64>,
    mitsuba_spp: Option<u32>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SceneT {
    path: String,
    filter: Option<String>,
    #[serde(default)]
    ci: bool,
    crosscheck: Option<bool>,
    spp: Option<u32>,
    seed: Option<u64>,
    test_spp: Option<u32>,
    test_seed: Option<u64>,
    mitsuba_spp: Option<u32>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct FileT {
    #[serde(default)]
    defaults: Settings,
    #[serde(default)]
    scene: Vec<SceneT>,
}

/// One scene with a reference.
#[derive(Clone, Debug)]
pub struct Entry {
    /// The reference's name: the scene's path under the scenes folder, without extension.
    pub name: String,
    /// The scene file's path under the scenes folder.
    pub path: String,
    /// Texture-filter override.
    pub filter: Option<FilterKind>,
    /// Reference samples per pixel.
    pub spp: u32,
    /// Reference seed.
    pub seed: u64,
    /// Regression-render samples per pixel.
    pub test_spp: u32,
    /// Regression-render seed.
    pub test_seed: u64,
    /// Whether `.ci/run` cross-checks it.
    pub ci: bool,
}

/// Reads `dir/references.toml`.
pub fn load(dir: &Path) -> Result<Vec<Entry>> {
    let file = dir.join(FILE_NAME);
    let src = crate::io::read_text(&file)
        .map_err(|e| Error::file(&file, format!("cannot read the reference manifest: {e}")))?;
    parse(&file, &src)
}

/// Parses a manifest's text (`file` names it in errors).
pub fn parse(file: &Path, src: &str) -> Result<Vec<Entry>> {
    let f: FileT = toml::from_str(src).map_err(|e| match e.span() {
        Some(s) => Error::at_offset(file, src, s.start, e.message()),
        None => Error::file(file, e.message()),
    })?;
    let d = &f.defaults;
    let mut out: Vec<Entry> = Vec::new();
    for (i, s) in f.scene.into_iter().enumerate() {
        let bad =
            |msg: String| Error::file(&PathBuf::from(file), format!("[[scene]] #{}: {msg}", i + 1));
        let p = Path::new(&s.path);
        if p.is_absolute()
            || p.components()
                .any(|c| matches!(c, std::path::Component::ParentDir))
        {
            return Err(bad(format!(
                "path `{}` must be relative, inside the scenes folder",
                s.path
            )));
        }
        let name = p.with_extension("").to_string_lossy().replace('\\', "/");
        if out.iter().any(|e| e.name == name) {
            return Err(bad(format!("`{name}` is listed twice")));
        }
        let filter = match &s.filter {
            Some(f) => Some(f.parse::<FilterKind>().map_err(bad)?),
            None => None,
        };
        let pick = |a: Option<u32>, b: Option<u32>, v: u32| a.or(b).unwrap_or(v);
        let e = Entry {
            name,
            path: s.path.clone(),
            filter,
            spp: pick(s.spp, d.spp, 1024),
            seed: s.seed.or(d.seed).unwrap_or(1),
            test_spp: pick(s.test_spp, d.test_spp, 64),
            test_seed: s.test_seed.or(d.test_seed).unwrap_or(2),
            ci: s.ci,
        };
        // mitsuba_spp is crosscheck.py's; accepted here so one schema covers the file.
        let _ = (s.mitsuba_spp, d.mitsuba_spp, s.crosscheck);
        if e.spp < 2 || e.test_spp < 2 {
            return Err(bad(
                "spp and test_spp must be at least 2 (a variance needs two samples)".into(),
            ));
        }
        if e.seed == e.test_seed {
            return Err(bad(
                "seed and test_seed must differ, or regress renders repeat the reference's samples"
                    .into(),
            ));
        }
        out.push(e);
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_and_overrides() {
        let src = "[defaults]\ntest_spp = 32\n[[scene]]\npath = \"a/b.toml\"\nfilter = \"point\"\nspp = 256\nci = true\n[[scene]]\npath = \"c.toml\"\n";
        let e = parse(Path::new("m.toml"), src).unwrap();
        assert_eq!(e[0].name, "a/b");
        assert_eq!((e[0].spp, e[0].test_spp, e[0].seed), (256, 32, 1));
        assert_eq!(e[0].filter, Some(FilterKind::Point));
        assert!(e[0].ci && !e[1].ci);
        assert_eq!((e[1].spp, e[1].test_seed), (1024, 2));
    }

    #[test]
    fn bad_manifests_say_where() {
        let err = parse(
            Path::new("m.toml"),
            "[[scene]]\npath = \"x.toml\"\nsp = 3\n",
        )
        .unwrap_err();
        assert!(err.to_string().starts_with("m.toml:3:1"), "{err}");
        let err = parse(Path::new("m.toml"), "[[scene]]\npath = \"../x.toml\"\n").unwrap_err();
        assert!(
            err.to_string().contains("#1") && err.to_string().contains("relative"),
            "{err}"
        );
        let err = parse(
            Path::new("m.toml"),
            "[[scene]]\npath = \"x.toml\"\nseed = 2\n",
        )
        .unwrap_err();
        assert!(err.to_string().contains("must differ"), "{err}");
    }
}
