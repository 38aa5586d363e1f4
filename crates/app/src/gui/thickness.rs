//! Display ▸ Thickness: the faces coloured by their shape diameter
//! ([`decompose::face_thickness`]), what the legend shows, and the value the Inspector reads.
//!
//! # Measuring
//!
//! - A measurement is of one [`Shape`]: the model's mesh, by its revision (every operation
//!   that changes the geometry — a subdivision, a filled hole, a cut's parts, a repair, and
//!   undo or redo of those — puts another mesh in place, with a revision of its own), and
//!   the shape part of its transform, the Gram matrix AᵀA of the linear part A: the model as
//!   shown, up to a rigid motion. The values are in the units of the model as shown (its
//!   scale applied; with the identity transform, the file's units). Moving or turning the
//!   model, and any change of its labels, leave a measurement current; a new mesh or another
//!   scale makes it stale.
//! - While Thickness is on, the [`Meter`] measures the visible models that lack a current
//!   measurement, one at a time (the selected model first), on a thread of its own running a
//!   rayon pool of every core as a job does, and wakes the window when it is done: a frame
//!   never waits. A result for a shape the model no longer has is dropped.
//!   `face_thickness` cannot stop halfway, so a measurement gone stale runs to its end before
//!   the next one starts.
//! - Each [`ModelRecord`] keeps its own measurement ([`Measured`]), so an undo that brings an
//!   older record back brings its measurement back too, and turning Thickness off and on
//!   again measures nothing anew.
//!
//! # Colouring
//!
//! One [`ThicknessScale`] spans the values of every visible model measured ([`scene_scale`]),
//! so that a colour means one thickness across the scene (the parts of a cut, say); each
//! face takes [`ramp_colour`] of its value on that scale, as colours of its own
//! ([`crate::render::Model::set_face_colours`]) while Thickness is on and its model's
//! measurement is current. Otherwise, and while it is being measured, the model shows its
//! patches. The colours are made again only when the scale changes.

use std::sync::Arc;
use std::sync::mpsc::{Receiver, TryRecvError};

use decompose::ThicknessScale;
use glam::{Mat3, Mat4};
use halfedge::{FaceId, Mesh};

use super::model::{ModelId, ModelRecord};
use crate::render::{Model, Scene, ramp_colour};

/// What a measurement was made of: a model's mesh and the shape its transform gives it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Shape {
    mesh_revision: u64,
    /// AᵀA of the transform's linear part A: xx, yy, zz, xy, xz, yz.
    metric: [f32; 6],
}

impl Shape {
    /// The shape of `model` as it is now.
    pub fn of(model: &Model) -> Self {
        let a = Mat3::from_mat4(model.transform);
        let g = a.transpose() * a;
        Self {
            mesh_revision: model.mesh_revision(),
            metric: [
                g.x_axis.x, g.y_axis.y, g.z_axis.z, g.y_axis.x, g.z_axis.x, g.z_axis.y,
            ],
        }
    }

    /// Whether `other` is the same shape: the same mesh, and metrics equal but for rounding
    /// (a turn made of floats leaves the last bits of AᵀA changed).
    pub fn matches(&self, other: &Shape) -> bool {
        let size = (self.metric[..3].iter())
            .chain(&other.metric[..3])
            .fold(0.0f32, |m, v| m.max(v.abs()));
        self.mesh_revision == other.mesh_revision
            && (self.metric.iter().zip(&other.metric)).all(|(a, b)| (a - b).abs() <= 1e-5 * size)
    }

    /// Whether the transform keeps sizes (AᵀA = I): the mesh is measured as it is.
    fn keeps_sizes(&self) -> bool {
        let identity = [1.0, 1.0, 1.0, 0.0, 0.0, 0.0];
        (self.metric.iter().zip(identity)).all(|(a, b)| (a - b).abs() <= 1e-5)
    }
}

/// A model's thickness, measured for one [`Shape`].
pub struct Measured {
    shape: Shape,
    values: Vec<f32>,
    span: Option<ThicknessScale>,
    /// The face colours and the scale they were made on.
    colours: Option<(ThicknessScale, Arc<[[u8; 3]]>)>,
}

