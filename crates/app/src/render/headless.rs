//! Rendering without a window: own device, offscreen targets, read-back to an image.

use super::renderer::{
    DEPTH_FORMAT, Renderer, default_sample_count, display_format, supported_sample_count,
};
use super::{OrbitCamera, RenderError, Scene};

/// Colour format of headless images and of the window's view: sRGB-encoded bytes like a PNG.
/// (The shaders output display values and convert them for sRGB targets, so every target
/// holds the same bytes; see [`OffscreenTarget`] for how to show them.)
pub const HEADLESS_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8UnormSrgb;

/// The textures [`Renderer::render`] draws into offscreen, of one size: colour
/// (multisampled when the renderer is), the single-sampled picture, depth, and the second
/// picture the post-process anti-aliasing pass writes. The GUI makes one, renders into it each
/// frame and registers [`OffscreenTarget::display_view`] with egui-wgpu
/// (`register_native_texture`).
///
/// # Colour
///
/// The pictures have the renderer's format, sRGB-encoded for [`HEADLESS_FORMAT`]: their bytes
/// are display values, as a PNG's are. Whatever reads them as display values must see them
/// through a view without sRGB conversion ([`display_format`]), or it would decode them to
/// linear once more and darken them: egui's painter samples its textures as display values,
/// so the window shows [`OffscreenTarget::display_view`], never the sRGB view the scene is
/// drawn through.
pub struct OffscreenTarget {
    size: [u32; 2],
    /// Single-sampled result: rendered to directly, or resolved into under MSAA.
    texture: wgpu::Texture,
    /// For drawing (the renderer's format).
    view: wgpu::TextureView,
    /// The same texture seen without sRGB conversion: what egui and the AA pass read.
    display: wgpu::TextureView,
    multisampled: Option<wgpu::TextureView>,
    depth: wgpu::TextureView,
    /// The anti-aliased picture, its display view, and the pass's binding of `display`.
    post: (wgpu::Texture, wgpu::TextureView, wgpu::BindGroup),
}

impl OffscreenTarget {
    /// Targets of `size` pixels (each at least 1) for `renderer` (its format and sample
    /// count). The result textures can be sampled and copied from.
    pub fn new(device: &wgpu::Device, renderer: &Renderer, size: [u32; 2]) -> Self {
        let (format, sample_count) = (renderer.format(), renderer.sample_count());
        let extent = wgpu::Extent3d {
            width: size[0].max(1),
            height: size[1].max(1),
            depth_or_array_layers: 1,
        };
        let display_format = display_format(format);
        let make = |label, format, samples, usage, view_formats: &[wgpu::TextureFormat]| {
            device.create_texture(&wgpu::TextureDescriptor {
                label: Some(label),
                size: extent,
                mip_level_count: 1,
                sample_count: samples,
                dimension: wgpu::TextureDimension::D2,
                format,
                usage,
                view_formats,
            })
        };
        let attachment = wgpu::TextureUsages::RENDER_ATTACHMENT;
        let picture =
            attachment | wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_SRC;
        let display_view = |texture: &wgpu::Texture| {
            texture.create_view(&wgpu::TextureViewDescriptor {
                format: Some(display_format),
                ..Default::default()
            })
        };
        let texture = make("meshseg target", format, 1, picture, &[display_format]);
        let multisampled = (sample_count > 1).then(|| {
            make("meshseg target msaa", format, sample_count, attachment, &[])
                .create_view(&Default::default())
        });
        let depth = make("meshseg depth", DEPTH_FORMAT, sample_count, attachment, &[])
            .create_view(&Default::default());
        let display = display_view(&texture);
        let post_texture = make("meshseg target fxaa", format, 1, picture, &[display_format]);
        let post_view = display_view(&post_texture);
        let post_input = renderer.fxaa_input(device, &display);
        Self {
            size: [extent.width, extent.height],
            view: texture.create_view(&Default::default()),
            display,
            texture,
            multisampled,
            depth,
            post: (post_texture, post_view, post_input),
        }
    }

    /// Size in pixels.
    pub fn size(&self) -> [u32; 2] {
        self.size
    }

    /// The texture holding the picture: the anti-aliased one when `post_aa`, as
    /// [`OffscreenTarget::render`] was told.
    pub fn texture(&self, post_aa: bool) -> &wgpu::Texture {
        if post_aa { &self.post.0 } else { &self.texture }
    }

