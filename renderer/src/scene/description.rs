//! What a loader produces before defaults are filled in and area lights are made: the one
//! meeting point of the TOML, OBJ and glTF front ends.

use super::frame::{frame_bounds, world_bounds};
use super::{Film, IntegratorSettings, Material, Mesh, Scene, Sphere};
use crate::camera::{Camera, FovAxis};
use crate::error::{Error, Result};
use crate::light::{AreaLight, ConstantLight, DirectionalLight, Light};
use crate::texture::ImageTexture;
use glam::Vec3;
use std::path::PathBuf;

/// A camera as a file describes it (size comes from the film).
#[derive(Clone, Copy, Debug)]
pub struct CameraSpec {
    /// Eye position.
    pub eye: Vec3,
    /// Point looked at.
    pub target: Vec3,
    /// Up vector.
    pub up: Vec3,
    /// Field of view in degrees.
    pub fov: f32,
    /// Axis the field of view spans.
    pub fov_axis: FovAxis,
    /// Orthographic: half the view's height in world units (`fov` is then unused).
    pub ortho: Option<f32>,
}

impl CameraSpec {
    /// Why this camera cannot form a view (eye equal to target, or up along the view
    /// direction), or `None` when it can. The one check every camera passes, still or on a path.
    pub fn degenerate(&self) -> Option<&'static str> {
        let view = self.target - self.eye;
        (view.length_squared() == 0.0 || view.cross(self.up).length_squared() == 0.0)
            .then_some("eye equals target, or up is parallel to the view direction")
    }

    /// The camera this describes, for an image of `width` × `height` pixels.
    pub fn camera(&self, width: u32, height: u32) -> Camera {
        let c = Camera::look_at(
            self.eye,
            self.target,
            self.up,
            self.fov,
            self.fov_axis,
            width,
            height,
        );
        match self.ortho {
            Some(h) => c.orthographic(h),
            None => c,
        }
    }
}

/// A scene as loaded, before defaults.
#[derive(Debug)]
pub struct Description {
    /// The file it came from (for messages).
    pub source: PathBuf,
    /// Image settings.
    pub film: Film,
    /// The camera, if the file has one.
    pub camera: Option<CameraSpec>,
    /// The camera's keyframed path, if the file has one (`camera` is then its first frame).
    pub camera_path: Option<super::camera_path::CameraPath>,
    /// Integrator settings.
    pub integrator: IntegratorSettings,
    /// Image textures.
    pub textures: Vec<ImageTexture>,
    /// Solid (3D procedural) textures.
    pub solids: Vec<super::synth_texture::SolidTexture>,
    /// Materials.
    pub materials: Vec<Material>,
    /// Meshes (world space).
    pub meshes: Vec<Mesh>,
    /// Spheres (world space).
    pub spheres: Vec<Sphere>,
    /// Lights other than area lights.
    pub lights: Vec<Light>,
    /// Notes collected while loading.
    pub notes: Vec<String>,
    /// The filter of file textures that do not choose one (OBJ maps, glTF textures with a
    /// mipmapped or no `minFilter`).
    pub default_filter: crate::texture::FilterKind,
    /// The textures whose filter is [`Self::default_filter`] because their file chose none
    /// (`weft render --default-filter` changes exactly these).
    pub defaulted_filters: Vec<usize>,
    /// Whether emissive surfaces light the scene on their own (TOML and OBJ, whose `Ke` marks
    /// lamps: no default lighting is added; glTF, whose emission is a label's or a screen's
    /// glow: a file without lights still gets the default lighting).
    pub emitters_are_lights: bool,
}

/// Radiance of the default sky: a neutral grey, so that white surfaces stand out against it.
pub const DEFAULT_SKY: f32 = 0.3;
/// Irradiance (W/m²) of the default sun.
pub const DEFAULT_SUN: f32 = 3.0;
/// Azimuth (from +z towards +x) and elevation of the default sun, in degrees: high over the
/// left shoulder of the default three-quarter view ([`super::frame::VIEW_AZIMUTH`]), fixed in
/// the world so that moving the camera does not move the light.
pub const DEFAULT_SUN_DIRECTION: [f32; 2] = [-10.0, 45.0];

impl Description {
    /// An empty description for `source` with default settings.
    pub fn new(source: PathBuf) -> Self {
        Description {
            source,
            film: Film::default(),
            camera: None,
            camera_path: None,
            integrator: IntegratorSettings {
                kind: Default::default(),
                max_depth: -1,
            },
            textures: Vec::new(),
            solids: Vec::new(),
            materials: Vec::new(),
            meshes: Vec::new(),
            spheres: Vec::new(),
            lights: Vec::new(),
            notes: Vec::new(),
            default_filter: crate::texture::FilterKind::Trilinear,
            defaulted_filters: Vec::new(),
            emitters_are_lights: true,
        }
    }

