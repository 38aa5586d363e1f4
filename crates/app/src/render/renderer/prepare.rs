//! What [`Renderer::prepare`] uploads, step by step: the frame's globals; for each model of
//! the scene its mesh's geometry (cached by `Arc<Mesh>` and revision), the mesh's lazy
//! layers (normals, dual graph, textured corners), the model's own buffers (uniform, palette
//! slots, texture), its overlays (loop, representatives, patch boundaries) and its level of
//! detail; then what the scene no longer shows is dropped. Each step writes only what
//! changed since the last frame and counts it in [`UploadStats`].

use std::collections::hash_map::Entry;
use std::sync::Arc;

use halfedge::Mesh;

use super::buffers::{Drawable, GpuMesh, build_gpu_mesh, mesh_key, upload_texture};
use super::{
    DUAL_LIFT, DrawItem, FrameKey, GlobalsUniform, GpuLod, GpuModel, LINE_OFFSET, ModelBinding,
    ModelUniform, NORMAL_LENGTH, Renderer, UploadStats, lines, srgb_to_linear,
};
use crate::render::geometry;
use crate::render::palette::{FUZZY_GREY, PATCH_PALETTE, Theme};
use crate::render::{DisplayOptions, Model, OrbitCamera, RenderError, Scene};

impl Renderer {
    /// Uploads what changed since the last call: geometry of new or replaced meshes, labels
    /// that changed, uniforms, overlays; layers (normals, dual graph) on first use. Meshes and
    /// models no longer in the scene are dropped. `size` is the target in pixels.
    pub fn prepare<M: AsRef<Model>>(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        scene: &Scene<M>,
        camera: &OrbitCamera,
        size: [u32; 2],
    ) -> Result<(), RenderError> {
        let mut stats = UploadStats::default();
        let options = scene.options;
        self.options = options;
        let globals = self.write_globals(queue, options, camera, size, &mut stats);

        for gpu in self.meshes.values_mut() {
            gpu.used = false;
        }
        for gpu in self.models.values_mut() {
            gpu.used = false;
        }
        self.draw_list.clear();
        // A lone model is not singled out: the outline tells one of several apart.
        let several = scene.models.iter().filter(|m| m.as_ref().visible).count() > 1;
        for (index, model) in scene.models.iter().map(AsRef::as_ref).enumerate() {
            let outline = several && scene.selected == Some(index);
            self.prepare_item(device, queue, model, outline, &mut stats)?;
        }
        self.meshes.retain(|_, m| m.used);
        self.models.retain(|_, m| m.used);
        let uploads =
            stats.meshes + stats.labels + stats.model_uniforms + stats.layers + stats.textures;
        let frame = FrameKey {
            globals,
            options,
            draw_list: self.draw_list.clone(),
        };
        self.changed = uploads > 0 || self.frame.as_ref() != Some(&frame);
        self.frame = Some(frame);
        self.stats = stats;
        Ok(())
    }

    /// Writes the globals of the frame (camera, light, viewport, theme and palette) and returns
    /// them.
    fn write_globals(
        &mut self,
        queue: &wgpu::Queue,
        options: DisplayOptions,
        camera: &OrbitCamera,
        size: [u32; 2],
        stats: &mut UploadStats,
    ) -> GlobalsUniform {
        let theme = Theme::new(options.inverted);
        let srgb = self.format.is_srgb();
        let [r, g, b] = theme
            .background
            .map(|c| if srgb { srgb_to_linear(c) } else { c } as f64);
        self.background = wgpu::Color { r, g, b, a: 1.0 };

        let (width, height) = (size[0].max(1) as f32, size[1].max(1) as f32);
        self.pixels_per_unit =
            height / (2.0 * camera.distance.max(1e-9) * (0.5 * camera.fov_y).tan());
        let eye = camera.eye();
        // A headlight from over the viewer's upper-left shoulder: flat faces facing the
        // camera differ from each other instead of all shading alike.
        let view_to_world = camera.view().inverse();
        let light = view_to_world
            .transform_vector3(glam::Vec3::new(-0.35, 0.45, 1.0))
            .normalize();
        // Display (sRGB) values: the shaders light in that space and convert for sRGB targets.
        let unit = |c: u8| c as f32 / 255.0;
        let palette = PATCH_PALETTE.map(|[r, g, b]| [unit(r), unit(g), unit(b), 1.0]);
        let globals = GlobalsUniform {
            view_proj: camera.view_proj(width / height).to_cols_array_2d(),
            eye: eye.extend(1.0).to_array(),
            light_dir: light.extend(0.0).to_array(),
            viewport: [width, height, LINE_OFFSET, 0.0],
            kinds: theme.kinds,
            palette,
            fuzzy: [
                unit(FUZZY_GREY[0]),
                unit(FUZZY_GREY[1]),
                unit(FUZZY_GREY[2]),
                1.0,
            ],
            flags: [srgb as u32, options.smooth_shading as u32, 0, 0],
        };
        queue.write_buffer(&self.globals, 0, bytemuck::bytes_of(&globals));
        stats.bytes += size_of::<GlobalsUniform>() as u64;
        globals
    }

