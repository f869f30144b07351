add_subdirectory(ik)
add_subdirectory(qp)
add_subdirectory(plant)