    /// Replaces the filter of the textures that did not choose one by `filter`.
    pub fn set_default_filter(&mut self, filter: crate::texture::FilterKind) {
        self.default_filter = filter;
        for &i in &self.defaulted_filters {
            self.textures[i].filter = filter;
        }
    }

    /// Lighting for a scene without lights: a grey sky of radiance [`DEFAULT_SKY`] and a sun
    /// of irradiance [`DEFAULT_SUN`] from [`DEFAULT_SUN_DIRECTION`], so that shapes show
    /// shading and shadows.
    fn add_default_lighting(&mut self) {
        let [az, el] = DEFAULT_SUN_DIRECTION.map(f32::to_radians);
        let towards_sun = Vec3::new(az.sin() * el.cos(), el.sin(), az.cos() * el.cos());
        if self.integrator.kind != super::IntegratorKind::Albedo {
            self.notes.push(format!(
                "{}: no lights; adding a grey sky of radiance {DEFAULT_SKY} and a sun of \
                 irradiance {DEFAULT_SUN} W/m² from high over the default view's left shoulder",
                self.source.display()
            ));
        }
        self.lights.push(Light::Constant(ConstantLight {
            radiance: Vec3::splat(DEFAULT_SKY),
        }));
        self.lights.push(Light::Directional(DirectionalLight {
            direction: -towards_sun,
            irradiance: Vec3::splat(DEFAULT_SUN),
        }));
    }

    /// Validates geometry, fills in a camera and a sky when missing, and makes area lights.
    pub fn build(mut self) -> Result<Scene> {
        for m in &self.meshes {
            if let Some(p) = m.positions.iter().find(|p| !p.is_finite()) {
                return Err(Error::file(
                    &self.source,
                    format!("mesh `{}` has a non-finite vertex {p}", m.name),
                ));
            }
            let n = m.positions.len() as u32;
            if let Some(t) = m.indices.iter().find(|t| t.iter().any(|&i| i >= n)) {
                return Err(Error::file(
                    &self.source,
                    format!(
                        "mesh `{}` indexes vertex {} of {n}",
                        m.name,
                        t.iter().max().unwrap()
                    ),
                ));
            }
        }
        let bounds = world_bounds(&self.meshes, &self.spheres);
        let camera_spec = match self.camera {
            Some(c) => c,
            None => {
                let Some(b) = bounds else {
                    return Err(Error::file(
                        &self.source,
                        "scene has no geometry and no camera",
                    ));
                };
                self.notes.push(format!(
                    "{}: no camera; framing the scene's bounding box",
                    self.source.display()
                ));
                frame_bounds(b, self.film.width, self.film.height)
            }
        };
        let emissive = self.meshes.iter().any(|m| m.emission.is_some())
            || self.spheres.iter().any(|s| s.emission.is_some());
        if self.lights.is_empty() && !(emissive && self.emitters_are_lights) {
            self.add_default_lighting();
        }
        let envs: Vec<usize> = self
            .lights
            .iter()
            .enumerate()
            .filter(|(_, l)| matches!(l, Light::Constant(_) | Light::EnvMap(_)))
            .map(|(i, _)| i)
            .collect();
        if envs.len() > 1 {
            return Err(Error::file(
                &self.source,
                "more than one environment light (constant or envmap); keep one",
            ));
        }
        let mut lights = self.lights;
        let mut mesh_lights = vec![None; self.meshes.len()];
        for (i, m) in self.meshes.iter().enumerate() {
            if let Some(e) = m.emission {
                mesh_lights[i] = Some(lights.len());
                let mut light = AreaLight::from_mesh(m, e);
                if let Some(t) = m.emission_texture.and_then(|t| self.textures.get(t)) {
                    light = light.with_texture(t.image.clone(), t.wrap, m);
                }
                lights.push(Light::Area(light));
            }
        }
        let mut sphere_lights = vec![None; self.spheres.len()];
        for (i, s) in self.spheres.iter().enumerate() {
            if let Some(e) = s.emission {
                sphere_lights[i] = Some(lights.len());
                lights.push(Light::Area(AreaLight::from_sphere(s, e)));
            }
        }
        let c = camera_spec;
        if let Some(why) = c.degenerate() {
            return Err(Error::file(&self.source, format!("camera: {why}")));
        }
        let camera = c.camera(self.film.width, self.film.height);
        if self.materials.is_empty() {
            self.materials.push(Material::default());
        }
        Ok(Scene {
            film: self.film,
            camera,
            camera_spec: c,
            camera_path: self.camera_path,
            integrator: self.integrator,
            textures: self.textures,
            solids: self.solids,
            materials: self.materials,
            meshes: self.meshes,
            spheres: self.spheres,
            lights,
            mesh_lights,
            sphere_lights,
            environment: envs.first().copied(),
            filter_override: None,
            notes: self.notes,
        })
    }
}
