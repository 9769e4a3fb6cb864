//! The domain's validation error: a field path in the request's terms and what is wrong.

/// One thing wrong with a request, named by its path (`task.polygon[3]`, `robot.dh[1].a`).
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("{path}: {message}")]
pub struct FieldError {
    /// Dotted/indexed path of the offending field, as in the JSON request.
    pub path: String,
    /// What is wrong, for a person.
    pub message: String,
}

impl FieldError {
    /// A new error for `path`.
    pub fn new(path: impl Into<String>, message: impl Into<String>) -> Self {
        Self { path: path.into(), message: message.into() }
    }

    /// The same error under a parent path: `robot` + `dh[2].a` → `robot.dh[2].a`.
    pub fn under(mut self, parent: &str) -> Self {
        self.path = if self.path.is_empty() {
            parent.to_string()
        } else if self.path.starts_with('[') {
            format!("{parent}{}", self.path)
        } else {
            format!("{parent}.{}", self.path)
        };
        self
    }
}

impl From<crate::kinematics::ModelError> for FieldError {
    fn from(e: crate::kinematics::ModelError) -> Self {
        FieldError::new(e.path, e.message)
    }
}
