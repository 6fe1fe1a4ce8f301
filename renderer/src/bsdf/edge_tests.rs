//! Every BSDF's sampling at the edges of the unit square: u = 0 and u just below 1 in each
//! dimension, at normal, oblique and grazing incidence, from above and (for the transmitting
//! one) below. A sample must be refused or be finite with a positive density: a sampler that
//! returns 0 or 1 − ε once in 2²⁴ draws must not turn a path into NaN.

use super::dielectric::Dielectric;
use super::diffuse::Diffuse;
use super::metal_rough::MetalRough;
use super::microfacet::Ggx;
use super::mirror::Mirror;
use super::rough_conductor::RoughConductor;
use super::rough_plastic::{CoatingLut, RoughPlastic};
use super::Bsdf;
use glam::{Vec2, Vec3};

use crate::sampling::{unit_square_edges, UNIT_EDGES};

fn incidences() -> Vec<Vec3> {
    let mut v = vec![Vec3::Z];
    for cos in [0.7f32, 0.05, 1e-4, 0.0] {
        let sin = (1.0 - cos * cos).sqrt();
        v.push(Vec3::new(sin, 0.0, cos));
        v.push(Vec3::new(0.0, -sin, -cos).normalize());
    }
    v
}

fn check(name: &str, b: &dyn Bsdf) {
    for wi in incidences() {
        for u1 in UNIT_EDGES {
            for u2 in unit_square_edges() {
                let Some(s) = b.sample(wi, u1, u2) else {
                    continue;
                };
                let ok = s.wo.is_finite()
                    && (s.wo.length() - 1.0).abs() < 1e-3
                    && s.weight.is_finite()
                    && s.pdf.is_finite()
                    && s.pdf > 0.0;
                assert!(ok, "{name}: wi {wi} u ({u1}, {u2}) gave {s:?}");
            }
        }
    }
}

#[test]
fn sampling_at_the_edges_of_the_unit_square_is_finite() {
    let lut = CoatingLut::new(0.3, 1.5);
    let ggx = |alpha| Ggx { alpha };
    let conductor = |alpha| RoughConductor {
        ggx: ggx(alpha),
        eta: Vec3::new(0.2, 0.9, 1.1),
        k: Vec3::new(3.0, 2.4, 2.2),
        specular_reflectance: Vec3::ONE,
    };
    let plastic = RoughPlastic {
        ggx: ggx(0.3),
        eta: 1.5,
        diffuse: Vec3::new(0.8, 0.4, 0.1),
        specular_reflectance: Vec3::ONE,
        nonlinear: false,
        specular_weight: 0.5,
        lut: &lut,
        lut_hi: &lut,
        lut_w: 0.0,
    };
    check(
        "diffuse",
        &Diffuse {
            albedo: Vec3::splat(0.5),
        },
    );
    check(
        "mirror",
        &Mirror {
            reflectance: Vec3::ONE,
        },
    );
    check("dielectric", &Dielectric { ior: 1.5 });
    for alpha in [1e-3, 0.3, 1.0] {
        check("conductor", &conductor(alpha));
    }
    check("plastic", &plastic);
    check(
        "metal-rough",
        &MetalRough {
            metallic: 0.5,
            metal: conductor(0.3),
            dielectric: plastic,
        },
    );
}

#[test]
fn btf_sampling_at_the_edges_of_the_unit_square_is_finite() {
    use super::btf::BtfBsdf;
    use crate::btf::{test_btf::analytic, BtfTexture, Dome, InterpolationKind};
    use crate::texture::FilterKind;
    let (b, _) = analytic(&Dome::ubo2014(), 4, 4).compress(8, 1).unwrap();
    let filter = FilterKind::Bilinear;
    let tex = BtfTexture::new(&b, filter, 8.0, InterpolationKind::Barycentric).unwrap();
    let uv = Vec2::new(0.3, 0.6);
    let u = glam::Vec4::splat(0.5);
    let sample = tex.lookup(
        uv,
        Vec2::ZERO,
        Vec2::ZERO,
        filter,
        u,
        &mut Default::default(),
    );
    check(
        "btf",
        &BtfBsdf {
            texture: &tex,
            sample: &sample,
        },
    );
}