impl Measured {
    /// `values` (one a face) measured for `shape`.
    pub fn new(shape: Shape, values: Vec<f32>) -> Self {
        let span = ThicknessScale::spanning(values.iter().copied());
        Self {
            shape,
            values,
            span,
            colours: None,
        }
    }

    /// The value of each face, in the units of the model as shown.
    pub fn values(&self) -> &[f32] {
        &self.values
    }

    /// The smallest and largest value.
    pub fn span(&self) -> Option<ThicknessScale> {
        self.span
    }

    /// The colour of each face on `scale`, made again only when the scale is another.
    pub fn colours_on(&mut self, scale: ThicknessScale) -> Arc<[[u8; 3]]> {
        match &self.colours {
            Some((made_on, colours)) if *made_on == scale => colours.clone(),
            _ => {
                let colours: Arc<[[u8; 3]]> = (self.values.iter())
                    .map(|&v| ramp_colour(scale.normalise(v)))
                    .collect();
                self.colours = Some((scale, colours.clone()));
                colours
            }
        }
    }
}

impl ModelRecord {
    /// The model's measurement, where it is of the model's current shape.
    pub fn current_thickness(&self) -> Option<&Measured> {
        let shape = Shape::of(&self.model);
        (self.thickness.as_ref()).filter(|m| m.shape.matches(&shape))
    }

    fn current_thickness_mut(&mut self) -> Option<&mut Measured> {
        let shape = Shape::of(&self.model);
        (self.thickness.as_mut()).filter(|m| m.shape.matches(&shape))
    }
}

/// What the Inspector says of a face's thickness.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Reading {
    /// Its value, in the units of the model as shown.
    Value(f32),
    /// Thickness is on and the model is being measured (or waits its turn).
    Measuring,
}

/// The thickness of face `f` of `record` for the Inspector: its value where the model's
/// measurement is current (whether or not Thickness is on), `Measuring` while Thickness is
/// on and the visible model waits for one, `None` otherwise.
pub fn reading(record: &ModelRecord, f: FaceId, on: bool) -> Option<Reading> {
    match record.current_thickness() {
        Some(m) => m.values.get(f.idx()).map(|&v| Reading::Value(v)),
        None if on && record.model.visible => Some(Reading::Measuring),
        None => None,
    }
}

/// What the legend shows: the scene's scale, once a model is measured, and whether models
/// are still being measured.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Legend {
    /// The values the ramp runs between.
    pub scale: Option<ThicknessScale>,
    /// A visible model waits for its measurement.
    pub measuring: bool,
}

/// The legend of `scene`, `None` while Thickness is off or nothing is on view.
pub fn legend(scene: &Scene<ModelRecord>) -> Option<Legend> {
    let visible = || scene.models.iter().filter(|r| r.model.visible);
    if !scene.options.thickness || visible().next().is_none() {
        return None;
    }
    Some(Legend {
        scale: scene_scale(scene),
        measuring: visible()
            .any(|r| r.model.mesh().num_faces() > 0 && r.current_thickness().is_none()),
    })
}

/// The scale spanning the current measurements of the visible models of `scene`.
pub fn scene_scale(scene: &Scene<ModelRecord>) -> Option<ThicknessScale> {
    (scene.models.iter())
        .filter(|r| r.model.visible)
        .filter_map(|r| r.current_thickness()?.span)
        .reduce(|a, b| ThicknessScale {
            lo: a.lo.min(b.lo),
            hi: a.hi.max(b.hi),
        })
}

/// The measurement in flight.
struct Running {
    id: ModelId,
    shape: Shape,
    result: Receiver<Vec<f32>>,
}

/// Measures the models' thickness, one at a time, off the frame (see the module docs).
#[derive(Default)]
pub struct Meter {
    running: Option<Running>,
    /// The last measurement whose thread ended without a result, not tried again.
    failed: Option<(ModelId, Shape)>,
}

impl Meter {
    /// Whether a measurement runs.
    pub fn measuring(&self) -> bool {
        self.running.is_some()
    }

