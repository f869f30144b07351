# reflex::collision: the Bullet collision world of the robot and its spherical obstacles, and the
# distance queries turned into ik::CollisionRow. Bullet's double-precision build (the
# "-float64" libraries of Debian's libbullet-dev) is found by hand, included as SYSTEM so its own
# warnings stay out of -Werror, and linked PRIVATE so its headers never reach dependents.
# The finding is cmake/ReflexBulletFloat64.cmake, which the installed package config runs too:
# it makes the imported target Reflex::bullet_float64.
include(ReflexBulletFloat64)
if(NOT REFLEX_BULLET_FLOAT64_FOUND)
  reflex_missing("Bullet (double precision)" libbullet-dev)
endif()

reflex_add_library(collision
  SOURCES
    collision_world.cc
    motion_registry.cc
    obstacles.cc
  PUBLIC_DEPS
    Eigen3::Eigen
    reflex::ik
    reflex::world
  PRIVATE_DEPS
    Reflex::bullet_float64
  INSTALL collision
)
