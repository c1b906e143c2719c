//! The graph of today's schema, committed (`fixtures/graphs/tiny-v10.bin`): it still loads,
//! and decoding and re-encoding it gives its bytes back, so a change to any type inside a
//! graph without a schema bump fails here (`fixtures/graphs/README.md`).

use std::path::PathBuf;

use crowdfit_artifact::{Artifact, Body, DEFAULT_SIZE_LIMIT, decode, encode};
use crowdfit_runtime::build::{GraphBody, GraphParts};
use crowdfit_runtime::{Graph, TimingMode};

fn fixture(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../fixtures/graphs")
        .join(name)
}

#[test]
fn todays_graph_fixture_loads_and_its_bytes_round_trip() {
    let version = GraphBody::KIND.schema_version;
    let path = fixture(&format!("tiny-v{version}.bin"));
    let bytes = std::fs::read(&path).unwrap_or_else(|_| {
        panic!(
            "no {}: the graph schema is {version}; commit a tiny graph of it there \
             (fixtures/graphs/README.md), keep the older ones and migrate them",
            path.display()
        )
    });
    let g = Graph::from_bytes(&bytes).expect("today's fixture loads");
    assert!(g.actions().len() > 1);
    let a: Artifact<GraphBody> = decode(&path, &bytes, DEFAULT_SIZE_LIMIT).unwrap();
    let again = encode(&a).unwrap();
    assert!(
        again == bytes,
        "{} decodes, but encodes to other bytes: a type inside the graph changed without a \
         schema version bump (GraphBody::KIND.schema_version, and a migration in \
         Graph::migrate)",
        path.display()
    );
}

#[test]
fn the_previous_schemas_load_migrated_and_older_or_newer_ones_are_refused() {
    let now = Graph::from_bytes(&std::fs::read(fixture("tiny-v10.bin")).unwrap()).unwrap();
    assert_eq!(GraphParts::params(&now).timing.mode, TimingMode::Learned);
    for (old_version, mode) in [(8u32, TimingMode::Clocked), (9, TimingMode::Learned)] {
        let old = std::fs::read(fixture(&format!("tiny-v{old_version}.bin"))).unwrap();
        let g = Graph::from_bytes(&old).expect("schemas 8 and 9 are read and migrated");
        assert_eq!(g.actions(), now.actions());
        // Their learned timing is the one they were made with (8: on a clock); their
        // training had no groups.
        assert_eq!(GraphParts::params(&g).timing.mode, mode);
        assert!(!g.companions());
        // The migrated graph is the one an upgrade writes: it re-encodes in the current
        // schema and loads again without migrating.
        let bytes = encode(&Artifact {
            provenance: crowdfit_artifact::Provenance::new("graph"),
            body: GraphBody { graph: g },
        })
        .unwrap();
        assert_eq!(u32::from_le_bytes(bytes[8..12].try_into().unwrap()), 10);
        assert!(Graph::from_bytes(&bytes).is_ok());
        for v in [7u32, 11] {
            let mut b = old.clone();
            b[8..12].copy_from_slice(&v.to_le_bytes());
            let e = Graph::from_bytes(&b).unwrap_err().to_string();
            assert!(e.contains("schema version"), "{v}: {e}");
        }
    }
    // Schema 7 is two behind the one before: refused, naming what remakes it.
    let e = Graph::from_bytes(&std::fs::read(fixture("tiny-v7.bin")).unwrap())
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("schema version 7") && e.contains("preprocess"),
        "{e}"
    );
}
