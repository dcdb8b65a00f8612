//! Errors of the JIT stage.
//!
//! Two kinds are kept apart (STYLE practice 8): a kernel whose inputs do not
//! cover its outputs is a mistake of the caller and gets its own variant;
//! anything Cranelift rejects, or an arena that breaks its own invariants, is
//! always a bug in mech and says so.

use cranelift_module::ModuleError;

/// Why a set of kernels could not be compiled.
#[derive(Debug, thiserror::Error)]
pub enum JitError {
    /// A symbol reachable from an output of `kernel` is neither one of its
    /// `vars` nor one of its `params`.
    #[error("kernel `{kernel}` uses symbol `{name}`, which is neither a variable nor a parameter")]
    UnboundSymbol {
        /// The kernel's name.
        kernel: String,
        /// The symbol's name.
        name: String,
    },
    /// A symbol appears more than once among the `vars` and `params` of
    /// `kernel`, so its slot would be ambiguous.
    #[error("kernel `{kernel}` lists symbol `{name}` more than once among its inputs")]
    DuplicateInput {
        /// The kernel's name.
        kernel: String,
        /// The symbol's name.
        name: String,
    },
    /// Cranelift cannot generate code for the machine mech is running on.
    #[error("the JIT does not support this machine: {0}")]
    UnsupportedHost(String),
    /// Cranelift rejected a function or the module (a verifier or register
    /// allocation failure, or a failed code-memory allocation). Apart from
    /// running out of memory, this is always a bug in mech.
    #[error("internal error (a bug in mech) while compiling kernel `{kernel}`: {source}")]
    Codegen {
        /// The kernel being compiled, or `<module>` for module-wide steps.
        kernel: String,
        /// What Cranelift reported.
        #[source]
        source: Box<ModuleError>,
    },
    /// An invariant of the JIT or of the expression arena does not hold
    /// (for example a call with the wrong number of arguments, a flag
    /// Cranelift does not know, or an import missing from the symbol table).
    /// Always a bug in mech.
    #[error("internal error (a bug in mech) in the JIT: {0}")]
    Internal(String),
}
