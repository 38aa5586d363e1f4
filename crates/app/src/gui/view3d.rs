//! The 3D viewport: the renderer draws into an offscreen colour + depth target that egui
//! shows as a texture.
//!
//! An offscreen target rather than an egui-wgpu paint callback, because the callback paints
//! into egui's own pass, which would then need a depth buffer and the renderer's sample
//! count: eframe can be asked for both, but egui_kittest's renderer has neither, and the tests
//! drive this very code. The target costs one texture copy's worth of bandwidth per frame.

use egui::{Color32, Pos2, Rect, Sense, Stroke, Vec2};
use glam::{Vec2 as GVec2, Vec3};
use halfedge::FaceId;

use crate::render::{
    HEADLESS_FORMAT, Model, OffscreenTarget, OrbitCamera, Readback, Renderer, Scene, UpAxis,
    pick_face, pick_point,
};

/// GPU side of the viewport: needs egui-wgpu's render state (device, queue, egui renderer).
struct Gpu {
    render_state: egui_wgpu::RenderState,
    renderer: Renderer,
    target: Option<OffscreenTarget>,
    texture: Option<egui::TextureId>,
    /// Whether `texture` shows the anti-aliased picture of `target`.
    texture_post_aa: bool,
    /// What `target` holds of the renderer's last prepared frame: `None` nothing,
    /// `Some(false)` the plain picture, `Some(true)` the anti-aliased one too.
    drawn: Option<bool>,
}

/// What happened in the viewport this frame.
#[derive(Default)]
pub struct ViewResponse {
    /// The face clicked (model index, face), for the inspector.
    pub clicked: Option<(usize, FaceId)>,
    /// Set when a click hit nothing.
    pub clicked_empty: bool,
    /// A renderer error to show.
    pub error: Option<String>,
    /// Where the primary button went down on the view this frame (a tool's stroke starts).
    pub pressed_at: Option<Pos2>,
    /// Whether the primary button is down.
    pub primary_down: bool,
    /// The pointer over the view, or anywhere while a drag that began on it goes on.
    pub pointer: Option<Pos2>,
}

/// Camera, hover state and the GPU resources of the 3D view.
pub struct Viewport {
    gpu: Option<Gpu>,
    /// The camera.
    pub camera: OrbitCamera,
    /// The face under the pointer.
    pub hovered: Option<(usize, FaceId)>,
    last_pointer: Option<Pos2>,
    /// Frames drawn, for tests that check the view keeps drawing during a job.
    pub frames_drawn: u64,
    /// Where the view was drawn last frame, in points (tests read its pixels there).
    pub rect: Option<Rect>,
    /// The up axis chosen in the View menu; `None` guesses it from the first model.
    pub up: Option<UpAxis>,
    /// The point under the pointer when the current drag began: orbits turn about it and
    /// pans move it with the pointer. `None` when the drag began off the models.
    drag_pivot: Option<glam::Vec3>,
    /// Frame the scene again at the next [`Viewport::show`], when the view's size is known
    /// (a file opened before the first layout, or while the window resizes).
    refit: bool,
    /// Primary-button drags belong to an editing tool (a brush stroke) instead of
    /// orbiting; the secondary button still orbits.
    pub tool_drag: bool,
    /// The size in pixels the view was last drawn at.
    drawn_size: Option<[u32; 2]>,
}

/// How much of the view's width or height a framed scene's bounding box fills.
pub const FRAME_FILL: f32 = 0.9;

impl Viewport {
    /// A viewport drawing with `render_state`'s device; without one it shows a message
    /// instead of the scene (e.g. the glow backend, which the renderer does not support).
    pub fn new(render_state: Option<egui_wgpu::RenderState>) -> Self {
        let gpu = render_state.map(|rs| {
            // As headless: no MSAA on a CPU adapter, where it would cost most of the frame.
            let samples = crate::render::default_sample_count(&rs.adapter, HEADLESS_FORMAT);
            Gpu {
                renderer: Renderer::new(&rs.device, HEADLESS_FORMAT, samples),
                render_state: rs,
                target: None,
                texture: None,
                texture_post_aa: false,
                drawn: None,
            }
        });
        Self {
            gpu,
            camera: OrbitCamera::default(),
            hovered: None,
            last_pointer: None,
            frames_drawn: 0,
            rect: None,
            up: None,
            drag_pivot: None,
            refit: false,
            tool_drag: false,
            drawn_size: None,
        }
    }

