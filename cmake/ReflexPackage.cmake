# The installed CMake package: `cmake --install <build> --prefix <prefix>` puts the headers
# (<prefix>/include/ik/..., world/..., ...), the static libraries and
# <prefix>/lib/cmake/Reflex/{ReflexConfig,ReflexConfigVersion}.cmake in place, with one export
# file per component (Reflex-<component>-targets.cmake):
#   ik         Reflex::ik, Reflex::qp, Reflex::errors          Eigen
#   world      Reflex::world                                   + urdfdom, console_bridge, yaml-cpp
#   collision  Reflex::collision                               + Bullet (double precision)
#   engine     Reflex::engine, Reflex::plant                   + SUNDIALS
#   render     Reflex::render                                  + OSMesa, libpng, FreeType, fontconfig
# A component brings the ones it needs (engine: collision, world, ik). Only the parts that were
# built are installed; asking the package for another one fails with a message naming the option.
include(CMakePackageConfigHelpers)
set(REFLEX_CMAKE_INSTALL_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/Reflex)

get_property(reflex_components GLOBAL PROPERTY REFLEX_INSTALLED_COMPONENTS)
list(REMOVE_DUPLICATES reflex_components)
foreach(component IN LISTS reflex_components)
  install(EXPORT Reflex_${component} NAMESPACE Reflex::
    FILE Reflex-${component}-targets.cmake DESTINATION ${REFLEX_CMAKE_INSTALL_DIR})
endforeach()

configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/ReflexConfig.cmake.in
  ${PROJECT_BINARY_DIR}/package/ReflexConfig.cmake
  INSTALL_DESTINATION ${REFLEX_CMAKE_INSTALL_DIR})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/package/ReflexConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/package/ReflexConfig.cmake
  ${PROJECT_BINARY_DIR}/package/ReflexConfigVersion.cmake
  ${PROJECT_SOURCE_DIR}/cmake/ReflexBulletFloat64.cmake
  DESTINATION ${REFLEX_CMAKE_INSTALL_DIR})
