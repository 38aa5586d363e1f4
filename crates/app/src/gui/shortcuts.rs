//! The seed program's hotkeys, as one table that both dispatches keys and fills the Help
//! window, so the two cannot disagree.
//!
//! The seed used `d` for both "decompose" and "dual graph"; here `d` decomposes and
//! `Shift+D` shows the dual graph. Its lone `Ctrl` (select the next component) and lone
//! `Alt` (next transform mode) work as taps of the modifier alone; `Tab` also selects.

use egui::{Key, Modifiers};

/// Something a key does.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Action {
    /// Show or hide faces.
    ToggleFaces,
    /// Show or hide edges.
    ToggleEdges,
    /// Show or hide vertices.
    ToggleVertices,
    /// Show or hide the dual graph.
    ToggleDualGraph,
    /// Show or hide face normals.
    ToggleNormals,
    /// Texture instead of patch colours.
    ToggleTexture,
    /// Light or dark palette.
    ToggleInverted,
    /// Show or hide the patch boundaries as lines.
    ToggleBoundaries,
    /// Faces coloured by thickness instead of patch.
    ToggleThickness,
    /// Aim the camera at everything, tightly.
    FrameAll,
    /// Binary decomposition (k = 2) of the selected model.
    Decompose,
    /// Assign the fuzzy faces.
    Partition,
    /// One patch more.
    IncrementK,
    /// Refine the representatives.
    Recluster,
    /// Cut the selected model into its patches.
    Cut,
    /// Select the next model.
    SelectNext,
    /// Loop-subdivide the selected model.
    Subdivide,
    /// Translate → scale → rotate → translate.
    NextTransformMode,
    /// Apply the transform mode along an axis (0 = x, 1 = y, 2 = z) by a step of `sign`.
    Nudge(usize, i8),
    /// Highlight the next hole.
    NextHole,
    /// Fill the highlighted hole.
    FillHole,
    /// Store all models' transforms as a keyframe.
    AddKeyframe,
    /// Play or stop the animation.
    ToggleAnimation,
    /// Open a mesh file.
    Open,
    /// Show the key list.
    Help,
    /// Undo the last change.
    Undo,
    /// Redo the last undone change.
    Redo,
}

/// A key with its modifiers, or a modifier tapped alone.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Trigger {
    /// A key pressed with exactly these modifiers.
    Key(Modifiers, Key),
    /// `Ctrl` pressed and released with no key in between.
    CtrlTap,
    /// `Alt` pressed and released with no key in between.
    AltTap,
}

/// One row of the table.
pub struct Shortcut {
    /// What triggers it.
    pub trigger: Trigger,
    /// What it does.
    pub action: Action,
    /// For the Help window.
    pub description: &'static str,
}

const fn key(key: Key, action: Action, description: &'static str) -> Shortcut {
    Shortcut {
        trigger: Trigger::Key(Modifiers::NONE, key),
        action,
        description,
    }
}

/// Every shortcut, in the order the Help window lists them. `consume_key` ignores extra
/// Shift and Alt, so a shifted key comes before its plain one (Shift+D before D).
pub const SHORTCUTS: &[Shortcut] = &[
    key(Key::F, Action::ToggleFaces, "faces"),
    key(Key::E, Action::ToggleEdges, "edges (open edges blue)"),
    key(Key::V, Action::ToggleVertices, "vertices"),
    Shortcut {
        trigger: Trigger::Key(Modifiers::SHIFT, Key::D),
        action: Action::ToggleDualGraph,
        description: "dual graph (representatives as white squares)",
    },
    key(Key::N, Action::ToggleNormals, "face normals"),
    // Before T, which would take Shift+T too (consume_key ignores an extra Shift).
    Shortcut {
        trigger: Trigger::Key(Modifiers::SHIFT, Key::T),
        action: Action::ToggleThickness,
        description: "thickness (shape diameter) colours",
    },
    key(Key::T, Action::ToggleTexture, "texture"),
    key(Key::C, Action::ToggleInverted, "inverted colours"),
    key(
        Key::B,
        Action::ToggleBoundaries,
        "patch boundaries as lines",
    ),
    key(Key::Home, Action::FrameAll, "frame all"),
    key(
        Key::D,
        Action::Decompose,
        "decompose (k = 2, fuzzy faces grey)",
    ),
    key(Key::P, Action::Partition, "partition the fuzzy faces"),
    key(Key::I, Action::IncrementK, "increment k"),
    key(Key::K, Action::Recluster, "recluster"),
    key(Key::X, Action::Cut, "cut into patches"),
    key(Key::Tab, Action::SelectNext, "select the next model"),
    Shortcut {
        trigger: Trigger::CtrlTap,
        action: Action::SelectNext,
        description: "select the next model (the seed's key)",
    },
    key(Key::S, Action::Subdivide, "Loop-subdivide"),
    Shortcut {
        trigger: Trigger::AltTap,
        action: Action::NextTransformMode,
        description: "transform mode: translate / scale / rotate",
    },
    key(Key::ArrowLeft, Action::Nudge(0, -1), "transform along −x"),
    key(Key::ArrowRight, Action::Nudge(0, 1), "transform along +x"),
    key(Key::ArrowDown, Action::Nudge(1, -1), "transform along −y"),
    key(Key::ArrowUp, Action::Nudge(1, 1), "transform along +y"),
    key(Key::PageDown, Action::Nudge(2, -1), "transform along −z"),
    key(Key::PageUp, Action::Nudge(2, 1), "transform along +z"),
    key(Key::H, Action::NextHole, "find the next hole (outlined)"),
    key(Key::Z, Action::FillHole, "fill the outlined hole"),
    key(Key::Slash, Action::AddKeyframe, "add a keyframe"),
    key(
        Key::Period,
        Action::ToggleAnimation,
        "play / stop the animation",
    ),
    Shortcut {
        trigger: Trigger::Key(Modifiers::COMMAND, Key::O),
        action: Action::Open,
        description: "open a mesh",
    },
    key(Key::F1, Action::Help, "this help"),
    // Redo before Ctrl+Z, which would take Ctrl+Shift+Z too (consume_key ignores an extra
    // Shift); a plain Z (fill) never takes a Ctrl+Z.
    Shortcut {
        trigger: Trigger::Key(Modifiers::COMMAND.plus(Modifiers::SHIFT), Key::Z),
        action: Action::Redo,
        description: "redo",
    },
    Shortcut {
        trigger: Trigger::Key(Modifiers::COMMAND, Key::Y),
        action: Action::Redo,
        description: "redo",
    },
    Shortcut {
        trigger: Trigger::Key(Modifiers::COMMAND, Key::Z),
        action: Action::Undo,
        description: "undo (labels, decomposition steps, cut, subdivide, fill, transforms)",
    },
];