    /// The cached geometry of `mesh` at `revision`, under `key` ([`mesh_key`]), built when
    /// it is new or its revision changed; marked as used by this frame.
    fn cached_mesh(
        &mut self,
        device: &wgpu::Device,
        key: usize,
        mesh: &Arc<Mesh>,
        revision: u64,
        stats: &mut UploadStats,
    ) -> &mut GpuMesh {
        let indexed_faces = self.indexed();
        let gpu = match self.meshes.entry(key) {
            Entry::Occupied(e) if e.get().revision == revision => e.into_mut(),
            entry => {
                let built = build_gpu_mesh(
                    device,
                    mesh,
                    revision,
                    self.indexed_edges,
                    indexed_faces,
                    stats,
                );
                entry.insert_entry(built).into_mut()
            }
        };
        gpu.used = true;
        gpu
    }

    /// Uploads what changed of one model of the scene, and adds it to the draw list when it
    /// is visible (`outline`d when it is the selected one of several). A hidden model's
    /// buffers are kept for when it shows again.
    fn prepare_item(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        model: &Model,
        outline: bool,
        stats: &mut UploadStats,
    ) -> Result<(), RenderError> {
        let options = self.options;
        let key = mesh_key(model.mesh());
        let gpu_mesh = self.cached_mesh(device, key, model.mesh(), model.mesh_revision(), stats);
        if !model.visible {
            // Kept for when it shows again.
            if let Some(gpu) = self.models.get_mut(&model.key()) {
                gpu.used = true;
            }
            return Ok(());
        }
        // Colours of the faces' own (thickness) show over the texture as over the patches.
        let textured = options.texture
            && gpu_mesh.has_uvs
            && model.texture().is_some()
            && model.face_colours().is_none();
        prepare_layers(device, gpu_mesh, options, textured, stats);
        let mean_edge = gpu_mesh.mean_edge;
        // A mesh buffer that did not fit fails every frame until the mesh changes (it
        // stays cached, so no frame rebuilds it); a lazy layer fails once and is then
        // left out.
        if let Some((buffer, bytes)) = gpu_mesh.oversized.or(stats.oversized.take()) {
            return Err(RenderError::TooLarge {
                model: model.name.clone(),
                buffer: buffer.trim_start_matches("meshseg "),
                bytes,
                limit: device.limits().max_buffer_size,
            });
        }
        let lod_mesh = self.cached_lod_mesh(device, model, stats);
        self.prepare_model(
            device,
            queue,
            model,
            key,
            options.boundaries,
            textured,
            mean_edge,
            stats,
        )?;
        let lod_ready = match lod_mesh {
            Some(key) => self.prepare_lod(device, queue, model, key, stats),
            None => {
                if let Some(gpu) = self.models.get_mut(&model.key()) {
                    gpu.lod = None;
                }
                false
            }
        };
        let faces_only = !(options.edges
            || options.vertices
            || options.normals
            || options.dual_graph
            || options.boundaries
            || textured
            || model.highlighted_loop.is_some());
        self.draw_list.push(DrawItem {
            model: model.key(),
            faces: options.faces,
            textured,
            lod: self.level_of_detail && lod_ready && faces_only && options.faces,
            outline,
        });
        Ok(())
    }

    /// The cache key of `model`'s level of detail's geometry, uploaded like a mesh's, when it
    /// has one and it can be drawn (one too large for the device is simply not drawn).
    fn cached_lod_mesh(
        &mut self,
        device: &wgpu::Device,
        model: &Model,
        stats: &mut UploadStats,
    ) -> Option<usize> {
        let lod = model.lod()?;
        let key = mesh_key(lod.mesh());
        let gpu = self.cached_mesh(device, key, lod.mesh(), lod.stamp(), stats);
        gpu.oversized.is_none().then_some(key)
    }

