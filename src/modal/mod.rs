//! Modal parameter estimation: poly-reference LSCF, stabilization, selection, LSFD, OBMA.
