//! Every field of every parameter struct is part of its stage's provenance: changing any
//! one of them changes the provenance, so a stale artifact never looks fresh.

use crowdfit_pipeline::cluster::{ClusterParams, NoneMode};
use crowdfit_pipeline::inputs::Format;
use crowdfit_pipeline::maps::MapParams;
use crowdfit_pipeline::params::{
    ClusterOptions, ExtractOptions, ImportParams, PixelParams, PreprocessOptions, Similarity,
    WeightSource, provenance_of,
};
use crowdfit_pipeline::runtime::build::GraphParams;
use crowdfit_pipeline::runtime::{TimingMode, TimingParams};
use serde::Serialize;
use serde::de::DeserializeOwned;
use serde_json::Value;

/// Every leaf of `v` (a number or a boolean) changed in turn, as JSON values; strings,
/// nulls and empty arrays are counted in `other`.
fn perturbations(v: &Value, other: &mut usize) -> Vec<Value> {
    let mut out = Vec::new();
    match v {
        Value::Object(m) => {
            for (k, x) in m {
                for p in perturbations(x, other) {
                    let mut c = v.clone();
                    c[k] = p;
                    out.push(c);
                }
            }
        }
        Value::Array(a) => {
            if a.is_empty() {
                *other += 1;
            }
            for (i, x) in a.iter().enumerate() {
                for p in perturbations(x, other) {
                    let mut c = v.clone();
                    c[i] = p;
                    out.push(c);
                }
            }
        }
        Value::Number(n) => {
            out.push(match n.as_u64() {
                Some(u) => Value::from(u + 1),
                None => Value::from(n.as_f64().unwrap_or(0.0) * 1.5 + 0.25),
            });
        }
        Value::Bool(b) => out.push(Value::Bool(!b)),
        Value::String(_) | Value::Null => *other += 1,
    }
    out
}

/// Changes each numeric and boolean field of `base` in turn and checks the provenance
/// changes; `variants` are whole values that differ from `base` in one non-numeric field
/// each (an enum, an option), one per such field. Returns the fields changed.
fn every_field_changes_provenance<T: Serialize + DeserializeOwned + PartialEq + std::fmt::Debug>(
    stage: &str,
    base: &T,
    variants: &[T],
) -> usize {
    let want = provenance_of(stage, base).unwrap();
    let v = serde_json::to_value(base).unwrap();
    let mut other = 0;
    let mut changed = 0;
    for p in perturbations(&v, &mut other) {
        let t: T = serde_json::from_value(p.clone()).expect("a perturbed value is a value");
        assert_ne!(&t, base, "{stage}: {p} did not change the value");
        assert_ne!(
            provenance_of(stage, &t).unwrap(),
            want,
            "{stage}: changing a field to {p} left the provenance as it was"
        );
        changed += 1;
    }
    assert_eq!(
        variants.len(),
        other,
        "{stage}: each field that is not a number or a boolean needs a variant"
    );
    for t in variants {
        assert_ne!(t, base);
        assert_ne!(provenance_of(stage, t).unwrap(), want, "{stage}: {t:?}");
        changed += 1;
    }
    changed
}

#[test]
fn every_parameter_of_every_stage_is_in_its_provenance() {
    let import = ImportParams::default();
    let n = every_field_changes_provenance(
        "import",
        &import,
        &[
            ImportParams {
                format: Some(Format::Vsp),
                ..import.clone()
            },
            ImportParams {
                source_fps: Some(15.0),
                ..import.clone()
            },
            ImportParams {
                pixels: PixelParams {
                    homography: Some([0.02, 0.0, 0.0, 0.0, 0.02, 0.0, 0.0, 0.0, 1.0]),
                    ..PixelParams::default()
                },
                ..import.clone()
            },
            ImportParams {
                pixels: PixelParams {
                    pixel_order: crowdfit_pipeline::traj::PixelOrder::ColRow,
                    ..PixelParams::default()
                },
                ..import.clone()
            },
            ImportParams {
                pixels: PixelParams {
                    camera: Some(
                        crowdfit_pipeline::traj::Camera::new(
                            [1000.0, 0.0, 640.0, 0.0, 1000.0, 360.0, 0.0, 0.0, 1.0],
                            [1.0, 0.0, 0.0, 0.0, -1.0, 0.0, 0.0, 0.0, -1.0],
                            [0.0, 0.0, 5.0],
                            vec![-0.1],
                        )
                        .unwrap(),
                    ),
                    ..PixelParams::default()
                },
                ..import.clone()
            },
            ImportParams {
                pixels: PixelParams {
                    action_map: Some("label car skip\n".to_owned()),
                    ..PixelParams::default()
                },
                ..import.clone()
            },
        ],
    );
    assert_eq!(
        n, 14,
        "format, fps, four px_to_m numbers, max_gap_frames, source_fps, and the pixels' \
         homography, pixel_order, camera, action_map, smooth_s, join_fragments"
    );

    let extract = ExtractOptions::default();
    let n = every_field_changes_provenance("extract", &extract, &[]);
    assert_eq!(n, 8, "seven ExtractParams numbers and csv_fps");

    assert_eq!(
        every_field_changes_provenance("maps", &MapParams::default(), &[]),
        9
    );

    let c = ClusterOptions::default();
    let n = every_field_changes_provenance(
        "cluster",
        &c,
        &[
            ClusterOptions {
                c_t: Some(vec![1.0; 5]),
                ..c.clone()
            },
            ClusterOptions {
                none_constant: Some(1.0),
                ..c.clone()
            },
            ClusterOptions {
                similarity: Similarity::OneWay,
                ..c.clone()
            },
            ClusterOptions {
                weights: WeightSource::Map,
                ..c.clone()
            },
        ],
    );
    assert_eq!(n, 13);

    // The cluster stage records the resolved parameters; they too change with every field.
    let resolved = c.params(5).unwrap();
    let n = every_field_changes_provenance(
        "cluster",
        &resolved,
        &[
            ClusterParams {
                none_mode: NoneMode::Constant(1.0),
                ..resolved.clone()
            },
            ClusterParams {
                weighting: crowdfit_pipeline::cluster::Weighting::TargetMap,
                ..resolved.clone()
            },
        ],
    );
    assert!(n >= 15, "{n}");

    let g = GraphParams::default();
    let n = every_field_changes_provenance(
        "graph",
        &g,
        &[
            GraphParams {
                min_len_frames: vec![("phone".into(), 50)],
                ..g.clone()
            },
            GraphParams {
                timing: TimingParams {
                    mode: TimingMode::Paper,
                    ..g.timing
                },
                ..g.clone()
            },
        ],
    );
    assert_eq!(
        n, 6,
        "minimal lengths (a number and a list), W_none, the timing mode and its two strengths"
    );

    // And the whole of preprocess, whose stages are the structs above.
    let p = PreprocessOptions::default();
    assert_ne!(
        provenance_of("p", &p).unwrap(),
        provenance_of(
            "p",
            &PreprocessOptions {
                maps: MapParams {
                    sigma_cells: 3.0,
                    ..p.maps
                },
                ..p.clone()
            }
        )
        .unwrap()
    );
}