    /// One frame's work: takes a finished measurement, starts the next one while Thickness
    /// is on, and gives every model the colours it is to show (or takes them away). `wake`
    /// is asked to repaint when a measurement ends. Returns whether anything the window
    /// shows changed: a measurement taken or started, or a model's colours.
    pub fn update(&mut self, scene: &mut Scene<ModelRecord>, wake: &egui::Context) -> bool {
        let was_running = self.running.is_some();
        self.collect(scene);
        if scene.options.thickness && self.running.is_none() {
            self.start_next(scene, wake);
        }
        colour(scene) || was_running != self.running.is_some()
    }

    /// Takes the running measurement's result, if it came, to the model it is for while
    /// the model still has the shape it was measured in.
    fn collect(&mut self, scene: &mut Scene<ModelRecord>) {
        let Some(running) = &self.running else {
            return;
        };
        let values = match running.result.try_recv() {
            Ok(values) => values,
            Err(TryRecvError::Empty) => return,
            Err(TryRecvError::Disconnected) => {
                self.failed = Some((running.id, running.shape));
                self.running = None;
                return;
            }
        };
        if let Some(record) = scene.models.iter_mut().find(|r| r.id == running.id)
            && Shape::of(&record.model).matches(&running.shape)
            && values.len() == record.model.mesh().num_faces()
        {
            record.thickness = Some(Measured::new(running.shape, values));
        }
        self.running = None;
    }

    /// Starts measuring the first visible model (the selected one first) that lacks a
    /// current measurement.
    fn start_next(&mut self, scene: &Scene<ModelRecord>, wake: &egui::Context) {
        let order = scene.selected.into_iter().chain(0..scene.models.len());
        let next = order.filter_map(|i| scene.models.get(i)).find(|r| {
            let shape = Shape::of(&r.model);
            r.model.visible
                && r.model.mesh().num_faces() > 0
                && r.current_thickness().is_none()
                && self
                    .failed
                    .is_none_or(|(id, s)| id != r.id || !s.matches(&shape))
        });
        let Some(record) = next else {
            return;
        };
        let shape = Shape::of(&record.model);
        let (mesh, transform) = (record.model.mesh().clone(), record.model.transform);
        let (tx, rx) = std::sync::mpsc::channel();
        let wake = wake.clone();
        let spawned = std::thread::Builder::new()
            .name("meshseg thickness".into())
            .spawn(move || {
                // In a pool of its own, as a job's work runs (crate::threads); where none
                // can start, the thread ends without a result and the model is not tried
                // again.
                if let Ok(pool) = crate::threads::pool(crate::threads::cores(), "thickness") {
                    let _ = tx.send(pool.install(|| measure(&mesh, shape, transform)));
                }
                wake.request_repaint();
            });
        match spawned {
            Ok(_) => {
                self.running = Some(Running {
                    id: record.id,
                    shape,
                    result: rx,
                })
            }
            Err(_) => self.failed = Some((record.id, shape)),
        }
    }
}

/// The thickness of `mesh` as `transform` shows it (whose shape is `shape`).
fn measure(mesh: &Arc<Mesh>, shape: Shape, transform: Mat4) -> Vec<f32> {
    if shape.keeps_sizes() {
        return decompose::face_thickness(mesh);
    }
    let mut shown = Mesh::clone(mesh);
    halfedge::transform::transform(&mut shown, Mat4::from_mat3(Mat3::from_mat4(transform)));
    decompose::face_thickness(&shown)
}

