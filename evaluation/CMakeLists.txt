# nook::evaluation: visibility, per-triangle metrics, coverage reports, plan comparison.
file(GLOB NOOK_EVALUATION_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
if(NOOK_EVALUATION_SOURCES)
  nook_add_library(evaluation SOURCES ${NOOK_EVALUATION_SOURCES} PUBLIC_DEPS nook::core
                   PRIVATE_DEPS TBB::tbb)
  # zlib compresses the report's inline PNGs; without it they are stored uncompressed.
  find_package(ZLIB QUIET)
  if(ZLIB_FOUND)
    target_link_libraries(nook_evaluation PRIVATE ZLIB::ZLIB)
    target_compile_definitions(nook_evaluation PRIVATE NOOK_EVALUATION_HAVE_ZLIB=1)
  endif()
endif()
