# Bullet's double-precision build (the "-float64" libraries of Debian's libbullet-dev) has no CMake
# config of its own: its header folder and two libraries are found by hand, and become the
# imported target Reflex::bullet_float64 (SYSTEM include, BT_USE_DOUBLE_PRECISION). Used by
# world/collision/CMakeLists.txt and by the installed ReflexConfig.cmake (component collision).
# Sets REFLEX_BULLET_FLOAT64_FOUND.
find_path(BULLET_FLOAT64_INCLUDE_DIR btBulletCollisionCommon.h PATH_SUFFIXES bullet)
find_library(BULLET_FLOAT64_COLLISION_LIBRARY BulletCollision-float64)
find_library(BULLET_FLOAT64_LINEARMATH_LIBRARY LinearMath-float64)
if(BULLET_FLOAT64_INCLUDE_DIR AND BULLET_FLOAT64_COLLISION_LIBRARY
   AND BULLET_FLOAT64_LINEARMATH_LIBRARY)
  set(REFLEX_BULLET_FLOAT64_FOUND TRUE)
else()
  set(REFLEX_BULLET_FLOAT64_FOUND FALSE)
endif()
if(REFLEX_BULLET_FLOAT64_FOUND AND NOT TARGET Reflex::bullet_float64)
  add_library(Reflex::bullet_float64 INTERFACE IMPORTED GLOBAL)
  set_target_properties(Reflex::bullet_float64 PROPERTIES
    INTERFACE_INCLUDE_DIRECTORIES "${BULLET_FLOAT64_INCLUDE_DIR}"
    INTERFACE_SYSTEM_INCLUDE_DIRECTORIES "${BULLET_FLOAT64_INCLUDE_DIR}"
    INTERFACE_COMPILE_DEFINITIONS BT_USE_DOUBLE_PRECISION
    INTERFACE_LINK_LIBRARIES
      "${BULLET_FLOAT64_COLLISION_LIBRARY};${BULLET_FLOAT64_LINEARMATH_LIBRARY}")
elseif(NOT TARGET Reflex::bullet_float64)
  # Missing: an empty target, so that the configure goes on to its one message of everything
  # missing (reflex_missing) instead of stopping at the first unknown target.
  add_library(Reflex::bullet_float64 INTERFACE IMPORTED GLOBAL)
endif()
