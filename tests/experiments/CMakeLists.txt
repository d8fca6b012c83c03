# The sweep under real schedulers: a one-node Slurm cluster on localhost (a three-task job
# array and its dependent summary job) and GNU parallel, each checked equal to a local run.
# Needs Slurm, munge and parallel (scripts/setup --tests) and root (the daemons' user).
foreach(scheduler IN ITEMS slurm parallel)
  add_test(NAME sweep_${scheduler}
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/sweep_schedulers_test.sh $<TARGET_FILE:oe3d_cli>
      ${scheduler})
  set_tests_properties(sweep_${scheduler} PROPERTIES TIMEOUT 900 LABELS scheduler)
endforeach()
