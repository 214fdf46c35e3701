//! Every WGSL file in `shaders/` parses and validates with naga, as the renderer assembles it
//! (the common uniforms prepended), and every file is one the renderer loads.

use pivot::render::shaders::{full_source, COMMON, SOURCES};

fn validate(name: &str, source: &str) {
    let module = naga::front::wgsl::parse_str(source)
        .unwrap_or_else(|e| panic!("{name}: {}", e.emit_to_string(source)));
    naga::valid::Validator::new(
        naga::valid::ValidationFlags::all(),
        naga::valid::Capabilities::default(),
    )
    .validate(&module)
    .unwrap_or_else(|e| panic!("{name}: {}", e.emit_to_string(source)));
}

#[test]
fn every_shader_validates() {
    validate("common.wgsl", COMMON);
    for (name, _) in SOURCES {
        let source = full_source(name).expect("listed");
        validate(name, &source);
    }
}

#[test]
fn every_shader_file_is_loaded_by_the_renderer() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("shaders");
    let mut files: Vec<String> = std::fs::read_dir(&dir)
        .expect("shaders/")
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".wgsl"))
        .collect();
    files.sort();
    for f in &files {
        assert!(
            f == "common.wgsl" || SOURCES.iter().any(|(n, _)| n == f),
            "shaders/{f} is not loaded by the renderer"
        );
    }
    assert_eq!(files.len(), SOURCES.len() + 1);
}

#[test]
fn a_broken_shader_is_caught() {
    // The validator is not a rubber stamp: a type error fails.
    let bad =
        format!("{COMMON}\n@fragment fn f() -> @location(0) vec4<f32> {{ return view.eye.x; }}");
    let module = naga::front::wgsl::parse_str(&bad);
    let failed = match module {
        Err(_) => true,
        Ok(m) => naga::valid::Validator::new(
            naga::valid::ValidationFlags::all(),
            naga::valid::Capabilities::default(),
        )
        .validate(&m)
        .is_err(),
    };
    assert!(failed);
}
