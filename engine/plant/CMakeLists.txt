# reflex::plant: the simulated arm the IK loop is closed on (rigid-body dynamics, joint servos,
# series-elastic joints, CVODE integration, and the ideal kinematic plant).
# SUNDIALS is linked PRIVATE: its headers appear only in cvode_integrator.cc.
find_package(SUNDIALS REQUIRED CONFIG)

reflex_add_library(plant
  SOURCES
    cvode_integrator.cc
    dynamic_plant.cc
    kinematic_plant.cc
    plant.cc
    rigid_body_dynamics.cc
    rigid_plant.cc
    series_elastic_plant.cc
  PUBLIC_DEPS
    Eigen3::Eigen
  PRIVATE_DEPS
    SUNDIALS::cvode_shared
    SUNDIALS::nvecserial_shared
    SUNDIALS::sunmatrixdense_shared
    SUNDIALS::sunlinsoldense_shared
)