/// Human-readable form of a trigger ("Shift+D", "Ctrl (alone)").
pub fn describe(trigger: Trigger) -> String {
    match trigger {
        Trigger::Key(m, k) => {
            let mut s = String::new();
            if m.command || m.ctrl {
                s.push_str("Ctrl+");
            }
            if m.alt {
                s.push_str("Alt+");
            }
            if m.shift {
                s.push_str("Shift+");
            }
            // Names, not symbols: the bundled fonts lack the arrow glyphs.
            s.push_str(k.name());
            s
        }
        Trigger::CtrlTap => "Ctrl (alone)".into(),
        Trigger::AltTap => "Alt (alone)".into(),
    }
}

/// Turns lone taps of Ctrl and Alt into triggers: a tap is a press and release of the
/// modifier with no key event in between.
#[derive(Default)]
pub struct TapDetector {
    ctrl: Tap,
    alt: Tap,
}

#[derive(Default)]
struct Tap {
    down: bool,
    spoiled: bool,
}

impl Tap {
    fn step(&mut self, now_down: bool, other_key: bool) -> bool {
        let fired = self.down && !now_down && !self.spoiled;
        if now_down && !self.down {
            self.spoiled = false;
        }
        if now_down && other_key {
            self.spoiled = true;
        }
        self.down = now_down;
        fired
    }
}

impl TapDetector {
    /// Feeds one frame's input; returns the taps completed in it.
    pub fn step(&mut self, input: &egui::InputState) -> Vec<Trigger> {
        let other_key = input.events.iter().any(|e| {
            matches!(e, egui::Event::Key { pressed: true, .. })
                || matches!(e, egui::Event::PointerButton { pressed: true, .. })
        });
        let mut out = Vec::new();
        if self.ctrl.step(input.modifiers.ctrl, other_key) {
            out.push(Trigger::CtrlTap);
        }
        if self.alt.step(input.modifiers.alt, other_key) {
            out.push(Trigger::AltTap);
        }
        out
    }
}

/// The actions of this frame's key presses; consumes the keys it uses. Call only when no
/// text field has the keyboard.
pub fn collect(ctx: &egui::Context, taps: &mut TapDetector) -> Vec<Action> {
    let mut actions = Vec::new();
    ctx.input_mut(|input| {
        for trigger in taps.step(input) {
            actions.extend(
                SHORTCUTS
                    .iter()
                    .filter(|s| s.trigger == trigger)
                    .map(|s| s.action),
            );
        }
        for s in SHORTCUTS {
            if let Trigger::Key(m, k) = s.trigger
                && input.consume_key(m, k)
            {
                actions.push(s.action);
            }
        }
    });
    actions
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_seed_key_is_bound_once() {
        for k in [
            Key::F,
            Key::E,
            Key::V,
            Key::D,
            Key::N,
            Key::T,
            Key::C,
            Key::P,
            Key::I,
            Key::K,
            Key::X,
            Key::S,
            Key::H,
            Key::Z,
            Key::Slash,
            Key::Period,
            Key::PageUp,
            Key::PageDown,
        ] {
            let n = SHORTCUTS
                .iter()
                .filter(|s| s.trigger == Trigger::Key(Modifiers::NONE, k))
                .count();
            assert_eq!(n, 1, "{k:?}");
        }
        assert_eq!(describe(SHORTCUTS[3].trigger), "Shift+D");
    }

    #[test]
    fn a_tap_is_a_press_and_release_alone() {
        let mut tap = Tap::default();
        assert!(!tap.step(true, false));
        assert!(tap.step(false, false));
        // Ctrl+O is no tap.
        assert!(!tap.step(true, true));
        assert!(!tap.step(false, false));
    }
}
