//! Light transport estimators behind one trait: `albedo`, `direct` and `path`.

pub mod albedo;
pub mod footprint;
pub mod path;
pub mod wavefront;

pub use albedo::AlbedoIntegrator;
pub use path::PathIntegrator;

use crate::accel::{Accel, SurfaceInteraction};
use crate::bsdf::{Dielectric, Diffuse, Mirror, SurfaceBsdf};
use crate::geometry::{Frame, Ray, RayDifferential};
use crate::sampler::PixelSampler;
use crate::scene::{IntegratorKind, Material, Scene, Spectrum};
use crate::texture::{FilterStats, UvFootprint};
use glam::{Vec2, Vec3, Vec4};

/// One camera sample as the render loop hands it to an integrator: the camera ray, its
/// differentials (or [`RayDifferential::none`]) and the sample's own stream.
#[derive(Clone, Debug)]
pub struct CameraSample {
    /// The camera ray.
    pub ray: Ray,
    /// Its differentials towards the neighbouring pixels, scaled for the sample count.
    pub diff: RayDifferential,
    /// The stream of this (pixel, sample), past the two pixel-position dimensions.
    pub rng: PixelSampler,
}

/// What one camera sample returns: radiance and the first hit's AOVs.
#[derive(Clone, Copy, Debug, Default)]
pub struct PathSample {
    /// Radiance along the camera ray.
    pub radiance: Vec3,
    /// Albedo at the first hit (zero on a miss).
    pub albedo: Vec3,
    /// World-space shading normal at the first hit (zero on a miss).
    pub normal: Vec3,
    /// Distance to the first hit (zero on a miss).
    pub depth: f32,
}

/// Per-thread counters for the end-of-render summary and `--stats`.
#[derive(Clone, Copy, Debug, Default)]
pub struct Counters {
    /// Rays traced (camera, bounce and shadow).
    pub rays: u64,
    /// Texture lookup statistics per filter, indexed by `FilterKind as usize`.
    pub filters: [FilterStats; crate::texture::FilterKind::COUNT],
    /// BTF map lookups (one per hit on a BTF material).
    pub btf_lookups: u64,
    /// BTF evaluations (B at a light and view pair) made from those lookups.
    pub btf_evals: u64,
    /// Stored (view, light) pairs weighed by those evaluations.
    pub btf_pairs: u64,
    /// Geometry-map lookups of BTF materials (K/4 texture lookups per BTF lookup).
    pub btf_maps: FilterStats,
}

impl Counters {
    /// Moves the evaluation counts a BTF hit gathered into these counters.
    pub fn count_btf(&mut self, btf: &Option<(crate::btf::BtfSample, Frame)>) {
        if let Some((s, _)) = btf {
            self.btf_evals += s.evals.take();
            self.btf_pairs += s.pairs.take();
        }
    }
}

impl std::ops::AddAssign for Counters {
    fn add_assign(&mut self, o: Self) {
        self.rays += o.rays;
        self.btf_lookups += o.btf_lookups;
        self.btf_evals += o.btf_evals;
        self.btf_pairs += o.btf_pairs;
        self.btf_maps.merge(&o.btf_maps);
        for (a, b) in self.filters.iter_mut().zip(o.filters.iter()) {
            a.merge(b);
        }
    }
}

/// Everything an integrator reads.
pub struct RenderContext<'a> {
    /// The scene.
    pub scene: &'a Scene,
    /// Its BVH.
    pub accel: &'a Accel,
    /// Per-pixel spread (radians) of ray cones after diffuse bounces, already scaled like
    /// the camera's differentials.
    pub camera_spread: f32,
}

/// A light transport estimator.
pub trait Integrator: Sync {
    /// Estimates the radiance along camera sample `cam`'s ray.
    fn sample(&self, ctx: &RenderContext, cam: CameraSample, c: &mut Counters) -> PathSample;

