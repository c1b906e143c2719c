//! The fast query against the exhaustive reference, and clustering behaviour, on the
//! built-in store-front scene.

use crowdfit_cluster::{
    ClusterParams, ClustersBody, EdgeScore, Kernel, Levels, Prepared, Query, QueryScratch,
    SimParams, Weighting, cluster_examples,
};
use crowdfit_extract::{ExamplesBody, ExtractParams, extract};
use crowdfit_maps::{MapParams, Maps, build_maps};
use crowdfit_sim::storefront::{StorefrontParams, generate};

pub fn training(seconds: f64, seed: u64) -> (ExamplesBody, Maps, ClustersBody) {
    let g = generate(
        &StorefrontParams {
            seconds,
            ..StorefrontParams::default()
        },
        seed,
    );
    let ex = extract(&[&g.scene], &ExtractParams::default()).unwrap();
    let maps = build_maps(&ex, &MapParams::default()).unwrap();
    let params = ClusterParams::defaults(ex.params.samples());
    let clusters = cluster_examples(&ex, &maps, &params);
    (ex, maps, clusters)
}

/// Scores every held-out query (every `step`-th example of a 120 s scene, seed 99) with
/// the fast query and the exhaustive reference over the same representatives, asserts
/// they are bit-identical, and returns (queries, non-zero scores, evaluated, reps).
fn fast_equals_exhaustive(
    maps: &Maps,
    c: &ClustersBody,
    step: usize,
    levels: Levels,
    union_drop: Option<f64>,
) -> (usize, usize, usize, usize) {
    let held = generate(
        &StorefrontParams {
            seconds: 120.0,
            ..StorefrontParams::default()
        },
        99,
    );
    let qex = extract(&[&held.scene], &ExtractParams::default()).unwrap();
    let p = &c.params;
    let mut scratch = QueryScratch::default();
    scratch.levels = levels;
    scratch.union_drop = union_drop;
    let mut w = Vec::new();
    let (mut queries, mut nonzero, mut evaluated, mut total_reps) = (0, 0, 0usize, 0usize);
    for e in qex.examples.iter().step_by(step) {
        let q = &e.config;
        // An action the training scene never showed has no edges to score.
        let Some(from) = c.actions.id(qex.actions.name(e.from)) else {
            continue;
        };
        for edge in c
            .edges
            .iter()
            .filter(|x| x.from == from && x.clusters().is_some())
        {
            c.params.weights(maps, edge.to, q, &mut w);
            let pq = Prepared::new(&p.sim, q, &w);
            let clusters = edge.clusters().expect("a clustered edge");
            let sc = p.scoring(&c.topology);
            let fast = clusters.score(&sc, Query::new(q, &pq), &mut scratch);
            let slow = clusters.exhaustive_score(&sc, Query::new(q, &pq));
            assert_eq!(
                fast.to_bits(),
                slow.to_bits(),
                "edge {}->{}: fast {fast} vs exhaustive {slow}",
                edge.from,
                edge.to
            );
            nonzero += usize::from(slow > 0.0);
            evaluated += scratch.evaluated;
            total_reps += edge.reps_len();
        }
        queries += 1;
    }
    (queries, nonzero, evaluated, total_reps)
}

#[test]
fn fast_query_equals_exhaustive_reference_on_thousands_of_queries() {
    let (_, maps, c) = training(120.0, 1);
    let (queries, nonzero, evaluated, total_reps) =
        fast_equals_exhaustive(&maps, &c, 4, Levels::Auto, None);
    println!(
        "{queries} queries, {nonzero} non-zero edge scores, fast scored {evaluated} of {total_reps} representatives"
    );
    assert!(queries >= 2000, "only {queries} queries");
    assert!(
        nonzero > queries / 2,
        "the test must exercise non-zero scores: {nonzero}"
    );
    assert!(evaluated < total_reps, "the index prunes something");
}

