//! Tests of the acceleration structure: layouts, spheres, batches.

use super::*;
use crate::scene::description::Description;
use crate::scene::Sphere;

fn scene_with_sphere() -> Scene {
    let mut d = Description::new("t".into());
    let unit = |center: Vec3| Sphere {
        center,
        radius: 1.0,
        material: 0,
        emission: None,
        world_to_object: glam::Mat4::from_translation(-center),
    };
    d.spheres.push(unit(Vec3::new(0.0, 0.0, -5.0)));
    d.spheres.push(unit(Vec3::new(50.0, 0.0, -5.0)));
    d.build().unwrap()
}

#[test]
fn both_layouts_find_hits_and_occlusion() {
    let s = scene_with_sphere();
    for layout in BvhLayout::ALL {
        let a = Accel::build_with(&s, layout);
        let h = a
            .intersect(&Ray::new(Vec3::ZERO, -Vec3::Z))
            .expect("axis-aligned ray hits");
        assert!((h.t - 4.0).abs() < 1e-5);
        assert!(
            a.occluded(Vec3::ZERO, -Vec3::Z, f32::INFINITY),
            "{layout:?}"
        );
        assert!(a.occluded(Vec3::ZERO, -Vec3::Z, 10.0));
        assert!(!a.occluded(Vec3::ZERO, -Vec3::Z, 3.5));
        assert!(!a.occluded(Vec3::ZERO, Vec3::Z, f32::INFINITY));
    }
}

/// Below [`FEW_SPHERES`] the spheres are tested one by one: the same closest hits (bits and
/// sphere) and occlusion answers as their tree gives, for rays from outside, inside and
/// between overlapping spheres, with and without a distance limit.
#[test]
fn few_spheres_answer_as_their_tree() {
    let mut d = Description::new("t".into());
    let s = scene_with_sphere();
    d.spheres.extend(s.spheres.iter().cloned());
    let mut third = s.spheres[0].clone();
    third.center = Vec3::new(0.6, 0.3, -5.2);
    third.radius = 0.8;
    d.spheres.push(third);
    let scene = d.build().unwrap();
    let a = Accel::build(&scene);
    assert!(a.spheres.len() <= FEW_SPHERES);
    let mut rng = crate::sampling::Rng::new(8, 3);
    let (mut hits, mut blocked) = (0, 0);
    for k in 0..4000 {
        let [u, v] = rng.next_2d().to_array();
        let o = Vec3::new(u * 4.0 - 2.0, v * 4.0 - 2.0, rng.next_f32() * 8.0 - 8.0);
        let [u, v] = rng.next_2d().to_array();
        let dir = crate::sampling::square_to_uniform_sphere(glam::Vec2::new(u, v));
        let tmax = if k % 2 == 0 { f32::INFINITY } else { 2.0 };
        let mut ray = Ray::new(o, dir);
        ray.tmax = tmax;
        let r = BRay::new(o.into(), positive_zeros(dir), 0.0, tmax);
        let tree = a.sphere_tree.closest(a.spheres.len(), r, |r, i| {
            intersect_sphere(a.spheres[i].center, a.spheres[i].radius, r)
        });
        let want = tree.map(|(t, i)| (t.to_bits(), a.sphere_base + i));
        let got = a.nearer_sphere(&ray, None).map(|h| (h.t.to_bits(), h.prim));
        assert_eq!(got, want, "ray {k}");
        let tree_any = a.sphere_tree.any(a.spheres.len(), r, |r, i| {
            intersect_sphere(a.spheres[i].center, a.spheres[i].radius, r)
        });
        let any = a.sphere_blocks(o.into(), positive_zeros(dir), tmax);
        assert_eq!(any, tree_any, "ray {k}");
        hits += usize::from(got.is_some());
        blocked += usize::from(any);
    }
    assert!(
        hits > 300 && blocked > 300,
        "{hits} hits, {blocked} blocked"
    );
}

