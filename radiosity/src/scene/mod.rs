//! Scenes: Lambertian materials, triangle meshes, area lights and a camera, validated once
//! and packed with their BVH for the integrators.

pub mod autocamera;
pub mod brdf;
pub mod builtin;
pub mod camera;
pub mod cornell;
pub mod dielectric;
pub mod file_numbers;
pub mod geometry;
pub mod light;
pub mod loader;
pub mod material;
mod obj_lines;
pub mod scene_file;

use crate::error::{Error, Result};
use crate::scene::camera::Camera;
use crate::scene::geometry::{Aabb, Ray, TriInfo, mean3};
use crate::scene::light::LightSampler;
pub use crate::scene::material::Material;
use crate::trace::bvh::{Bvh, Hit};
use crate::trace::occluders::Occluders;
use glam::Vec3;

/// Index of a material inside its [`SceneBuilder`] / [`Scene`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct MaterialId(pub u32);

/// Collects materials, meshes and a camera, and validates them into a [`Scene`].
///
/// ```
/// use glam::Vec3;
/// use radiosity::{Camera, Material, SceneBuilder};
/// let mut b = SceneBuilder::new();
/// let white = b.material(Material::diffuse("white", Vec3::splat(0.5)));
/// let lamp = b.material(Material::emissive("lamp", Vec3::ZERO, Vec3::ONE));
/// b.quad("floor", [Vec3::new(-1., 0., -1.), Vec3::new(-1., 0., 1.), Vec3::new(1., 0., 1.), Vec3::new(1., 0., -1.)], white);
/// b.quad("lamp", [Vec3::new(-0.2, 1., -0.2), Vec3::new(0.2, 1., -0.2), Vec3::new(0.2, 1., 0.2), Vec3::new(-0.2, 1., 0.2)], lamp);
/// b.camera(Camera::new(Vec3::new(0., 0.5, -3.), Vec3::Z, Vec3::Y, 40.).unwrap());
/// let scene = b.build().unwrap();
/// assert_eq!(scene.triangle_count(), 4);
/// ```
#[derive(Clone, Debug, Default)]
pub struct SceneBuilder {
    materials: Vec<Material>,
    meshes: Vec<MeshInput>,
    camera: Option<Camera>,
    notes: Vec<String>,
}

#[derive(Clone, Debug)]
struct MeshInput {
    name: String,
    positions: Vec<Vec3>,
    indices: Vec<[u32; 3]>,
    material: MaterialId,
}

impl SceneBuilder {
    /// An empty builder.
    pub fn new() -> Self {
        Self::default()
    }

    /// Adds a material and returns its id.
    pub fn material(&mut self, m: Material) -> MaterialId {
        self.materials.push(m);
        MaterialId(self.materials.len() as u32 - 1)
    }

    /// The (first) material called `name`, to change it before the scene is built.
    pub fn material_by_name(&mut self, name: &str) -> Option<&mut Material> {
        self.materials.iter_mut().find(|m| m.name == name)
    }

    /// Gives every mesh whose name starts with `prefix` the material `material` (the built-in
    /// scene variants swap a block's material this way).
    pub fn set_material_of_meshes(&mut self, prefix: &str, material: MaterialId) {
        for m in self
            .meshes
            .iter_mut()
            .filter(|m| m.name.starts_with(prefix))
        {
            m.material = material;
        }
    }

    /// Adds an indexed triangle mesh with one material.
    pub fn mesh(
        &mut self,
        name: impl Into<String>,
        positions: Vec<Vec3>,
        indices: Vec<[u32; 3]>,
        material: MaterialId,
    ) {
        self.meshes.push(MeshInput {
            name: name.into(),
            positions,
            indices,
            material,
        });
    }

    /// Adds a planar quad `v0 v1 v2 v3`, split as `(v0,v1,v2)` and `(v0,v2,v3)` (the Cornell
    /// data's convention, which matters only for its slightly non-planar red wall).
    pub fn quad(&mut self, name: impl Into<String>, v: [Vec3; 4], material: MaterialId) {
        self.mesh(name, v.to_vec(), vec![[0, 1, 2], [0, 2, 3]], material);
    }

