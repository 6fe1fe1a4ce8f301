//! World-space geometry: triangle meshes and analytic spheres, each with a material and an
//! optional area emission.

use glam::{Mat4, Vec2, Vec3};

/// A triangle mesh in world space; winding is counter-clockwise seen from the front.
#[derive(Clone, Debug, Default)]
pub struct Mesh {
    /// Name for messages (file and object).
    pub name: String,
    /// Vertex positions.
    pub positions: Vec<Vec3>,
    /// Per-vertex shading normals, when the file has them.
    pub normals: Vec<Vec3>,
    /// Per-vertex texture coordinates (v = 0 at the image's bottom row), when present.
    pub uvs: Vec<Vec2>,
    /// Triangles as vertex indices.
    pub indices: Vec<[u32; 3]>,
    /// Index into the scene's materials.
    pub material: usize,
    /// Radiance emitted from the front side (counter-clockwise normal), if an area light.
    pub emission: Option<Vec3>,
    /// A texture (index into the scene's) the emission is multiplied by at each uv.
    pub emission_texture: Option<usize>,
    /// A tangent-space normal map (index into the scene's textures, linear, +x along ∂p/∂u,
    /// +y along ∂p/∂v, encoded as (n + 1)/2) and its scale on x and y (glTF's `scale`).
    pub normal_map: Option<(usize, f32)>,
    /// From world space back to the mesh's own (its file's, or the unit quad's) coordinates,
    /// undoing the scene's transform: solid textures are evaluated there, so they move with
    /// the object.
    pub world_to_object: Mat4,
}

impl Mesh {
    /// Vertices of triangle `i`.
    #[inline]
    pub fn triangle(&self, i: usize) -> [Vec3; 3] {
        let [a, b, c] = self.indices[i];
        [
            self.positions[a as usize],
            self.positions[b as usize],
            self.positions[c as usize],
        ]
    }

    /// Area of triangle `i`.
    pub fn triangle_area(&self, i: usize) -> f32 {
        let [a, b, c] = self.triangle(i);
        0.5 * (b - a).cross(c - a).length()
    }
}

/// An analytic sphere; its normal points outwards (emission too).
#[derive(Clone, Debug)]
pub struct Sphere {
    /// Centre.
    pub center: Vec3,
    /// Radius, > 0.
    pub radius: f32,
    /// Index into the scene's materials.
    pub material: usize,
    /// Radiance emitted outwards, if an area light.
    pub emission: Option<Vec3>,
    /// From world space to the sphere's own coordinates (centre at the origin, before the
    /// scene's transform), where solid textures are evaluated.
    pub world_to_object: Mat4,
}

/// A shape of either kind, addressed by index within its list.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ShapeRef {
    /// `scene.meshes[i]`.
    Mesh(usize),
    /// `scene.spheres[i]`.
    Sphere(usize),
}

/// The quad shape: [−1, 1]² in the z = 0 plane facing +z, uv (0, 0) at (−1, −1) and (1, 1) at
/// (1, 1), so an image shows upright seen from +z with +y up.
pub fn unit_quad(material: usize, emission: Option<Vec3>, name: String) -> Mesh {
    Mesh {
        name,
        positions: vec![
            Vec3::new(-1.0, -1.0, 0.0),
            Vec3::new(1.0, -1.0, 0.0),
            Vec3::new(1.0, 1.0, 0.0),
            Vec3::new(-1.0, 1.0, 0.0),
        ],
        normals: Vec::new(),
        uvs: vec![
            Vec2::new(0.0, 0.0),
            Vec2::new(1.0, 0.0),
            Vec2::new(1.0, 1.0),
            Vec2::new(0.0, 1.0),
        ],
        indices: vec![[0, 1, 2], [0, 2, 3]],
        material,
        emission,
        emission_texture: None,
        normal_map: None,
        world_to_object: Mat4::IDENTITY,
    }
}
