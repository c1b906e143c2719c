//! The UCY vsp reader: any bytes give an error or a scene.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    let _ =
        crowdfit_traj::read_vsp_str(std::path::Path::new("fuzz.vsp"), &text, Default::default());
});
