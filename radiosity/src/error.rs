//! The one error type of the crate: every way a scene, a setting or a file can be wrong.

use std::path::PathBuf;

/// Result alias used throughout the crate.
pub type Result<T, E = Error> = std::result::Result<T, E>;

/// ` (object "NAME")` for an OBJ error inside a named object, else nothing.
fn in_object(object: Option<&str>) -> String {
    object.map_or_else(String::new, |o| format!(" (object \"{o}\")"))
}

/// Everything that can go wrong when building a scene, rendering it or reading and
/// writing render files. Each variant names the offending object so that a user can fix it.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// The scene has no emissive surface, so nothing can be lit.
    #[error("the scene has no light: no material has a positive emission (Ke)")]
    NoLight,
    /// The scene has no triangles at all.
    #[error("the scene has no triangles")]
    EmptyScene,
    /// A vertex coordinate is NaN or infinite.
    #[error("mesh '{mesh}': vertex {vertex} has a non-finite coordinate {value:?}")]
    NonFiniteVertex {
        /// Mesh name.
        mesh: String,
        /// Vertex index inside the mesh.
        vertex: usize,
        /// The offending position.
        value: [f32; 3],
    },
    /// A triangle has (numerically) zero area, so it has no normal.
    #[error("mesh '{mesh}': triangle {triangle} is degenerate (zero area)")]
    DegenerateTriangle {
        /// Mesh name.
        mesh: String,
        /// Triangle index inside the mesh.
        triangle: usize,
    },
    /// A triangle refers to a vertex that does not exist.
    #[error(
        "mesh '{mesh}': triangle {triangle} refers to vertex {index}, but the mesh has {count} vertices"
    )]
    BadIndex {
        /// Mesh name.
        mesh: String,
        /// Triangle index inside the mesh.
        triangle: usize,
        /// The out-of-range vertex index.
        index: u32,
        /// Number of vertices of the mesh.
        count: usize,
    },
    /// A material has a reflectance outside `[0, 1)` or a negative / non-finite emission.
    #[error("material '{name}': {reason}")]
    InvalidMaterial {
        /// Material name.
        name: String,
        /// What is wrong.
        reason: String,
    },
    /// The camera is ill-defined (zero direction, up parallel to direction, bad field of view).
    #[error("invalid camera: {0}")]
    InvalidCamera(String),
    /// A render setting is out of range.
    #[error("invalid setting '{name}': {reason}")]
    InvalidSetting {
        /// Setting (or command-line flag) name.
        name: &'static str,
        /// What is wrong.
        reason: String,
    },
    /// A gatherer cannot do what the scene or the settings ask (see
    /// [`crate::gather::Capabilities`]).
    #[error("the {gatherer} gatherer cannot do this render: {reason}")]
    Unsupported {
        /// The gatherer's name.
        gatherer: &'static str,
        /// What it lacks, and what to do instead.
        reason: String,
    },
    /// A file could not be read or written.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The underlying error.
        #[source]
        source: std::io::Error,
    },
    /// An OBJ or MTL file could not be parsed.
    #[error("{}: cannot load the OBJ/MTL mesh: {reason}", path.display())]
    Obj {
        /// The OBJ file.
        path: PathBuf,
        /// The parser's message.
        reason: String,
    },
    /// A statement of an OBJ file is wrong: named by file, line and object (`o`/`g`).
    #[error("{}:{line}{}: {reason}", path.display(), in_object(object.as_deref()))]
    ObjAt {
        /// The OBJ file.
        path: PathBuf,
        /// 1-based line of the statement.
        line: usize,
        /// Name of the object (`o`/`g`) the statement belongs to, if the file names one.
        object: Option<String>,
        /// What is wrong.
        reason: String,
    },
    /// A scene file (TOML or JSON) is malformed.
    #[error("{}: {reason}", path.display())]
    SceneFile {
        /// The scene file.
        path: PathBuf,
        /// What is wrong.
        reason: String,
    },
    /// An image could not be encoded or decoded.
    #[error("image: {0}")]
    Image(String),
    /// An image that should hold linear radiance holds integer display values (a tone-mapped
    /// PNG).
    #[error(
        "{}: holds {bits}-bit integer (tone-mapped display) values, not linear radiance; \
         give a floating-point OpenEXR (.exr) image",
        path.display()
    )]
    NotLinear {
        /// The image file.
        path: PathBuf,
        /// Bits per channel of the stored samples.
        bits: u16,
    },
    /// A partial-render file is malformed, or partial renders do not fit together.
    #[error("partial render: {0}")]
    Partial(String),
    /// Partial renders that should be merged were rendered with different settings.
    #[error(
        "partial render: the parts were rendered with other settings: {field} {first} vs {other}"
    )]
    PartsDiffer {
        /// The setting that differs (`size`, `passes`, `total VPLs`, `aa`, `clamp`, `seed`,
        /// `interleave`, `compensate`, or `settings` where only some parts record them).
        field: &'static str,
        /// Its value in the first part.
        first: String,
        /// Its value in the part that differs.
        other: String,
    },
    /// Two images that should be compared have different sizes.
    #[error("image sizes differ: {a:?} vs {b:?}")]
    SizeMismatch {
        /// Width and height of the first image.
        a: (usize, usize),
        /// Width and height of the second image.
        b: (usize, usize),
    },
    /// The sequence library refused a request.
    #[error("sampling: {0}")]
    Sampling(#[from] sampling::Error),
    /// No GPU adapter exists at all (no Vulkan driver, no GL): the GPU backend cannot run here.
    #[error("no GPU: {0}")]
    GpuUnavailable(String),
    /// The GPU adapter lacks something the GPU gather needs, or the device reported an error.
    #[error("GPU: {0}")]
    Gpu(String),
    /// A device limit is too low: the device cannot run the GPU gather at all, or one of this
    /// render's buffers or textures (`what`) would exceed it.
    #[error("GPU: {what}: needs {limit} ≥ {needed}, the device allows {available}")]
    GpuLimit {
        /// The wgpu limit (`max_storage_buffer_binding_size`, `max_texture_dimension_2d`, …).
        limit: &'static str,
        /// What needs it.
        what: String,
        /// The value needed.
        needed: u64,
        /// The device's value.
        available: u64,
    },
    /// The device could not allocate a buffer or texture of the render, or the render would
    /// exceed the memory budget of [`crate::gpu::GpuSettings::memory_budget`].
    #[error("GPU out of memory: {0}")]
    GpuOutOfMemory(String),
}
