add_subdirectory(ik)
add_subdirectory(qp)
add_subdirectory(world)
add_subdirectory(plant)
