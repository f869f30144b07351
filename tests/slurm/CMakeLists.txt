# The Slurm job array of scenarios/slurm/ on a real single-node Slurm started by the test on
# localhost (Debian's slurm-wlm and munge, own munge key and slurm.conf, no systemd, no cgroups):
# 3 shards of 10 short runs and the dependent merge, checked against a local run byte for byte.
# Needs root (slurmd runs the jobs) and a cgroup filesystem at /sys/fs/cgroup (Debian 12's slurmd
# cannot start without one); exits 77 (skipped) otherwise, saying which.
add_test(NAME reflex_slurm_array_test
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/slurm_array_test.sh $<TARGET_FILE:reflex>
    ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/work)
set_tests_properties(reflex_slurm_array_test PROPERTIES LABELS slurm TIMEOUT 300
  SKIP_RETURN_CODE 77)
