# The parallel-platform mathematics. Header-mostly; the library holds the explicit
# instantiations for double, float and the Q7.24 fixed-point scalar.
add_library(sixdof_platform STATIC
  src/instantiations.cpp
  src/gain_table.cpp
  src/trajectory.cpp
  src/retarget_profile.cpp)
target_include_directories(sixdof_platform PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(sixdof_platform PUBLIC Eigen3::Eigen)
# The core never allocates: any Eigen heap use in it is a hard error at run time.
# (PRIVATE: host tools that include the headers may use dynamic Eigen matrices.)
target_compile_definitions(sixdof_platform PRIVATE EIGEN_NO_MALLOC)
sixdof_core_warnings(sixdof_platform)