    /// Adds a sphere of `radius` about `center`, tessellated into `stacks` latitude bands and
    /// `slices` longitude sectors (at least 2 and 3; fewer are raised to those), its front faces
    /// pointing out (as glass needs, see [`crate::scene::dielectric`]).
    ///
    /// ```
    /// use glam::Vec3;
    /// use radiosity::{Material, SceneBuilder};
    /// let mut b = SceneBuilder::new();
    /// let g = b.material(Material::glass("glass", 1.5));
    /// b.sphere("ball", Vec3::ZERO, 1.0, 8, 16, g);
    /// // Two caps of triangles and quads (two triangles) in between.
    /// # let lamp = b.material(Material::emissive("lamp", Vec3::ZERO, Vec3::ONE));
    /// # b.quad("lamp", [Vec3::new(-0.2, 3., -0.2), Vec3::new(0.2, 3., -0.2), Vec3::new(0.2, 3., 0.2), Vec3::new(-0.2, 3., 0.2)], lamp);
    /// # b.camera(radiosity::Camera::new(Vec3::new(0., 0.5, -5.), Vec3::Z, Vec3::Y, 40.).unwrap());
    /// let s = b.build().unwrap();
    /// assert_eq!(s.triangle_count(), 2 * 16 + 2 * 16 * 6 + 2);
    /// for i in 0..2 * 16 * 7 {
    ///     assert!(s.triangle_normal(i).dot(s.triangle(i)[0]) > 0.0); // outwards
    /// }
    /// ```
    pub fn sphere(
        &mut self,
        name: impl Into<String>,
        center: Vec3,
        radius: f32,
        stacks: u32,
        slices: u32,
        material: MaterialId,
    ) {
        let (stacks, slices) = (stacks.max(2), slices.max(3));
        // Vertex 0 is the south pole, 1 the north pole, then the rings south to north.
        let mut positions = vec![center - Vec3::Y * radius, center + Vec3::Y * radius];
        for i in 1..stacks {
            let theta = std::f32::consts::PI * i as f32 / stacks as f32;
            for j in 0..slices {
                let phi = std::f32::consts::TAU * j as f32 / slices as f32;
                let d = Vec3::new(
                    theta.sin() * phi.cos(),
                    -theta.cos(),
                    theta.sin() * phi.sin(),
                );
                positions.push(center + d * radius);
            }
        }
        let at = |i: u32, j: u32| 2 + (i - 1) * slices + j % slices;
        let mut indices = Vec::new();
        for j in 0..slices {
            // Counter-clockwise seen from outside: the normal (v1 − v0) × (v2 − v0) points out.
            indices.push([0, at(1, j), at(1, j + 1)]);
            indices.push([1, at(stacks - 1, j + 1), at(stacks - 1, j)]);
            for i in 1..stacks - 1 {
                let (a, b, c, d) = (at(i, j), at(i, j + 1), at(i + 1, j + 1), at(i + 1, j));
                indices.push([a, d, c]);
                indices.push([a, c, b]);
            }
        }
        self.mesh(name, positions, indices, material);
    }

    /// Sets the camera.
    pub fn camera(&mut self, camera: Camera) {
        self.camera = Some(camera);
    }

    /// Records something the user should know about how the input was read (the scene keeps
    /// it: [`Scene::notes`]).
    pub fn note(&mut self, note: impl Into<String>) {
        self.notes.push(note.into());
    }