    /// Estimates a batch of camera samples, appending `out[i]` for `cams[i]`: bit for bit what
    /// [`Integrator::sample`] gives for each, however the batch is split. An integrator that
    /// gains from running many paths together (a wavefront) overrides it.
    fn sample_batch(
        &self,
        ctx: &RenderContext,
        cams: Vec<CameraSample>,
        out: &mut Vec<PathSample>,
        c: &mut Counters,
    ) {
        out.extend(cams.into_iter().map(|cam| self.sample(ctx, cam, c)));
    }

    /// Whether [`Integrator::sample`] reads the camera ray's differentials (for texture
    /// footprints). Without, the render loop passes [`RayDifferential::none`] and saves the
    /// two extra camera directions.
    fn reads_differentials(&self) -> bool {
        true
    }
}

/// The integrator a scene asks for.
pub fn from_scene(scene: &Scene) -> Box<dyn Integrator> {
    match scene.integrator.kind {
        IntegratorKind::Albedo => Box::new(AlbedoIntegrator::new(scene)),
        IntegratorKind::Direct => Box::new(PathIntegrator::new(scene, 2, u32::MAX)),
        IntegratorKind::Path => Box::new(PathIntegrator::new(
            scene,
            scene.integrator.max_depth,
            path::RR_DEPTH,
        )),
    }
}

/// Evaluates a reflectance at a footprint; `u` feeds stochastic filtering.
pub fn eval_spectrum(
    scene: &Scene,
    s: Spectrum,
    fp: &UvFootprint,
    u: Vec4,
    c: &mut Counters,
) -> Vec3 {
    match s {
        Spectrum::Constant(c) => c,
        // Solid textures need the hit point: `surface_albedo` evaluates them.
        Spectrum::Solid(_) => Vec3::splat(0.5),
        Spectrum::Texture(i) => {
            let t = &scene.textures[i];
            let kind = scene.filter_override.unwrap_or(t.filter);
            t.lookup(fp, kind, u, &mut c.filters[kind as usize])
                .truncate()
        }
    }
}

/// A BTF material's filtered maps at a hit and its tile frame: x along the tangent
/// normalize(∂p/∂u) projected onto the shading plane, y along ±n × x with the sign that makes
/// it follow ∂p/∂v (so mirrored uvs mirror the angular frame too), z along the shading normal
/// turned towards `wi` (two-sided), then x and y turned by the material's `rotation` (less an
/// atlas texel's azimuth, [`crate::btf::atlas`]). `None`
/// for every other material.
pub fn surface_btf(
    scene: &Scene,
    si: &SurfaceInteraction,
    wi: Vec3,
    fp: &UvFootprint,
    u: Vec4,
    c: &mut Counters,
) -> Option<(crate::btf::BtfSample, Frame)> {
    let Material::Btf {
        texture,
        uv_scale,
        rotation,
        filter,
    } = &scene.materials[si.material]
    else {
        return None;
    };
    let n = if wi.dot(si.ng) < 0.0 { -si.ns } else { si.ns };
    let tangent = si.dpdu - n * n.dot(si.dpdu);
    let base = if tangent.length_squared() > 1e-20 {
        let t = tangent.normalize();
        let mut b = n.cross(t);
        if b.dot(si.dpdv) < 0.0 {
            b = -b;
        }
        Frame { s: t, t: b, n }
    } else {
        Frame::from_normal(n)
    };
    let (sr, cr) = rotation.sin_cos();
    // Tile coordinates R·(uv ∘ scale); the tile's x axis lies along Rᵀ·e_x in uv, its y along
    // Rᵀ·e_y.
    let to_tile = |v: Vec2| {
        let v = v * *uv_scale;
        Vec2::new(cr * v.x - sr * v.y, sr * v.x + cr * v.y)
    };
    // On an atlas the sample is turned by the texel's azimuth α: directions turn by −α more.
    let (sa, ca) = (rotation - texture.0.azimuth_at(to_tile(fp.uv))).sin_cos();
    let frame = Frame {
        s: base.s * ca - base.t * sa,
        t: base.s * sa + base.t * ca,
        n,
    };
    let kind = scene.filter_override.unwrap_or(*filter);
    c.btf_lookups += 1;
    let sample = texture.0.lookup(
        to_tile(fp.uv),
        to_tile(fp.duv_dx),
        to_tile(fp.duv_dy),
        kind,
        u,
        &mut c.btf_maps,
    );
    Some((sample, frame))
}

