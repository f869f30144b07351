# reflex::collision: the Bullet collision world of the robot and its spherical obstacles, and the
# distance queries turned into ik::CollisionRow. Bullet's double-precision build (the
# "-float64" libraries of Debian's libbullet-dev) is found by hand, included as SYSTEM so its own
# warnings stay out of -Werror, and linked PRIVATE so its headers never reach dependents.
find_path(BULLET_FLOAT64_INCLUDE_DIR btBulletCollisionCommon.h PATH_SUFFIXES bullet)
find_library(BULLET_FLOAT64_COLLISION_LIBRARY BulletCollision-float64)
find_library(BULLET_FLOAT64_LINEARMATH_LIBRARY LinearMath-float64)
if(NOT BULLET_FLOAT64_INCLUDE_DIR OR NOT BULLET_FLOAT64_COLLISION_LIBRARY
   OR NOT BULLET_FLOAT64_LINEARMATH_LIBRARY)
  reflex_missing("Bullet (double precision)" libbullet-dev)
endif()
if(NOT TARGET reflex_bullet_float64)
  add_library(reflex_bullet_float64 INTERFACE)
  target_include_directories(reflex_bullet_float64 SYSTEM INTERFACE ${BULLET_FLOAT64_INCLUDE_DIR})
  target_compile_definitions(reflex_bullet_float64 INTERFACE BT_USE_DOUBLE_PRECISION)
  target_link_libraries(reflex_bullet_float64 INTERFACE ${BULLET_FLOAT64_COLLISION_LIBRARY}
    ${BULLET_FLOAT64_LINEARMATH_LIBRARY})
endif()

reflex_add_library(collision
  SOURCES
    collision_world.cc
    obstacles.cc
  PUBLIC_DEPS
    Eigen3::Eigen
    reflex::ik
    reflex::world
  PRIVATE_DEPS
    reflex_bullet_float64
)
