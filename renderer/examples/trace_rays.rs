//! Times weft's ray queries on rays given in a file, for `benches/compare_embree.py`, which
//! times Embree on the same rays in the same run.
//!
//! `cargo run --release -p weft-render --example trace_rays -- MESH RAYS [--layout wide|wide4|bvh2|cwbvh]
//! [--build fastest|very_fast|fast|medium|slow|very_slow] [--repeats K]` (`--build`: obvhs's
//! build presets; renders use medium). MESH: little-endian u32 vertex count, u32 triangle count, then f32 x y z per
//! vertex and u32 a b c per triangle. RAYS: u32 count, then f32 ox oy oz dx dy dz tmax per ray
//! (unit directions). One thread, as Embree's single-ray calls in the script. Prints one JSON
//! line: BVH build seconds, accelerator bytes per triangle, and per query the best of K
//! timings, the hit count and the sum of hit distances (so that the script can check both
//! tracers found the same hits). Each query is timed both ways weft offers: one ray at a time
//! (`closest`, `occluded`: `Accel::intersect`, `Accel::occluded`) and the whole set as one
//! batch traced four rays side by side (`closest_batch`, `occluded_batch`).

use glam::{Vec2, Vec3};
use std::time::Instant;
use weft_render::accel::{Accel, BvhLayout};
use weft_render::geometry::Ray;
use weft_render::scene::description::Description;
use weft_render::scene::Mesh;

fn words(bytes: &[u8]) -> impl Iterator<Item = [u8; 4]> + '_ {
    bytes.chunks_exact(4).map(|c| [c[0], c[1], c[2], c[3]])
}

fn read_mesh(path: &str) -> Mesh {
    let b = std::fs::read(path).unwrap_or_else(|e| panic!("{path}: {e}"));
    let mut w = words(&b);
    let mut u = || u32::from_le_bytes(w.next().expect("truncated mesh"));
    let (nv, nt) = (u() as usize, u() as usize);
    let f: Vec<f32> = words(&b[8..8 + 12 * nv]).map(f32::from_le_bytes).collect();
    let i: Vec<u32> = words(&b[8 + 12 * nv..8 + 12 * nv + 12 * nt])
        .map(u32::from_le_bytes)
        .collect();
    Mesh {
        name: path.into(),
        positions: f.chunks_exact(3).map(Vec3::from_slice).collect(),
        normals: Vec::new(),
        uvs: vec![Vec2::ZERO; nv],
        indices: i.chunks_exact(3).map(|t| [t[0], t[1], t[2]]).collect(),
        material: 0,
        emission: None,
        emission_texture: None,
        normal_map: None,
        world_to_object: glam::Mat4::IDENTITY,
    }
}

fn read_rays(path: &str) -> Vec<(Vec3, Vec3, f32)> {
    let b = std::fs::read(path).unwrap_or_else(|e| panic!("{path}: {e}"));
    let f: Vec<f32> = words(&b[4..]).map(f32::from_le_bytes).collect();
    f.chunks_exact(7)
        .map(|r| {
            (
                Vec3::new(r[0], r[1], r[2]),
                Vec3::new(r[3], r[4], r[5]),
                r[6],
            )
        })
        .collect()
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let flag = |name: &str| {
        args.iter()
            .position(|a| a == name)
            .and_then(|i| args.get(i + 1))
    };
    let layout = match flag("--layout").map(String::as_str) {
        Some("cwbvh") => BvhLayout::CwBvh,
        Some("bvh2") => BvhLayout::Bvh2,
        Some("wide4") => BvhLayout::Wide4,
        _ => BvhLayout::Wide,
    };
    let params = match flag("--build").map(String::as_str) {
        Some("fastest") => obvhs::BvhBuildParams::fastest_build(),
        Some("very_fast") => obvhs::BvhBuildParams::very_fast_build(),
        Some("fast") => obvhs::BvhBuildParams::fast_build(),
        Some("slow") => obvhs::BvhBuildParams::slow_build(),
        Some("very_slow") => obvhs::BvhBuildParams::very_slow_build(),
        _ => obvhs::BvhBuildParams::medium_build(),
    };
    let repeats: usize = flag("--repeats").map_or(5, |r| r.parse().expect("--repeats K"));
    let mesh = read_mesh(&args[1]);
    let rays = read_rays(&args[2]);
    let mut d = Description::new("trace_rays".into());
    d.meshes.push(mesh);
    let scene = d.build().expect("the mesh builds a scene");
    let t = Instant::now();
    let accel = Accel::build_with_params(&scene, layout, params);
    let build_s = t.elapsed().as_secs_f64();
    let tris = scene.triangle_count();
    let rays: Vec<Ray> = rays
        .iter()
        .map(|&(o, dir, tmax)| {
            let mut r = Ray::new(o, dir);
            r.tmax = tmax;
            r
        })
        .collect();
    let best = |f: &dyn Fn() -> (usize, f64)| {
        let mut out = (0, 0.0, f64::INFINITY);
        for _ in 0..repeats {
            let t = Instant::now();
            let (n, sum) = f();
            let s = t.elapsed().as_secs_f64();
            out = (n, sum, out.2.min(s));
        }
        out
    };
    let closest = best(&|| {
        let mut n = 0;
        let mut sum = 0.0f64;
        for r in &rays {
            if let Some(h) = accel.intersect(r) {
                n += 1;
                sum += h.t as f64;
            }
        }
        (n, sum)
    });
    let closest_batch = best(&|| {
        let mut out = vec![None; rays.len()];
        accel.intersect_batch(rays.len(), |i| rays[i], |i, h| out[i] = h);
        let hits = out.iter().flatten();
        (hits.clone().count(), hits.map(|h| h.t as f64).sum())
    });
    let occluded = best(&|| {
        let n = rays
            .iter()
            .filter(|r| accel.occluded(r.o, r.d, r.tmax))
            .count();
        (n, 0.0)
    });
    let occluded_batch = best(&|| {
        let mut n = 0;
        let seg = |i: usize| (rays[i].o, rays[i].d, rays[i].tmax);
        accel.occluded_batch(rays.len(), seg, |_, b| n += usize::from(b));
        (n, 0.0)
    });
    let query = |(hits, sum, s): (usize, f64, f64)| {
        format!("{{\"s\": {s}, \"hits\": {hits}, \"t_sum\": {sum}}}")
    };
    println!(
        "{{\"triangles\": {tris}, \"rays\": {}, \"build_s\": {build_s}, \"bytes_per_triangle\": {}, \
         \"closest\": {}, \"closest_batch\": {}, \"occluded\": {}, \"occluded_batch\": {}}}",
        rays.len(),
        accel.memory_bytes() as f64 / tris.max(1) as f64,
        query(closest),
        query(closest_batch),
        query(occluded),
        query(occluded_batch),
    );
}
