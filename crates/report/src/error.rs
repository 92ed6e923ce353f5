//! The one error type of the crate.

/// What can go wrong while computing metrics or drawing a figure.
#[derive(Debug, thiserror::Error)]
pub enum ReportError {
    /// The drawing backend refused an operation.
    #[error("cannot draw {what}: {reason}")]
    Draw { what: String, reason: String },
    /// There was nothing to compute or draw.
    #[error("no data for {0}")]
    Empty(String),
    /// The data or a parameter cannot be used (NaN values, zero bins, an empty window, ...).
    #[error("invalid input for {0}")]
    Invalid(String),
}

/// Maps any displayable backend error to [`ReportError::Draw`] for `what`.
pub fn draw_err<E: std::fmt::Display>(what: &str) -> impl Fn(E) -> ReportError + '_ {
    move |e| ReportError::Draw { what: what.to_string(), reason: e.to_string() }
}
