//! Every shipped scene loads and renders (tiny and fast here), without NaN or fallbacks.

use lustre::load::{load, LoadOptions};
use lustre::render::{render, RenderOptions};

#[test]
fn every_shipped_scene_renders() {
    // The shipped scenes' tables go to the test process's own cache.
    crate::common::private_cache();
    let mut scenes: Vec<_> = std::fs::read_dir("scenes")
        .unwrap()
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|e| e == "lua"))
        .collect();
    scenes.sort();
    assert!(scenes.len() >= 6, "{scenes:?}");
    for path in scenes {
        let opts = LoadOptions {
            overrides: vec!["film.width=24".into(), "film.height=16".into()],
            ..LoadOptions::default()
        };
        let l = load(&path, &opts).unwrap_or_else(|e| panic!("{}: {e:#}", path.display()));
        let ro = RenderOptions {
            spp: 2,
            seed: 0,
            filter: l.film.filter,
            progress: false,
        };
        let (img, stats) = render(&l.scene, &l.camera, &l.integrator, 24, 16, &ro);
        assert_eq!(stats.nan_samples, 0, "{}", path.display());
        assert_eq!(stats.frame_fallbacks, 0, "{}", path.display());
        assert!(
            img.pixels.iter().all(|p| p.is_finite()),
            "{}",
            path.display()
        );
        assert!(
            img.pixels.iter().any(|p| p.max_element() > 0.0),
            "{}: black",
            path.display()
        );
    }
}
