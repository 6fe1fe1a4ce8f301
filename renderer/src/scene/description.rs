//! What a loader produces before defaults are filled in and area lights are made: the one
//! meeting point of the TOML, OBJ and glTF front ends.

use super::frame::{frame_bounds, world_bounds};
use super::{Film, IntegratorSettings, Material, Mesh, Scene, Sphere};
use crate::camera::{Camera, FovAxis};
use crate::error::{Error, Result};
use crate::light::{AreaLight, ConstantLight, Light};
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
}

impl CameraSpec {
    /// The camera this describes, for an image of `width` × `height` pixels.
    pub fn camera(&self, width: u32, height: u32) -> Camera {
        Camera::look_at(
            self.eye,
            self.target,
            self.up,
            self.fov,
            self.fov_axis,
            width,
            height,
        )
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
}

impl Description {
    /// An empty description for `source` with default settings.
    pub fn new(source: PathBuf) -> Self {
        Description {
            source,
            film: Film::default(),
            camera: None,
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
        }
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
                frame_bounds(b)
            }
        };
        let emissive = self.meshes.iter().any(|m| m.emission.is_some())
            || self.spheres.iter().any(|s| s.emission.is_some());
        if self.lights.is_empty() && !emissive {
            self.notes.push(format!(
                "{}: no lights; adding a constant white sky of radiance 1",
                self.source.display()
            ));
            self.lights.push(Light::Constant(ConstantLight {
                radiance: Vec3::ONE,
            }));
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
                lights.push(Light::Area(AreaLight::from_mesh(m, e)));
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
        if (c.target - c.eye).length_squared() == 0.0
            || (c.target - c.eye).cross(c.up).length_squared() == 0.0
        {
            return Err(Error::file(
                &self.source,
                "camera: eye equals target, or up is parallel to the view direction",
            ));
        }
        let camera = c.camera(self.film.width, self.film.height);
        if self.materials.is_empty() {
            self.materials.push(Material::default());
        }
        Ok(Scene {
            film: self.film,
            camera,
            camera_spec: c,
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
