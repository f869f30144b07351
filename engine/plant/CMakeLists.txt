# reflex::plant: the simulated arm the IK loop is closed on (rigid-body dynamics, joint servos,
# series-elastic joints, CVODE integration, and the ideal kinematic plant).
# SUNDIALS is linked PRIVATE: its headers appear only in cvode_integrator.cc.
# Debian's SUNDIALS config asks for OpenMP (find_dependency): with clang that needs LLVM's OpenMP
# runtime, a package of its own, so a config that is there but fails names that package instead.
find_package(SUNDIALS CONFIG QUIET)
if(NOT SUNDIALS_FOUND)
  if(SUNDIALS_DIR AND CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    string(REGEX MATCH "^[0-9]+" clang_major "${CMAKE_CXX_COMPILER_VERSION}")
    reflex_missing("OpenMP for clang, which SUNDIALS's CMake config needs"
      libomp-${clang_major}-dev)
  else()
    reflex_missing(SUNDIALS libsundials-dev)
  endif()
endif()

reflex_add_library(plant
  SOURCES
    cvode_integrator.cc
    dynamic_plant.cc
    kinematic_plant.cc
    plant.cc
    plant_registry.cc
    rigid_body_dynamics.cc
    rigid_plant.cc
    series_elastic_plant.cc
  PUBLIC_DEPS
    Eigen3::Eigen
    reflex::ik
    reflex::errors
  PRIVATE_DEPS
    SUNDIALS::cvode_shared
    SUNDIALS::nvecserial_shared
    SUNDIALS::sunmatrixdense_shared
    SUNDIALS::sunlinsoldense_shared
  INSTALL engine
)