    /// [`OffscreenTarget::texture`] seen without sRGB conversion ([`display_format`]): the
    /// view to show with egui, whose painter reads textures as display values.
    pub fn display_view(&self, post_aa: bool) -> &wgpu::TextureView {
        if post_aa { &self.post.1 } else { &self.display }
    }

    /// Clears and draws `renderer`'s prepared scene into this target, then, with `post_aa`,
    /// runs the anti-aliasing pass into the second picture (see
    /// [`Renderer::post_antialiasing`] for when it is wanted).
    pub fn render(&self, renderer: &Renderer, encoder: &mut wgpu::CommandEncoder, post_aa: bool) {
        match &self.multisampled {
            Some(msaa) => renderer.render(encoder, msaa, Some(&self.view), &self.depth),
            None => renderer.render(encoder, &self.view, None, &self.depth),
        }
        if post_aa {
            renderer.run_fxaa(encoder, &self.post.2, &self.post.1);
        }
    }
}

/// Keeps the Vulkan probing quiet where no Wayland display can exist. Mesa's device-selection
/// layer (`VK_LAYER_MESA_device_select`, loaded implicitly into every Vulkan program) asks
/// libwayland for a display on each new instance, to put the GPU that drives it first; without
/// an absolute `XDG_RUNTIME_DIR` (batch nodes, containers, ssh sessions) libwayland cannot
/// connect and prints `error: XDG_RUNTIME_DIR is invalid or not set in the environment.` for
/// each probe, though nothing failed. There the layer has nothing to learn, so this turns it
/// off with its own switch (`NODEVICE_SELECT=1`, unless set already) for this process:
/// wgpu's own choice ([`request_adapter`]) stands, and a real lack of an adapter is still
/// reported, once, by it.
///
/// # Safety
///
/// It changes the process's environment: call it at the start of `main`, before any other
/// thread runs (none may read the environment meanwhile).
pub unsafe fn quiet_vulkan_probes() {
    let runtime_dir = std::env::var_os("XDG_RUNTIME_DIR");
    let wayland_possible = runtime_dir.is_some_and(|d| std::path::Path::new(&d).is_absolute());
    if !wayland_possible && std::env::var_os("NODEVICE_SELECT").is_none() {
        // SAFETY: the caller runs this before any other thread exists.
        unsafe { std::env::set_var("NODEVICE_SELECT", "1") };
    }
}

/// Picks an adapter: the one whose name contains `WGPU_ADAPTER_NAME` (case-insensitive) if
/// set, else the default, among the backends of `WGPU_BACKEND` (e.g. `vulkan`, `gl`) or all
/// compiled in. A software adapter (lavapipe, llvmpipe) is accepted.
pub fn request_adapter(instance: &wgpu::Instance) -> Result<wgpu::Adapter, RenderError> {
    if let Ok(wanted) = std::env::var("WGPU_ADAPTER_NAME") {
        let wanted = wanted.to_lowercase();
        let adapters = pollster::block_on(instance.enumerate_adapters(wgpu::Backends::all()));
        let names: Vec<String> = adapters.iter().map(|a| a.get_info().name).collect();
        return adapters
            .into_iter()
            .find(|a| a.get_info().name.to_lowercase().contains(&wanted))
            .ok_or(RenderError::NoAdapter(format!(
                "WGPU_ADAPTER_NAME={wanted} matches none of {names:?}"
            )));
    }
    let options = wgpu::RequestAdapterOptions {
        power_preference: wgpu::PowerPreference::from_env().unwrap_or_default(),
        ..Default::default()
    };
    pollster::block_on(instance.request_adapter(&options))
        .map_err(|e| RenderError::NoAdapter(e.to_string()))
}

/// The device meshseg asks `adapter` for, headless and in the window: with
/// [`wgpu::Features::PRIMITIVE_INDEX`] where offered (indexed faces, see
/// [`Renderer::with_indexing`]), and the adapter's own buffer and texture limits, since a
/// million-face mesh needs vertex buffers beyond wgpu's portable defaults. (eframe's own
/// descriptor asks for neither.)
pub fn device_descriptor(adapter: &wgpu::Adapter) -> wgpu::DeviceDescriptor<'static> {
    wgpu::DeviceDescriptor {
        label: Some("meshseg device"),
        required_features: adapter.features() & wgpu::Features::PRIMITIVE_INDEX,
        required_limits: adapter.limits(),
        experimental_features: wgpu::ExperimentalFeatures::disabled(),
        memory_hints: wgpu::MemoryHints::Performance,
        trace: wgpu::Trace::Off,
    }
}

