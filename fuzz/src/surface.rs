//! The surface-synthesis fuzz targets: OBJ meshes through atlas, geometry image, graphcut on
//! the surface, gutters and seams; and orientation-field key files.

use std::path::Path;

/// Seeds: the project's OBJs and a small open piece of the bunny.
pub fn seeds(root: &Path) -> Vec<Vec<u8>> {
    let mut s = crate::scenes::obj_seeds(root);
    // The bunny's first 300 faces with their vertices: a small open piece of a scanned mesh.
    let bunny = std::fs::read_to_string(root.join("scenes/atlas/bunny.obj")).unwrap_or_default();
    let mut piece: Vec<&str> = bunny.lines().filter(|l| l.starts_with("v ")).collect();
    piece.extend(bunny.lines().filter(|l| l.starts_with("f ")).take(300));
    s.push(piece.join("\n").into_bytes());
    s
}

/// A file's meshes as one surface, as `weft synth atlas` reads them.
fn surface_of(file: &Path) -> Result<weft_synth::surface::mesh::SurfaceMesh, String> {
    let d = weft_render::scene::obj::load_as_scene(file).map_err(|e| e.to_string())?;
    let mut m = weft_synth::surface::mesh::SurfaceMesh::default();
    let all_uvs = d.meshes.iter().all(|x| x.uvs.len() == x.positions.len());
    for x in &d.meshes {
        let base = m.positions.len() as u32;
        m.positions.extend(&x.positions);
        if all_uvs {
            m.uvs.extend(&x.uvs);
        }
        m.faces
            .extend(x.indices.iter().map(|t| t.map(|i| i + base)));
    }
    m.check("mesh").map_err(|e| e.to_string())?;
    Ok(m)
}

/// Reads an OBJ as `weft synth atlas` does and runs the whole surface pipeline at 64².
pub fn run(file: &Path) -> Result<(), String> {
    use weft_synth::surface::{atlas, field::Field, gutter, mcgim::Mcgim, seams};
    let m = surface_of(file)?;
    let n = 64;
    let m = match atlas::atlas_problem(&m, n) {
        None => m,
        Some(_) => atlas::generate(
            &m,
            &atlas::AtlasOptions {
                resolution: n,
                padding: 2,
            },
        )
        .map_err(|e| e.to_string())?,
    };
    if let Some(why) = atlas::atlas_problem(&m, n) {
        panic!("a generated atlas is not an atlas: {why}");
    }
    let g = Mcgim::new(&m, n, &Field::default());
    if g.is_empty() {
        return Ok(());
    }
    let mut ex = weft_synth::Image::new(12, 12, 1);
    for (i, v) in ex.data.iter_mut().enumerate() {
        *v = ((i * 37) % 11) as f32 / 10.0;
    }
    let gc = weft_synth::surface::graphcut::SurfaceGraphcut {
        patch: 8,
        ..Default::default()
    };
    let s = weft_synth::surface::graphcut::Surface::new(&g, g.texel_world.max(1e-30));
    let ind = gc
        .synthesize(&s, &ex, &Default::default())
        .map_err(|e| e.to_string())?;
    let img = gutter::fill(&m, &g, &ind.values(&ex), 1);
    let v = seams::visibility(&m, &g, &img);
    if !v.across.is_finite() || img.data.iter().any(|x| !x.is_finite()) {
        panic!("non-finite surface synthesis: {v:?}");
    }
    Ok(())
}

/// Seeds: two small key files on the bunny.
pub fn field_seeds(_: &Path) -> Vec<Vec<u8>> {
    vec![
        b"# keys\n0 0 1 0\n100 1 0 0\n2000 0 0 1\n".to_vec(),
        b"5 0.3 0.9 -0.1\n".to_vec(),
    ]
}

/// Parses a key file against the bunny and evaluates the field.
pub fn run_field(file: &Path) -> Result<(), String> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let m = surface_of(&root.join("scenes/atlas/bunny.obj"))?;
    let text = weft_synth::io::read_text(file)?;
    let f = weft_synth::surface::field::Field::parse_keys(&text, &m, "keys")
        .map_err(|e| e.to_string())?;
    let t = f.tangent(m.positions[0], glam::Vec3::Z);
    if !t.is_finite() {
        panic!("a non-finite field tangent {t}");
    }
    Ok(())
}
