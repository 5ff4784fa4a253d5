//! The workspace engine (paper Section 3): for every node of a slice's grid
//! and every IK branch, decide whether R_σ is empty, keep a witness posture,
//! then derive boundaries, internal barriers and connected components.
//!
//! [`compute`] is the entry point; [`Workspace`] holds the result.

mod bitset;
pub(crate) mod branch_change;
mod certified;
mod classify;
mod engine;
mod fast;
mod fast_state;
mod grid;
mod monte_carlo;
mod output;
#[cfg(feature = "parquet")]
mod parquet;
mod planes;
mod pose;
mod result;
pub(crate) mod search;
mod slice;
mod stack;
mod table;

pub use bitset::NodeSet;
pub use branch_change::BranchChangeOptions;
pub use classify::{barrier, boundary, components};
pub use engine::{
    BRANCHES_AT_ONCE, BYTES_PER_NODE_BRANCH, BYTES_PER_NODE_BRANCH_ALONE, BYTES_PER_NODE_SEARCH,
    compute, compute_with_progress, memory_estimate, support_of,
};
pub use grid::{Axis, Grid};
pub use output::{
    Tables, Written, job_key, summary_json, write_all, write_all_cached, write_nodes_bin,
};
#[cfg(feature = "parquet")]
pub use parquet::{
    BATCH_ROWS, GROUP_ROWS, group_rows, pieces, record_batch_of, schema, write_nodes_parquet,
    write_nodes_parquet_in_groups,
};
pub use pose::reachable_at;
pub use result::{BranchChange, BranchWorkspace, ProofCounts, Workspace};
pub use slice::Slice;
pub use stack::Sweep;
pub(crate) use stack::common_case;
pub use table::{COLUMNS, NodeRow, status, write_nodes_csv};

pub use crate::certify::CertifyOptions;
use crate::error::{Error, Result};
pub use crate::progress::{Progress, Silent};

/// How R_σ is tested for emptiness.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
#[non_exhaustive]
pub enum Method {
    /// Ours: witness continuation from neighbouring nodes over the grid, a
    /// local search around their witnesses where it fails, and a stratified
    /// search matching Monte Carlo's budget there and at seed nodes (see
    /// `docs/fast-method.md`).
    Fast,
    /// The paper's algorithm: up to n_t uniform samples per (node, branch).
    MonteCarlo,
    /// The fast method, then a proof for every node it leaves unreachable:
    /// interval branch and prune over the decision variables
    /// (module `certify`, `docs/certified.md`). Each (node, branch) ends
    /// reachable (a witness), unreachable (proved) or undecided.
    Certified,
}

impl Method {
    /// Name as written at the CLI and in outputs.
    pub(crate) fn name(&self) -> &'static str {
        match self {
            Method::Fast => "fast",
            Method::MonteCarlo => "monte-carlo",
            Method::Certified => "certified",
        }
    }
}

/// Options of a workspace computation.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
#[non_exhaustive]
pub struct Options {
    /// Emptiness test.
    pub method: Method,
    /// n_t: Monte-Carlo samples per (node, branch).
    pub samples: usize,
    /// Seed of every random draw.
    pub seed: u64,
    /// Fast method: spacing of the seed nodes (global search) along each free
    /// axis (cm); on a coarser grid every node is a seed.
    pub seed_spacing: f64,
    /// Fast method: the Monte Carlo budget (uniform draws) that the
    /// stratified search at a seed node matches; 0 means n_t, the budget
    /// matched at every other node the fast method searches.
    pub seed_samples: usize,
    /// Fast method: candidate angle pairs of the local search around the
    /// neighbours' witnesses, at a node where none of them is feasible.
    pub local_samples: usize,
    /// Refuse grids whose estimated memory exceeds this many bytes.
    pub max_memory: u64,
    /// Candidate decisions per (node, pair of branches) of the
    /// branch-change search (`branch_change`); 0 skips it.
    pub branch_change_samples: usize,
    /// Certified method: the width limit and box budgets of the proofs.
    pub certify: crate::certify::CertifyOptions,
}

impl Default for Options {
    /// The paper's budget (n_t = 5000) with the fast method, seed 1, and a
    /// 4 GiB memory limit: the defaults of scenes and of the command line.
    fn default() -> Self {
        Options {
            method: Method::Fast,
            samples: 5000,
            seed: 1,
            seed_spacing: 8.0,
            seed_samples: 0,
            local_samples: 100,
            max_memory: 4 << 30,
            branch_change_samples: 64,
            certify: crate::certify::CertifyOptions::default(),
        }
    }
}

impl Options {
    /// Checks the budgets: n_t ≥ 1 and a positive, finite seed spacing; the
    /// error names the option.
    pub fn validate(&self) -> Result<()> {
        if self.samples == 0 {
            return Err(Error::invalid(
                "samples",
                "0: at least one sample per (node, branch) is needed",
            ));
        }
        if !(self.seed_spacing.is_finite() && self.seed_spacing > 0.0) {
            return Err(Error::invalid(
                "seed_spacing",
                format!("{} must be a positive length in cm", self.seed_spacing),
            ));
        }
        self.certify.validate()
    }
}