/// The BSDF at a hit and its local frame, given the hit's [`surface_albedo`] and, for a BTF
/// material, its [`surface_btf`]. Diffuse and mirror are two-sided (the frame faces `wi`); a
/// dielectric's frame keeps +z outside.
pub fn surface_bsdf<'a>(
    scene: &'a Scene,
    si: &SurfaceInteraction,
    wi: Vec3,
    albedo: Vec3,
    metal_rough: Vec2,
    btf: Option<&'a (crate::btf::BtfSample, Frame)>,
) -> (SurfaceBsdf<'a>, Frame) {
    let toward = if wi.dot(si.ng) < 0.0 { -si.ns } else { si.ns };
    match &scene.materials[si.material] {
        Material::Btf { texture, .. } => {
            let (sample, frame) = btf.expect("surface_btf is computed for BTF materials");
            (
                SurfaceBsdf::Btf(crate::bsdf::BtfBsdf {
                    texture: &texture.0,
                    sample,
                }),
                *frame,
            )
        }
        Material::Diffuse { .. } => (
            SurfaceBsdf::Diffuse(Diffuse { albedo }),
            Frame::from_normal(toward),
        ),
        &Material::Mirror { reflectance } => (
            SurfaceBsdf::Mirror(Mirror { reflectance }),
            Frame::from_normal(toward),
        ),
        &Material::Dielectric { ior } => (
            SurfaceBsdf::Dielectric(Dielectric { ior }),
            Frame::from_normal(si.ns),
        ),
        &Material::RoughConductor { alpha, eta, k, .. } => (
            SurfaceBsdf::RoughConductor(crate::bsdf::RoughConductor {
                ggx: crate::bsdf::microfacet::Ggx { alpha },
                eta,
                k,
                specular_reflectance: albedo,
            }),
            Frame::from_normal(toward),
        ),
        Material::RoughPlastic {
            alpha,
            int_ior,
            ext_ior,
            specular_reflectance,
            nonlinear,
            specular_weight,
            lut,
            ..
        } => (
            SurfaceBsdf::RoughPlastic(crate::bsdf::RoughPlastic {
                ggx: crate::bsdf::microfacet::Ggx { alpha: *alpha },
                eta: int_ior / ext_ior,
                diffuse: albedo,
                specular_reflectance: *specular_reflectance,
                nonlinear: *nonlinear,
                specular_weight: *specular_weight,
                lut,
                lut_hi: lut,
                lut_w: 0.0,
            }),
            Frame::from_normal(toward),
        ),
        Material::MetalRough {
            specular_weight,
            luts,
            ..
        } => {
            let (m, r) = (metal_rough.x, metal_rough.y);
            let ggx = crate::bsdf::microfacet::Ggx {
                alpha: (r * r).max(1e-3),
            };
            let x = r * (luts.len() - 1) as f32;
            let k = (x as usize).min(luts.len() - 2);
            (
                SurfaceBsdf::MetalRough(crate::bsdf::MetalRough {
                    metallic: m,
                    metal: crate::bsdf::RoughConductor {
                        ggx,
                        eta: Vec3::ZERO,
                        k: Vec3::ONE,
                        specular_reflectance: albedo,
                    },
                    dielectric: crate::bsdf::RoughPlastic {
                        ggx,
                        eta: 1.5,
                        diffuse: albedo,
                        specular_reflectance: Vec3::ONE,
                        nonlinear: false,
                        specular_weight: *specular_weight,
                        lut: &luts[k],
                        lut_hi: &luts[k + 1],
                        lut_w: x - k as f32,
                    },
                }),
                Frame::from_normal(toward),
            )
        }
    }
}