    /// Whether the scene can be drawn.
    pub fn has_gpu(&self) -> bool {
        self.gpu.is_some()
    }

    /// Aims the camera at everything visible, tightly (Frame all), with the chosen up axis
    /// or the one guessed from the first model.
    pub fn fit<M: AsRef<Model>>(&mut self, scene: &Scene<M>) {
        let up = self.up.unwrap_or_else(|| {
            scene
                .models
                .first()
                .map_or(UpAxis::Y, |m| UpAxis::guess(m.as_ref().mesh()))
        });
        self.camera.up = up.vector();
        // Until the view has been laid out, a 16:10 window's view.
        let aspect = self
            .rect
            .map_or(1.4, |r| (r.width() / r.height().max(1.0)).max(1e-3));
        if let Some(bounds) = scene.bounding_box() {
            self.camera.fit_view(bounds, aspect, FRAME_FILL);
        }
        self.refit = true;
    }

    /// Turns the camera to look at a feature of `radius` about `point` (a hole) from
    /// `direction`, near enough that it fills about a third of the view's height, with a
    /// tenth of the scene around it at least.
    pub fn look_at(&mut self, point: glam::Vec3, direction: glam::Vec3, radius: f32) {
        let seen = (3.0 * radius).max(0.1 * self.camera.scene_radius);
        let distance = seen / (0.5 * self.camera.fov_y).tan();
        self.camera.look_at_from(point, direction, distance);
        self.refit = false;
    }

    /// The view as a `size`-pixel picture: the scene as the camera sees it, drawn still
    /// (the full meshes, anti-aliased as the view is), into a target of its own on the
    /// window's device, so that the picture can be larger than the window. The width and
    /// height set the aspect: the camera's vertical field of view is kept. The view's next
    /// frame prepares the renderer for its own size again.
    pub fn render_image<M: AsRef<Model>>(
        &mut self,
        scene: &Scene<M>,
        size: [u32; 2],
    ) -> Result<image::RgbaImage, String> {
        let Some(gpu) = &mut self.gpu else {
            return Err("there is no wgpu device to draw the view with".into());
        };
        let rs = &gpu.render_state;
        let limits = rs.device.limits();
        let most = limits.max_texture_dimension_2d;
        if size[0] == 0 || size[1] == 0 || size[0] > most || size[1] > most {
            return Err(format!(
                "a view picture of {}×{} pixels cannot be drawn: each side must be 1 to {most}",
                size[0], size[1]
            ));
        }
        // The read-back buffer holds rows padded to wgpu's copy alignment.
        let row = (4 * u64::from(size[0])).next_multiple_of(256);
        let bytes = row * u64::from(size[1]);
        if bytes > limits.max_buffer_size {
            return Err(format!(
                "a view picture of {}×{} pixels needs {} MiB, more than this device's largest \
                 buffer ({} MiB): choose a smaller size",
                size[0],
                size[1],
                bytes >> 20,
                limits.max_buffer_size >> 20
            ));
        }
        gpu.renderer.set_level_of_detail(false);
        gpu.renderer
            .prepare(&rs.device, &rs.queue, scene, &self.camera, size)
            .map_err(|e| e.to_string())?;
        let target = OffscreenTarget::new(&rs.device, &gpu.renderer, size);
        Readback::default()
            .draw_and_read(&rs.device, &rs.queue, &gpu.renderer, &target)
            .map_err(|e| e.to_string())
    }

    /// The view's size in pixels when it was last drawn (`None` before the first frame).
    pub fn pixel_size(&self) -> Option<[u32; 2]> {
        self.drawn_size
    }

    /// The up axis the camera uses now.
    pub fn up_axis(&self) -> UpAxis {
        [UpAxis::X, UpAxis::Y, UpAxis::Z]
            .into_iter()
            .find(|a| a.vector() == self.camera.up)
            .unwrap_or_default()
    }