/// Batched queries give the one-ray answers bit for bit in every layout, on a scene of
/// spheres in front of and behind a grid of triangles (so that both trees answer).
#[test]
fn batches_answer_as_single_rays() {
    let mut d = Description::new("t".into());
    let s = scene_with_sphere();
    d.spheres.extend(s.spheres.iter().cloned());
    let n = 40;
    let positions = (0..=n)
        .flat_map(|j| (0..=n).map(move |i| (i, j)))
        .map(|(i, j)| {
            Vec3::new(
                i as f32 / 4.0 - 5.0,
                j as f32 / 4.0 - 5.0,
                -3.0 - (i % 3) as f32,
            )
        })
        .collect::<Vec<_>>();
    let row = n + 1;
    let indices = (0..n)
        .flat_map(|j| (0..n).map(move |i| j * row + i))
        .flat_map(|a| [[a, a + 1, a + row], [a + 1, a + row + 1, a + row]])
        .collect();
    d.meshes.push(crate::scene::Mesh {
        name: "grid".into(),
        uvs: vec![glam::Vec2::ZERO; positions.len()],
        positions,
        normals: Vec::new(),
        indices,
        material: 0,
        emission: None,
        emission_texture: None,
        normal_map: None,
        world_to_object: glam::Mat4::IDENTITY,
    });
    let scene = d.build().unwrap();
    let mut rng = crate::sampling::Rng::new(1, 2);
    let rays: Vec<Ray> = (0..500)
        .map(|k| {
            let [a, b] = rng.next_2d().to_array();
            let dir = Vec3::new(a - 0.5, b - 0.5, -1.0).normalize();
            let mut r = Ray::new(Vec3::new(0.0, 0.0, 1.0), dir);
            r.tmax = if k % 3 == 0 { 6.0 } else { f32::INFINITY };
            r
        })
        .collect();
    for layout in BvhLayout::ALL {
        let a = Accel::build_with(&scene, layout);
        let bits = |h: Option<Hit>| h.map(|h| (h.t.to_bits(), h.prim));
        let mut hits = vec![None; rays.len()];
        a.intersect_batch(rays.len(), |i| rays[i], |i, h| hits[i] = Some(bits(h)));
        let mut blocked = vec![None; rays.len()];
        let seg = |i: usize| (rays[i].o, rays[i].d, rays[i].tmax);
        a.occluded_batch(rays.len(), seg, |i, b| blocked[i] = Some(b));
        let (mut tri, mut sphere) = (0, 0);
        for (i, r) in rays.iter().enumerate() {
            let one = a.intersect(r);
            assert_eq!(hits[i], Some(bits(one)), "{layout:?} ray {i}");
            assert_eq!(blocked[i], Some(a.occluded(r.o, r.d, r.tmax)), "{layout:?}");
            match one.map(|h| a.owners[h.prim as usize].0) {
                Some(ShapeRef::Mesh(_)) => tri += 1,
                Some(ShapeRef::Sphere(_)) => sphere += 1,
                None => {}
            }
        }
        assert!(
            tri > 100 && sphere > 5,
            "{layout:?}: {tri} triangle, {sphere} sphere hits"
        );
    }
}

/// `s` with its material 0 made diffuse with a texture for albedo, so that hits on its
/// spheres carry their uv.
fn textured(mut s: Scene) -> Scene {
    let img = crate::texture::Image::filled(4, 4, glam::Vec4::ONE);
    let wrap = crate::texture::Wrap::default();
    let kind = crate::texture::FilterKind::Bilinear;
    s.textures
        .push(crate::texture::ImageTexture::new(img, wrap, kind, 8.0));
    s.materials[0] = crate::scene::Material::Diffuse {
        albedo: crate::scene::Spectrum::Texture(s.textures.len() - 1),
    };
    s
}

/// A sphere whose material reads no texture leaves its uv and derivatives at zero; a textured
/// one has them.
#[test]
fn sphere_uv_only_where_a_texture_reads_it() {
    let ray = Ray::new(Vec3::new(0.3, 0.2, 0.0), -Vec3::Z);
    let plain = scene_with_sphere();
    let si = Accel::build(&plain)
        .intersect_surface(&plain, &ray)
        .unwrap();
    assert_eq!(
        (si.uv, si.dpdu, si.dpdv),
        (glam::Vec2::ZERO, Vec3::ZERO, Vec3::ZERO)
    );
    let tex = textured(scene_with_sphere());
    let si = Accel::build(&tex).intersect_surface(&tex, &ray).unwrap();
    assert!(si.uv.x > 0.0 && si.uv.y > 0.5 && si.dpdu.length() > 1.0 && si.dpdv.length() > 1.0);
    assert!(si.dpdu.dot(si.ng).abs() < 1e-5 && si.dpdv.dot(si.ng).abs() < 1e-5);
}

/// Mitsuba's sphere uv: u = φ/2π from +x towards +y; the image's top row at the +z pole.
/// weft's lookups put v = 0 on the bottom row, so the +z pole is v = 1 here.
#[test]
fn sphere_uv_is_mitsubas() {
    let s = textured(scene_with_sphere());
    let a = Accel::build(&s);
    let centre = Vec3::new(0.0, 0.0, -5.0);
    let hit = |from: Vec3| {
        let d = (centre - from).normalize();
        a.intersect_surface(&s, &Ray::new(from, d)).unwrap().uv
    };
    // Seen from +z (the ray runs down −z, hitting the +z pole): top row.
    assert!((hit(Vec3::new(0.0, 1e-3, 0.0)).y - 1.0).abs() < 1e-3);
    // From +y: φ = π/2, on the equator.
    let uv = hit(centre + Vec3::new(0.0, 5.0, 0.0));
    assert!(
        (uv.x - 0.25).abs() < 1e-4 && (uv.y - 0.5).abs() < 1e-4,
        "{uv:?}"
    );
    // From +x: φ = 0 (u wraps to 0 or 1).
    let uv = hit(centre + Vec3::new(5.0, 0.0, 1e-4));
    assert!(uv.x.min(1.0 - uv.x) < 1e-3, "{uv:?}");
}