/// A glTF metal-rough material's (metallic, roughness) at the hit: the factors times the
/// texture's blue and green channels (one lookup with the texture's filter), clamped to [0, 1];
/// zero for every other material (which does not read it).
pub fn surface_metal_rough(
    scene: &Scene,
    si: &SurfaceInteraction,
    fp: &UvFootprint,
    u: Vec4,
    c: &mut Counters,
) -> Vec2 {
    let Material::MetalRough {
        metallic,
        roughness,
        texture,
        ..
    } = &scene.materials[si.material]
    else {
        return Vec2::ZERO;
    };
    let t = match texture {
        Some(i) => eval_spectrum(scene, Spectrum::Texture(*i), fp, u, c),
        None => Vec3::ONE,
    };
    Vec2::new(
        (metallic * t.z).clamp(0.0, 1.0),
        (roughness * t.y).clamp(0.0, 1.0),
    )
}

/// The spectrum a material's albedo ([`surface_albedo`]) is evaluated from, or the fixed
/// albedo of a material that has none (mirror reflectance, a BTF's mean, 1 for dielectrics).
fn albedo_spectrum(m: &Material) -> Result<Spectrum, Vec3> {
    match m {
        Material::Diffuse { albedo } => Ok(*albedo),
        Material::RoughPlastic {
            diffuse_reflectance,
            ..
        } => Ok(*diffuse_reflectance),
        Material::MetalRough { base, .. } => Ok(*base),
        Material::Mirror { reflectance } => Err(*reflectance),
        Material::Btf { texture, .. } => Err(texture.0.mean_albedo),
        Material::Dielectric { .. } => Err(Vec3::ONE),
        Material::RoughConductor {
            specular_reflectance,
            ..
        } => Ok(*specular_reflectance),
    }
}

/// The image texture a material's albedo is looked up in, if it is one: the lookup
/// [`surface_albedo`] makes, which the wavefront makes for a material's run of hits at once.
pub fn albedo_texture(m: &Material) -> Option<usize> {
    match albedo_spectrum(m) {
        Ok(Spectrum::Texture(i)) => Some(i),
        _ => None,
    }
}

/// The albedo reported by the `albedo` integrator and AOV, and the reflectance a BSDF is built
/// with: diffuse albedo (a diffuse's, a rough plastic's base), a rough conductor's specular
/// reflectance (one lookup when textured), mirror reflectance, and 1 for dielectrics (they
/// neither absorb nor emit).
pub fn surface_albedo(
    scene: &Scene,
    si: &SurfaceInteraction,
    fp: &UvFootprint,
    u: Vec4,
    c: &mut Counters,
) -> Vec3 {
    let albedo = match albedo_spectrum(&scene.materials[si.material]) {
        Ok(s) => s,
        Err(fixed) => return fixed,
    };
    match albedo {
        Spectrum::Solid(i) => {
            // The footprint in world units: the uv differentials through ∂p/∂u and ∂p/∂v;
            // then both it and the point in the shape's own coordinates, so the solid moves
            // with the object.
            let dx = si.dpdu * fp.duv_dx.x + si.dpdv * fp.duv_dx.y;
            let dy = si.dpdu * fp.duv_dy.x + si.dpdv * fp.duv_dy.y;
            let m = match si.shape {
                crate::scene::ShapeRef::Mesh(k) => scene.meshes[k].world_to_object,
                crate::scene::ShapeRef::Sphere(k) => scene.spheres[k].world_to_object,
            };
            let width = m
                .transform_vector3(dx)
                .length()
                .max(m.transform_vector3(dy).length());
            scene.solids[i].eval(m.transform_point3(si.p), width)
        }
        albedo => eval_spectrum(scene, albedo, fp, u, c),
    }
}
