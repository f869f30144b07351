# Test programs that must not run in the sanitizer build (build-asan/, REFLEX_SANITIZE=ON): they
# get the ctest label no_sanitizer, which reflex.sh skips there. One line each, with the reason.
set(REFLEX_NO_SANITIZER_TESTS
)

add_subdirectory(ik)
add_subdirectory(qp)
add_subdirectory(world)
add_subdirectory(plant)
add_subdirectory(render)
add_subdirectory(collision)
add_subdirectory(fuzz)
add_subdirectory(engine)
add_subdirectory(scenarios)
add_subdirectory(metrics)
add_subdirectory(setup)
add_subdirectory(slurm)