    /// Draws `scene` into the remaining space of `ui` and handles the camera: drag with the
    /// left or right button to orbit (the seed: right) about the point grabbed, middle-drag to
    /// zoom (the seed) or Shift+drag to pan (the point grabbed follows the pointer), scroll to
    /// zoom towards the pointer; a click picks a face. While [`Viewport::tool_drag`] is set a
    /// left-button drag is a tool's stroke, reported in the response, and only the right
    /// button orbits.
    pub fn show<M: AsRef<Model>>(&mut self, ui: &mut egui::Ui, scene: &Scene<M>) -> ViewResponse {
        let mut out = ViewResponse::default();
        let (rect, response) = ui.allocate_exact_size(ui.available_size(), Sense::click_and_drag());
        self.rect = Some(rect);
        if std::mem::take(&mut self.refit) {
            self.fit(scene);
            self.refit = false;
        }
        let aspect = (rect.width() / rect.height().max(1.0)).max(1e-3);
        read_pointer(ui, &response, &mut out);
        if response.drag_started() {
            let at = ui
                .input(|i| i.pointer.press_origin())
                .or(response.hover_pos());
            self.drag_pivot = at.and_then(|p| {
                pick_point(scene, &self.camera, ndc(rect, p), aspect).map(|(_, _, x)| x)
            });
        }
        let camera_before = self.camera;
        self.handle_camera(ui, &response, rect, aspect);
        self.pick_under_pointer(scene, &response, rect, aspect, &mut out);
        // While the camera moves (orbit, pan, zoom; not a tool's stroke) the post-process
        // anti-aliasing pass is left out and big models draw their level of detail, so that
        // orbiting a big mesh on a CPU adapter keeps its frame rate; the still frame after
        // the drag has both the full mesh and the anti-aliasing. A moving frame asks for one
        // more, so that when the pointer stops (mid-drag too) or the scroll ends, the still
        // frame follows without new input.
        let moving = self.camera != camera_before;
        if moving {
            ui.ctx().request_repaint();
        }
        if let Err(e) = self.paint_scene(ui, scene, rect, !moving) {
            out.error = Some(e);
        }
        if let Some((m, f)) = self.hovered {
            self.outline_face(ui, scene, m, f);
        }
        out
    }

    /// The face under the pointer (picked again only when the pointer or the camera moved:
    /// picking is O(faces)), and the one clicked, into `out`.
    fn pick_under_pointer<M: AsRef<Model>>(
        &mut self,
        scene: &Scene<M>,
        response: &egui::Response,
        rect: Rect,
        aspect: f32,
        out: &mut ViewResponse,
    ) {
        if let Some(p) = response.hover_pos() {
            if self.last_pointer != Some(p) || response.dragged() {
                self.hovered = pick_face(scene, &self.camera, ndc(rect, p), aspect);
                self.last_pointer = Some(p);
            }
        } else {
            self.hovered = None;
            self.last_pointer = None;
        }
        if response.clicked() {
            match response.interact_pointer_pos() {
                Some(p) => match pick_face(scene, &self.camera, ndc(rect, p), aspect) {
                    Some(hit) => out.clicked = Some(hit),
                    None => out.clicked_empty = true,
                },
                None => out.clicked_empty = true,
            }
        }
    }

    /// Draws `scene` into `rect` (anti-aliased when `still`), or says why it cannot; the
    /// renderer's error when drawing failed.
    fn paint_scene<M: AsRef<Model>>(
        &mut self,
        ui: &egui::Ui,
        scene: &Scene<M>,
        rect: Rect,
        still: bool,
    ) -> Result<(), String> {
        let size = pixel_size(rect, ui.ctx().pixels_per_point());
        self.drawn_size = Some(size);
        let Some(gpu) = &mut self.gpu else {
            ui.painter().rect_filled(rect, 0.0, Color32::from_gray(30));
            ui.painter().text(
                rect.center(),
                egui::Align2::CENTER_CENTER,
                "No wgpu device: the 3D view needs the wgpu renderer",
                egui::FontId::proportional(16.0),
                Color32::LIGHT_GRAY,
            );
            return Ok(());
        };
        let texture = gpu.draw(scene, &self.camera, size, still)?;
        ui.painter().image(
            texture,
            rect,
            Rect::from_min_max(Pos2::ZERO, Pos2::new(1.0, 1.0)),
            Color32::WHITE,
        );
        self.frames_drawn += 1;
        Ok(())
    }

