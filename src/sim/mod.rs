//! Time integration of the bench: Newmark run-up with time-varying mesh stiffness, virtual sensors, tacho.