    /// Uploads what changed of one visible model: its uniform, labels, texture and overlays
    /// (its patch boundaries when `boundaries`).
    #[allow(clippy::too_many_arguments)]
    fn prepare_model(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        model: &Model,
        mesh_key: usize,
        boundaries: bool,
        textured: bool,
        mean_edge: f32,
        stats: &mut UploadStats,
    ) -> Result<(), RenderError> {
        let uniform_value = self.model_uniform(model, textured, mean_edge);
        let faces = model.mesh().num_faces();
        let gpu = match self.models.entry(model.key()) {
            Entry::Occupied(e) if e.get().labels_len == faces.max(1) => e.into_mut(),
            entry => entry
                .insert_entry(self.binding.new_model(device, model, mesh_key)?)
                .into_mut(),
        };
        gpu.used = true;
        gpu.mesh_key = mesh_key;
        if gpu.uniform_value != uniform_value {
            queue.write_buffer(&gpu.uniform, 0, bytemuck::bytes_of(&uniform_value));
            gpu.uniform_value = uniform_value;
            stats.model_uniforms += 1;
            stats.bytes += size_of::<ModelUniform>() as u64;
        }
        if gpu.labels_revision != model.display_revision() && faces > 0 {
            // The buffer holds each face's palette slot, which is all the shaders need.
            self.label_scratch.clear();
            self.label_scratch
                .extend((0..faces).map(|f| model.face_slot(f)));
            queue.write_buffer(&gpu.labels, 0, bytemuck::cast_slice(&self.label_scratch));
            gpu.labels_revision = model.display_revision();
            stats.labels += 1;
            stats.bytes += 4 * faces as u64;
        }
        prepare_texture(&self.binding, device, queue, gpu, model, textured, stats);
        prepare_overlays(device, gpu, model, boundaries, DUAL_LIFT * mean_edge, stats)
    }

    /// `model`'s uniform: its transform, the normals' matrix, and how opaque its edges are
    /// drawn (from the mean edge on screen) and whether it is `textured`.
    fn model_uniform(&self, model: &Model, textured: bool, mean_edge: f32) -> ModelUniform {
        // The mean edge on screen, as seen at the orbit's distance with the model's largest
        // scale: how crowded its edges look.
        let scale = (model.transform.x_axis.truncate().length())
            .max(model.transform.y_axis.truncate().length())
            .max(model.transform.z_axis.truncate().length());
        let edge_px = mean_edge * scale * self.pixels_per_unit;
        ModelUniform {
            model: model.transform.to_cols_array_2d(),
            normal: model.transform.inverse().transpose().to_cols_array_2d(),
            params: [
                lines::edge_opacity(edge_px),
                textured as u32 as f32,
                0.0,
                0.0,
            ],
        }
    }

    /// Uploads what changed of `model`'s level of detail, whose geometry is cached under
    /// `mesh_key`: its slot buffer when the LOD is new, its slots (transferred from the full
    /// mesh's, see [`crate::render::Lod::transfer_slots`]) when the labels changed. False
    /// when it cannot be drawn (its slots exceed the device's buffer limits).
    fn prepare_lod(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        model: &Model,
        mesh_key: usize,
        stats: &mut UploadStats,
    ) -> bool {
        let (Some(lod), Some(gpu)) = (model.lod(), self.models.get_mut(&model.key())) else {
            return false;
        };
        let faces = lod.mesh().num_faces();
        if faces == 0 {
            gpu.lod = None;
            return false;
        }
        if gpu.lod.as_ref().is_none_or(|l| l.stamp != lod.stamp()) {
            let bytes = 4 * faces as u64;
            let limits = device.limits();
            if bytes
                > limits
                    .max_buffer_size
                    .min(limits.max_storage_buffer_binding_size)
            {
                gpu.lod = None;
                return false;
            }
            let labels = device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("meshseg lod labels"),
                size: bytes,
                usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            });
            let bind_group = self.binding.bind_group(device, &gpu.uniform, &labels, None);
            gpu.lod = Some(GpuLod {
                stamp: lod.stamp(),
                mesh_key,
                labels,
                bind_group,
                labels_revision: 0,
            });
        }
        let Some(gpu_lod) = gpu.lod.as_mut() else {
            return false;
        };
        gpu_lod.mesh_key = mesh_key;
        if gpu_lod.labels_revision != model.display_revision() {
            // Slots of the full mesh's faces, carried to the level of detail's.
            self.label_scratch.clear();
            self.label_scratch
                .extend((0..model.mesh().num_faces()).map(|f| model.face_slot(f)));
            lod.transfer_slots(&self.label_scratch, &mut self.lod_scratch);
            queue.write_buffer(&gpu_lod.labels, 0, bytemuck::cast_slice(&self.lod_scratch));
            gpu_lod.labels_revision = model.display_revision();
            stats.labels += 1;
            stats.bytes += 4 * faces as u64;
        }
        true
    }
}