    fn handle_camera(&mut self, ui: &egui::Ui, response: &egui::Response, rect: Rect, aspect: f32) {
        let delta = response.drag_delta();
        if delta != Vec2::ZERO {
            let (shift, middle) = ui.input(|i| {
                (
                    i.modifiers.shift,
                    i.pointer.button_down(egui::PointerButton::Middle),
                )
            });
            let scale = 1.0 / rect.height().max(1.0);
            if middle {
                // Dragging down zooms out, as in the seed.
                self.camera
                    .zoom_to(GVec2::ZERO, (delta.y * 4.0 * scale).exp(), aspect);
            } else if shift {
                // The point grabbed follows the pointer one to one.
                let depth = self
                    .drag_pivot
                    .map_or(self.camera.distance, |p| self.camera.depth_of(p));
                self.camera
                    .pan_at_depth(delta.x * scale, -delta.y * scale, depth);
            } else if self.tool_drag && ui.input(|i| i.pointer.primary_down()) {
                // The tool's stroke, not the camera's.
            } else {
                // About the point grabbed, or the model's centre when the drag began off it.
                let (dx, dy) = (-delta.x * 4.0 * scale, delta.y * 4.0 * scale);
                match self.drag_pivot {
                    Some(pivot) => self.camera.orbit_about(pivot, dx, dy),
                    None => self.camera.orbit(dx, dy),
                }
            }
        }
        if response.hovered() {
            let scroll = ui.input(|i| i.smooth_scroll_delta.y);
            if scroll != 0.0 {
                let p = response.hover_pos().unwrap_or(rect.center());
                self.camera
                    .zoom_to(ndc(rect, p), (-scroll * 0.002).exp(), aspect);
            }
        }
    }

    /// Outlines the hovered face in screen space with egui's painter (the renderer has no
    /// per-face highlight, and a 2D outline never fights the depth buffer).
    fn outline_face<M: AsRef<Model>>(
        &self,
        ui: &egui::Ui,
        scene: &Scene<M>,
        model: usize,
        face: FaceId,
    ) {
        let Some(m) = scene.models.get(model).map(AsRef::as_ref) else {
            return;
        };
        let stroke = Stroke::new(2.0, Color32::from_rgb(255, 220, 0));
        self.outline_faces(ui, m, std::iter::once(face), stroke);
    }

    /// Outlines `faces` of `model` in screen space, as the hovered face is (faces behind
    /// the camera or out of range are skipped).
    pub fn outline_faces(
        &self,
        ui: &egui::Ui,
        model: &Model,
        faces: impl IntoIterator<Item = FaceId>,
        stroke: Stroke,
    ) {
        let nf = model.mesh().num_faces();
        for face in faces.into_iter().filter(|f| f.idx() < nf) {
            let corners = model
                .mesh()
                .face_positions(face)
                .map(|p| self.project(model, p));
            if let [Some(a), Some(b), Some(c)] = corners {
                ui.painter().line(vec![a, b, c, a], stroke);
            }
        }
    }

    /// Where the point `p` of `model` (in its own coordinates) appears in the view drawn
    /// last; `None` behind the camera or before the first frame.
    pub fn project(&self, model: &Model, p: Vec3) -> Option<Pos2> {
        let rect = self.rect?;
        let aspect = (rect.width() / rect.height().max(1.0)).max(1e-3);
        let c = self.camera.view_proj(aspect) * model.transform * p.extend(1.0);
        if c.w <= 0.0 {
            return None;
        }
        let n = c.truncate() / c.w;
        Some(Pos2::new(
            rect.left() + (n.x + 1.0) * 0.5 * rect.width(),
            rect.top() + (1.0 - n.y) * 0.5 * rect.height(),
        ))
    }

    /// The face under the screen position `pos` in the view drawn last (model index, face).
    pub fn pick<M: AsRef<Model>>(&self, scene: &Scene<M>, pos: Pos2) -> Option<(usize, FaceId)> {
        let rect = self.rect?;
        let aspect = (rect.width() / rect.height().max(1.0)).max(1e-3);
        let ndc = GVec2::new(
            2.0 * (pos.x - rect.left()) / rect.width() - 1.0,
            1.0 - 2.0 * (pos.y - rect.top()) / rect.height(),
        );
        pick_face(scene, &self.camera, ndc, aspect)
    }

