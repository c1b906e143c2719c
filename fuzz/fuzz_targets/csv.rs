//! The annotated CSV reader and its `target` column: any bytes give an error or a scene.
#![no_main]

use std::path::Path;

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    let p = Path::new("fuzz.csv");
    if let Ok((scene, _)) = crowdfit_traj::read_csv_str(p, &text, Default::default()) {
        let _ = crowdfit_traj::read_targets_str(p, &text, &scene);
        let _ = crowdfit_traj::write_csv_string(&scene, None);
    }
});