/// A mesh's lazy layers, each built on its first use: normals, dual-graph arcs, and the
/// de-indexed corners (with their UVs) that `textured` faces are drawn from.
fn prepare_layers(
    device: &wgpu::Device,
    gpu_mesh: &mut GpuMesh,
    options: DisplayOptions,
    textured: bool,
    stats: &mut UploadStats,
) {
    let mesh = gpu_mesh.mesh.clone();
    if options.normals && gpu_mesh.normals.is_none() {
        let lines = geometry::normal_lines(&mesh, NORMAL_LENGTH * gpu_mesh.mean_edge);
        gpu_mesh.normals = Some(Drawable::new(device, "meshseg normals", &lines, stats));
        stats.layers += 1;
    }
    if options.dual_graph && gpu_mesh.dual.is_none() {
        let arcs = geometry::dual_arcs(&mesh, DUAL_LIFT * gpu_mesh.mean_edge);
        gpu_mesh.dual = Some(Drawable::new(device, "meshseg dual graph", &arcs, stats));
        stats.layers += 1;
    }
    if options.faces && textured && gpu_mesh.faces.is_none() {
        let corners = geometry::face_corners(&mesh);
        gpu_mesh.faces = Some(Drawable::new(device, "meshseg faces", &corners, stats));
        stats.layers += 1;
    }
}

/// A model's texture: uploaded once per revision while it is `textured`, let go when not;
/// the bind group follows.
fn prepare_texture(
    binding: &ModelBinding,
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    gpu: &mut GpuModel,
    model: &Model,
    textured: bool,
    stats: &mut UploadStats,
) {
    let wanted = if textured {
        model.texture().map(|t| (model.texture_revision(), t))
    } else {
        None
    };
    let current = gpu.texture.as_ref().map(|(r, _)| *r);
    if wanted.map(|(r, _)| r) != current && (wanted.is_some() || current.is_some()) {
        let view = wanted.map(|(revision, image)| {
            stats.textures += 1;
            stats.bytes += image.as_raw().len() as u64;
            (revision, upload_texture(device, queue, image))
        });
        gpu.bind_group = binding.bind_group(
            device,
            &gpu.uniform,
            &gpu.labels,
            view.as_ref().map(|(_, v)| v),
        );
        gpu.texture = view;
    }
}

/// A model's overlays, small and rebuilt whenever their source or the mesh changed: the
/// highlighted loop, the representatives (lifted by `lift`), and with `boundaries` the
/// patch boundaries.
fn prepare_overlays(
    device: &wgpu::Device,
    gpu: &mut GpuModel,
    model: &Model,
    boundaries: bool,
    lift: f32,
    stats: &mut UploadStats,
) -> Result<(), RenderError> {
    let mesh = model.mesh();
    let mesh_changed = gpu.overlay_mesh_revision != model.mesh_revision();
    if mesh_changed || gpu.highlighted_source != model.highlighted_loop {
        gpu.highlighted = match &model.highlighted_loop {
            Some(l) => Drawable::new(
                device,
                "meshseg loop",
                &geometry::loop_segments(mesh, &model.name, l)?,
                stats,
            ),
            None => None,
        };
        gpu.highlighted_source = model.highlighted_loop.clone();
        stats.layers += 1;
    }
    if mesh_changed || gpu.representatives_source != model.representatives {
        let points =
            geometry::representative_points(mesh, &model.name, &model.representatives, lift)?;
        gpu.representatives = Drawable::new(device, "meshseg representatives", &points, stats);
        gpu.representatives_source = model.representatives.clone();
        stats.layers += 1;
    }
    if boundaries && (mesh_changed || gpu.boundaries_revision != model.labels_revision()) {
        let segments = geometry::boundary_segments(mesh, model.labels());
        gpu.boundaries = Drawable::new(device, "meshseg patch boundaries", &segments, stats);
        gpu.boundaries_revision = model.labels_revision();
        stats.layers += 1;
    }
    gpu.overlay_mesh_revision = model.mesh_revision();
    Ok(())
}