/// How a [`HeadlessRenderer`] draws; the default is what the product uses.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct HeadlessOptions {
    /// MSAA samples: 1, or above 1 for 4 (1 where unsupported); `None`:
    /// [`default_sample_count`].
    pub sample_count: Option<u32>,
    /// Shared vertices and indexed draws where the adapter can: see
    /// [`Renderer::with_indexing`].
    pub indexed: bool,
}

impl Default for HeadlessOptions {
    fn default() -> Self {
        Self {
            sample_count: None,
            indexed: true,
        }
    }
}

impl HeadlessOptions {
    /// The configuration before indexed drawing and CPU-adapter sample counts: de-indexed,
    /// 4× MSAA where supported. For comparisons.
    pub fn legacy() -> Self {
        Self {
            sample_count: Some(4),
            indexed: false,
        }
    }
}

/// A device, a renderer and targets kept across frames: for tests, benchmarks and the CLI.
pub struct HeadlessRenderer {
    device: wgpu::Device,
    queue: wgpu::Queue,
    adapter_info: wgpu::AdapterInfo,
    renderer: Renderer,
    target: Option<OffscreenTarget>,
    readback: Readback,
}

impl HeadlessRenderer {
    /// Opens a device on the adapter [`request_adapter`] picks, with the default
    /// [`HeadlessOptions`]: [`default_sample_count`] samples, indexed where possible.
    pub fn new() -> Result<Self, RenderError> {
        Self::with_options(HeadlessOptions::default())
    }

    /// Like [`HeadlessRenderer::new`], drawing as `options` say.
    pub fn with_options(options: HeadlessOptions) -> Result<Self, RenderError> {
        let instance =
            wgpu::Instance::new(wgpu::InstanceDescriptor::new_without_display_handle_from_env());
        let adapter = request_adapter(&instance)?;
        let sample_count = match options.sample_count {
            None => default_sample_count(&adapter, HEADLESS_FORMAT),
            Some(n) if n > 1 => supported_sample_count(&adapter, HEADLESS_FORMAT),
            Some(_) => 1,
        };
        let mut descriptor = device_descriptor(&adapter);
        descriptor.label = Some("meshseg headless");
        if !options.indexed {
            descriptor.required_features = wgpu::Features::empty();
        }
        let (device, queue) = pollster::block_on(adapter.request_device(&descriptor))?;
        let renderer =
            Renderer::with_indexing(&device, HEADLESS_FORMAT, sample_count, options.indexed);
        Ok(Self {
            device,
            queue,
            adapter_info: adapter.get_info(),
            renderer,
            target: None,
            readback: Readback::default(),
        })
    }

    /// The adapter in use (name, backend, device type).
    pub fn adapter_info(&self) -> &wgpu::AdapterInfo {
        &self.adapter_info
    }

    /// The renderer, e.g. for its [`Renderer::upload_stats`].
    pub fn renderer(&self) -> &Renderer {
        &self.renderer
    }

    /// The renderer, e.g. to [`Renderer::set_level_of_detail`].
    pub fn renderer_mut(&mut self) -> &mut Renderer {
        &mut self.renderer
    }

    /// Uploads what changed in `scene` (see [`Renderer::prepare`]) without drawing.
    pub fn prepare(
        &mut self,
        scene: &Scene,
        camera: &OrbitCamera,
        width: u32,
        height: u32,
    ) -> Result<(), RenderError> {
        self.renderer
            .prepare(&self.device, &self.queue, scene, camera, [width, height])
    }

    /// Draws the prepared scene at `width`×`height` and waits for the GPU, without reading
    /// the pixels back (for timing the drawing alone). Runs the anti-aliasing pass when the
    /// scene wants it ([`Renderer::post_antialiasing`]).
    pub fn draw(&mut self, width: u32, height: u32) -> Result<(), RenderError> {
        self.ensure_target(width, height);
        let Some(target) = &self.target else {
            unreachable!("target just made")
        };
        let mut encoder = self.device.create_command_encoder(&Default::default());
        target.render(
            &self.renderer,
            &mut encoder,
            self.renderer.post_antialiasing(),
        );
        self.queue.submit([encoder.finish()]);
        self.device.poll(wgpu::PollType::wait_indefinitely())?;
        Ok(())
    }

