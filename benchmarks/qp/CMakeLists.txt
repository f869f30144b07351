# QP solver benchmarks (Reflex's QpSolver cold and warm, ALGLIB as a peer).
reflex_find_package(ALGLIB libalglib-dev)
reflex_add_benchmark(qp_solver_benchmark SOURCES qp_solver_benchmark.cc
                     DEPS reflex::qp ${ALGLIB_LIB})
target_include_directories(qp_solver_benchmark SYSTEM PRIVATE ${ALGLIB_INCLUDE_DIRS})
