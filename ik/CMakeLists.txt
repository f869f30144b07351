# ik/: kinematics, manipulability and its derivatives, the QP solver and the controller.
# Eigen only: no Bullet, no file or console I/O.

# reflex::errors (Reflex::errors): the exception types (ik/errors.h), a header-only target of its
# own that every layer may use (world, engine, render and scenarios include it without seeing the
# rest of ik/). Its staging folder holds ik/errors.h only; ik/'s own staging folder leaves it out.
reflex_folder_include_dir(ik_staging EXCLUDE errors.h)
set(errors_staging ${PROJECT_BINARY_DIR}/reflex_include/errors)
file(MAKE_DIRECTORY ${errors_staging}/ik)
file(CREATE_LINK ${CMAKE_CURRENT_SOURCE_DIR}/errors.h ${errors_staging}/ik/errors.h SYMBOLIC)
add_library(reflex_errors INTERFACE)
add_library(reflex::errors ALIAS reflex_errors)
add_library(Reflex::errors ALIAS reflex_errors)
target_include_directories(reflex_errors INTERFACE $<BUILD_INTERFACE:${errors_staging}>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(reflex_errors INTERFACE cxx_std_17)
reflex_install_target(reflex_errors ik)
install(FILES errors.h DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/ik)

add_subdirectory(qp)

# The constraint kinds: one .cc file each, globbed (ik/constraints/registry.cc lists them in row
# order). tests/ik/CMakeLists.txt globs them too, for the malloc-guarded test.
file(GLOB constraint_sources RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} CONFIGURE_DEPENDS
  ${CMAKE_CURRENT_SOURCE_DIR}/constraints/*.cc)

reflex_add_library(ik
  SOURCES
    ${constraint_sources}
    ik_controller.cc
    joint_limit_damper.cc
    kinematic_chain.cc
    manipulability.cc
    max_manipulability.cc
    stiffness_profile.cc
  PUBLIC_DEPS Eigen3::Eigen reflex::qp reflex::errors
  INSTALL ik)
