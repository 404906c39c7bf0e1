# The nook CLI. Commands live in nook_cli so tests can call them; main.cc only forwards argv.
# apps/procedural/ holds the generator of the bundled demo proxies (`nook asset`).
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/procedural/CMakeLists.txt)
  add_subdirectory(procedural)
endif()

file(GLOB NOOK_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/command*.cc
     ${CMAKE_CURRENT_SOURCE_DIR}/cli_util.cc ${CMAKE_CURRENT_SOURCE_DIR}/pipeline.cc
     ${CMAKE_CURRENT_SOURCE_DIR}/plan_writer.cc ${CMAKE_CURRENT_SOURCE_DIR}/stages.cc
     ${CMAKE_CURRENT_SOURCE_DIR}/job_array.cc
     ${CMAKE_CURRENT_SOURCE_DIR}/rehearsal.cc
     ${CMAKE_CURRENT_SOURCE_DIR}/run_report.cc)
add_library(nook_cli STATIC ${NOOK_CLI_SOURCES})
target_include_directories(nook_cli PUBLIC ${PROJECT_SOURCE_DIR})
# nook rehearse reads the image ids COLMAP's database gave the photos.
find_package(SQLite3 REQUIRED)
target_link_libraries(nook_cli PUBLIC nook::core CLI11::CLI11 PRIVATE nook_procedural nook::opencv SQLite::SQLite3)
target_compile_definitions(nook_cli PRIVATE NOOK_SOURCE_ASSETS_DIR="${PROJECT_SOURCE_DIR}/assets")
foreach(module planner refinement preflight renderer evaluation ortho)
  if(TARGET nook_${module})
    target_link_libraries(nook_cli PUBLIC nook::${module})
    string(TOUPPER ${module} upper)
    target_compile_definitions(nook_cli PUBLIC NOOK_HAVE_${upper}=1)
  endif()
endforeach()

add_executable(nook main.cc)
target_link_libraries(nook PRIVATE nook_cli)
