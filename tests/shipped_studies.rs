//! Every shipped study (`studies/*.ron`) loads, and every one of its
//! variants is a valid case: a schema change that breaks a study, or a
//! variant that names a field wrongly, is caught here rather than after a
//! long run. Nothing is stepped.

use mpsbem::case::load::apply_overrides;
use mpsbem::case::Setup;
use mpsbem::study::load_study;
use std::path::Path;

#[test]
fn every_shipped_study_and_variant_validates() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut files: Vec<_> = std::fs::read_dir(root.join("studies"))
        .expect("studies folder")
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "ron"))
        .collect();
    files.sort();
    let mut variants = 0;
    for file in &files {
        let study = load_study(file).unwrap_or_else(|e| panic!("{e:#}"));
        let dir = study.case_file.parent().expect("case directory");
        for v in &study.variants {
            let case = apply_overrides(&study.base, &v.sets)
                .unwrap_or_else(|e| panic!("{}: {}: {e:#}", file.display(), v.name));
            let built = match case.dim {
                2 => Setup::<2>::from_case_in(&case, dir).map(|_| ()),
                3 => Setup::<3>::from_case_in(&case, dir).map(|_| ()),
                d => panic!("{}: dim {d}", file.display()),
            };
            if let Err(e) = built {
                panic!("{}: variant {}: {e:#}", file.display(), v.name);
            }
            variants += 1;
        }
    }
    println!("{} studies, {variants} variants valid", files.len());
    assert!(
        files.len() >= 40,
        "only {} shipped studies found",
        files.len()
    );
}