    /// Validates everything and builds the BVH and the light sampler.
    ///
    /// Fails with a typed error for: no triangles, a non-finite vertex, an index out of range,
    /// a degenerate triangle, an invalid material (an emission past
    /// [`material::MAX_EMISSION`] included, alone or in all), an unknown material id, no light,
    /// no camera.
    pub fn build(self) -> Result<Scene> {
        for m in &self.materials {
            m.validate()?;
        }
        let camera = self
            .camera
            .ok_or_else(|| Error::InvalidCamera("the scene has no camera".into()))?;
        let mut tris = Vec::new();
        let mut info = Vec::new();
        let mut bounds = Aabb::EMPTY;
        for mesh in &self.meshes {
            if mesh.material.0 as usize >= self.materials.len() {
                return Err(Error::InvalidMaterial {
                    name: format!("#{}", mesh.material.0),
                    reason: format!("mesh '{}' uses a material that was never added", mesh.name),
                });
            }
            for (i, p) in mesh.positions.iter().enumerate() {
                if !p.is_finite() {
                    return Err(Error::NonFiniteVertex {
                        mesh: mesh.name.clone(),
                        vertex: i,
                        value: p.to_array(),
                    });
                }
                bounds.grow(*p);
            }
        }
        if self.meshes.iter().all(|m| m.indices.is_empty()) {
            return Err(Error::EmptyScene);
        }
        let diag = bounds.diagonal();
        for (mi, mesh) in self.meshes.iter().enumerate() {
            for (ti, idx) in mesh.indices.iter().enumerate() {
                let mut v = [Vec3::ZERO; 3];
                for (k, &j) in idx.iter().enumerate() {
                    v[k] = *mesh
                        .positions
                        .get(j as usize)
                        .ok_or_else(|| Error::BadIndex {
                            mesh: mesh.name.clone(),
                            triangle: ti,
                            index: j,
                            count: mesh.positions.len(),
                        })?;
                }
                let c = (v[1] - v[0]).cross(v[2] - v[0]);
                let area = 0.5 * c.length();
                if area.is_nan() || is_degenerate_area(area, diag) || !c.is_finite() {
                    return Err(Error::DegenerateTriangle {
                        mesh: mesh.name.clone(),
                        triangle: ti,
                    });
                }
                tris.push(v);
                info.push(TriInfo {
                    normal: c / (2.0 * area),
                    area,
                    material: mesh.material.0,
                    mesh: mi as u32,
                });
            }
        }
        check_emitted_flux(&self.materials, &info)?;
        let lights = LightSampler::new(&tris, &info, &self.materials).ok_or(Error::NoLight)?;
        // Keller's ρ̄: the area-weighted mean reflectance (channel average) of the scene.
        let total_area: f64 = info.iter().map(|t| f64::from(t.area)).sum();
        let rho_sum: f64 = info
            .iter()
            .map(|t| {
                f64::from(t.area)
                    * f64::from(mean3(
                        self.materials[t.material as usize].brdf().normal_albedo(),
                    ))
            })
            .sum();
        let average_reflectivity = (rho_sum / total_area) as f32;
        // Ray offsets scale with the largest coordinate magnitude: that is what sets the
        // absolute rounding error of f32 positions (a fixed epsilon fails for scenes in km or µm).
        let ray_epsilon = 64.0 * f32::EPSILON * bounds.max_abs().max(diag);
        let bvh = Bvh::build(&tris);
        let occluders = Occluders::build(&tris, bounds.max_abs().max(diag));
        Ok(Scene {
            notes: self.notes,
            materials: self.materials,
            mesh_names: self.meshes.into_iter().map(|m| m.name).collect(),
            tris,
            info,
            bvh,
            occluders,
            lights,
            camera,
            bounds,
            ray_epsilon,
            average_reflectivity,
            total_area,
        })
    }
}

/// Refuses a scene whose luminaires emit more than [`material::MAX_EMISSION`] in all, as
/// `π·Σ max(Le)·A` summed in `f64` (each emission and area is finite, their product in `f32`
/// need not be), naming the material that emits the most. The walk divides this flux among
/// the VPLs in `f32`; past the bound a VPL's flux times the transport's factors can overflow
/// to infinity, and infinity times a zero factor is NaN.
fn check_emitted_flux(materials: &[Material], info: &[TriInfo]) -> Result<()> {
    let mut flux = vec![(0.0f64, 0.0f64); materials.len()];
    for t in info {
        let m = &materials[t.material as usize];
        if m.is_emissive() {
            let area = f64::from(t.area);
            let f = &mut flux[t.material as usize];
            f.0 += std::f64::consts::PI * f64::from(m.emission.max_element()) * area;
            f.1 += area;
        }
    }
    let total: f64 = flux.iter().map(|f| f.0).sum();
    let limit = f64::from(material::MAX_EMISSION);
    let brightest = flux
        .iter()
        .enumerate()
        .max_by(|a, b| a.1.0.total_cmp(&b.1.0));
    let Some((k, (most, area))) = brightest.filter(|_| total > limit) else {
        return Ok(());
    };
    let e = materials[k].emission;
    Err(Error::InvalidMaterial {
        name: materials[k].name.clone(),
        reason: format!(
            "emission [{:e}, {:e}, {:e}] over an area of {area:.4e} emits a flux of {most:.4e}; \
             the scene's luminaires may emit at most {:e} in all (π·Σ Le·A), past which the \
             f32 light transport can overflow: scale the emissions or the scene's units down",
            e.x,
            e.y,
            e.z,
            material::MAX_EMISSION
        ),
    })
}

/// Whether a triangle of area `area` is degenerate in a scene of diagonal `diag`: an area
/// below (1e-6·diagonal)² is rounding noise, and its normal would be meaningless.
pub(crate) fn is_degenerate_area(area: f32, diag: f32) -> bool {
    area <= (1e-6 * diag) * (1e-6 * diag)
}

