# One executable per bench/<name>_bench.cc, named bench_<name>. Benchmarks that compare nook against
# a bare third-party baseline in the same run link that library directly (Embree, TBB).
# A benchmark that needs more (another nook module) adds a line below the loop, e.g.
#   target_link_libraries(bench_planner PRIVATE nook::planner)
file(GLOB NOOK_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_bench.cc)
foreach(bench_source ${NOOK_BENCH_SOURCES})
  get_filename_component(name ${bench_source} NAME_WE)
  string(REGEX REPLACE "_bench$" "" name ${name})
  add_executable(bench_${name} ${bench_source})
  target_link_libraries(bench_${name} PRIVATE nook::core embree TBB::tbb)
endforeach()
if(TARGET bench_renderer)
  # The baseline loop draws through the renderer's own context and loader (internal headers).
  target_link_libraries(bench_renderer PRIVATE nook::renderer nook_glad)
endif()
