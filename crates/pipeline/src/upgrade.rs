//! `crowdfit upgrade`: a graph artifact of an earlier schema version rewritten in the
//! current one (`docs/formats.md`, "Compatibility").

use std::path::Path;

use crowdfit_runtime::build::GraphBody;

use crate::Result;

/// What an upgrade did.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Upgraded {
    /// The schema version the input was written with.
    pub from: u32,
    /// The version written (the current one).
    pub to: u32,
}

/// Reads the graph at `input` (any schema version the runtime reads, migrated as
/// [`Graph::load`] migrates it) and writes it to `out` in the current schema, atomically,
/// keeping its provenance. `out` may not be `input`, nor `-` (an artifact is a file).
pub fn upgrade_graph(input: &Path, out: &Path) -> Result<Upgraded> {
    if out == Path::new("-") {
        return Err(crate::Error::input(
            out,
            "an upgraded graph is an artifact file, not a stream: give --out a file name",
        ));
    }
    crate::inputs::check_outputs(&[("INPUT", input)], &[("--out", out)])?;
    let (artifact, from) = crowdfit_runtime::build::load_artifact(input)?;
    crowdfit_artifact::write(out, &artifact)?;
    Ok(Upgraded {
        from,
        to: <GraphBody as crowdfit_artifact::Body>::KIND.schema_version,
    })
}
