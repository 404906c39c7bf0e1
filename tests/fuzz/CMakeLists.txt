# libFuzzer targets (issue #18), built only with -DNOOK_BUILD_FUZZERS=ON and clang; scripts/fuzz.sh
# configures a build-fuzz folder with ASan + UBSan (+ float-cast-overflow) and runs one target.
# Each target feeds the bytes to one reader and accepts nook::InputError as the only way out:
# any crash, sanitizer report, other exception, leak, hang (-timeout) or memory blow-up
# (-rss_limit_mb) is a finding.
foreach(target mission plan mesh point_cloud)
  add_executable(fuzz_${target} ${CMAKE_CURRENT_SOURCE_DIR}/${target}_fuzz.cc)
  target_include_directories(fuzz_${target} PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(fuzz_${target} PRIVATE nook::core)
  target_compile_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
  target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
endforeach()