/// Gives each model the colours of its thickness on the scene's scale while Thickness is on
/// and its measurement is current, and its patches otherwise. Returns whether a model's
/// colours changed.
fn colour(scene: &mut Scene<ModelRecord>) -> bool {
    let scale = scene
        .options
        .thickness
        .then(|| scene_scale(scene))
        .flatten();
    let mut changed = false;
    for record in &mut scene.models {
        let before = record.model.face_colours().map(Arc::as_ptr);
        let colours = match scale {
            Some(scale) if record.model.visible => {
                record.current_thickness_mut().map(|m| m.colours_on(scale))
            }
            _ => None,
        };
        // A measurement has one value a face of the mesh it is current for, so the count
        // always fits; were it not to, the patches show.
        if record.model.set_face_colours(colours).is_err() {
            let _ = record.model.set_face_colours(None);
        }
        changed |= record.model.face_colours().map(Arc::as_ptr) != before;
    }
    changed
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::gui::model::ModelIds;
    use glam::{Quat, Vec3};

    fn record(ids: &mut ModelIds) -> ModelRecord {
        let soup = halfedge::shapes::icosphere(1);
        let (mesh, _) = Mesh::from_soup(&soup).expect("builds");
        ModelRecord::from_file(
            ids.issue(),
            Model::new("ball.obj", Arc::new(mesh)),
            Arc::new(soup),
            "ball".into(),
        )
    }

    fn measured(record: &mut ModelRecord, values: Vec<f32>) {
        record.thickness = Some(Measured::new(Shape::of(&record.model), values));
    }

    #[test]
    fn moving_turning_and_labels_keep_a_measurement_and_a_new_mesh_or_scale_does_not() {
        let mut ids = ModelIds::default();
        let mut r = record(&mut ids);
        let faces = r.model.mesh().num_faces();
        measured(&mut r, vec![1.0; faces]);
        assert!(r.current_thickness().is_some());

        // Labels are no geometry.
        let labels = (0..faces).map(|f| Some((f % 3) as u32)).collect();
        r.model.set_labels(labels).expect("one a face");
        assert!(r.current_thickness().is_some(), "labels changed");
        // Nor is a rigid motion, a mirror included.
        r.model.transform = Mat4::from_rotation_translation(
            Quat::from_axis_angle(Vec3::new(1.0, 2.0, 3.0).normalize(), 1.1),
            Vec3::new(5.0, -2.0, 0.5),
        ) * Mat4::from_scale(Vec3::new(-1.0, 1.0, 1.0));
        assert!(
            r.current_thickness().is_some(),
            "moved, turned and mirrored"
        );
        // A scale changes the thickness.
        r.model.transform *= Mat4::from_scale(Vec3::new(1.0, 2.0, 1.0));
        assert!(r.current_thickness().is_none(), "stretched");
        r.model.transform = Mat4::IDENTITY;
        assert!(
            r.current_thickness().is_some(),
            "back to the shape measured"
        );
        // A new mesh, even the same one again (a subdivision, a fill, a repair set one).
        let mesh = r.model.mesh().clone();
        r.set_mesh(mesh);
        assert!(r.current_thickness().is_none(), "new mesh");
    }

    #[test]
    fn an_undo_brings_the_record_back_with_its_measurement() {
        let mut ids = ModelIds::default();
        let mut old = record(&mut ids);
        let faces = old.model.mesh().num_faces();
        measured(&mut old, (0..faces).map(|f| f as f32).collect());
        // What an operation does: a new record of the same id with a new mesh in its place,
        // the old one kept for undo.
        let mut model = old.model.clone();
        model.set_mesh(old.model.mesh().clone());
        let new = ModelRecord::derived(old.id, model, Default::default(), "ball".into());
        assert!(new.current_thickness().is_none());
        assert_eq!(
            old.current_thickness().map(|m| m.values()[7]),
            Some(7.0),
            "the record taken out keeps its measurement"
        );
    }

    #[test]
    fn one_scale_spans_the_visible_models_and_colours_follow_it() {
        let mut ids = ModelIds::default();
        let mut scene = Scene::<ModelRecord>::default();
        let (mut a, mut b, mut hidden) = (record(&mut ids), record(&mut ids), record(&mut ids));
        let faces = a.model.mesh().num_faces();
        measured(
            &mut a,
            (0..faces).map(|f| 1.0 + f as f32 / faces as f32).collect(),
        );
        measured(&mut b, vec![4.0; faces]);
        measured(&mut hidden, vec![100.0; faces]);
        hidden.model.visible = false;
        scene.models = vec![a, b, hidden];
        assert_eq!(legend(&scene), None, "Thickness is off");
        colour(&mut scene);
        assert!(
            scene
                .models
                .iter()
                .all(|r| r.model.face_colours().is_none())
        );

        scene.options.thickness = true;
        let scale = scene_scale(&scene).expect("measured");
        assert_eq!(scale, ThicknessScale { lo: 1.0, hi: 4.0 });
        assert_eq!(
            legend(&scene),
            Some(Legend {
                scale: Some(scale),
                measuring: false
            })
        );
        colour(&mut scene);
        let of = |scene: &Scene<ModelRecord>, m: usize| {
            scene.models[m]
                .model
                .face_colours()
                .expect("coloured")
                .clone()
        };
        // The thinnest face of the scene is the ramp's start, the thickest its end.
        assert_eq!(of(&scene, 0)[0], ramp_colour(0.0));
        assert!((of(&scene, 1).iter()).all(|&c| c == ramp_colour(1.0)));
        assert!(scene.models[2].model.face_colours().is_none(), "hidden");
        // Colours are made once per scale: the next frame sets the very same.
        let before = of(&scene, 0);
        colour(&mut scene);
        assert!(Arc::ptr_eq(&before, &of(&scene, 0)));

        // A model that grows stale shows its patches, leaves the scale, and the legend says
        // it is being measured.
        scene.models[1].model.transform = Mat4::from_scale(Vec3::splat(2.0));
        colour(&mut scene);
        assert!(scene.models[1].model.face_colours().is_none());
        let legend = legend(&scene).expect("on");
        assert!(legend.measuring);
        let narrower = legend.scale.expect("model 0 is still measured");
        assert!((narrower.hi - (1.0 + (faces - 1) as f32 / faces as f32)).abs() < 1e-6);
        assert!(
            !Arc::ptr_eq(&before, &of(&scene, 0)),
            "recoloured on its own scale"
        );
        assert_eq!(of(&scene, 0)[faces - 1], ramp_colour(1.0));

        let f = FaceId::new(3);
        assert_eq!(
            reading(&scene.models[0], f, true),
            Some(Reading::Value(1.0 + 3.0 / faces as f32))
        );
        assert_eq!(reading(&scene.models[1], f, true), Some(Reading::Measuring));
        assert_eq!(reading(&scene.models[1], f, false), None);
    }

    #[test]
    fn the_meter_measures_off_the_frame_and_drops_a_stale_result() {
        let ctx = egui::Context::default();
        let mut ids = ModelIds::default();
        let mut scene = Scene {
            models: vec![record(&mut ids)],
            ..Scene::default()
        };
        let mut meter = Meter::default();
        meter.update(&mut scene, &ctx);
        assert!(
            !meter.measuring(),
            "nothing is measured while Thickness is off"
        );

        scene.options.thickness = true;
        let wait = |meter: &mut Meter, scene: &mut Scene<ModelRecord>| {
            let deadline = std::time::Instant::now() + std::time::Duration::from_secs(60);
            meter.update(scene, &ctx);
            while meter.measuring() {
                assert!(std::time::Instant::now() < deadline, "measured in time");
                std::thread::sleep(std::time::Duration::from_millis(5));
                meter.update(scene, &ctx);
            }
        };
        // A model changed while it is measured: the result is dropped, and it is measured
        // again in its new shape.
        meter.update(&mut scene, &ctx);
        assert!(meter.measuring());
        scene.models[0].model.transform = Mat4::from_scale(Vec3::splat(3.0));
        wait(&mut meter, &mut scene);
        let values = (scene.models[0].current_thickness())
            .map(|m| m.values().to_vec())
            .expect("measured in its new shape");
        // A unit icosphere scaled by 3: as thick as a sphere of radius 3 (its chords are
        // about 2r cos θ, so every value lies between r and 2r).
        assert!(
            values.iter().all(|&v| (2.4..6.5).contains(&v)),
            "{values:?}"
        );
        assert!(scene.models[0].model.face_colours().is_some());
        meter.update(&mut scene, &ctx);
        assert!(!meter.measuring(), "nothing more to measure");
    }
}