/// A validated scene with its acceleration structure and light sampler.
#[derive(Clone, Debug)]
pub struct Scene {
    notes: Vec<String>,
    materials: Vec<Material>,
    mesh_names: Vec<String>,
    tris: Vec<[Vec3; 3]>,
    info: Vec<TriInfo>,
    bvh: Bvh,
    /// The triangles that can block a segment between two surface points; shadow rays only
    /// test these (see the `occluders` module).
    occluders: Occluders,
    lights: LightSampler,
    camera: Camera,
    bounds: Aabb,
    ray_epsilon: f32,
    average_reflectivity: f32,
    total_area: f64,
}

/// What a ray hit: position, the geometric normal oriented towards the ray's origin, and material.
#[derive(Clone, Copy, Debug)]
pub struct SurfaceHit {
    /// Hit position (from barycentrics, which is more accurate than `o + t·d`).
    pub position: Vec3,
    /// Unit geometric normal on the side the ray came from (reflectors are two-sided).
    pub normal: Vec3,
    /// Whether the ray hit the front face (the side emission leaves from).
    pub front_face: bool,
    /// Ray parameter.
    pub t: f32,
    /// Triangle index.
    pub triangle: u32,
    /// Material index.
    pub material: u32,
}

impl Scene {
    /// What loading the scene has to say about how its input was read (for example, MTL
    /// materials this renderer cannot show as written); empty for most scenes.
    pub fn notes(&self) -> &[String] {
        &self.notes
    }

    /// The camera.
    pub fn camera(&self) -> &Camera {
        &self.camera
    }

    /// Replaces the camera (scene files and tests reuse geometry with another view).
    pub fn set_camera(&mut self, camera: Camera) {
        self.camera = camera;
    }

    /// The materials, indexed by [`SurfaceHit::material`].
    pub fn materials(&self) -> &[Material] {
        &self.materials
    }

    /// Whether any material has a glossy lobe (else the integrators take their Lambertian
    /// fast paths).
    pub fn has_glossy(&self) -> bool {
        self.materials.iter().any(|m| m.brdf().is_glossy())
    }

    /// Whether any material is an ideal mirror.
    pub fn has_mirror(&self) -> bool {
        self.materials.iter().any(|m| m.brdf().is_mirror())
    }

    /// Whether any material is glass (an ideal dielectric).
    pub fn has_glass(&self) -> bool {
        self.materials.iter().any(|m| m.brdf().is_glass())
    }

    /// Whether any material is purely specular, a mirror or glass (else no specular chain is
    /// ever traced and the integrators skip them).
    ///
    /// ```
    /// let s = radiosity::scene::cornell::cornell_variant("cornell-glass").unwrap();
    /// assert!(s.has_glass() && s.has_specular() && !s.has_mirror());
    /// assert!(!radiosity::cornell_box().unwrap().has_specular());
    /// ```
    pub fn has_specular(&self) -> bool {
        self.materials.iter().any(|m| m.brdf().is_specular())
    }

    /// Whether every material is Lambertian: no glossy lobe, mirror or glass (the integrators'
    /// fast paths, and the interleaving filter, which demodulates a diffuse albedo).
    ///
    /// ```
    /// use radiosity::scene::cornell::cornell_variant;
    /// assert!(radiosity::cornell_box()?.is_lambertian());
    /// assert!(!cornell_variant("cornell-glossy")?.is_lambertian());
    /// assert!(!cornell_variant("cornell-mirror")?.is_lambertian());
    /// # Ok::<(), radiosity::Error>(())
    /// ```
    pub fn is_lambertian(&self) -> bool {
        !(self.has_glossy() || self.has_specular())
    }

    /// The material of a hit.
    pub fn material(&self, index: u32) -> &Material {
        &self.materials[index as usize]
    }

    /// Number of triangles.
    pub fn triangle_count(&self) -> usize {
        self.tris.len()
    }

    /// Vertices of triangle `i`.
    pub fn triangle(&self, i: usize) -> [Vec3; 3] {
        self.tris[i]
    }

    /// Unit geometric (front-face) normal of triangle `i`.
    pub fn triangle_normal(&self, i: usize) -> Vec3 {
        self.info[i].normal
    }

    /// Area of triangle `i`.
    pub fn triangle_area(&self, i: usize) -> f32 {
        self.info[i].area
    }