    /// Whether the last frame drew a model's level of detail instead of its mesh.
    pub fn drew_level_of_detail(&self) -> bool {
        self.gpu
            .as_ref()
            .is_some_and(|g| g.renderer.drew_level_of_detail())
    }

    /// Frames the scene was drawn in so far.
    pub fn frames(&self) -> u64 {
        self.frames_drawn
    }
}

/// `p` in `rect` as normalised device coordinates: -1 to 1, y up.
fn ndc(rect: Rect, p: Pos2) -> GVec2 {
    GVec2::new(
        2.0 * (p.x - rect.left()) / rect.width() - 1.0,
        1.0 - 2.0 * (p.y - rect.top()) / rect.height(),
    )
}

/// The primary button and the pointer into `out`: where the button went down on the view
/// this frame, whether it is down, and the pointer over the view (or anywhere while a drag
/// that began on it goes on).
fn read_pointer(ui: &egui::Ui, response: &egui::Response, out: &mut ViewResponse) {
    let (pressed, origin, down, latest) = ui.input(|i| {
        let p = &i.pointer;
        (
            p.primary_pressed(),
            p.press_origin(),
            p.primary_down(),
            p.latest_pos(),
        )
    });
    if pressed && response.contains_pointer() {
        out.pressed_at = origin.or(latest);
    }
    out.primary_down = down;
    out.pointer = response
        .hover_pos()
        .or_else(|| response.dragged().then_some(latest).flatten());
}
impl Gpu {
    fn draw<M: AsRef<Model>>(
        &mut self,
        scene: &Scene<M>,
        camera: &OrbitCamera,
        size: [u32; 2],
        still: bool,
    ) -> Result<egui::TextureId, String> {
        let rs = &self.render_state;
        // While the view moves, big models draw their level of detail.
        self.renderer.set_level_of_detail(!still);
        self.renderer
            .prepare(&rs.device, &rs.queue, scene, camera, size)
            .map_err(|e| e.to_string())?;
        let post_aa = self.renderer.post_antialiasing() && still;
        let resized = self.target.as_ref().is_none_or(|t| t.size() != size);
        if resized {
            self.target = Some(OffscreenTarget::new(&rs.device, &self.renderer, size));
        }
        let Some(target) = &self.target else {
            return Err("viewport target missing".into());
        };
        if resized || self.texture.is_none() || self.texture_post_aa != post_aa {
            // egui reads its textures as display values: it is shown the picture through a
            // view without sRGB conversion, which holds the bytes the PNG would.
            let view = target.display_view(post_aa);
            let mut egui_renderer = rs.renderer.write();
            let filter = wgpu::FilterMode::Linear;
            match self.texture {
                Some(id) => egui_renderer
                    .update_egui_texture_from_wgpu_texture(&rs.device, view, filter, id),
                None => {
                    self.texture =
                        Some(egui_renderer.register_native_texture(&rs.device, view, filter))
                }
            }
            self.texture_post_aa = post_aa;
        }
        let Some(texture) = self.texture else {
            return Err("viewport texture missing".into());
        };
        // A frame that draws what the last one drew (a job's progress frame, a hover) keeps
        // the picture in the target instead of drawing the scene again.
        if resized || self.renderer.changed() {
            self.drawn = None;
        }
        if self.drawn.is_none_or(|aa| post_aa && !aa) {
            let mut encoder = rs
                .device
                .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                    label: Some("meshseg viewport"),
                });
            target.render(&self.renderer, &mut encoder, post_aa);
            // Submitted before egui's own commands of this frame, which sample the target.
            rs.queue.submit([encoder.finish()]);
            self.drawn = Some(post_aa);
        }
        Ok(texture)
    }
}

impl Drop for Gpu {
    fn drop(&mut self) {
        if let Some(id) = self.texture.take() {
            self.render_state.renderer.write().free_texture(&id);
        }
    }
}

/// The size in pixels of `rect` (points) at `pixels_per_point`, at least one each way.
fn pixel_size(rect: Rect, pixels_per_point: f32) -> [u32; 2] {
    [
        (rect.width() * pixels_per_point).round().max(1.0) as u32,
        (rect.height() * pixels_per_point).round().max(1.0) as u32,
    ]
}
