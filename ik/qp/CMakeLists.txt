# The dense convex QP solver (Goldfarb–Idnani dual active set). Eigen only.
reflex_add_library(qp SOURCES qp_solver.cc PUBLIC_DEPS Eigen3::Eigen reflex::errors INSTALL ik)
