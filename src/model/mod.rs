//! The bench model: parameters, assembly of M and K, mesh stiffness, eigen-analysis (see MODEL_SPEC.md).
