find_package(orocos_kdl REQUIRED)
find_path(KDL_PARSER_INCLUDE_DIR kdl_parser/kdl_parser.hpp REQUIRED)
find_library(KDL_PARSER_LIBRARY kdl_parser REQUIRED)
reflex_add_benchmark(reflex_kinematics_benchmark SOURCES kinematics_benchmark.cc
  DEPS reflex::ik reflex::world ${KDL_PARSER_LIBRARY} ${orocos_kdl_LIBRARIES})
target_include_directories(reflex_kinematics_benchmark SYSTEM PRIVATE ${KDL_PARSER_INCLUDE_DIR}
  ${orocos_kdl_INCLUDE_DIRS})
reflex_add_benchmark(reflex_controller_benchmark SOURCES controller_benchmark.cc
  DEPS reflex::ik reflex::world)
