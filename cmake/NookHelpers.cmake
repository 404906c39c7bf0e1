# nook_add_library(NAME SOURCES ... PUBLIC_DEPS ... PRIVATE_DEPS ...)
# One folder = one target nook_NAME with alias nook::NAME; the include root is the repository root,
# so headers are included as "core/camera.h".
function(nook_add_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES;PUBLIC_DEPS;PRIVATE_DEPS" ${ARGN})
  add_library(nook_${name} STATIC ${ARG_SOURCES})
  add_library(nook::${name} ALIAS nook_${name})
  target_include_directories(nook_${name} PUBLIC ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR}/generated)
  target_link_libraries(nook_${name} PUBLIC ${ARG_PUBLIC_DEPS} PRIVATE ${ARG_PRIVATE_DEPS})
endfunction()

# nook_add_test(MODULE NAME SOURCES ... DEPS ...)
# One binary per test file, registered in CTest as MODULE/NAME (so `ctest -R core/` works).
function(nook_add_test module name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  set(target test_${module}_${name})
  add_executable(${target} ${ARG_SOURCES})
  target_link_libraries(${target} PRIVATE ${ARG_DEPS} nook_test_support GTest::gtest GTest::gtest_main)
  add_test(NAME ${module}/${name} COMMAND ${target})
  set_tests_properties(${module}/${name} PROPERTIES
    ENVIRONMENT "NOOK_SHARED_DATA_DIR=${NOOK_SHARED_DATA_DIR};NOOK_ASSETS_DIR=${NOOK_ASSETS_DIR};NOOK_BINARY=$<TARGET_FILE:nook>")
endfunction()