#[test]
fn fast_query_equals_exhaustive_reference_in_the_other_scoring_modes() {
    // The paper's one-way Sim with map weights (uneven weights: some stimuli unsearched, the
    // two level choices mixed), symmetric with map weights, and a low kernel floor (where
    // λ ≤ 0 for crowded queries and nothing prunes).
    let g = generate(
        &StorefrontParams {
            seconds: 90.0,
            ..StorefrontParams::default()
        },
        5,
    );
    let ex = extract(&[&g.scene], &ExtractParams::default()).unwrap();
    let maps = build_maps(&ex, &MapParams::default()).unwrap();
    let n = ex.params.samples();
    let spec = ClusterParams {
        symmetric: false,
        weighting: Weighting::TargetMap,
        kernel: Kernel {
            floor: 0.85,
            power: 1.0,
        },
        ..ClusterParams::defaults(n)
    };
    let sym_map = ClusterParams {
        weighting: Weighting::TargetMap,
        ..ClusterParams::defaults(n)
    };
    let low = ClusterParams {
        kernel: Kernel {
            floor: 0.55,
            power: 1.0,
        },
        ..ClusterParams::defaults(n)
    };
    let squared = ClusterParams {
        kernel: Kernel {
            floor: 0.7,
            power: 2.0,
        },
        ..ClusterParams::defaults(n)
    };
    // The paper's similarity (α = 2/3: far stimuli score 1/3, and the tags are read), in
    // both directions, and an α between the two forms one-way.
    let paper = ClusterParams {
        sim: SimParams::paper(n),
        ..ClusterParams::defaults(n)
    };
    let mut mid = SimParams::defaults(n);
    (mid.alpha, mid.beta) = (0.9, 0.1);
    let mid_spec = ClusterParams {
        sim: mid,
        symmetric: false,
        ..ClusterParams::defaults(n)
    };
    for (label, params) in [
        ("paper", paper),
        ("alpha 0.9 one-way", mid_spec),
        ("spec", spec),
        ("symmetric map", sym_map),
        ("floor 0.55", low),
        ("floor 0.7 squared", squared),
    ] {
        let c = cluster_examples(&ex, &maps, &params);
        // Every choice of levels gives the same bits (the default one is checked above),
        // unions searched at λ itself and far below it included.
        for (levels, drop) in [
            (Levels::Auto, None),
            (Levels::Intersection, None),
            (Levels::Union, None),
            (Levels::Union, Some(0.0)),
            (Levels::Union, Some(0.5)),
        ] {
            let (queries, nonzero, _, _) = fast_equals_exhaustive(&maps, &c, 12, levels, drop);
            println!(
                "{label}, {levels:?}, drop {drop:?}: {queries} queries, {nonzero} non-zero edge scores"
            );
            assert!(queries >= 500, "{label}: only {queries} queries");
            assert!(nonzero > queries / 4, "{label}: {nonzero} non-zero scores");
        }
    }
}

#[test]
fn clustering_is_deterministic_and_compresses() {
    let (ex, maps, a) = training(60.0, 3);
    let b = cluster_examples(&ex, &maps, &ClusterParams::defaults(ex.params.samples()));
    assert_eq!(a, b);
    let mut other = ClusterParams::defaults(ex.params.samples());
    other.seed = 2;
    let c = cluster_examples(&ex, &maps, &other);
    assert_ne!(
        a.edges, c.edges,
        "another seed visits examples in another order"
    );
    let examples: u64 = a.edges.iter().map(|e| e.examples).sum();
    assert_eq!(examples as usize, ex.examples.len());
    for e in &a.edges {
        let c = e.clusters().expect("calibrated mode clusters every edge");
        let w: f64 = c.weights.iter().sum();
        assert_eq!(w as u64, e.examples, "weights are cluster sizes");
        assert!(c.reps.len() as u64 <= e.examples);
    }
    assert!(a.total_reps() < ex.examples.len() / 2);
}

#[test]
fn constant_none_mode_gives_one_constant_edge_per_source() {
    let (ex, maps, _) = training(60.0, 4);
    let mut p = ClusterParams::defaults(ex.params.samples());
    p.none_mode = crowdfit_cluster::NoneMode::Constant(2.5);
    let c = cluster_examples(&ex, &maps, &p);
    for e in &c.edges {
        if e.to == 0 {
            assert_eq!(e.score, EdgeScore::Constant(2.5));
        } else {
            assert!(matches!(e.score, EdgeScore::Clustered(_)));
        }
    }
}

/// The approximate query's coarser representatives: each is one of the edge's, with its
/// origin and prepared form; the weights add up to the edge's; fewer at a lower
/// threshold; none merged above Sim 1 (every representative stays, with its weight).
#[test]
fn coarsening_keeps_weight_and_takes_representatives_from_the_edge() {
    let (_, maps, a) = training(60.0, 3);
    let p = &a.params;
    let mut fewer = false;
    for e in &a.edges {
        let c = e.clusters().unwrap();
        let total: f64 = c.weights.iter().sum();
        let same = c.coarsen(e.to, &maps, &a.topology, p, 1.5);
        assert_eq!(same.reps.len(), c.reps.len());
        let mut w0 = c.weights.clone();
        let mut w1 = same.weights.clone();
        w0.sort_by(f64::total_cmp);
        w1.sort_by(f64::total_cmp);
        assert_eq!(w0, w1, "nothing merges above Sim 1");
        let coarse = c.coarsen(e.to, &maps, &a.topology, p, 0.85);
        assert_eq!(coarse.weights.iter().sum::<f64>(), total);
        assert!(coarse.reps.len() <= c.reps.len());
        fewer |= coarse.reps.len() < c.reps.len();
        assert_eq!(coarse.prepared.len(), coarse.reps.len());
        for (r, rep) in coarse.reps.iter().enumerate() {
            let i = c
                .reps
                .iter()
                .position(|x| x == rep)
                .expect("one of the edge's");
            assert_eq!(coarse.origins[r], c.origins[i]);
            assert_eq!(coarse.prepared[r], c.prepared[i]);
        }
    }
    assert!(fewer, "a lower threshold merges some representatives");
}
