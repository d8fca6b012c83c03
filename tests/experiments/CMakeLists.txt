# The sweep under real schedulers: a one-node Slurm cluster on localhost (a three-task job
# array and its dependent summary job) and GNU parallel, each checked equal to a local run.
# Needs Slurm, munge and parallel (scripts/setup --tests) and root (the daemons' user).
foreach(scheduler IN ITEMS slurm parallel)
  add_test(NAME sweep_${scheduler}
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/sweep_schedulers_test.sh $<TARGET_FILE:oe3d_cli>
      ${scheduler})
  set_tests_properties(sweep_${scheduler} PROPERTIES TIMEOUT 900 LABELS scheduler)
endforeach()

# Every figure docs/results.md and the README quote, recomputed from the stored files of
# experiments/results: fails, listing each, when a figure in the text differs from its file.
find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND)
  add_test(NAME results_figures
    COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/experiments/check_results.py)
else()
  message(WARNING "python3 not found: the results_figures test is not registered")
endif()