    /// Prepares, draws and reads back `scene` as a `width`×`height` image.
    pub fn render(
        &mut self,
        scene: &Scene,
        camera: &OrbitCamera,
        width: u32,
        height: u32,
    ) -> Result<image::RgbaImage, RenderError> {
        if width == 0 || height == 0 {
            return Err(RenderError::EmptyImage { width, height });
        }
        self.prepare(scene, camera, width, height)?;
        self.ensure_target(width, height);
        let Some(target) = &self.target else {
            unreachable!("target just made");
        };
        self.readback
            .draw_and_read(&self.device, &self.queue, &self.renderer, target)
    }

    fn ensure_target(&mut self, width: u32, height: u32) {
        let size = [width.max(1), height.max(1)];
        if self.target.as_ref().is_none_or(|t| t.size() != size) {
            self.target = Some(OffscreenTarget::new(&self.device, &self.renderer, size));
        }
    }
}

/// Draws a prepared [`Renderer`] into an [`OffscreenTarget`] and copies the picture back to
/// the CPU, keeping its staging buffer for the next picture of the same size. The headless
/// renderer reads its frames with one; the window reads its view at a chosen resolution
/// (File ▸ Save view as PNG) with another, on its own device.
#[derive(Default)]
pub struct Readback {
    buffer: Option<(wgpu::Buffer, u64)>,
}

impl Readback {
    /// Draws what `renderer` last prepared into `target` (with the anti-aliasing pass when
    /// the scene wants it), waits for the GPU and returns the picture: sRGB-encoded bytes,
    /// as a PNG holds them.
    pub fn draw_and_read(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        renderer: &Renderer,
        target: &OffscreenTarget,
    ) -> Result<image::RgbaImage, RenderError> {
        let [width, height] = target.size();
        let padded_row = (4 * width).div_ceil(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT)
            * wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;
        let bytes = padded_row as u64 * height as u64;
        if self.buffer.as_ref().is_none_or(|(_, size)| *size != bytes) {
            let buffer = device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("meshseg read-back"),
                size: bytes,
                usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            });
            self.buffer = Some((buffer, bytes));
        }
        let Some((buffer, _)) = &self.buffer else {
            unreachable!("read-back buffer just made");
        };
        let mut encoder = device.create_command_encoder(&Default::default());
        let post_aa = renderer.post_antialiasing();
        target.render(renderer, &mut encoder, post_aa);
        encoder.copy_texture_to_buffer(
            target.texture(post_aa).as_image_copy(),
            wgpu::TexelCopyBufferInfo {
                buffer,
                layout: wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(padded_row),
                    rows_per_image: None,
                },
            },
            wgpu::Extent3d {
                width,
                height,
                depth_or_array_layers: 1,
            },
        );
        queue.submit([encoder.finish()]);
        let slice = buffer.slice(..);
        let (sender, receiver) = std::sync::mpsc::channel();
        slice.map_async(wgpu::MapMode::Read, move |result| {
            // The receiver waits below; a send can only fail if it is gone, and then no one cares.
            let _ = sender.send(result);
        });
        device.poll(wgpu::PollType::wait_indefinitely())?;
        receiver
            .recv()
            .map_err(|_| RenderError::ReadBack("map callback dropped".into()))??;
        let mut pixels = Vec::with_capacity(4 * width as usize * height as usize);
        {
            let mapped = slice
                .get_mapped_range()
                .map_err(|e| RenderError::ReadBack(e.to_string()))?;
            for row in mapped.chunks_exact(padded_row as usize) {
                pixels.extend_from_slice(&row[..4 * width as usize]);
            }
        }
        buffer.unmap();
        image::RgbaImage::from_raw(width, height, pixels).ok_or_else(|| {
            RenderError::ReadBack("pixel count does not match the image size".into())
        })
    }
}

/// Renders `scene` once as seen by `camera` into a `width`×`height` image on a device of its
/// own (see [`request_adapter`] for the choice of adapter). For many frames keep a
/// [`HeadlessRenderer`] instead.
pub fn render_to_image(
    scene: &Scene,
    camera: &OrbitCamera,
    width: u32,
    height: u32,
) -> Result<image::RgbaImage, RenderError> {
    HeadlessRenderer::new()?.render(scene, camera, width, height)
}
