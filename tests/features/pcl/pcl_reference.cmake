# oe3d_features_pcl_reference: PCL 1.13's feature pipeline behind a plain interface
# (pcl_reference.h), shared by the PCL oracle test and the PCL benchmark. Compiled for the
# baseline x86-64 like Debian's PCL: PCL's headers under -march=native change Eigen's alignment
# and crash inside PCL. Included from tests/features and benchmarks/features.
# pcl_esf_reference.h: PCL's ESFEstimation, for the ESF oracle test and benchmark.
if(NOT TARGET oe3d_features_pcl_reference)
  # Debian's PCL io pulls in VTK, whose targets link MPI::MPI_C: find MPI (a C package) first.
  enable_language(C)
  find_package(MPI COMPONENTS C)
  find_package(PCL 1.13 REQUIRED COMPONENTS common io features filters kdtree search)
  add_library(oe3d_features_pcl_reference STATIC ${CMAKE_CURRENT_LIST_DIR}/pcl_reference.cpp
    ${CMAKE_CURRENT_LIST_DIR}/pcl_esf_reference.cpp)
  target_include_directories(oe3d_features_pcl_reference PUBLIC ${CMAKE_CURRENT_LIST_DIR})
  target_include_directories(oe3d_features_pcl_reference SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
  target_link_libraries(oe3d_features_pcl_reference PRIVATE ${PCL_LIBRARIES})
  target_compile_options(oe3d_features_pcl_reference PRIVATE -march=x86-64 -mtune=generic)
  oe3d_set_warnings(oe3d_features_pcl_reference)
endif()
