# Benchmarks of reflex::plant, with Orocos KDL (through kdl_parser, found by hand as in
# benchmarks/ik) as the side-by-side reference for the dynamics.
find_package(orocos_kdl REQUIRED)
find_path(KDL_PARSER_INCLUDE_DIR kdl_parser/kdl_parser.hpp REQUIRED)
find_library(KDL_PARSER_LIBRARY kdl_parser REQUIRED)
reflex_add_benchmark(reflex_plant_benchmark SOURCES plant_benchmark.cc
  DEPS reflex::plant reflex::world ${KDL_PARSER_LIBRARY} ${orocos_kdl_LIBRARIES})
target_include_directories(reflex_plant_benchmark SYSTEM PRIVATE ${KDL_PARSER_INCLUDE_DIR}
  ${orocos_kdl_INCLUDE_DIRS})
