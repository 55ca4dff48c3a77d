# Tests of the reckon estimator family.
list(APPEND RECKON_FUSION_TEST_SOURCES
  common/broad_regression_test.cpp
  common/reckon_estimator_test.cpp
)
# Its own translation unit in a unity build: the file silences a GCC 12 false positive
# (-Wuninitialized in Eigen temporaries returned through std::function) with a pragma above its
# includes, which in a batch would come after Eigen's headers and so not cover them.
set_source_files_properties(common/reckon_estimator_test.cpp PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
