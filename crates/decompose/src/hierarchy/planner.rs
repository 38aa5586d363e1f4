//! The automatic mode's splits as tasks: each split, once done, is decided on
//! ([`crate::decision::decide`]) and, when kept, makes its children's graphs and starts their
//! splits at once, so that as many splits run side by side as there are patches waiting,
//! whatever order the loop takes them in. A split depends only on its patch, so the tree is
//! the same as when the loop splits each patch as it comes up.

use super::split::{Outcome, Splitter};
use super::{RunReport, Shape};
use crate::decision::{Decision, before_split, decide};
use crate::dijkstra::Dijkstra;
use crate::dual::DualGraph;
use crate::error::{Error, Result};
use std::collections::HashMap;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::mpsc;
use std::time::{Duration, Instant};

/// A split run ahead of the loop, as [`Planner::run`] hands it over.
pub(super) struct Planned {
    /// The split and the decision on it.
    pub outcome: Result<Option<(Outcome, Decision)>>,
    /// Its stage times and distance path.
    pub report: RunReport,
    /// When the split is kept, per child in patch order: its shape, and the key of the task
    /// splitting it, if the size and depth rules let it be split. Empty otherwise.
    pub children: Vec<(Shape, Option<u64>)>,
}

/// The planner: see the module documentation.
pub(super) struct Planner<'a> {
    pub splitter: Splitter<'a>,
    /// The whole mesh's geodesic diameter.
    pub diameter: f32,
    /// The salience threshold.
    pub threshold: f32,
    pub cancel: &'a AtomicBool,
    /// Set when the loop is left early (an error, a cancel): no new split starts.
    pub abandoned: AtomicBool,
    pub next_key: AtomicU64,
}

impl<'a> Planner<'a> {
    /// Splits the patch of `graph` at `depth`, decides on the split and sends both under
    /// `key`, after starting the splits of its children in `scope` when it is kept.
    pub fn run<'s>(
        &'s self,
        scope: &rayon::Scope<'s>,
        key: u64,
        graph: DualGraph,
        depth: usize,
        sender: mpsc::Sender<(u64, Planned)>,
    ) {
        let mut report = RunReport::default();
        // Not started once the loop is gone or going, and not taken when cancelled while
        // it ran: the loop must not take a split whose children were not made.
        let outcome = if self.stopped() {
            Err(Error::Cancelled)
        } else {
            let outcome = self.splitter.split(&graph, depth == 0, None, &mut report);
            if self.stopped() {
                Err(Error::Cancelled)
            } else {
                outcome
            }
        };
        drop(graph);
        let outcome = outcome.map(|o| {
            o.map(|o| {
                let d = decide(
                    self.splitter.params,
                    o.kind,
                    o.children.len(),
                    o.salience,
                    depth,
                    self.threshold,
                );
                (o, d)
            })
        });
        let mut children = Vec::new();
        if let Ok(Some((outcome, decision))) = &outcome
            && decision.is_split()
        {
            children = self.start_children(scope, outcome, depth, &sender, &mut report);
        }
        // After an error or a cancel nobody may be listening.
        let _ = sender.send((
            key,
            Planned {
                outcome,
                report,
                children,
            },
        ));
    }

    /// Makes the graph and shape of each child of a kept split at `depth`, and starts the
    /// split of each that the size and depth rules let be split.
    fn start_children<'s>(
        &'s self,
        scope: &rayon::Scope<'s>,
        outcome: &Outcome,
        depth: usize,
        sender: &mpsc::Sender<(u64, Planned)>,
        report: &mut RunReport,
    ) -> Vec<(Shape, Option<u64>)> {
        let dual = self.splitter.dual;
        let params = self.splitter.params;
        let mut scratch = vec![u32::MAX; dual.num_faces()];
        let mut dijkstra = Dijkstra::new();
        let mut children = Vec::new();
        for faces in &outcome.children {
            let t = Instant::now();
            let graph = DualGraph::of_faces(dual, faces, &mut scratch, params);
            report.timings.dual_graph += t.elapsed().as_secs_f64();
            let shape = Shape::of(&graph, &mut dijkstra, self.diameter);
            let task = before_split(params, faces.len(), depth + 1)
                .is_none()
                .then(|| {
                    let key = self.next_key.fetch_add(1, Ordering::Relaxed);
                    let sender = sender.clone();
                    scope.spawn(move |scope| self.run(scope, key, graph, depth + 1, sender));
                    key
                });
            children.push((shape, task));
        }
        children
    }

    /// Whether the caller cancelled or the loop has ended.
    fn stopped(&self) -> bool {
        self.cancel.load(Ordering::Relaxed) || self.abandoned.load(Ordering::Relaxed)
    }
}

/// The planner's results as they arrive.
pub(super) struct TaskResults {
    pub results: mpsc::Receiver<(u64, Planned)>,
    pub ready: HashMap<u64, Planned>,
}

impl TaskResults {
    /// The result of task `key`, waiting for it if it is still running. On a thread of a
    /// rayon pool (a caller that decomposes several meshes at once runs each in a pool of
    /// its own, which may have a single thread) the wait runs the pool's pending splits
    /// rather than blocking, so that the splits it waits for can run.
    pub fn wait(&mut self, key: u64) -> Result<Planned> {
        loop {
            if let Some(planned) = self.ready.remove(&key) {
                return Ok(planned);
            }
            let received = match rayon::yield_now() {
                // Not on a pool's thread: the splits run on the global pool.
                None => self.results.recv().map_err(|_| ()),
                Some(rayon::Yield::Executed) => match self.results.try_recv() {
                    Err(mpsc::TryRecvError::Empty) => continue,
                    other => other.map_err(|_| ()),
                },
                // Nothing to run here: the splits waited for run on other threads.
                Some(rayon::Yield::Idle) => {
                    match self.results.recv_timeout(Duration::from_micros(200)) {
                        Err(mpsc::RecvTimeoutError::Timeout) => continue,
                        other => other.map_err(|_| ()),
                    }
                }
            };
            match received {
                Ok((k, planned)) => {
                    self.ready.insert(k, planned);
                }
                // Every task has ended without sending `key`: one panicked, and the
                // scope around the loop resumes that panic when the loop returns.
                Err(()) => return Err(Error::Cancelled),
            }
        }
    }
}

/// Sets its flag when dropped.
pub(super) struct AbandonOnDrop<'a>(pub &'a AtomicBool);

impl Drop for AbandonOnDrop<'_> {
    fn drop(&mut self) {
        self.0.store(true, Ordering::Relaxed);
    }
}
