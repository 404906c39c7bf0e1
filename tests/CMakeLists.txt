# One GoogleTest binary per *_test.cc, registered as <module>/<name> (tests/core/camera_test.cc ->
# core/camera). Each module's tests link that module.
add_library(nook_test_support STATIC ${CMAKE_CURRENT_SOURCE_DIR}/test_support.cc)
target_include_directories(nook_test_support PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(nook_test_support PUBLIC nook::core GTest::gtest)

set(NOOK_TEST_MODULES core planner refinement preflight renderer evaluation ortho apps reliability)
foreach(module ${NOOK_TEST_MODULES})
  file(GLOB tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/*_test.cc)
  foreach(test_source ${tests})
    get_filename_component(name ${test_source} NAME_WE)
    string(REGEX REPLACE "_test$" "" name ${name})
    if(module STREQUAL "apps" OR module STREQUAL "reliability")
      set(deps nook_cli nook_procedural)
    elseif(module STREQUAL "renderer")
      # Renderer tests read images and photo metadata back with the libraries users' tools use.
      set(deps nook::renderer nook::opencv exiv2lib)
    elseif(module STREQUAL "core" AND name STREQUAL "osgb")
      # Builds OSGB tile sets with OpenSceneGraph and checks ENU placement against PROJ directly.
      set(deps nook::core nook_openscenegraph PROJ::proj)
    elseif(module STREQUAL "evaluation" AND name STREQUAL "renderer_crosscheck")
      # Checks the evaluation's visibility against the renderer's triangle-id output.
      set(deps nook::evaluation nook::renderer)
    else()
      set(deps nook::${module})
    endif()
    nook_add_test(${module} ${name} SOURCES ${test_source} DEPS ${deps})
  endforeach()
endforeach()
