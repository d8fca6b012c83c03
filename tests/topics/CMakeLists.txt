# As oe3d_add_tests(topics), plus: the sampler kernel test reads the module's private header
# and is compiled as the library is (no a*b+c fusion), so both paths round identically.
oe3d_add_tests(topics)
target_include_directories(oe3d_topics_tests PRIVATE ${PROJECT_SOURCE_DIR}/src/topics)
target_compile_options(oe3d_topics_tests PRIVATE -ffp-contract=off)
