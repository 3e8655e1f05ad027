//! The registry is the one declaration of the car parameters: the README's table is
//! rendered from it, and the expansion order it fixes is the documented one.

use quarter_sweep_model::registry::markdown_table;
use quarter_sweep_model::{CarParams, ModelKind, Param, Section};

#[test]
fn readme_spec_table_equals_the_registry() {
    let readme = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../../README.md"))
        .expect("README.md");
    let (start, end) = (
        "<!-- registry table: begin -->\n",
        "<!-- registry table: end -->",
    );
    let i = readme.find(start).expect("begin marker") + start.len();
    let j = readme.find(end).expect("end marker");
    let want = markdown_table();
    assert!(
        readme[i..j] == want,
        "README.md's parameter table differs from the registry; replace it with:\n{want}"
    );
}

#[test]
fn keys_are_unique_and_defaults_are_allowed() {
    for (i, p) in Param::ALL.iter().enumerate() {
        let d = p.def();
        assert_eq!(Param::from_key(d.key), Some(*p));
        assert!(
            d.range.contains(d.default),
            "{}: default {} outside its range",
            d.key,
            d.default
        );
        assert!(Param::ALL[..i].iter().all(|q| q.key() != d.key));
        assert_eq!(CarParams::default()[*p], d.default);
    }
}

#[test]
fn sections_and_applies() {
    assert_eq!(Section::from_key("skyhook"), Some(Section::Control));
    assert!(Param::P0.applies_to(ModelKind::AIR_PASSIVE));
    assert!(!Param::P0.applies_to(ModelKind::LINEAR_SKYHOOK));
    // k_s sets c_sky, so it multiplies skyhook runs of every spring.
    assert!(Param::SpringStiffness.applies_to(ModelKind::AIR_SKYHOOK));
    assert!(!Param::SpringStiffness.applies_to(ModelKind::AIR_PASSIVE));
    assert!(Param::Damping.applies_to(ModelKind::AIR_PASSIVE));
    assert!(!Param::Damping.applies_to(ModelKind::LINEAR_SKYHOOK));
}
