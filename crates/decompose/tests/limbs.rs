//! Shapes with limbs are not left whole at normal detail (issue 24): a four-legged animal,
//! a five-armed star and a flat figure with arms and legs, built from primitives that meet
//! in smooth fillets (no crease to cut along), each at several resolutions. Each must come
//! out in parts that follow its primitives, with the automatic default.

use decompose::metrics::rand_index_error;
use decompose::{Params, segment as decompose};
use std::collections::HashMap;

mod common;
use common::{LimbedShape, reasons};

/// How well each limb (every part but the body, part 0) came out as a part of its own:
/// for the segment holding most of the limb's faces, the share of the limb in it and the
/// share of it in the limb (both 1 for a limb cut exactly at its base).
fn limb_shares(labels: &[u32], truth: &[u32], parts: usize) -> Vec<(f64, f64)> {
    let mut count: HashMap<(u32, u32), usize> = HashMap::new();
    let mut of_label: HashMap<u32, usize> = HashMap::new();
    let mut of_part = vec![0usize; parts];
    for (&l, &t) in labels.iter().zip(truth) {
        *count.entry((t, l)).or_default() += 1;
        *of_label.entry(l).or_default() += 1;
        of_part[t as usize] += 1;
    }
    (1..parts as u32)
        .map(|part| {
            let (label, n) = count
                .iter()
                .filter(|((t, _), _)| *t == part)
                .map(|((_, l), &n)| (*l, n))
                .max_by_key(|&(l, n)| (n, std::cmp::Reverse(l)))
                .unwrap_or((0, 0));
            let in_segment = n as f64 / of_label.get(&label).copied().unwrap_or(1) as f64;
            let in_limb = n as f64 / of_part[part as usize].max(1) as f64;
            (in_segment, in_limb)
        })
        .collect()
}

/// Decomposes `shape` at each grid step of `steps` with the default parameters, and checks
/// that every limb is a part: most of the segment holding it is the limb, and most of the
/// limb is in that segment.
fn check(shape: &LimbedShape, steps: &[f32]) {
    for &h in steps {
        let mesh = shape.mesh(h);
        assert_eq!(
            mesh.connected_components().0,
            1,
            "{} at step {h}",
            shape.name
        );
        let truth = shape.truth(&mesh);
        let d = decompose(&mesh, &Params::default()).expect("decomposes");
        let ri = rand_index_error(&d.labels, &truth).expect("same length");
        let shares = limb_shares(&d.labels, &truth, shape.num_parts());
        let context = format!(
            "{} at step {h}: {} faces, {} segments for {} parts, RI error {ri:.3}, limb shares \
             {shares:.2?}{}",
            shape.name,
            mesh.num_faces(),
            d.segments,
            shape.num_parts(),
            reasons(&d)
        );
        println!("{context}");
        for (limb, &(in_segment, in_limb)) in shares.iter().enumerate() {
            assert!(
                in_segment > 0.6 && in_limb > 0.6,
                "limb {} is not a part of its own: {context}",
                limb + 1
            );
        }
        assert!(ri < 0.1, "{context}");
    }
}

#[test]
fn a_four_legged_animal_has_its_legs_head_and_tail() {
    check(&LimbedShape::animal(), &[0.12, 0.07, 0.04]);
}

#[test]
fn a_star_has_its_arms() {
    check(&LimbedShape::star(), &[0.1, 0.06, 0.035]);
}

#[test]
fn a_flat_figure_has_its_head_arms_and_legs() {
    // At 10,108 and 26,044 faces (the exact path). Through the proxy path (41,368 faces at
    // step 0.04, 76,812 at 0.03) one leg stays on the body, its cut scoring just under the
    // threshold on the 25,000-face proxy: a known failure, in docs/psb-dev.md.
    check(&LimbedShape::figure(), &[0.08, 0.05]);
}