    /// Name of the mesh triangle `i` belongs to.
    pub fn triangle_mesh_name(&self, i: usize) -> &str {
        &self.mesh_names[self.info[i].mesh as usize]
    }

    /// Material index of triangle `i`.
    pub fn triangle_material(&self, i: usize) -> u32 {
        self.info[i].material
    }

    /// Total surface area.
    pub fn total_area(&self) -> f64 {
        self.total_area
    }

    /// The BVH.
    pub fn bvh(&self) -> &Bvh {
        &self.bvh
    }

    /// The luminaires and their power-proportional sampler.
    pub fn lights(&self) -> &LightSampler {
        &self.lights
    }

    /// Bounding box of all geometry.
    pub fn bounds(&self) -> Aabb {
        self.bounds
    }

    /// The scale-aware ray offset: 64 ulps of the largest coordinate magnitude.
    pub fn ray_epsilon(&self) -> f32 {
        self.ray_epsilon
    }

    /// Keller's ρ̄: the area-weighted mean reflectance (averaged over the three channels).
    pub fn average_reflectivity(&self) -> f32 {
        self.average_reflectivity
    }

    /// Closest hit along `ray` with `t < tmax`, with its surface data.
    #[inline]
    pub fn intersect(&self, ray: &Ray, tmax: f32) -> Option<SurfaceHit> {
        let h = self.bvh.closest_hit(ray, tmax)?;
        Some(self.surface(ray, &h))
    }

    /// Whether anything blocks `ray` for `0 < t < tmax`.
    #[inline]
    pub fn occluded(&self, ray: &Ray, tmax: f32) -> bool {
        self.bvh.occluded(ray, tmax)
    }

    /// Whether anything blocks the segment from `origin` to `end`, both points on (or within
    /// the ray epsilon of) the scene's surfaces — the shadow ray of a gather or of next-event
    /// estimation. Faster than [`Scene::occluded`]: it only visits the triangles that can
    /// block such a segment (enclosing walls cannot), so it must not be used for rays that
    /// start or end away from the geometry.
    ///
    /// ```
    /// # fn main() -> Result<(), radiosity::Error> {
    /// let scene = radiosity::scene::cornell::cornell_box()?;
    /// let floor = glam::Vec3::new(278.0, 1.0, 279.0);
    /// let ceiling = glam::Vec3::new(278.0, 547.0, 279.0);
    /// // Straight up from the middle of the floor: nothing in between.
    /// assert!(!scene.segment_occluded(floor, ceiling));
    /// // Up through the tall block (its footprint is centred near x = 368, z = 351).
    /// let under_tall = glam::Vec3::new(368.0, 1.0, 351.0);
    /// assert!(scene.segment_occluded(under_tall, glam::Vec3::new(368.0, 547.0, 351.0)));
    /// // Only the blocks' faces can block such segments; the walls never do.
    /// assert!(scene.occluder_count() < scene.triangle_count());
    /// # Ok(())
    /// # }
    /// ```
    #[inline]
    pub fn segment_occluded(&self, origin: Vec3, end: Vec3) -> bool {
        self.occluders.segment_occluded(origin, end)
    }

    /// How many triangles shadow rays test (see [`Scene::segment_occluded`]).
    pub fn occluder_count(&self) -> usize {
        self.occluders.len()
    }

    fn surface(&self, ray: &Ray, h: &Hit) -> SurfaceHit {
        let i = h.triangle as usize;
        let v = &self.tris[i];
        let info = &self.info[i];
        let position = v[0] * (1.0 - h.b1 - h.b2) + v[1] * h.b1 + v[2] * h.b2;
        let front_face = info.normal.dot(ray.dir) < 0.0;
        let normal = if front_face {
            info.normal
        } else {
            -info.normal
        };
        SurfaceHit {
            position,
            normal,
            front_face,
            t: h.t,
            triangle: h.triangle,
            material: info.material,
        }
    }

    /// Whether the segment between two surface points (each offset off its surface along
    /// its normal, towards the other) is free of occluders.
    #[inline]
    pub fn visible(&self, x: Vec3, nx: Vec3, y: Vec3, ny: Vec3) -> bool {
        let eps = self.ray_epsilon;
        let d = y - x;
        let o = crate::scene::geometry::offset_origin(x, nx, d, eps);
        let e = crate::scene::geometry::offset_origin(y, ny, -d, eps);
        !self.segment_occluded(o, e)
    }
}
