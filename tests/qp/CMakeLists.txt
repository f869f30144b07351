# Tests of the QP solver (ik/qp), its replay file format and the replay command (engine/).

reflex_add_test(qp_solver_test SOURCES qp_solver_test.cc DEPS reflex::qp LABELS unit)

# Cross-check against ALGLIB (libalglib-dev), used by tests and benchmarks only.
reflex_find_package(ALGLIB libalglib-dev)
reflex_add_test(qp_alglib_test SOURCES qp_alglib_test.cc DEPS reflex::qp ${ALGLIB_LIB}
                LABELS unit)
target_include_directories(qp_alglib_test SYSTEM PRIVATE ${ALGLIB_INCLUDE_DIRS})

# Hard problems (κ up to 1e10, n up to 300, many dependent active rows): feasible, infeasible and
# unbounded by construction, with ALGLIB as the oracle of the optimal value.
reflex_add_test(qp_ill_conditioned_test SOURCES qp_ill_conditioned_test.cc DEPS reflex::qp
                ${ALGLIB_LIB} LABELS unit)
target_include_directories(qp_ill_conditioned_test SYSTEM PRIVATE ${ALGLIB_INCLUDE_DIRS})

# The no-allocation test compiles the solver source itself with EIGEN_RUNTIME_NO_MALLOC (the
# macro changes Eigen's inline code, so linking reflex::qp built without it would be an ODR
# violation), and with -UNDEBUG so that Eigen's allocation check (an eigen_assert) is armed in
# Release builds too. See the comment at the top of qp_no_malloc_test.cc.
reflex_add_test(qp_no_malloc_test
  SOURCES qp_no_malloc_test.cc ${PROJECT_SOURCE_DIR}/ik/qp/qp_solver.cc
  DEPS Eigen3::Eigen
  LABELS unit)
target_include_directories(qp_no_malloc_test PRIVATE
  $<TARGET_PROPERTY:reflex_qp,INTERFACE_INCLUDE_DIRECTORIES>
  $<TARGET_PROPERTY:reflex_errors,INTERFACE_INCLUDE_DIRECTORIES>)
target_compile_definitions(qp_no_malloc_test PRIVATE EIGEN_RUNTIME_NO_MALLOC)
target_compile_options(qp_no_malloc_test PRIVATE -UNDEBUG)

reflex_add_test(qp_file_test SOURCES qp_file_test.cc DEPS reflex::qp_file LABELS unit)

reflex_add_test(qp_replay_test SOURCES qp_replay_test.cc DEPS reflex::qp_file LABELS unit)
reflex_path_definitions(qp_replay_test
  REFLEX_QP_REPLAY "$<TARGET_FILE:reflex_qp_replay>")
add_dependencies(qp_replay_test reflex_qp_replay)

# Random-QP campaign (≥ 100,000 problems, ~10 s CPU in Release): statuses against ground truth
# built into each problem, KKT residuals, warm starts and an ALGLIB subsample. REFLEX_CAMPAIGN_SCALE
# scales the count (default 1.0, 0.2 under AddressSanitizer); see the top of the source.
reflex_add_test(qp_campaign_test SOURCES qp_campaign_test.cc
                DEPS reflex::qp reflex::qp_file ${ALGLIB_LIB} LABELS property)
target_include_directories(qp_campaign_test SYSTEM PRIVATE ${ALGLIB_INCLUDE_DIRS})
